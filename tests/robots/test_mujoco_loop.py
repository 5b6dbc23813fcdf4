"""The n-joint C++ closed loop around MuJoCo (armctl_mujoco.run_loop) on the Panda: the same
rows as the Python loop of armctl.mujoco_plant.simulate_mujoco (same controller type, same
MuJoCo plant with damping and friction loss the controller does not know) to 1e-12 over 0.5 s,
internals included; which loop "auto" takes; the Panda study's MuJoCo runs (now
armctl.simulate(plant="mujoco", damping=, frictionloss=)) equal to the plant it built itself
before."""

from __future__ import annotations

import armctl
import armctl_mujoco
import numpy as np
import pytest
from armctl import robot_sim
from armctl import robot_study as rs
from armctl.mujoco_plant import MujocoPlant, simulate_mujoco
from armctl.robots import load_robot, mujoco_model_from_urdf

DT, SUBSTEPS, DURATION = 1e-3, 2, 0.5
SIGNALS = ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f")
#: the two loops do the same arithmetic but for the disturbance's sums (Eigen against NumPy):
#: rounding only
ATOL = 1e-12


def _objects(controller, payload=1.0, trajectory=None, hardened=False):
    return robot_sim.robot_objects(controller, robot="panda", plant="mujoco", payload=payload,
                                   dt=DT, substeps=SUBSTEPS, duration=DURATION,
                                   trajectory=trajectory, hardened=hardened)


def _plant(o, damping=0.1, frictionloss=0.2):
    loaded = o["loaded"]
    return MujocoPlant(mujoco_model_from_urdf(loaded.urdf, armature=loaded.armature,
                                              damping=damping, frictionloss=frictionloss,
                                              gravity=loaded.gravity, timestep=DT / SUBSTEPS))


def _run(o, loop, disturbance="robot", **plant):
    dist = o["disturbance"] if disturbance == "robot" else disturbance
    return simulate_mujoco(o["controller"], _plant(o, **plant), o["sampler"], dt=DT,
                           substeps=SUBSTEPS, duration=DURATION, q0=o["q0"], qd0=o["qd0"],
                           disturbance=dist, loop=loop, record_internals=True)


def _assert_same(cpp, py):
    assert cpp.status == py.status and cpp.failed_step == py.failed_step
    for name in SIGNALS:
        a, b = getattr(cpp, name), getattr(py, name)
        assert a.shape == b.shape, name
        np.testing.assert_allclose(a, b, rtol=0, atol=ATOL, err_msg=name)
    assert set(cpp.internals) == set(py.internals) and cpp.internals
    for name, v in py.internals.items():
        assert cpp.internals[name].shape == v.shape, name
        np.testing.assert_allclose(cpp.internals[name], v, rtol=0, atol=ATOL, err_msg=name)


@pytest.mark.parametrize("controller,hardened", [("fv", False), ("fv", True),
                                                 ("backstepping", False)])
def test_the_cpp_loop_is_the_python_loop_on_the_panda(controller, hardened):
    assert armctl_mujoco.WITH_PINOCCHIO
    o = _objects(controller, hardened=hardened)
    py, cpp = _run(o, "python"), _run(_objects(controller, hardened=hardened), "cpp")
    assert py.config["loop"] == "python" and cpp.config["loop"] == "cpp"
    assert py.ok and cpp.ok and cpp.q.shape == (round(DURATION / DT) + 1, 7)
    _assert_same(cpp, py)
    # not a comparison of zeros: the arm moves, the disturbance acts, the error is not nil
    assert np.abs(py.q - py.q[0]).max() > 0.05 and np.abs(py.f).max() > 0.1
    assert np.abs(py.error).max() > 1e-3


@pytest.mark.parametrize("controller,trajectory", [
    ("pd", {"kind": "quintic", "goal": [0.2, 0.3, -0.2, -1.8, 0.1, 1.9, 0.6], "t1": 0.4}),
    ("computed_torque", {"kind": "spline", "times": [0.0, 0.25, 0.5],
                         "positions": [[0.0, 0.0, 0.0, -1.5, 0.0, 1.8, 0.8],
                                       [0.1, 0.2, 0.1, -1.6, 0.1, 1.9, 0.7],
                                       [0.2, 0.1, 0.0, -1.7, 0.0, 2.0, 0.8]]}),
])
def test_baselines_and_trajectories_of_n_joints_in_the_cpp_loop(controller, trajectory):
    py = _run(_objects(controller, trajectory=trajectory), "python")
    cpp = _run(_objects(controller, trajectory=trajectory), "auto")
    assert cpp.config["loop"] == "cpp"  # compiled controller and trajectory: C++ by default
    _assert_same(cpp, py)
    assert np.abs(py.xd - py.xd[0]).max() > 0.05  # the trajectory moves


