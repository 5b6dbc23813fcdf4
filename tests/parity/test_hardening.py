"""The real-time layer (docs/REALTIME.md) from Python: core against reference with the new
options on, the defaults-off guarantee, step/try_step semantics, the hardened preset and the
paper's scenario at 1 kHz through the core simulator."""

from __future__ import annotations

import math

import armctl_core as core  # required: never skipped (conftest.py)
import numpy as np
import pytest
from armctl import reference as R

DT = 1e-3


def _measurements(n: int, dt: float, seed: int = 3):
    """A smooth measurement sequence near the paper's reference (open loop), with errors
    large enough that the robust terms, the observer and the limits all act."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, size=4)
    sr = R.SinusoidReference()
    for k in range(n):
        t = k * dt
        r = sr.sample(t)
        q = r.xd + np.array([0.3 * math.cos(0.7 * t + phase[0]),
                             0.2 * math.sin(1.3 * t + phase[1])])
        qd = r.xd_dot + np.array([0.5 * math.sin(2.1 * t + phase[2]),
                                  0.4 * math.cos(t + phase[3])])
        yield t, q, qd, r


def _core_safety(p, tau_max, fault="zero"):
    p.safety.tau_max = [tau_max, tau_max]
    p.safety.q_min = [-3.0, -3.0]
    p.safety.q_max = [3.0, 3.0]
    p.safety.qd_max = [20.0, 20.0]
    p.safety.t_min = 0.0
    p.safety.fault_torque = getattr(core.FaultTorque, fault)


def _ref_safety(tau_max, fault="zero"):
    return R.SafetyParams(tau_max=(tau_max, tau_max), q_min=(-3.0, -3.0), q_max=(3.0, 3.0),
                          qd_max=(20.0, 20.0), t_min=0.0, fault_torque=fault)


def _fv_pair(tau_max: float, fault: str = "zero"):
    cp = core.FVParams.hardened(DT)
    _core_safety(cp, tau_max, fault)
    rp = R.FVParams.hardened(DT, safety=_ref_safety(tau_max, fault))
    return core.FVController(cp), R.FVController(rp)


def _bs_pair(tau_max: float, projection: str):
    cp = core.BacksteppingParams()
    cp.observer = core.DisturbanceObserverParams(enabled=True, bandwidth=40.0)
    cp.W_projection = getattr(core.WeightProjection, projection)
    cp.W_bound = 0.02
    cp.theta_max = 0.002
    _core_safety(cp, tau_max)
    rp = R.BacksteppingParams(
        observer=R.DisturbanceObserverParams(enabled=True, bandwidth=40.0),
        W_projection=projection, W_bound=0.02, theta_max=0.002, safety=_ref_safety(tau_max))
    return core.BacksteppingController(cp), R.BacksteppingController(rp)


def test_hardened_preset_is_the_same_in_core_and_reference():
    for dt in (1e-3, 1e-4):
        c, r = core.FVParams.hardened(dt), R.FVParams.hardened(dt)
        for name in ("robust_gain_max", "o_min", "a_min", "a_max", "theta_min", "theta_max",
                     "sigma_a", "sigma_theta"):
            assert getattr(c, name) == pytest.approx(getattr(r, name), rel=1e-12), name
        assert c.observer.enabled and r.observer.enabled
        assert c.observer.bandwidth == r.observer.bandwidth
        # The cap keeps the total gain r1 + robust at lambda_min(Mbar)/dt (factor 1).
        lmin = core.min_inertia_eigenvalue(c.nominal)
        assert lmin == pytest.approx(R.min_inertia_eigenvalue(r.nominal), rel=1e-12)
        assert c.r1 + c.robust_gain_max == pytest.approx(lmin / dt, rel=1e-12)


@pytest.mark.parametrize("fault", ["zero", "last_good"])
def test_fv_options_on_core_matches_reference(fault):
    """Projection, leakage, o floor, gain cap, observer, saturation with frozen adaptation and
    injected bad samples: core and reference agree to 1e-12 sample by sample."""
    c, r = _fv_pair(tau_max=300.0, fault=fault)
    saturated = frozen = faults = 0
    for k, (t, q, qd, ref) in enumerate(_measurements(600, DT)):
        if k % 50 == 17:  # a bad sample: NaN in q, or q out of range
            qb = q.copy()
            qb[k % 2] = np.nan if k % 100 == 17 else 5.0
            sc, tc = c.try_step(t, qb, qd, tuple(ref), DT)
            sr, tr = r.try_step(t, qb, qd, ref, DT)
            assert sc.name == sr
            assert sr in ("non_finite_input", "out_of_range_input")
            np.testing.assert_allclose(tc, tr, rtol=1e-12, atol=1e-12)
            np.testing.assert_array_equal(tc, c.last_tau if fault == "last_good" else 0.0)
            faults += 1
        a0 = c.state.a_hat
        tc = c.step(t, q, qd, tuple(ref), DT)
        tr = r.step(t, q, qd, ref, DT)
        np.testing.assert_allclose(tc, tr, rtol=1e-12, atol=1e-12)
        assert c.a_hat == pytest.approx(r.a_hat, rel=1e-12, abs=1e-12)
        assert c.theta_hat == pytest.approx(r.theta_hat, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(c.d_hat, r.observer_state["d_hat"], rtol=1e-12, atol=1e-12)
        assert c.saturated == r.saturated
        assert np.all(np.abs(tc) <= 300.0)
        saturated += c.saturated
        frozen += c.saturated and c.state.a_hat == a0
    assert faults == 12
    assert 0 < saturated < 600  # the limit acted on some samples but not all
    assert frozen == saturated


@pytest.mark.parametrize("projection", ["box", "ball"])
def test_backstepping_options_on_core_matches_reference(projection):
    c, r = _bs_pair(tau_max=60.0, projection=projection)
    saturated = 0
    for t, q, qd, ref in _measurements(400, DT):
        tc = c.step(t, q, qd, tuple(ref), DT)
        tr = r.step(t, q, qd, ref, DT)
        np.testing.assert_allclose(tc, tr, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(c.W_hat, r.W_hat, rtol=1e-12, atol=1e-13)
        assert c.theta_hat == pytest.approx(r.theta_hat, rel=1e-12, abs=1e-15)
        assert c.saturated == r.saturated
        saturated += c.saturated
    assert 0 < saturated < 400
    assert r.theta_hat <= 0.002
    if projection == "box":
        assert np.max(np.abs(r.W_hat)) <= 0.02
    else:
        assert np.linalg.norm(r.W_hat) <= 0.02 * (1 + 1e-12)


def test_defaults_off_bit_for_bit():
    """Wide ranges and huge limits set, nothing else: exactly the paper's controller."""
    plain = core.FVController()
    p = core.FVParams()
    _core_safety(p, 1e9)
    guarded = core.FVController(p)
    rplain = R.FVController()
    for t, q, qd, ref in _measurements(300, DT):
        t1 = plain.step(t, q, qd, tuple(ref), DT)
        t2 = guarded.step(t, q, qd, tuple(ref), DT)
        np.testing.assert_array_equal(t1, t2)
        np.testing.assert_allclose(t1, rplain.step(t, q, qd, ref, DT), rtol=1e-12, atol=1e-12)
    assert plain.a_hat == guarded.a_hat and plain.theta_hat == guarded.theta_hat


