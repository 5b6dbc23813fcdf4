"""MuJoCo as an independent plant (docs/ROBOTS.md, "MuJoCo as the plant"): the MJCF of the
paper's arm has MuJoCo's M and bias equal to the closed form of sec. 2.1 to 1e-9; the closed
loop of the FV controller at 10 kHz on MuJoCo tracks like armctl's own simulator; a plant with
gravity's sign flipped fails both checks; the plant options the controller does not know
(damping, friction loss, armature) reach MuJoCo; bad models and options are refused by name."""

from __future__ import annotations

import math

import armctl
import armctl_core as core
import mujoco
import numpy as np
import pytest
from armctl import overrides
from armctl import reference as R
from armctl import trajectories as T
from armctl.mujoco_plant import MujocoPlant, arm_mjcf, simulate_mujoco
from armctl.registry import REGISTRY
from armctl.simulation import _reference_network, core_objects

#: closed-loop horizon of the comparison (s) and the window its errors are taken over
DURATION, SETTLED = 3.0, 1.0


def random_arm(rng):
    l1, l2 = rng.uniform(0.2, 0.6, 2)
    return core.ArmParams(m1=rng.uniform(0.5, 3), m2=rng.uniform(0.5, 3), l1=l1, l2=l2,
                          lc1=rng.uniform(0.1, 1) * l1, lc2=rng.uniform(0.1, 1) * l2,
                          I1=rng.uniform(0.01, 0.1), I2=rng.uniform(0.01, 0.1),
                          g=rng.uniform(5, 11))


def model_gap(plant, arm, rng, samples=100):
    """Largest |M_mujoco − M| and |bias_mujoco − (C q̇ + G)| over random states."""
    gap_m = gap_b = 0.0
    for _ in range(samples):
        q, qd = rng.uniform(-math.pi, math.pi, 2), rng.uniform(-4, 4, 2)
        M = core.inertia(arm, q)
        bias = core.coriolis(arm, q, qd) @ qd + core.gravity(arm, q)
        gap_m = max(gap_m, np.abs(plant.inertia(q) - M).max())
        gap_b = max(gap_b, np.abs(plant.bias(q, qd) - bias).max())
    return gap_m, gap_b


def test_mujoco_inertia_and_bias_equal_the_closed_form():
    rng = np.random.default_rng(5)
    for arm in [core.ArmParams()] + [random_arm(rng) for _ in range(5)]:
        gap_m, gap_b = model_gap(MujocoPlant(arm_mjcf(arm)), arm, rng)
        assert gap_m < 1e-9 and gap_b < 1e-9, (gap_m, gap_b)
    # the reference's ArmParams and a dict build the same model
    ref_plant = MujocoPlant(arm_mjcf(R.ArmParams()))
    assert model_gap(ref_plant, core.ArmParams(), rng, 10) < (1e-9, 1e-9)


#: The paper's arm as URDF (what MuJoCo reads besides MJCF): no gravity in URDF, so the plant
#: sets it; continuous joints (no limits).
ARM_URDF = """<robot name="arm2">
  <link name="base"/>
  <link name="link1"><inertial><origin xyz="{lc1!r} 0 0"/><mass value="{m1!r}"/>
    <inertia ixx="{I1!r}" iyy="{I1!r}" izz="{I1!r}" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="link2"><inertial><origin xyz="{lc2!r} 0 0"/><mass value="{m2!r}"/>
    <inertia ixx="{I2!r}" iyy="{I2!r}" izz="{I2!r}" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="joint1" type="continuous"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="joint2" type="continuous"><parent link="link1"/><child link="link2"/>
    <origin xyz="{l1!r} 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"""


def test_a_urdf_of_the_arm_loads_with_the_same_dynamics(tmp_path):
    rng = np.random.default_rng(8)
    arm = random_arm(rng)
    text = ARM_URDF.format(**{k: getattr(arm, k) for k in
                              ("m1", "m2", "l1", "lc1", "lc2", "I1", "I2")})
    path = tmp_path / "arm2.urdf"
    path.write_text(text)
    plant = MujocoPlant(str(path), gravity=[0.0, -arm.g, 0.0])
    assert plant.joint_names == ["joint1", "joint2"] and plant.source == str(path)
    assert model_gap(plant, arm, rng) < (1e-9, 1e-9)
    # without the gravity the URDF's plant is MuJoCo's default (along -z): G is missing
    assert model_gap(MujocoPlant(text), arm, rng, 10)[1] > 0.1
    with pytest.raises(ValueError, match=r"^gravity: expected 3 finite values"):
        MujocoPlant(text, gravity=[0.0, -9.8])


