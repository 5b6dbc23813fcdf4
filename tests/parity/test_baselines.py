"""The two baselines (PD + nominal gravity compensation, computed torque on the nominal model):
the C++ core against the NumPy reference, and both against the identities that define them.

* the torque laws, step by step, core against reference (to rounding);
* the computed-torque error dynamics: with the exact model and no disturbance the error obeys
  ë + Kd ė + Kp e = 0, whose closed-form solution the simulated error must follow;
* the lumped uncertainty μ of each baseline: M (q̈ − ·) = μ − f along a simulated run;
* bad input: ValueError naming the field, τ = 0 after a failed step;
* the closed loop through ``armctl.simulate`` in both implementations.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl

import armctl.reference as R
import armctl_core as core  # noqa: E402  (required: never skipped, see conftest.py)

BASELINES = ("pd", "computed_torque")


def _core_controller(name, fraction=0.6, **gains):
    arm = core.ArmParams()
    if name == "pd":
        p = core.PDParams(**gains)
        p.nominal = core.nominal(arm, fraction)
        return core.PDController(p)
    p = core.ComputedTorqueParams(**gains)
    p.nominal = core.nominal(arm, fraction)
    return core.ComputedTorqueController(p)


def _ref_controller(name, fraction=0.6, **gains):
    nom = R.nominal(R.ArmParams(), fraction)
    if name == "pd":
        return R.PDController(R.PDParams(nominal=nom, **gains))
    return R.ComputedTorqueController(R.ComputedTorqueParams(nominal=nom, **gains))


@pytest.mark.parametrize("name", BASELINES)
def test_step_core_matches_reference(name):
    rng = np.random.default_rng(6)
    c, r = _core_controller(name, kp=37.0, kd=5.5), _ref_controller(name, kp=37.0, kd=5.5)
    for _ in range(200):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)
        xd, xdd, xddd = rng.uniform(-2, 2, (3, 2))
        t = float(rng.uniform(0, 20))
        tau_c = c.step(t, q, qd, (xd, xdd, xddd), 1e-3)
        tau_r = r.step(t, q, qd, R.ReferenceSample(xd, xdd, xddd), 1e-3)
        np.testing.assert_allclose(tau_c, tau_r, rtol=1e-13, atol=1e-12)
        for k, v in r.internals.items():
            np.testing.assert_allclose(c.internals[k], v, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(
            c.lumped_uncertainty(core.ArmParams(), t, q, qd, (xd, xdd, xddd)),
            r.lumped_uncertainty(R.ArmParams(), t, q, qd, R.ReferenceSample(xd, xdd, xddd)),
            rtol=1e-13, atol=1e-12)


def test_pd_law_by_hand():
    """τ = −Kp e − Kd ė + Ḡ(q), with Ḡ = fraction·G written out from DESIGN.md."""
    c = _core_controller("pd", fraction=0.6, kp=50.0, kd=7.0)
    q, qd = np.array([0.4, -1.1]), np.array([0.3, 2.0])
    xd, xdd = np.array([0.1, 0.2]), np.array([-0.5, 0.7])
    tau = c.step(0.0, q, qd, (xd, xdd, np.zeros(2)), 1e-3)
    m1, m2, l1, lc1, lc2, g = 2.0, 0.85, 0.35, 0.175, 0.155, 9.8
    g2 = m2 * lc2 * g * np.cos(q[0] + q[1])
    G = np.array([(m1 * lc1 + m2 * l1) * g * np.cos(q[0]) + g2, g2])
    np.testing.assert_allclose(tau, -50.0 * (q - xd) - 7.0 * (qd - xdd) + 0.6 * G, rtol=1e-14)


def test_computed_torque_exact_model_gives_linear_error_dynamics():
    """Fraction 1, no disturbance: ë + Kd ė + Kp e = 0. With Kp = 400, Kd = 40 (ζ = 1,
    ω_n = 20): e(t) = (e0 + (ė0 + 20 e0) t) exp(−20 t). At 10 kHz with τ held the simulated
    error follows it to O(dt)."""
    res = armctl.simulate("computed_torque", known_fraction=1.0, dt=1e-4, duration=1.0,
                          disturbance={"F": [[0, 0], [0, 0]], "fd_amplitude": [0, 0]})
    assert res.ok
    t = res.t
    e0 = res.error[0]
    ed0 = res.error_rate[0]
    expect = (e0 + np.outer(t, ed0 + 20.0 * e0)) * np.exp(-20.0 * t)[:, None]
    # scale of the error: |e0| ~ 0.7 rad; a sampled loop lags by about dt/2
    assert np.max(np.abs(res.error - expect)) < 2e-3 * np.max(np.abs(e0))
    # and a wrong law (say Kd on e) would be visibly off: the check has teeth
    wrong = (e0 + np.outer(t, ed0 + 10.0 * e0)) * np.exp(-10.0 * t)[:, None]
    assert np.max(np.abs(res.error - wrong)) > 0.05


@pytest.mark.parametrize("name", BASELINES)
def test_lumped_uncertainty_closes_the_loop_equation(name):
    """Along a run: M(q) (q̈ − q̈*) = μ − f, with q̈ from the true forward dynamics and
    q̈* = Ḡ-free PD part M⁻¹(−Kp e − Kd ė − C q̇) (PD) or v (computed torque)."""
    res = armctl.simulate(name, duration=2.0)
    assert res.ok
    arm = R.ArmParams()
    kp, kd = (100.0, 20.0) if name == "pd" else (400.0, 40.0)
    for k in range(0, len(res.t), 97):
        q, qd, tau, f, mu = res.q[k], res.qd[k], res.tau[k], res.f[k], res.mu[k]
        qdd = R.forward_dynamics(arm, q, qd, tau, f)
        M = R.inertia(arm, q)
        e, ed = q - res.xd[k], qd - res.xd_dot[k]
        if name == "pd":
            lhs = M @ qdd + R.coriolis(arm, q, qd) @ qd + kp * e + kd * ed
        else:
            v = res.xd_ddot[k] - kd * ed - kp * e
            lhs = M @ (qdd - v)
        np.testing.assert_allclose(lhs, mu - f, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("name", BASELINES)
def test_closed_loop_core_matches_reference(name):
    rc = armctl.simulate(name, duration=1.0)
    rr = armctl.simulate(name, implementation="reference", duration=1.0)
    assert rc.ok and rr.ok
    for s in ("q", "qd", "tau", "mu"):
        np.testing.assert_allclose(getattr(rc, s), getattr(rr, s), rtol=1e-12, atol=1e-12)
    assert set(rc.internals) == set(rr.internals)
    for k in rc.internals:
        np.testing.assert_allclose(rc.internals[k], rr.internals[k], rtol=1e-12, atol=1e-12)
    assert rc.n_adaptive_parameters == rr.n_adaptive_parameters == 0


@pytest.mark.parametrize("name", BASELINES)
def test_bad_input_zero_torque_and_named_errors(name):
    c = _core_controller(name)
    ref = (np.zeros(2), np.ones(2), np.zeros(2))
    tau = c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3)
    assert np.any(tau != 0)
    with pytest.raises(ValueError, match="q"):
        c.step(0.0, [np.nan, 0.7], [0.0, 0.0], ref, 1e-3)
    with pytest.raises(ValueError, match="dt"):
        c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 0.0)
    params_cls = core.PDParams if name == "pd" else core.ComputedTorqueParams
    with pytest.raises(ValueError, match="kp"):
        params_cls(kp=-1.0)
    with pytest.raises(ValueError, match="kd"):
        params_cls(kd=float("nan"))
    p = params_cls()
    with pytest.raises(ValueError, match="kp"):
        p.kp = 0.0
    assert np.all(p.kp == (100.0 if name == "pd" else 400.0))  # the old value is kept
    ref_cls = R.PDParams if name == "pd" else R.ComputedTorqueParams
    with pytest.raises(ValueError, match="kp"):
        ref_cls(kp=0.0)
    with pytest.raises(ValueError, match="gains"):
        armctl.simulate(name, gains={"r1": 1.0}, duration=0.01)


@pytest.mark.parametrize("name", BASELINES)
def test_core_step_failure_sets_tau_zero(name):
    """The C++ contract (τ = 0 when the step fails) as seen through the controller's last
    output. Non-finite inputs are stopped by the binding before C++; a finite velocity so large
    that Kd ė overflows reaches the core's own check (non_finite_output)."""
    c = _core_controller(name)
    ref = (np.zeros(2), np.ones(2), np.zeros(2))
    c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3)
    assert np.any(c.tau != 0)
    with pytest.raises(ValueError, match="non_finite_output"):
        c.step(0.0, [0.3, 0.7], [1e308, 0.0], ref, 1e-3)
    np.testing.assert_array_equal(c.tau, [0.0, 0.0])