@pytest.mark.parametrize("impl", ["core", "reference"])
@pytest.mark.parametrize(
    "field, mutate",
    [
        ("q", lambda m: m["q"].__setitem__(0, np.nan)),
        ("qd", lambda m: m["qd"].__setitem__(1, np.inf)),
        ("t", lambda m: m.__setitem__("t", -1.0)),
        ("q", lambda m: m["q"].__setitem__(1, 4.0)),
        ("qd", lambda m: m["qd"].__setitem__(0, -30.0)),
        ("reference.xd_ddot", lambda m: m["xd_ddot"].__setitem__(0, np.nan)),
    ],
)
def test_step_raises_naming_the_field_and_try_step_returns_status(impl, field, mutate):
    c, r = _fv_pair(tau_max=50.0, fault="last_good")
    ctl = c if impl == "core" else r
    t, q, qd, ref = next(iter(_measurements(1, DT)))
    tau_good = ctl.step(t, q, qd, tuple(ref) if impl == "core" else ref, DT)
    m = {"t": t + DT, "q": q.copy(), "qd": qd.copy(), "xd_ddot": ref.xd_ddot.copy()}
    mutate(m)
    bad_ref = R.ReferenceSample(ref.xd, ref.xd_dot, m["xd_ddot"])
    arg_ref = tuple(bad_ref) if impl == "core" else bad_ref
    before = (ctl.a_hat, ctl.theta_hat)
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        ctl.step(m["t"], m["q"], m["qd"], arg_ref, DT)
    status, tau = ctl.try_step(m["t"], m["q"], m["qd"], arg_ref, DT)
    name = status.name if impl == "core" else status
    assert name in ("non_finite_input", "out_of_range_input")
    want_nan = not all(np.all(np.isfinite(v)) for v in (m["q"], m["qd"], m["xd_ddot"]))
    assert name == ("non_finite_input" if want_nan else "out_of_range_input")
    np.testing.assert_array_equal(tau, tau_good)  # the last good torque, by option
    assert (ctl.a_hat, ctl.theta_hat) == before
    # and a bad dt
    status, tau = ctl.try_step(t + DT, q, qd, tuple(ref) if impl == "core" else ref, 0.0)
    assert (status.name if impl == "core" else status) == "invalid_dt"
    with pytest.raises(ValueError, match="dt"):
        ctl.step(t + DT, q, qd, tuple(ref) if impl == "core" else ref, float("nan"))


