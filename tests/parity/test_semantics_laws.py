"""The control laws against the paper, in both implementations, with no cross-comparison.

Every expected value is computed in this file from the paper's equations (sec. 2.1 model with
G1's erratum, the Gaussian RBF of sec. 2.2, (7) and (9) for backstepping, (19) for FV with both
adaptive-law forms) and from the documented real-time options (leakage, projection, o floor,
gain cap, momentum observer, saturation with frozen adaptation, fault torque) and baselines
(PD + Ḡ, computed torque M̄ v + C̄ q̇ + Ḡ). Each test runs once on the NumPy reference and once
on the compiled core; neither is used to judge the other. On top: properties the theory
implies (the estimates never decrease without leakage, each robust term opposes its error,
Lemma 2: Ṁ − 2C is skew-symmetric).
"""

from __future__ import annotations

import math

import armctl_core as core
import numpy as np
import pytest
from armctl import reference as R

IMPLS = ("reference", "core")

# --- the paper's model, written out (sec. 2.1, Table 1, lc = l/2) ---------------------------
ARM = dict(m1=2.0, m2=0.85, l1=0.35, l2=0.31, lc1=0.175, lc2=0.155, I1=61.25e-3,
           I2=20.42e-3, g=9.8)


def nominal_arm(f=0.6):
    a = dict(ARM)
    for k in ("m1", "m2", "I1", "I2"):
        a[k] *= f
    return a


def M_of(a, q):
    c2 = math.cos(q[1])
    m11 = (a["m1"] * a["lc1"] ** 2 + a["m2"] * (a["l1"] ** 2 + a["lc2"] ** 2
           + 2 * a["l1"] * a["lc2"] * c2) + a["I1"] + a["I2"])
    m12 = a["m2"] * (a["lc2"] ** 2 + a["l1"] * a["lc2"] * c2) + a["I2"]
    m22 = a["m2"] * a["lc2"] ** 2 + a["I2"]
    return np.array([[m11, m12], [m12, m22]])


def C_of(a, q, qd):
    h = a["m2"] * a["l1"] * a["lc2"] * math.sin(q[1])
    return np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])


def G_of(a, q):
    g12 = a["m2"] * a["lc2"] * a["g"] * math.cos(q[0] + q[1])
    return np.array([(a["m1"] * a["lc1"] + a["m2"] * a["l1"]) * a["g"] * math.cos(q[0]) + g12,
                     g12])


def S_of(x, n=7, width=2.0):
    """Gaussian RBF (erratum of sec. 2.2), centres −1.5 + 3j/(n−1) in every coordinate."""
    x = np.asarray(x, float)
    c = -1.5 + 3.0 * np.arange(n) / (n - 1)
    d2 = ((x[None, :] - c[:, None]) ** 2).sum(axis=1)
    return np.exp(-d2 / (2 * width ** 2))


T0 = 0.4
Q = np.array([0.3, 0.7])
QD = np.array([0.25, -0.6])
XD = np.array([math.sin(T0), math.cos(T0)])
XD_DOT = np.array([math.cos(T0), -math.sin(T0)])
XD_DDOT = np.array([-math.sin(T0), -math.cos(T0)])
NOM = nominal_arm()


def sample(t):
    return (np.array([math.sin(t), math.cos(t)]), np.array([math.cos(t), -math.sin(t)]),
            np.array([-math.sin(t), -math.cos(t)]))


