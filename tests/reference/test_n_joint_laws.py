"""The laws of the reference on the 7-joint Panda (PinModel), each against the paper's equations
written out here independently (the nominal terms straight from Pinocchio, the RBF regressor
from its definition), plus the n-joint disturbance and sinusoid, the safety layer with vector
limits and a closed loop of backstepping that stays bounded (and fails the same bound with a
deliberately wrong sign)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from armctl import reference as R
from n_joint_models import PANDA_FINGERS, panda, panda_urdf_path, random_state

N_NODES = 7
KNOWN = 0.6


@pytest.fixture(scope="module")
def arm7():
    return panda()


@pytest.fixture(scope="module")
def nom7(arm7):
    return R.nominal(arm7, KNOWN)


def _nominal_terms(q, qd):
    """M_bar, C_bar, G_bar straight from Pinocchio: 60 % of the Panda with armature 0.1."""
    full = pin.buildModelFromUrdf(panda_urdf_path())
    lock = [full.getJointId(j) for j in PANDA_FINGERS]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    model.armature = np.full(7, 0.1)
    data = model.createData()
    m = pin.crba(model, data, q)
    m = np.triu(m) + np.triu(m, 1).T
    c = pin.computeCoriolisMatrix(model, data, q, qd)
    g = pin.computeGeneralizedGravity(model, data, q)
    return KNOWN * m, KNOWN * np.array(c), KNOWN * np.array(g)


def _S(x, n_nodes=N_NODES, width=2.0):
    """Gaussian regressor of sec. 2.2 with the default centres (every coordinate of centre j
    at -1.5 + 3 j / (N - 1))."""
    return np.array([math.exp(-np.sum((x - (-1.5 + 3.0 * j / (n_nodes - 1))) ** 2)
                              / (2.0 * width**2)) for j in range(n_nodes)])


def _sample(rng):
    return R.ReferenceSample(rng.uniform(-1, 1, 7), rng.normal(size=7), rng.normal(size=7))


def test_fv_step_is_eq_19_with_the_consistent_laws(arm7, nom7):
    p = R.FVParams.for_model(nom7)
    assert p.network.n_inputs == 14  # x = [q, qd]: 2n inputs
    ctl = R.FVController(p)
    rng = np.random.default_rng(11)
    for k in range(4):
        q, qd = random_state(rng, arm7)
        ref = _sample(rng)
        a, th = 0.3 + k, 0.2 + 0.5 * k
        ctl.a_hat, ctl.theta_hat = a, th
        t, dt = 0.4 * k, 1e-3
        tau = ctl.step(t, q, qd, ref, dt)
        # sec. 3.2: s = beta e + e_dot, L = beta e_dot - xd_ddot (erratum), phi = ||S|| + 1
        e, edot = q - ref.xd, qd - ref.xd_dot
        s = p.beta * e + edot
        L = p.beta * edot - ref.xd_ddot
        phi = np.linalg.norm(_S(np.concatenate([q, qd]))) + 1.0
        o = p.o0 * math.exp(-p.o_rate * t)
        ns = np.linalg.norm(s)
        Mb, Cb, Gb = _nominal_terms(q, qd)
        expect = (-p.r1 * s + Cb @ qd + Gb - Cb @ s - Mb @ L
                  - 2 * s * th**2 / math.sqrt(ns**2 * th**2 + o**2)
                  - s * (a * phi) ** 2 / math.sqrt(ns**2 * (a * phi) ** 2 + o**2))  # (19)
        np.testing.assert_allclose(tau, expect, rtol=1e-10, atol=1e-10)
        # (21)-(22): theta_hat_dot = 2 ||s||, a_hat_dot = ||s|| phi (forward Euler)
        assert ctl.theta_hat == pytest.approx(th + dt * 2 * ns, rel=1e-13)
        assert ctl.a_hat == pytest.approx(a + dt * ns * phi, rel=1e-13)


def test_backstepping_step_is_eqs_7_and_9(arm7, nom7):
    p = R.BacksteppingParams.for_model(nom7, sigma1=0.01, sigma2=0.1)
    assert p.network.n_inputs == 28 and p.W_hat0.shape == (N_NODES, 7)  # Z: 4n inputs
    ctl = R.BacksteppingController(p)
    assert ctl.n_adaptive_parameters == 7 * N_NODES + 1
    rng = np.random.default_rng(12)
    for _ in range(4):
        q, qd = random_state(rng, arm7)
        ref = _sample(rng)
        W = rng.normal(size=(N_NODES, 7))
        th = rng.uniform(0, 2)
        ctl.W_hat, ctl.theta_hat = W.copy(), th
        dt = 1e-3
        tau = ctl.step(0.0, q, qd, ref, dt)
        k1, k2 = (1 + 2 * p.r1) / 2, (1 + 2 * p.r2) / 2
        z1 = q - ref.xd
        alpha = ref.xd_dot - k1 * z1  # (7)
        alpha_dot = ref.xd_ddot - k1 * (qd - ref.xd_dot)
        z2 = qd - alpha
        S = _S(np.concatenate([q, qd, alpha, alpha_dot]))
        _, Cb, Gb = _nominal_terms(q, qd)
        expect = -k2 * z2 + Cb @ alpha + Gb - W.T @ S - 2 * p.kappa * (th + 0.5) * z2  # (9)
        np.testing.assert_allclose(tau, expect, rtol=1e-10, atol=1e-10)
        # (9): W_dot = S z2^T - sigma1 W (N x n), theta_dot = 2 kappa ||z2||^2 - sigma2 theta
        np.testing.assert_allclose(ctl.W_hat, W + dt * (np.outer(S, z2) - p.sigma1 * W),
                                   rtol=1e-13, atol=1e-15)
        assert ctl.theta_hat == pytest.approx(th + dt * (2 * p.kappa * z2 @ z2 - p.sigma2 * th),
                                              rel=1e-13)


def test_baselines_and_zero_on_7_joints(arm7, nom7):
    rng = np.random.default_rng(13)
    q, qd = random_state(rng, arm7)
    ref = _sample(rng)
    e, edot = q - ref.xd, qd - ref.xd_dot
    Mb, Cb, Gb = _nominal_terms(q, qd)
    pd = R.PDController(R.PDParams.for_model(nom7))
    np.testing.assert_allclose(pd.step(0.0, q, qd, ref, 1e-3), -100 * e - 20 * edot + Gb,
                               rtol=1e-12, atol=1e-10)
    ct = R.ComputedTorqueController(R.ComputedTorqueParams.for_model(nom7))
    v = ref.xd_ddot - 40 * edot - 400 * e
    np.testing.assert_allclose(ct.step(0.0, q, qd, ref, 1e-3), Mb @ v + Cb @ qd + Gb,
                               rtol=1e-11, atol=1e-9)
    np.testing.assert_array_equal(R.ZeroController(7).step(0.0, q, qd, ref, 1e-3), np.zeros(7))


def test_safety_limits_are_vectors_of_n(arm7, nom7):
    tau_max = np.array([87, 87, 87, 87, 12, 12, 12.0])
    p = R.PDParams.for_model(nom7, kp=1e4, safety=R.SafetyParams.for_joints(
        7, tau_max=tau_max, qd_max=np.full(7, 2.5)))
    ctl = R.PDController(p)
    q = arm7.q_mid.copy()
    ref = R.ReferenceSample(q + np.r_[1.0, np.zeros(5), -1.0], np.zeros(7), np.zeros(7))
    tau = ctl.step(0.0, q, np.zeros(7), ref, 1e-3)
    assert ctl.saturated and tau[0] == 87.0 and tau[6] == -12.0
    assert np.all(np.abs(tau) <= tau_max)
    status, tau = ctl.try_step(0.0, q, np.r_[np.zeros(6), 3.0], ref, 1e-3)
    assert status == "out_of_range_input" and np.array_equal(tau, np.zeros(7))
    # limits of the wrong joint count are refused, naming the field
    with pytest.raises(ValueError, match=r"FVParams\.safety: must be a SafetyParams with "
                                         r"limits of shape \(n,\)"):
        R.FVParams.for_model(nom7, safety=R.SafetyParams())
    with pytest.raises(ValueError, match=r"FVParams\.network: must be a RbfNetwork with 2n"):
        R.FVParams.for_model(nom7, network=R.RbfNetwork.default(4, 7))
    with pytest.raises(ValueError, match="q must have shape \\(7,\\)"):
        ctl.step(0.0, np.zeros(2), np.zeros(2), ref, 1e-3)


def test_observer_on_7_joints_sees_a_constant_disturbance(arm7):
    # plant = nominal, a constant torque d: the generalized-momentum observer recovers it
    # (Lemma 2 gives p_dot = C^T qd - G + tau - d for p = M qd)
    from armctl.reference.disturbance_observer import observer_initial, observer_update

    obs = R.DisturbanceObserverParams(enabled=True, bandwidth=200.0)
    d = np.linspace(-1.0, 1.0, 7)
    state = observer_initial(7)
    q, qd = arm7.q_mid.copy(), np.zeros(7)
    dt, h = 1e-3, 1e-3 / 20
    for _ in range(300):
        state = observer_update(obs, state, arm7, q, qd, dt)
        tau = -5.0 * qd + arm7.gravity(q) + 0.5 * np.sin(np.arange(7))
        state["tau_prev"] = tau
        for _sub in range(20):  # M qdd + C qd + G + d = tau, small explicit steps
            qdd = arm7.forward_dynamics(q, qd, tau, d)
            q, qd = q + h * qd, qd + h * qdd
    np.testing.assert_allclose(state["d_hat"], d, atol=0.02)


def test_disturbance_and_sinusoid_repeat_the_paper_pattern():
    dist = R.DisturbanceParams.for_joints(7)
    F2 = np.array([[10.0, 20.0], [5.0, 6.0]])
    M2 = np.diag([-0.5, -0.1])
    F7 = np.kron(np.eye(4), F2)[:7, :7]  # block diagonal; joint 7 keeps F2[0, 0]
    M7 = np.kron(np.eye(4), M2)[:7, :7]
    np.testing.assert_array_equal(dist.F, F7)
    np.testing.assert_array_equal(dist.Mexo, M7)
    omega = np.linspace(0.5, 2.0, 7)
    for t in (0.0, 0.7, 3.1):
        fd = 0.1 * np.array([math.sin(t) if i % 2 == 0 else math.cos(t) for i in range(7)])
        np.testing.assert_allclose(R.disturbance(dist, t, omega), F7 @ omega + fd, rtol=1e-15,
                                   atol=1e-15)
    np.testing.assert_allclose(R.exo_rate(dist, omega), M7 @ omega, rtol=1e-15)
    # n = 2: exactly the paper's defaults
    d2 = R.DisturbanceParams.for_joints(2)
    np.testing.assert_array_equal(d2.F, R.DisturbanceParams().F)
    np.testing.assert_array_equal(d2.Mexo, R.DisturbanceParams().Mexo)
    ref = R.SinusoidReference.for_joints(7, amplitude=0.2, offset=np.arange(7.0))
    for t in (0.0, 1.3):
        xd = np.array([0.2 * (math.sin(t) if i % 2 == 0 else math.cos(t)) + i
                       for i in range(7)])
        np.testing.assert_allclose(ref.sample(t).xd, xd, atol=1e-15)
    assert np.array_equal(R.SinusoidReference.for_joints(2).sample(0.3).xd,
                          R.SinusoidReference().sample(0.3).xd)


def test_for_model_on_the_2_link_arm_is_the_default():
    # n = 2: for_model gives the defaults, so the laws' numbers are those of today
    nom = R.nominal(R.ArmParams(), 0.6)
    rng = np.random.default_rng(14)
    q, qd = rng.normal(size=2), rng.normal(size=2)
    ref = R.ReferenceSample(rng.normal(size=2), rng.normal(size=2), rng.normal(size=2))
    for params_cls, ctl_cls in ((R.FVParams, R.FVController),
                                (R.BacksteppingParams, R.BacksteppingController),
                                (R.PDParams, R.PDController),
                                (R.ComputedTorqueParams, R.ComputedTorqueController)):
        a = ctl_cls(params_cls(nominal=nom)).step(0.2, q, qd, ref, 1e-3)
        b = ctl_cls(params_cls.for_model(nom)).step(0.2, q, qd, ref, 1e-3)
        assert np.array_equal(a, b), params_cls.__name__


def test_simulator_takes_a_callable_trajectory():
    # any callable t -> (xd, xd_dot, xd_ddot); the same run as the equivalent sinusoid
    sin = R.SinusoidReference()
    a = R.simulate(R.PDController(), reference=sin, duration=0.02)
    b = R.simulate(R.PDController(), reference=lambda t: tuple(sin.sample(t)), duration=0.02)
    for key in ("q", "qd", "tau", "xd"):
        assert np.array_equal(a[key], b[key])
    with pytest.raises(TypeError, match="reference: must have sample"):
        R.simulate(R.PDController(), reference=3.0, duration=0.02)


# --- the closed loop: backstepping on the Panda --------------------------------------------


class WrongThetaSign(R.BacksteppingController):
    """A test copy with the theta_hat law of (9) sign-flipped (theta_dot = -2 kappa ||z2||^2
    ...): the robust term then pushes the error up instead of down."""

    def _adapt(self, ctx, dt):
        new = super()._adapt(ctx, dt)
        p, z2 = self.params, ctx["z2"]
        new["theta_hat"] = self.theta_hat + dt * (-2.0 * p.kappa * (z2 @ z2)
                                                  - p.sigma2 * self.theta_hat)
        return new


def _panda_loop(arm7, nom7, cls):
    ref = R.SinusoidReference.for_joints(7, amplitude=0.2, offset=arm7.q_mid)
    ctl = cls(R.BacksteppingParams.for_model(nom7))
    return R.simulate(ctl, arm=arm7, reference=ref, dt=1e-3, substeps=4, duration=2.0,
                      q0=ref.sample(0.0).xd)


def _bounded(r) -> bool:
    """Theorem 1 on a finite horizon: the run completes, every signal finite, the tracking
    error of the last 0.5 s below 0.2 rad on every joint and below that of the first 0.5 s."""
    if r["status"] != "ok" or len(r["t"]) != 2001:
        return False
    if not all(np.all(np.isfinite(r[k])) for k in ("q", "qd", "tau", "theta_hat", "W_norm")):
        return False
    e = np.abs(r["q"] - r["xd"])
    first, last = e[r["t"] < 0.5].max(), e[r["t"] >= 1.5].max()
    return bool(last < 0.2 and last < first)


@pytest.mark.slow
def test_backstepping_closed_loop_on_the_panda_stays_bounded(arm7, nom7):
    r = _panda_loop(arm7, nom7, R.BacksteppingController)
    assert r["q"].shape == (2001, 7) and r["omega"].shape == (2001, 7)
    assert _bounded(r), np.abs(r["q"] - r["xd"]).max(axis=0)
    assert r["theta_hat"][-1] > 0  # theta_dot = 2 kappa ||z2||^2 - sigma2 theta from 0
    # the same check fails for a law with a wrong sign
    wrong = _panda_loop(arm7, nom7, WrongThetaSign)
    assert not _bounded(wrong)


def test_one_period_gain_bound_for_the_panda(arm7, nom7):
    from armctl.reference.gain_bound import check_gain_bound, gain_bound_problem

    # lambda_min(Mbar) over the sampled configurations: 60 % of the plant's
    lam = min(np.linalg.eigvalsh(KNOWN * arm7.inertia(q))[0]
              for q in arm7.sample_configurations())
    w, v = np.linalg.eigh(_nominal_terms(np.zeros(7), np.zeros(7))[0])
    joint = int(np.argmax(np.abs(v[:, 0])))
    fv = R.FVParams.for_model(nom7)
    assert gain_bound_problem(fv, 1e-3) is None  # r1 = 10 << 2 lambda / 1e-3
    dt = 3.0 * lam / fv.r1  # bound 2 lambda / dt = r1 / 1.5 < r1
    prob = gain_bound_problem(fv, dt)
    assert prob.gain == "r1" and prob.joint == joint
    assert prob.bound == pytest.approx(2 * lam / dt, rel=1e-12)
    with pytest.raises(ValueError, match=r"FVParams\.r1: the loop gain 10 N m s/rad exceeds"):
        check_gain_bound(fv, dt)
    bs = R.BacksteppingParams.for_model(nom7, theta_hat0=2.0)
    k2 = 0.5 + bs.r2
    total = k2 + 2 * bs.kappa * (2.0 + 0.5)
    dt = 2 * lam / (0.5 * (k2 + total))  # k2 inside, k2 + robust term over
    prob = gain_bound_problem(bs, dt)
    assert prob.gain == "kappa" and prob.gain_value == pytest.approx(total, rel=1e-14)
    assert gain_bound_problem(bs, 2 * lam / (0.9 * k2)).gain == "r2"  # bound below k2
    assert gain_bound_problem(bs, 2 * lam / (1.01 * total)) is None  # both inside


def test_unforced_panda_conserves_energy_in_the_simulator(arm7):
    # no torque, no disturbance: 1/2 qd^T M qd + P(q) is constant along (1) (the simulator's
    # n-joint state layout, RK4 and the armature all enter); P from Pinocchio
    quiet = R.DisturbanceParams.for_joints(7, F=np.zeros((7, 7)), fd_amplitude=np.zeros(7))
    r = R.simulate(R.ZeroController(7), arm=arm7, disturbance=quiet,
                   reference=lambda t: (np.zeros(7), np.zeros(7), np.zeros(7)),
                   dt=1e-3, substeps=4, duration=0.5, q0=arm7.q_mid, qd0=np.full(7, 0.5))

    def energy(q, qd):
        return 0.5 * qd @ arm7.inertia(q) @ qd + pin.computePotentialEnergy(arm7.model,
                                                                            arm7.data, q)

    e = np.array([energy(q, qd) for q, qd in zip(r["q"], r["qd"])])
    assert r["status"] == "ok" and np.ptp(r["q"], axis=0).max() > 0.1  # it moved
    assert np.abs(e - e[0]).max() < 1e-7 * (1 + abs(e[0]))