def test_invalid_options_are_rejected_naming_the_field():
    p = core.FVParams()
    with pytest.raises(ValueError, match="sigma_a"):
        p.sigma_a = -1.0
    with pytest.raises(ValueError, match="robust_gain_max"):
        p.robust_gain_max = 0.0
    with pytest.raises(ValueError, match="tau_max"):
        p.safety.tau_max = [np.nan, 1.0]
    with pytest.raises(ValueError, match="bandwidth"):
        p.observer.bandwidth = -2.0
    assert p.sigma_a == 0.0 and math.isinf(p.robust_gain_max)
    with pytest.raises(ValueError, match="a_max"):
        R.FVParams(a_min=1.0, a_max=0.0)
    with pytest.raises(ValueError, match="W_projection"):
        R.BacksteppingParams(W_projection="sphere")
    with pytest.raises(ValueError, match="fault_torque"):
        R.SafetyParams(fault_torque="hold")


def _metrics(out, dt):
    t = out["t"]
    e = np.abs(out["q"] - out["xd"])
    return (e[t >= 10.0].max(axis=0), np.abs(out["tau"][t >= 1.0]).max(),
            max(out["a_hat"].max(), out["theta_hat"].max()))


def test_paper_scenario_1khz_120s_hardened_fv():
    """The must-holds at 1 kHz (REALTIME.md): bounded estimates, |tau| <= 50 N m after 1 s,
    max |e| over t >= 10 s no worse than backstepping at 1 kHz, and <= 5 mrad."""
    settings = core.SimSettings(dt=DT, duration=120.0)
    bs = core.simulate(core.BacksteppingController(), settings=settings)
    assert bs["status"] == "ok"
    e_bs = np.abs(bs["q"] - bs["xd"])[bs["t"] >= 10.0].max(axis=0)
    out = core.simulate(core.FVController(core.FVParams.hardened(DT)), settings=settings)
    assert out["status"] == "ok"
    e, tau_max, est_max = _metrics(out, DT)
    assert np.all(np.isfinite(out["a_hat"])) and np.all(np.isfinite(out["theta_hat"]))
    assert est_max <= 10.0
    assert tau_max <= 50.0
    assert np.all(e <= e_bs)
    assert np.all(e <= 0.005)
    # within 1.5x of what the run measures today (0.00037, 0.00012 rad; 28.4 N m; 0.690)
    assert np.all(e <= [0.00056, 0.00018]) and np.all(e >= [0.00025, 0.00008])
    assert 19.0 <= tau_max <= 42.6
    assert 0.46 <= est_max <= 1.04