# --- one adaptor per implementation ---------------------------------------------------------
class Ctrl:
    """Builds a controller of one implementation from plain keyword options and steps it."""

    def __init__(self, impl, kind, **kw):
        self.impl, self.kind = impl, kind
        kw = dict(kw)
        tau_max = kw.pop("tau_max", None)
        freeze = kw.pop("freeze_on_saturation", None)
        fault = kw.pop("fault_torque", None)
        observer = kw.pop("observer", None)
        est = {k: kw.pop(k) for k in ("a_hat0", "theta_hat0", "W_hat0") if k in kw}
        if impl == "core":
            P = {"fv": core.FVParams, "bs": core.BacksteppingParams, "pd": core.PDParams,
                 "ct": core.ComputedTorqueParams}[kind]
            p = P()
            for k, v in {**kw, **est}.items():
                if k == "adaptive_law":
                    v = getattr(core.AdaptiveLaw, v)
                if k == "W_projection":
                    v = getattr(core.WeightProjection, v)
                setattr(p, k, v)
            if observer:
                p.observer = core.DisturbanceObserverParams(enabled=True, **observer)
            if tau_max is not None:
                p.safety.tau_max = list(tau_max)
            if freeze is not None:
                p.safety.freeze_on_saturation = freeze
            if fault is not None:
                p.safety.fault_torque = getattr(core.FaultTorque, fault)
            C = {"fv": core.FVController, "bs": core.BacksteppingController,
                 "pd": core.PDController, "ct": core.ComputedTorqueController}[kind]
            self.c = C(p)
        else:
            P = {"fv": R.FVParams, "bs": R.BacksteppingParams, "pd": R.PDParams,
                 "ct": R.ComputedTorqueParams}[kind]
            if observer:
                kw["observer"] = R.DisturbanceObserverParams(enabled=True, **observer)
            safety = {}
            if tau_max is not None:
                safety["tau_max"] = tuple(tau_max)
            if freeze is not None:
                safety["freeze_on_saturation"] = freeze
            if fault is not None:
                safety["fault_torque"] = fault
            if safety:
                kw["safety"] = R.SafetyParams(**safety)
            p = P(**kw)
            C = {"fv": R.FVController, "bs": R.BacksteppingController, "pd": R.PDController,
                 "ct": R.ComputedTorqueController}[kind]
            self.c = C(p, **est) if kind in ("fv", "bs") else C(p)

    def step(self, t, q, qd, ref, dt):
        Rs = core.ReferenceSample if self.impl == "core" else R.ReferenceSample
        return np.asarray(self.c.step(t, np.asarray(q, float), np.asarray(qd, float),
                                      Rs(*ref), dt), dtype=float)

    def try_step(self, t, q, qd, ref, dt):
        Rs = core.ReferenceSample if self.impl == "core" else R.ReferenceSample
        status, tau = self.c.try_step(t, np.asarray(q, float), np.asarray(qd, float), Rs(*ref),
                                      dt)
        name = status if isinstance(status, str) else status.name
        return name, np.asarray(tau, dtype=float)

    def _st(self):
        return self.c.state if self.impl == "core" else self.c

    @property
    def a_hat(self):
        return float(self._st().a_hat)

    @property
    def theta_hat(self):
        return float(self._st().theta_hat)

    @property
    def W_hat(self):
        return np.array(self._st().W_hat, dtype=float)

    @property
    def internals(self):
        return self.c.internals


REF0 = (XD, XD_DOT, XD_DDOT)


def expect_fv(a, th, t, q, qd, ref, dt, law="consistent", sigma_a=0.0, sigma_theta=0.0,
              o=None, beta=10.0, r1=10.0):
    xd, xd_dot, xd_ddot = ref
    e, ed = q - xd, qd - xd_dot
    s = beta * e + ed
    L = beta * ed - xd_ddot  # erratum: L = β ė − ẍ_d
    phi = np.linalg.norm(S_of(np.concatenate([q, qd]))) + 1.0
    if o is None:
        o = math.exp(-0.2 * t)
    ns = np.linalg.norm(s)
    C = C_of(NOM, q, qd)
    tau = (-r1 * s + C @ qd + G_of(NOM, q) - C @ s - M_of(NOM, q) @ L
           - 2 * s * th ** 2 / math.sqrt(ns ** 2 * th ** 2 + o ** 2)
           - s * a ** 2 * phi ** 2 / math.sqrt(ns ** 2 * a ** 2 * phi ** 2 + o ** 2))
    if law == "consistent":  # θ̂̇ = 2‖s‖, â̇ = ‖s‖φ (the proof (21)-(22))
        th1, a1 = th + dt * (2 * ns - sigma_theta * th), a + dt * (ns * phi - sigma_a * a)
    else:  # printed (19): â̇ = 2‖s‖, θ̂̇ = ‖s‖φ
        a1, th1 = a + dt * (2 * ns - sigma_a * a), th + dt * (ns * phi - sigma_theta * th)
    return dict(tau=tau, s=s, phi=phi, o=o, a=a1, theta=th1)