def test_a_plant_with_gravity_flipped_fails_the_model_check():
    rng = np.random.default_rng(6)
    gap_m, gap_b = model_gap(MujocoPlant(arm_mjcf(gravity_sign=-1.0)), core.ArmParams(), rng)
    assert gap_m < 1e-9 and gap_b > 1.0


def fv_runs(plant_xml, duration=DURATION, loop="python", **plant_options):
    """armctl's own FV run at 10 kHz and the same controller on MuJoCo."""
    own = armctl.simulate("fv", dt=1e-4, duration=duration)
    cfg = own.config
    ctrl, _, dist, ref, _, _ = core_objects("fv", cfg, None, None, cfg["initial"])
    plant = MujocoPlant(plant_xml, **plant_options)
    mj = simulate_mujoco(ctrl, plant, ref, dt=cfg["dt"], substeps=cfg["substeps"],
                         duration=duration, q0=cfg["q0"], qd0=cfg["qd0"], disturbance=dist,
                         loop=loop)
    assert mj.config["loop"] == loop
    return own, mj


def tracks_like(own, mj, factor=1.05, trace=1e-3):
    """Both runs complete and bounded; over t >= SETTLED the max |e| of MuJoCo's run within
    `factor` of armctl's per joint, and the two error traces within `trace` × armctl's max |e|
    (measured: ratio 1.000, traces within 2.3e-6 × max |e|)."""
    if not (own.ok and mj.ok and len(mj.t) == len(own.t)):
        return False
    w = own.t >= SETTLED
    e_own, e_mj = np.abs(own.error[w]).max(axis=0), np.abs(mj.error[w]).max(axis=0)
    within = np.all(e_mj <= factor * e_own) and np.all(e_own <= factor * e_mj)
    close = np.abs(mj.error[w] - own.error[w]).max(axis=0) <= trace * e_own
    return bool(within and np.all(close) and np.abs(mj.q).max() < 10)


@pytest.fixture(scope="module", params=["python", "cpp"])
def right_and_wrong(request):
    return (fv_runs(arm_mjcf(), loop=request.param),
            fv_runs(arm_mjcf(gravity_sign=-1.0), loop=request.param))


def test_fv_at_10khz_on_mujoco_tracks_like_armctls_simulator(right_and_wrong):
    (own, mj), _ = right_and_wrong
    np.testing.assert_array_equal(mj.t, own.t)
    np.testing.assert_array_equal(mj.xd, own.xd)
    assert tracks_like(own, mj)
    # bounded and tracking, each bound within 1.5x of what it measures (docs/TESTING.md):
    # max |e| over t >= 1 s is 0.085 / 0.028 rad, over t >= 2 s 0.018 / 0.006 rad
    for t_from, measured in ((1.0, [0.0854, 0.0282]), (2.0, [0.0184, 0.0060])):
        e = np.abs(mj.error[own.t >= t_from]).max(axis=0)
        assert np.all(e < 1.5 * np.array(measured)) and np.all(e > np.array(measured) / 1.5)
    # the disturbance recorded is the paper's f = F ω + f_d at the same instants
    np.testing.assert_allclose(mj.f, own.f, rtol=0, atol=1e-9)
    assert math.isfinite(mj.us_per_period) and mj.us_per_period > 0


def test_a_plant_with_gravity_flipped_fails_the_closed_loop_check(right_and_wrong):
    _, (own, wrong) = right_and_wrong
    assert not tracks_like(own, wrong)


def reference_fv(cfg):
    """The NumPy reference FV controller of a config, built as armctl.simulate builds it."""
    spec = REGISTRY["fv"]
    fixed = {"nominal": R.nominal(R.ArmParams(), cfg["known_fraction"]),
             "network": _reference_network(R, spec.network_inputs, cfg["n_nodes"],
                                           cfg["width"], None, None)}
    cls = spec.reference_params_class()
    params = cls(**overrides.reference_kwargs(cls, cfg["gains"], fixed))
    return spec.reference_controller_class()(params, **cfg["initial"])


