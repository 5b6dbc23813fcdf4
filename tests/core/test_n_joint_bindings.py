"""The n-joint controllers of armctl_core on the Panda (PinocchioModel7: 7 joints, fingers
locked, armature 0.1 kg m^2): one step of each law against the paper's equations written out
here for n joints (FV (19), backstepping (7), (9), the two baselines) with M, C, G from the
model, the Python contract (field errors, try_step, live params), simulate() with the model as
plant, the one-period gain bound, and the 2-link API left as it was.

The laws are written from the paper independently of the core and of armctl.reference: a bug
in the core's generic law fails here. M, C, G come from the Pinocchio model (checked against
MuJoCo and Python pin in tests/robots)."""

from __future__ import annotations

import importlib.metadata

import armctl_core as core  # required test dependency: never skipped
import numpy as np
import pytest

FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


def panda_urdf() -> str:
    dist = importlib.metadata.distribution("example-robot-data")
    path = dist.locate_file(
        "cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf")
    assert path.exists(), path
    return str(path)


@pytest.fixture(scope="module")
def panda():
    return core.PinocchioModel7(panda_urdf(), locked_joints=FINGERS, armature=np.full(7, 0.1))


def mid(model):
    lo, hi = np.asarray(model.lower_position_limit), np.asarray(model.upper_position_limit)
    return 0.5 * (lo + hi)


def gaussian(x, centres, widths):
    """S_j(x) = exp(-|x - c_j|^2 / (2 b_j^2)) (sec. 2.2); centres (In, N)."""
    d2 = ((x[:, None] - centres) ** 2).sum(axis=0)
    return np.exp(-d2 / (2.0 * widths ** 2))


def a_state(model, t=0.37):
    rng = np.random.default_rng(7)
    q0 = mid(model)
    ref = core.SinusoidReference7(offset=q0, amplitude=np.full(7, 0.2)).sample(t)
    q = q0 + rng.uniform(-0.1, 0.1, 7)
    qd = rng.uniform(-0.5, 0.5, 7)
    return t, q, qd, ref


def test_names_follow_the_cpp_templates():
    assert core.FVController7_[7] is core.FVController7 is core.FVController7_N7
    assert core.BacksteppingController7_[7] is core.BacksteppingController7
    assert core.ComputedTorqueState7 is core.PDState7
    assert core.FVParams7.n_nodes == 7
    for name in ("SafetyParams7", "ReferenceSample7", "SinusoidReference7", "DisturbanceParams7",
                 "SimSettings7", "PDController7", "ComputedTorqueController7"):
        assert hasattr(core, name), name
    assert core.RbfNetwork_[(7, 14)].n_inputs == 14  # FV: [q, qd], 2n
    assert core.RbfNetwork_[(7, 28)].n_inputs == 28  # backstepping: [q, qd, alpha, alpha_dot], 4n