@pytest.mark.parametrize("name", BASELINES)
def test_baselines_track_the_paper_scenario(name):
    """Sec. 4 scenario at 1 kHz: both baselines complete, and their steady error is within 1.5x
    of what they measure today (PD 0.100, 0.0247 rad; computed torque 0.119, 0.0943 rad)."""
    res = armctl.simulate(name)
    assert res.ok and np.all(np.isfinite(res.tau))
    steady = res.t >= 10.0
    e = np.max(np.abs(res.error[steady]), axis=0)
    measured = {"pd": [0.100, 0.0247], "computed_torque": [0.119, 0.0943]}[name]
    assert np.all(e <= 1.5 * np.array(measured)) and np.all(e >= np.array(measured) / 1.5), e


# ---------------------------------------------------------------------------------------------
# The safety layer (safety.hpp), the same as the adaptive controllers'
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", BASELINES)
def test_torque_limit_clamps_per_joint(name):
    free, lim = _core_controller(name), _core_controller(name)
    p = lim.params
    p.safety = core.SafetyParams(tau_max=[2.0, 50.0])
    lim = (core.PDController if name == "pd" else core.ComputedTorqueController)(p)
    ref = (np.array([1.0, 0.7]), np.zeros(2), np.zeros(2))
    tau_free = free.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3)
    tau_lim = lim.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3)
    assert abs(tau_free[0]) > 2.0 and abs(tau_free[1]) < 50.0  # joint 1 must clamp, 2 not
    np.testing.assert_array_equal(tau_lim, [np.sign(tau_free[0]) * 2.0, tau_free[1]])
    assert lim.saturated and not free.saturated
    np.testing.assert_array_equal(lim.state.last_tau, tau_lim)
    # over a whole run the applied torque never exceeds the limit
    arm = core.ArmParams()
    out = core.simulate(lim, arm, core.DisturbanceParams(), core.SinusoidReference(),
                        core.SimSettings(duration=2.0))
    assert out["status"] == "ok"
    assert np.max(np.abs(out["tau"][:, 0])) <= 2.0
    assert np.max(np.abs(out["tau"][:, 0])) == 2.0  # and the limit was active