def test_the_loop_takes_the_reference_controller_and_the_same_steps():
    # the NumPy reference FV and the compiled one give the same loop on MuJoCo (0.05 s)
    cfg = armctl.simulate("fv", dt=1e-4, duration=1e-3).config
    ctrl, _, dist, ref, _, _ = core_objects("fv", cfg, None, None, cfg["initial"])
    runs = [simulate_mujoco(c, MujocoPlant(arm_mjcf()), r, dt=1e-4, duration=0.05)
            for c, r in ((ctrl, ref), (reference_fv(cfg), R.SinusoidReference()))]
    assert runs[0].ok and runs[1].ok
    np.testing.assert_allclose(runs[0].q, runs[1].q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(runs[0].tau, runs[1].tau, rtol=0, atol=1e-9)


def test_the_cpp_loop_is_the_python_loop():
    # armctl_mujoco runs the same loop in C++ (GIL released): same rows, to rounding
    import armctl_mujoco

    assert armctl_mujoco.MUJOCO_VERSION == mujoco.mj_versionString()
    cfg = armctl.simulate("fv", dt=1e-4, duration=1e-3).config
    runs = {}
    for loop in ("python", "cpp"):
        ctrl, _, dist, ref, _, _ = core_objects("fv", cfg, None, None, cfg["initial"])
        runs[loop] = simulate_mujoco(ctrl, MujocoPlant(arm_mjcf()), ref, dt=1e-4, duration=0.2,
                                     disturbance=dist, loop=loop)
    py, cpp = runs["python"], runs["cpp"]
    assert py.ok and cpp.ok and cpp.config["loop"] == "cpp"
    for name in ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f"):
        np.testing.assert_allclose(getattr(cpp, name), getattr(py, name), rtol=0, atol=1e-9,
                                   err_msg=name)
    # the user's spline through the C++ loop, the front end's wrapper unwrapped
    spline = T.Spline([0.0, 0.1, 0.2], [[0.3, 0.7], [0.4, 0.5], [0.2, 0.6]])
    pd = [core.PDController(core.PDParams(nominal=core.ArmParams())) for _ in range(2)]
    a, b = (simulate_mujoco(c, MujocoPlant(arm_mjcf()), spline, dt=1e-3, duration=0.3,
                            loop=loop) for c, loop in zip(pd, ("python", "cpp")))
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12)
    # "auto" takes C++ where it applies and Python elsewhere; "cpp" refuses what it cannot run
    auto = simulate_mujoco(core.ZeroController(), MujocoPlant(arm_mjcf()), R.SinusoidReference(),
                           dt=1e-3, duration=0.01)
    assert auto.config["loop"] == "python"  # the reference's sinusoid is not a C++ type
    with pytest.raises(TypeError, match=r"^reference: the C\+\+ loop takes"):
        simulate_mujoco(core.ZeroController(), MujocoPlant(arm_mjcf()), R.SinusoidReference(),
                        dt=1e-3, duration=0.01, loop="cpp")
    with pytest.raises(TypeError, match=r"^controller: the C\+\+ loop takes"):
        simulate_mujoco(R.ZeroController(), MujocoPlant(arm_mjcf()), core.SinusoidReference(),
                        dt=1e-3, duration=0.01, loop="cpp")


def test_plant_options_reach_mujoco():
    arm = core.ArmParams()
    plant = MujocoPlant(arm_mjcf(arm), damping=[0.3, 0.2], frictionloss=0.05,
                        armature=[0.1, 0.02])
    assert isinstance(plant.model, mujoco.MjModel)
    np.testing.assert_array_equal(plant.model.dof_damping, [0.3, 0.2])
    np.testing.assert_array_equal(plant.model.dof_frictionloss, [0.05, 0.05])
    q = np.array([0.4, -0.9])
    np.testing.assert_allclose(plant.inertia(q), core.inertia(arm, q) + np.diag([0.1, 0.02]),
                               rtol=0, atol=1e-12)
    plant.set_state(q, [1.0, -2.0])
    np.testing.assert_allclose(plant.data.qfrc_passive, [-0.3, 0.4], rtol=0, atol=1e-12)
    # the FV controller still tracks the plant it does not know (damped, with friction)
    own, mj = fv_runs(arm_mjcf(), duration=2.0, damping=0.3, frictionloss=0.05,
                      armature=0.01)
    w = own.t >= SETTLED
    e_own, e_mj = np.abs(own.error[w]).max(axis=0), np.abs(mj.error[w]).max(axis=0)
    assert mj.ok and np.all(e_mj < 1.5 * e_own)  # measured: 0.0863 / 0.0274 against 0.0854
    assert np.abs(mj.q - own.q).max() > 1e-5  # and the plant is not armctl's