def expect_bs(W, th, q, qd, ref, dt, r1=10.0, r2=10.0, kappa=0.3, sigma1=0.002, sigma2=0.1):
    xd, xd_dot, xd_ddot = ref
    k1, k2 = (1 + 2 * r1) / 2, (1 + 2 * r2) / 2
    z1 = q - xd
    alpha = xd_dot - k1 * z1  # (7)
    alpha_dot = xd_ddot - k1 * (qd - xd_dot)
    z2 = qd - alpha
    S = S_of(np.concatenate([q, qd, alpha, alpha_dot]))
    tau = (-k2 * z2 + C_of(NOM, q, qd) @ alpha + G_of(NOM, q) - W.T @ S
           - 2 * kappa * (th + 0.5) * z2)  # (9)
    W1 = W + dt * (np.outer(S, z2) - sigma1 * W)  # Ŵ̇ = S z2ᵀ − σ1 Ŵ (erratum of the shape)
    th1 = th + dt * (2 * kappa * z2 @ z2 - sigma2 * th)
    return dict(tau=tau, W=W1, theta=th1, z2=z2, S=S)


W0 = np.array([[0.3 * math.sin(1 + j), -0.2 * math.cos(2 * j)] for j in range(7)])


# ============================================================================================
@pytest.mark.parametrize("impl", IMPLS)
def test_model_matches_sec_2_1_and_lemma_2(impl):
    lib = core if impl == "core" else R
    arm = lib.ArmParams(**ARM)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-2, 2, 2)
        np.testing.assert_allclose(lib.inertia(arm, q), M_of(ARM, q), rtol=0, atol=1e-14)
        np.testing.assert_allclose(lib.coriolis(arm, q, qd), C_of(ARM, q, qd), atol=1e-14)
        np.testing.assert_allclose(lib.gravity(arm, q), G_of(ARM, q), atol=1e-13)
        # Lemma 2: Ṁ − 2C skew-symmetric (Ṁ by central differences along q̇)
        h = 1e-6
        Mdot = (np.asarray(lib.inertia(arm, q + h * qd)) -
                np.asarray(lib.inertia(arm, q - h * qd))) / (2 * h)
        K = Mdot - 2 * np.asarray(lib.coriolis(arm, q, qd))
        np.testing.assert_allclose(K + K.T, 0.0, atol=1e-8)
        v = rng.normal(size=2)
        assert abs(v @ K @ v) < 1e-8


def test_rbf_is_the_gaussian_of_sec_2_2():
    x = np.array([0.3, -0.7, 1.2, 0.05])
    np.testing.assert_allclose(R.RbfNetwork.default(4, 7).evaluate(x), S_of(x), atol=1e-15)
    x8 = np.array([0.3, -0.7, 1.2, 0.05, -1.4, 2.2, 0.0, 0.9])
    np.testing.assert_allclose(R.RbfNetwork.default(8, 7).evaluate(x8), S_of(x8), atol=1e-15)


# ============================================================================================
@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("law", ["consistent", "printed"])
def test_fv_one_step_eq19(impl, law):
    c = Ctrl(impl, "fv", adaptive_law=law, a_hat0=0.7, theta_hat0=1.3)
    tau = c.step(T0, Q, QD, REF0, 0.01)
    ex = expect_fv(0.7, 1.3, T0, Q, QD, REF0, 0.01, law=law)
    np.testing.assert_allclose(tau, ex["tau"], rtol=1e-12, atol=1e-12)
    assert c.a_hat == pytest.approx(ex["a"], rel=1e-13)
    assert c.theta_hat == pytest.approx(ex["theta"], rel=1e-13)
    i = c.internals
    assert float(i["phi"]) == pytest.approx(ex["phi"], rel=1e-13)
    assert float(i["a_phi"]) == pytest.approx(0.7 * ex["phi"], rel=1e-13)
    assert float(i["o"]) == pytest.approx(ex["o"], rel=1e-13)
    # the law's increments, spelled out: which estimate gets 2‖s‖ and which ‖s‖φ
    ns, phi = np.linalg.norm(ex["s"]), ex["phi"]
    d_theta, d_a = (2 * ns, ns * phi) if law == "consistent" else (ns * phi, 2 * ns)
    assert c.theta_hat - 1.3 == pytest.approx(0.01 * d_theta, rel=1e-9)
    assert c.a_hat - 0.7 == pytest.approx(0.01 * d_a, rel=1e-9)