def test_params_need_the_nominal_model(panda):
    with pytest.raises(TypeError):
        core.FVParams7()
    p = core.FVParams7(panda, r1=5.0, beta=3.0)
    assert np.array_equal(p.r1, np.full(7, 5.0)) and p.beta == 3.0  # r1: per joint
    assert p.network.n_inputs == 14
    with pytest.raises(ValueError, match=r"FVParams7_N7.r1: must be finite and > 0"):
        core.FVParams7(panda, r1=-1.0)
    with pytest.raises(TypeError, match="unknown field 'r9'"):
        core.FVParams7(panda, r9=1.0)
    with pytest.raises(TypeError, match=r"FVParams7_N7.hardened: base is required"):
        core.FVParams7.hardened(1e-3)
    h = core.FVParams7.hardened(1e-3, core.FVParams7(panda))
    assert h.hardened_dt == 1e-3 and h.gain_bound_problem(1e-3) is None
    s = core.SafetyParams7(tau_max=[87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_array_equal(s.tau_max, [87, 87, 87, 87, 12, 12, 12])
    with pytest.raises(ValueError, match=r"SafetyParams7.tau_max: every entry must be > 0"):
        core.SafetyParams7(tau_max=[87, 87, 87, 87, 12, 12, -1])


def test_fv_step_is_eq_19(panda):
    p = core.FVParams7(panda)
    ctrl = core.FVController7(p)
    t, q, qd, ref = a_state(panda)
    tau = ctrl.step(t, q, qd, ref, 1e-3)
    e, edot = q - ref.xd, qd - ref.xd_dot
    s = p.beta * e + edot
    L = p.beta * edot - ref.xd_ddot
    phi = np.linalg.norm(gaussian(np.concatenate([q, qd]), p.network.centres,
                                  p.network.widths)) + 1.0
    o = p.o0 * np.exp(-p.o_rate * t)
    M, C, G = panda.inertia(q), panda.coriolis(q, qd), panda.gravity(q)
    th, a = p.theta_hat0, p.a_hat0
    ns = np.linalg.norm(s)
    want = (-p.r1 * s + C @ qd + G - C @ s - M @ L
            - 2 * s * th ** 2 / np.sqrt(ns ** 2 * th ** 2 + o ** 2)
            - s * (a * phi) ** 2 / np.sqrt(ns ** 2 * (a * phi) ** 2 + o ** 2))
    np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    assert ctrl.state.theta_hat == pytest.approx(th + 1e-3 * 2 * ns, rel=1e-13)
    assert ctrl.state.a_hat == pytest.approx(a + 1e-3 * ns * phi, rel=1e-13)
    np.testing.assert_allclose(ctrl.internals["s"], s, rtol=1e-13)


def test_backstepping_step_is_eqs_7_and_9(panda):
    p = core.BacksteppingParams7(panda, theta_hat0=0.3)
    W0 = np.linspace(-0.5, 0.5, 49).reshape(7, 7)
    p.W_hat0 = W0
    ctrl = core.BacksteppingController7(p)
    t, q, qd, ref = a_state(panda)
    dt = 1e-3
    tau = ctrl.step(t, q, qd, ref, dt)
    k1, k2 = (1 + 2 * p.r1) / 2, (1 + 2 * p.r2) / 2
    z1 = q - ref.xd
    alpha = ref.xd_dot - k1 * z1
    alpha_dot = ref.xd_ddot - k1 * (qd - ref.xd_dot)
    z2 = qd - alpha
    S = gaussian(np.concatenate([q, qd, alpha, alpha_dot]), p.network.centres, p.network.widths)
    C, G = panda.coriolis(q, qd), panda.gravity(q)
    want = -k2 * z2 + C @ alpha + G - W0.T @ S - 2 * p.kappa * (0.3 + 0.5) * z2
    np.testing.assert_allclose(tau, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
    W_next = W0 + dt * (np.outer(S, z2) - p.sigma1 * W0)
    np.testing.assert_allclose(ctrl.state.W_hat, W_next, rtol=1e-13, atol=1e-15)
    theta_next = 0.3 + dt * (2 * p.kappa * z2 @ z2 - p.sigma2 * 0.3)
    assert ctrl.state.theta_hat == pytest.approx(theta_next, rel=1e-13)


def test_baselines_are_their_equations(panda):
    t, q, qd, ref = a_state(panda)
    pd = core.PDController7(core.PDParams7(panda))
    ct = core.ComputedTorqueController7(core.ComputedTorqueParams7(panda))
    e, edot = q - ref.xd, qd - ref.xd_dot
    np.testing.assert_allclose(pd.step(t, q, qd, ref, 1e-3),
                               -100 * e - 20 * edot + panda.gravity(q), rtol=1e-12, atol=1e-9)
    v = ref.xd_ddot - 40 * edot - 400 * e
    want = panda.inertia(q) @ v + panda.coriolis(q, qd) @ qd + panda.gravity(q)
    np.testing.assert_allclose(ct.step(t, q, qd, ref, 1e-3), want, rtol=1e-12, atol=1e-9)


def test_bad_input_names_the_field_and_keeps_the_state(panda):
    ctrl = core.FVController7(core.FVParams7(panda))
    t, q, qd, ref = a_state(panda)
    with pytest.raises(ValueError, match=r"q: expected shape \(7,\)"):
        ctrl.step(t, q[:2], qd, ref, 1e-3)
    bad = q.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="q: contains NaN or Inf"):
        ctrl.step(t, bad, qd, ref, 1e-3)
    status, tau = ctrl.try_step(t, bad, qd, ref, 1e-3)
    assert status == core.Status.non_finite_input
    np.testing.assert_array_equal(tau, np.zeros(7))
    assert ctrl.state.a_hat == 0.5
    with pytest.raises(TypeError, match="ReferenceSample7 or a tuple .* of 7-vectors"):
        ctrl.step(t, q, qd, 3.0, 1e-3)


def test_saturation_per_joint(panda):
    p = core.BacksteppingParams7(panda)
    p.safety.tau_max = [87, 87, 87, 87, 12, 12, 1e-3]
    ctrl = core.BacksteppingController7(p)
    t, q, qd, ref = a_state(panda)
    tau = ctrl.step(t, q, qd, ref, 1e-3)
    assert abs(tau[6]) == 1e-3 and ctrl.saturated
    assert np.all(np.abs(tau[:4]) <= 87) and np.all(np.abs(tau[4:]) <= 12)


def test_simulate_with_the_model_as_plant(panda):
    q0 = mid(panda)
    ref = core.SinusoidReference7(offset=q0, amplitude=np.full(7, 0.2))
    settings = core.SimSettings7(duration=1.0, q0=q0 + 0.05)
    dist = core.DisturbanceParams7(F=np.zeros((7, 7)))
    ctrl = core.BacksteppingController7(core.BacksteppingParams7(panda))
    out = core.simulate(ctrl, panda, dist, ref, settings)
    assert out["status"] == "ok"
    assert out["q"].shape == (1001, 7) and out["z2"].shape == (1001, 7)
    err = np.abs(out["q"] - out["xd"])
    assert err[-200:].max() < 0.5 * err[0].max()  # it tracks: the error shrinks
    assert np.all(np.isfinite(out["tau"]))
    with pytest.raises(TypeError, match="simulate.disturbance: expected DisturbanceParams7"):
        core.simulate(ctrl, panda, core.DisturbanceParams(), ref, settings)


def test_gain_bound_names_gain_and_joint(panda):
    p = core.FVParams7(panda)
    assert p.gain_bound_problem(1e-3) is None
    p.r1 = 1e5
    msg = p.gain_bound_problem(1e-3)
    assert msg.startswith("FVParams7_N7.r1: the loop gain 100000") and "joint" in msg
    bound = 2 * panda.min_inertia_eigenvalue() / 1e-3
    assert f"{bound:g}" in msg
    ctrl = core.FVController7(p)
    with pytest.raises(ValueError, match=r"controller.params.r1: the loop gain"):
        core.simulate(ctrl, panda, core.DisturbanceParams7(), core.SinusoidReference7(),
                      core.SimSettings7(duration=0.01, q0=mid(panda)))


def test_the_2_link_api_is_unchanged():
    assert core.ComputedTorqueState is core.PDState
    assert core.FVParams().gain_bound_problem(1e-3) is None
    p = core.FVParams(r1=1e5)
    assert "FVParams_N7.r1" in p.gain_bound_problem(1e-3)
    core.FVController(p)  # still accepted by the 2-link API
    tau = core.FVController().step(0.0, [0.3, 0.7], [0.0, 0.0],
                                   core.SinusoidReference().sample(0.0), 1e-3)
    assert tau.shape == (2,)