def test_auto_falls_back_to_python_and_cpp_refuses_by_name():
    o = _objects("pd")
    xd = np.asarray(o["sampler"].sample(0.0).xd)

    def hold(t):  # a callable reference: the Python loop only
        return xd, np.zeros(7), np.zeros(7)

    run = simulate_mujoco(o["controller"], _plant(o), hold, dt=DT, substeps=SUBSTEPS,
                          duration=0.05, q0=o["q0"], disturbance=None)
    assert run.ok and run.config["loop"] == "python"
    with pytest.raises(TypeError, match=r"^reference: the C\+\+ loop takes armctl_core's "
                                        r"SinusoidReference7"):
        simulate_mujoco(o["controller"], _plant(o), hold, dt=DT, duration=0.05, q0=o["q0"],
                        disturbance=None, loop="cpp")
    # the paper's 2-joint disturbance pattern on 7 joints (omega of 2 entries): Python only
    paper = _run(_objects("pd"), "auto", disturbance="paper")
    assert paper.config["loop"] == "python" and paper.omega.shape[1] == 2
    with pytest.raises(TypeError, match=r"^disturbance: the C\+\+ loop of 7 joints takes "
                                        r"armctl_core.DisturbanceParams7"):
        _run(_objects("pd"), "cpp", disturbance="paper")
    # a 2-joint controller on the 7-joint plant: the model's joint count is named
    import armctl_core as core

    plant = _plant(o)  # kept alive: run_loop takes the model by its address
    with pytest.raises(ValueError, match=r"^model: the controller has 2 joints, the MuJoCo "
                                         r"model nq = 7, nv = 7$"):
        armctl_mujoco.run_loop(core.ZeroController(), plant.model._address,
                               core.SinusoidReference(), DT, 1, 10, np.zeros(2), np.zeros(2),
                               None, None)


def test_robot_runs_take_the_cpp_loop_and_say_so():
    r = armctl.simulate("fv", robot="panda", plant="mujoco", duration=0.05)
    assert r.ok and r.config["loop"] == "cpp" and r.internals


def test_the_study_runs_mujoco_through_armctl_simulate_as_it_did_itself():
    # before: robot_study built MujocoPlant(..., damping=0.1, frictionloss=0.2) and ran the
    # Python loop; now armctl.simulate(plant="mujoco", damping=, frictionloss=) (C++ loop)
    panda = load_robot("panda")
    new = rs.run_one("fv_hardened", "mujoco", 2.0, DURATION, panda)
    assert new["loop"] == "cpp"
    o = robot_sim.robot_objects("fv", robot=panda, plant="mujoco", payload=2.0, dt=rs.DT,
                                substeps=rs.SUBSTEPS, duration=DURATION, hardened=True,
                                known_fraction=rs.KNOWN_FRACTION)
    old = simulate_mujoco(o["controller"], _plant(o, rs.MUJOCO_DAMPING, rs.MUJOCO_FRICTIONLOSS),
                          o["sampler"], dt=rs.DT, substeps=rs.SUBSTEPS, duration=DURATION,
                          q0=o["q0"], qd0=o["qd0"], disturbance=o["disturbance"],
                          loop="python", record_internals=True)
    for name in ("t", "q", "qd", "xd", "tau", "f", *old.internals):
        ref = getattr(old, name) if name in SIGNALS else old.internals[name]
        np.testing.assert_allclose(new[name], ref, rtol=0, atol=ATOL, err_msg=name)
    m_new, m_old = rs.metrics(new), rs.metrics({**new, "q": old.q, "tau": old.tau})
    for key in ("max_e", "rms_e", "max_tau_ratio"):
        np.testing.assert_allclose(m_new[key], m_old[key], rtol=1e-9, atol=1e-12)


def test_the_cost_measurement_runs_both_loops():
    # python -m armctl.mujoco_costs on a tiny run: both loops ran as asked (it raises
    # otherwise) and every figure is a positive CPU time; no speed is asserted (bench/ and
    # docs/ROBOTS.md hold the measurement)
    from armctl.mujoco_costs import robot_loop_costs

    out = robot_loop_costs(duration=0.02, rounds=2)
    assert out["periods"] == 21 and set(out["controllers"]) == {"fv", "backstepping"}
    for row in out["controllers"].values():
        for key in ("python_cpu_us", "cpp_cpu_us", "python_wall_us", "cpp_wall_us"):
            assert np.isfinite(row[key]) and row[key] > 0, key
        assert row["cpu_ratio"] == pytest.approx(row["python_cpu_us"] / row["cpp_cpu_us"])