@pytest.mark.parametrize("impl", IMPLS)
def test_fv_leakage_and_projection(impl):
    c = Ctrl(impl, "fv", sigma_a=3.0, sigma_theta=5.0, a_hat0=0.7, theta_hat0=1.3)
    c.step(T0, Q, QD, REF0, 0.01)
    ex = expect_fv(0.7, 1.3, T0, Q, QD, REF0, 0.01, sigma_a=3.0, sigma_theta=5.0)
    assert c.a_hat == pytest.approx(ex["a"], rel=1e-13)
    assert c.theta_hat == pytest.approx(ex["theta"], rel=1e-13)
    free = expect_fv(0.7, 1.3, T0, Q, QD, REF0, 0.01)
    assert free["a"] - c.a_hat == pytest.approx(0.01 * 3.0 * 0.7, rel=1e-9)
    assert free["theta"] - c.theta_hat == pytest.approx(0.01 * 5.0 * 1.3, rel=1e-9)
    p = Ctrl(impl, "fv", a_max=0.71, theta_min=1.2, theta_max=1.31, a_hat0=0.7, theta_hat0=1.3)
    assert free["a"] > 0.71 and free["theta"] > 1.31
    p.step(T0, Q, QD, REF0, 0.01)
    assert p.a_hat == 0.71 and p.theta_hat == 1.31
    lo = Ctrl(impl, "fv", a_min=0.9, a_hat0=0.0)
    lo.step(T0, Q, QD, REF0, 1e-6)
    assert lo.a_hat == 0.9


@pytest.mark.parametrize("impl", IMPLS)
def test_fv_o_floor_and_gain_cap(impl):
    t = 100.0  # o(t) = exp(−20) ≈ 2e-9 without the floor
    ref = sample(t)
    q, qd = ref[0] + [0.001, -0.002], ref[1] + [0.003, 0.0]
    c = Ctrl(impl, "fv", o_min=0.05, a_hat0=0.7, theta_hat0=1.3)
    tau = c.step(t, q, qd, ref, 1e-3)
    assert float(c.internals["o"]) == 0.05
    np.testing.assert_allclose(tau, expect_fv(0.7, 1.3, t, q, qd, ref, 1e-3, o=0.05)["tau"],
                               rtol=1e-10)
    plain = Ctrl(impl, "fv")
    plain.step(t, q, qd, ref, 1e-3)
    assert float(plain.internals["o"]) == pytest.approx(math.exp(-0.2 * t), rel=1e-12)
    g = Ctrl(impl, "fv", robust_gain_max=40.0, a_hat0=0.7, theta_hat0=1.3)
    tau = g.step(t, q, qd, ref, 1e-3)
    phi = float(g.internals["phi"])
    o_cap = (2 * 1.3 ** 2 + (0.7 * phi) ** 2) / 40.0
    assert float(g.internals["o"]) == pytest.approx(o_cap, rel=1e-12)
    np.testing.assert_allclose(tau, expect_fv(0.7, 1.3, t, q, qd, ref, 1e-3, o=o_cap)["tau"],
                               rtol=1e-10)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("law", ["consistent", "printed"])
def test_fv_estimates_never_decrease_and_robust_terms_oppose_s(impl, law):
    c = Ctrl(impl, "fv", adaptive_law=law)
    a, th = c.a_hat, c.theta_hat
    for k in range(200):
        t = 0.01 * k
        ref = sample(t)
        q = ref[0] + [0.2 * math.sin(3 * t), -0.1 * math.cos(2 * t)]
        qd = ref[1] + [0.3 * math.cos(t), 0.2 * math.sin(5 * t)]
        c.step(t, q, qd, ref, 1e-3)
        assert c.a_hat >= a and c.theta_hat >= th
        a, th = c.a_hat, c.theta_hat
    assert a > 0.501 and th > 0.501
    base = Ctrl(impl, "fv", a_hat0=0.0, theta_hat0=0.0).step(T0, Q, QD, REF0, 1e-3)
    s = 10.0 * (Q - XD) + (QD - XD_DOT)
    for kw in ({"theta_hat0": 1.0, "a_hat0": 0.0}, {"theta_hat0": 0.0, "a_hat0": 1.0}):
        d = Ctrl(impl, "fv", **kw).step(T0, Q, QD, REF0, 1e-3) - base
        assert d @ s < 0
        assert abs(d[0] * s[1] - d[1] * s[0]) < 1e-12  # along s


