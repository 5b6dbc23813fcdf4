"""Closed loops through the C++ core on the paper's scenario (sec. 4, 20 s), and the simulator's
stopping rule on diverging runs for both implementations (DESIGN.md "Closed-loop simulator").

The first runs of DESIGN.md (an independent NumPy simulation): backstepping at 1 kHz
max|e| over t >= 10 s of 0.023, 0.006 rad; FV at 10 kHz 0.0023, 0.0017 rad. The required
bounds are 0.05 rad and 0.005 rad. The reference's own FV 10 kHz run
(tests/reference/test_reference_controllers.py) is slow; these go through the
core and take a fraction of a second each.
"""

from __future__ import annotations

import armctl
import numpy as np
import pytest

LATE = 10.0  # s: the window "t >= 10 s" of the must-holds


def _all_finite(r):
    for name, value in r.signals().items():
        assert np.all(np.isfinite(value)), name


def test_backstepping_1khz_scenario_core():
    r = armctl.simulate("backstepping", implementation="core", dt=1e-3, duration=20.0)
    assert r.status == "ok" and r.failed_step == -1
    assert r.t.shape == (20001,) and r.t[-1] == pytest.approx(20.0)
    _all_finite(r)
    late = r.t >= LATE
    z1 = np.max(np.abs(r.internals["z1"][late]), axis=0)
    print(f"backstepping 1 kHz: max|z1| over t >= 10 s = {z1}, "
          f"max|tau| = {np.max(np.abs(r.tau[late]), axis=0)}, theta_hat(20) = "
          f"{r.internals['theta_hat'][-1]:.3f}, |W|(20) = {r.internals['W_norm'][-1]:.3f}")
    assert np.all(z1 <= 0.05)  # the must-hold
    # Within 1.5x of what the run measures today (measured value in each comment), both sides:
    assert np.all(z1 <= [0.034, 0.009]) and np.all(z1 >= [0.015, 0.004])  # 0.0230, 0.0060
    assert np.max(np.abs(r.q)) < 1.6 and np.max(np.abs(r.qd)) < 4.9  # 1.076, 3.26
    assert 8.8 < np.max(np.abs(r.tau[late])) < 19.7  # 13.15
    assert np.max(np.abs(r.internals["nn_output"])) < 10.7  # 7.12
    assert 1.06 <= r.internals["theta_hat"][-1] <= 2.4  # 1.594
    assert np.max(r.internals["theta_hat"]) < 9.2  # 6.12
    assert np.max(r.internals["W_norm"]) < 11.0  # 7.35
    assert r.internals["W_norm"][-1] >= 4.5  # 6.78


def test_fv_10khz_scenario_core():
    r = armctl.simulate("fv", implementation="core", dt=1e-4, duration=20.0)
    assert r.status == "ok" and r.failed_step == -1
    _all_finite(r)
    late = r.t >= LATE
    e = np.max(np.abs(r.error[late]), axis=0)
    print(f"FV 10 kHz: max|e| over t >= 10 s = {e}, max|tau| = "
          f"{np.max(np.abs(r.tau[late]), axis=0)}, a_hat(20) = {r.internals['a_hat'][-1]:.2f}, "
          f"theta_hat(20) = {r.internals['theta_hat'][-1]:.2f}")
    assert np.all(e <= 0.005)  # the must-hold
    # Within 1.5x of what the run measures today (measured value in each comment), both sides;
    # the lower bounds on the estimates catch a wrong-signed adaptive law, which still tracks.
    assert np.all(e <= [0.0034, 0.0026]) and np.all(e >= [0.0015, 0.0011])  # 0.00228, 0.00170
    np.testing.assert_array_equal(r.internals["e"], r.error)  # e is q - x_d as recorded
    assert np.max(np.abs(r.q)) < 1.5 and np.max(np.abs(r.tau[late])) < 58.0  # 1.004, 38.5
    assert 6.0 <= r.internals["a_hat"][-1] <= 13.7  # 9.09
    assert 4.9 <= r.internals["theta_hat"][-1] <= 11.0  # 7.34


# ----------------------------------------------------------------------------------------
# stopping rule: both implementations on diverging runs
# ----------------------------------------------------------------------------------------

DIVERGING = {
    # sampled gain far beyond the one-period bound: |z2| grows ~k2 dt / M per period
    "backstepping_r2_300": dict(controller="backstepping", gains={"r2": 300.0}),
    "fv_r1_300": dict(controller="fv", gains={"r1": 300.0}),
    # tiny second link: the plant itself is too stiff for RK4 at h = 0.25 ms
    "backstepping_tiny_link2": dict(controller="backstepping", arm={"m2": 1e-4, "I2": 1e-7}),
    # the step itself fails at t_0: k2 z2 overflows (non_finite_output)
    "backstepping_r2_1e308": dict(controller="backstepping", gains={"r2": 1e308}),
}


@pytest.mark.parametrize("name", list(DIVERGING))
def test_diverging_run_same_in_both(name):
    kw = DIVERGING[name]
    c = armctl.simulate(implementation="core", duration=1.0, **kw)
    r = armctl.simulate(implementation="reference", duration=1.0, **kw)
    assert c.status != "ok"
    assert (c.status, c.failed_step) == (r.status, r.failed_step)
    k = c.failed_step
    assert k >= 0
    # rows 0..k-1 kept, in both
    for res in (c, r):
        assert res.t.shape == (k,) and res.q.shape == (k, 2) and res.tau.shape == (k, 2)
        np.testing.assert_array_equal(res.t, np.arange(k) * 1e-3)
        assert np.all(np.isfinite(res.q)) and np.all(np.isfinite(res.qd))
    # and the kept rows agree (relative to the size they reach before the blow-up)
    for key in ("q", "qd", "tau"):
        a, b = getattr(c, key), getattr(r, key)
        assert np.all(np.abs(a - b) <= 1e-9 * np.maximum(1.0, np.abs(b))), key
    if name.endswith("1e308"):
        assert c.status == "non_finite_output" and k == 0
    else:
        assert c.status == "diverged" and k >= 1