def test_a_spline_reference_on_mujoco_with_computed_torque():
    # the user's trajectory on the MuJoCo plant: computed torque on the exact model, undisturbed,
    # follows the spline from rest at its first waypoint and settles at the last
    times = np.array([0.0, 0.5, 1.0, 1.5])
    pos = np.array([[0.3, 0.7], [0.8, 0.2], [0.1, -0.3], [0.5, 0.5]])
    spline = T.Spline(times, pos)
    ctrl = core.ComputedTorqueController(core.ComputedTorqueParams(nominal=core.ArmParams()))
    out = simulate_mujoco(ctrl, MujocoPlant(arm_mjcf()), spline, dt=1e-3, duration=3.0,
                          disturbance=None)
    assert out.ok
    np.testing.assert_array_equal(out.xd[-1], pos[-1])
    assert np.abs(out.error[out.t >= 2.5]).max() < 1e-6  # settled at the last waypoint
    e = np.abs(out.error).max(axis=0)  # measured 1.7e-4 / 2.1e-4 rad while moving (1 kHz)
    assert np.all(e < 1.5 * np.array([1.7e-4, 2.1e-4])) and np.all(e > 1e-5)


def test_bad_models_and_options_are_refused_by_name(tmp_path):
    with pytest.raises(ValueError, match=r"nothing\.xml: no such model file"):
        MujocoPlant(str(tmp_path / "nothing.xml"))
    with pytest.raises(ValueError, match=r"^model text: MuJoCo could not load it"):
        MujocoPlant("<mujoco><worldbody><body><joint type='hinge' axis='0 0'/></body>"
                    "</worldbody></mujoco>")
    ball = ("<mujoco><worldbody><body><joint type='ball'/><inertial pos='0 0 0' mass='1' "
            "diaginertia='1 1 1'/></body></worldbody></mujoco>")
    with pytest.raises(ValueError, match=r"only hinge and slide joints"):
        MujocoPlant(ball)
    with pytest.raises(ValueError, match=r"^damping: expected a scalar or shape \(2,\)"):
        MujocoPlant(arm_mjcf(), damping=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match=r"^armature: must be finite and >= 0"):
        MujocoPlant(arm_mjcf(), armature=-1.0)
    with pytest.raises(ValueError, match=r"^integrator: expected one of"):
        MujocoPlant(arm_mjcf(), integrator="leapfrog")
    plant = MujocoPlant(arm_mjcf())
    with pytest.raises(ValueError, match=r"^q0: expected 2 finite values"):
        simulate_mujoco(core.ZeroController(), plant, R.SinusoidReference(), q0=[0.0] * 3)
    with pytest.raises(ValueError, match=r"^trajectory: has 7 joints, the loop expects 2$"):
        simulate_mujoco(core.ZeroController(), plant,
                        T.Quintic([0.0] * 7, [1.0] * 7, 0.0, 1.0), duration=0.01)


def test_a_diverging_plant_stops_the_run_with_rows_kept(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT here
    # zero torque on a frictionless arm does not diverge; a huge torque from a bogus
    # controller does: MuJoCo's bad-acceleration warning or a non-finite state stops the run
    class Blowup:
        def step(self, t, q, qd, ref, dt):
            return np.array([1e300, -1e300])

    out = simulate_mujoco(Blowup(), MujocoPlant(arm_mjcf()), R.SinusoidReference(),
                          dt=1e-3, duration=0.1)
    assert out.status == "diverged" and out.failed_step >= 1
    assert len(out.t) == out.failed_step and np.all(np.isfinite(out.q))
    assert (tmp_path / "MUJOCO_LOG.TXT").exists()  # MuJoCo noticed it too