# ============================================================================================
@pytest.mark.parametrize("impl", IMPLS)
def test_backstepping_one_step_eq9_with_sigma1(impl):
    c = Ctrl(impl, "bs", W_hat0=W0, theta_hat0=0.4)
    tau = c.step(T0, Q, QD, REF0, 0.01)
    ex = expect_bs(W0, 0.4, Q, QD, REF0, 0.01)
    np.testing.assert_allclose(tau, ex["tau"], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(c.W_hat, ex["W"], rtol=0, atol=1e-14)
    assert c.theta_hat == pytest.approx(ex["theta"], rel=1e-13)
    # σ1 really acts: Ŵ is dt σ1 Ŵ below the pure gradient step
    pure = W0 + 0.01 * np.outer(ex["S"], ex["z2"])
    np.testing.assert_allclose(pure - c.W_hat, 0.01 * 0.002 * W0, atol=1e-15)
    np.testing.assert_allclose(np.asarray(c.internals["nn_output"]), W0.T @ ex["S"], atol=1e-14)


@pytest.mark.parametrize("impl", IMPLS)
def test_backstepping_properties_and_projections(impl):
    c = Ctrl(impl, "bs", sigma2=0.0)
    th = c.theta_hat
    for k in range(200):
        t = 0.01 * k
        ref = sample(t)
        c.step(t, ref[0] + [0.2 * math.sin(3 * t), 0.1], ref[1] + [0.3 * math.cos(t), 0.0],
               ref, 1e-3)
        assert c.theta_hat >= th
        th = c.theta_hat
    assert th > 1e-3
    t0 = Ctrl(impl, "bs").step(T0, Q, QD, REF0, 1e-3)
    t1 = Ctrl(impl, "bs", theta_hat0=2.0).step(T0, Q, QD, REF0, 1e-3)
    z2 = expect_bs(np.zeros((7, 2)), 0.0, Q, QD, REF0, 1e-3)["z2"]
    np.testing.assert_allclose(t1 - t0, -2 * 0.3 * 2.0 * z2, rtol=1e-10)  # opposes z2
    ex = expect_bs(W0, 0.4, Q, QD, REF0, 0.01)
    box = Ctrl(impl, "bs", W_hat0=W0, theta_hat0=0.4, W_projection="box", W_bound=0.25,
               theta_max=0.41)
    box.step(T0, Q, QD, REF0, 0.01)
    np.testing.assert_allclose(box.W_hat, np.clip(ex["W"], -0.25, 0.25), atol=1e-15)
    assert ex["theta"] > 0.41 and box.theta_hat == 0.41
    ball = Ctrl(impl, "bs", W_hat0=W0, theta_hat0=0.4, W_projection="ball", W_bound=0.25)
    ball.step(T0, Q, QD, REF0, 0.01)
    assert np.linalg.norm(ex["W"]) > 0.25
    np.testing.assert_allclose(ball.W_hat, ex["W"] * 0.25 / np.linalg.norm(ex["W"]), atol=1e-14)


# ============================================================================================
@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("kind", ["fv", "bs"])
def test_observer_trapezoid_and_exact_gain(impl, kind):
    dt, K = 0.01, 50.0  # K dt = 0.5: 1 − exp(−K dt) = 0.39 against the linearised 0.5
    q0, qd0 = np.array([0.3, 0.7]), np.array([0.2, -0.5])
    q1, qd1 = np.array([0.302, 0.695]), np.array([0.26, -0.43])
    r0, r1 = sample(0.0), sample(dt)
    c = Ctrl(impl, kind, observer={"bandwidth": K})
    plain = Ctrl(impl, kind)
    tau0 = c.step(0.0, q0, qd0, r0, dt)
    plain.step(0.0, q0, qd0, r0, dt)
    tau1 = c.step(dt, q1, qd1, r1, dt)
    law1 = plain.step(dt, q1, qd1, r1, dt)

    def g(q, qd):
        return C_of(NOM, q, qd).T @ qd - G_of(NOM, q)

    dp = M_of(NOM, q1) @ qd1 - M_of(NOM, q0) @ qd0
    d_bar = tau0 + 0.5 * (g(q0, qd0) + g(q1, qd1)) - dp / dt
    d_hat = (1 - math.exp(-K * dt)) * d_bar
    np.testing.assert_allclose(tau1 - law1, d_hat, rtol=1e-9, atol=1e-10)


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("which", [0, 1, None])
def test_saturation_any_joint_freezes(impl, which):
    free = Ctrl(impl, "fv").step(T0, Q, QD, REF0, 1e-3)
    lim = 2 * np.abs(free)
    if which is not None:
        lim[which] = 0.5 * abs(free[which])
    c = Ctrl(impl, "fv", tau_max=lim)
    tau = c.step(T0, Q, QD, REF0, 1e-3)
    if which is None:
        np.testing.assert_array_equal(tau, free)
        assert c.a_hat > 0.5 and c.theta_hat > 0.5
    else:
        assert tau[which] == math.copysign(lim[which], free[which])
        assert tau[1 - which] == free[1 - which]
        assert c.a_hat == 0.5 and c.theta_hat == 0.5
    bfree = Ctrl(impl, "bs").step(T0, Q, QD, REF0, 1e-3)
    blim = 2 * np.abs(bfree)
    if which is not None:
        blim[which] = 0.5 * abs(bfree[which])
    b = Ctrl(impl, "bs", tau_max=blim)
    b.step(T0, Q, QD, REF0, 1e-3)
    assert (b.theta_hat == 0.0) == (which is not None)
    unfrozen = Ctrl(impl, "fv", tau_max=[1e-3, 1e-3], freeze_on_saturation=False)
    unfrozen.step(T0, Q, QD, REF0, 1e-3)
    assert unfrozen.a_hat > 0.5


@pytest.mark.parametrize("impl", IMPLS)
@pytest.mark.parametrize("fault", ["zero", "last_good"])
def test_fault_torque(impl, fault):
    for kind in ("fv", "bs", "pd", "ct"):
        c = Ctrl(impl, kind, fault_torque=fault)
        good = c.step(T0, Q, QD, REF0, 1e-3)
        assert np.any(good != 0)
        status, tau = c.try_step(T0, [math.nan, 0.7], QD, REF0, 1e-3)
        assert status == "non_finite_input"
        np.testing.assert_array_equal(tau, good if fault == "last_good" else np.zeros(2))


# ============================================================================================
@pytest.mark.parametrize("impl", IMPLS)
def test_baselines_by_hand(impl):
    e, ed = Q - XD, QD - XD_DOT
    tau = Ctrl(impl, "pd").step(T0, Q, QD, REF0, 1e-3)
    np.testing.assert_allclose(tau, -100 * e - 20 * ed + G_of(NOM, Q), rtol=1e-12, atol=1e-12)
    tau = Ctrl(impl, "ct").step(T0, Q, QD, REF0, 1e-3)
    v = XD_DDOT - 40 * ed - 400 * e
    cq = C_of(NOM, Q, QD) @ QD
    assert np.linalg.norm(cq) > 1e-3  # the C̄q̇ term matters at this state
    np.testing.assert_allclose(tau, M_of(NOM, Q) @ v + cq + G_of(NOM, Q), rtol=1e-12,
                               atol=1e-12)


# ============================================================================================
@pytest.mark.parametrize("impl", IMPLS)
def test_disturbance_of_sec_4(impl):
    lib = core if impl == "core" else R
    d = lib.DisturbanceParams()
    for t, om in ((0.0, [1.0, 1.0]), (0.9, [0.7, -1.2]), (2.5, [-0.3, 0.4])):
        om = np.array(om)
        expect = np.array([[10, 20], [5, 6]]) @ om + [0.1 * math.sin(t), 0.1 * math.cos(t)]
        np.testing.assert_allclose(lib.disturbance(d, t, om), expect, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(R.exo_rate(R.DisturbanceParams(), [2.0, 3.0]), [-1.0, -0.3])


def test_reference_rk4_period_is_fourth_order():
    # one RK4 step of h against 64 steps of h/64: the local error of a fourth-order method
    # falls by 2^5 = 32 when h halves (Euler: 4, a mis-weighted RK4: about 8 or 16)
    from armctl.reference.simulator import _rk4_period

    arm, dist = R.ArmParams(), R.DisturbanceParams()
    x0 = np.array([0.3, 0.7, 0.5, -0.4, 1.0, 1.0])
    tau = np.array([3.0, -1.0])
    err = []
    for h in (0.02, 0.01):
        one = _rk4_period(arm, dist, 0.0, x0, tau, h, 1)
        fine = _rk4_period(arm, dist, 0.0, x0, tau, h, 64)
        err.append(np.linalg.norm(one - fine))
    assert 20 < err[0] / err[1] < 45