@pytest.mark.parametrize("name", BASELINES)
def test_out_of_range_measurement_and_fault_torque(name):
    c = _core_controller(name)
    p = c.params
    p.safety = core.SafetyParams(qd_max=[10.0, 10.0], fault_torque=core.FaultTorque.last_good)
    c = (core.PDController if name == "pd" else core.ComputedTorqueController)(p)
    ref = (np.zeros(2), np.ones(2), np.zeros(2))
    good = c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3)
    with pytest.raises(ValueError, match="qd"):
        c.step(0.0, [0.3, 0.7], [0.0, 11.0], ref, 1e-3)
    st, tau = c.try_step(0.0, [0.3, 0.7], [0.0, 11.0], ref, 1e-3)
    assert st == core.Status.out_of_range_input
    np.testing.assert_array_equal(tau, good)  # last good torque, by option
    st, tau = c.try_step(0.0, [np.nan, 0.7], [0.0, 0.0], ref, 1e-3)
    assert st == core.Status.non_finite_input
    np.testing.assert_array_equal(tau, good)
    np.testing.assert_array_equal(c.state.last_tau, good)  # state untouched by the failures
    with pytest.raises(ValueError, match="safety|tau_max"):
        core.SafetyParams(tau_max=[0.0, 1.0])


@pytest.mark.parametrize("name", BASELINES)
def test_safety_layer_core_matches_reference(name):
    """With limits and ranges on, core and reference agree on status, torque and last good
    torque over random measurements (a third of them out of range, some non-finite)."""
    lim = dict(tau_max=[8.0, 3.0], qd_max=[4.0, 4.0], q_min=[-2.0, -2.0], q_max=[2.0, 2.0])
    cp = (core.PDParams if name == "pd" else core.ComputedTorqueParams)()
    cp.nominal = core.nominal(core.ArmParams(), 0.6)
    cp.safety = core.SafetyParams(fault_torque=core.FaultTorque.last_good, **lim)
    c = (core.PDController if name == "pd" else core.ComputedTorqueController)(cp)
    rp = (R.PDParams if name == "pd" else R.ComputedTorqueParams)(
        nominal=R.nominal(R.ArmParams(), 0.6),
        safety=R.SafetyParams(fault_torque="last_good", **lim))
    r = (R.PDController if name == "pd" else R.ComputedTorqueController)(rp)
    rng = np.random.default_rng(61)
    statuses, sats = set(), set()
    for k in range(300):
        q, qd = rng.uniform(-2.5, 2.5, 2), rng.uniform(-5, 5, 2)
        if k % 37 == 0:
            qd[1] = np.nan
        xd, xdd, xddd = rng.uniform(-1, 1, (3, 2))
        if k % 3 == 0:  # close to the reference: the torque limit need not be active
            q, qd = xd + rng.uniform(-0.01, 0.01, 2), xdd + rng.uniform(-0.01, 0.01, 2)
        st_c, tau_c = c.try_step(0.01 * k, q, qd, (xd, xdd, xddd), 1e-3)
        st_r, tau_r = r.try_step(0.01 * k, q, qd, R.ReferenceSample(xd, xdd, xddd), 1e-3)
        assert st_c.name == st_r
        statuses.add(st_r)
        np.testing.assert_allclose(tau_c, tau_r, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(c.state.last_tau, r.last_tau, rtol=1e-13, atol=1e-12)
        if st_r == "ok":
            assert c.saturated == r.saturated
            sats.add(r.saturated)
    assert statuses == {"ok", "out_of_range_input", "non_finite_input"}
    assert sats == {True, False}  # the torque limit was both active and inactive
