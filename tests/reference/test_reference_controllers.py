"""Checks of the NumPy reference's controllers and simulator against independent truth.

* the lumped uncertainties against the identities that define them, (5) and (17);
* the controllers' sampling semantics (tau with current estimates, then Euler);
* validation of the parameters;
* the simulator's loop (sample times, RK4 order, divergence);
* closed-loop sanity runs against DESIGN.md first runs.

(The arm model, the disturbance, the reference and the RBF network: test_reference_model.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import ref


def random_states(rng: np.random.Generator, n: int):
    """n random (q, qd) pairs: angles over a full turn, velocities up to 5 rad/s."""
    for _ in range(n):
        yield rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)


# ----------------------------------------------------------------------------------------
# controllers
# ----------------------------------------------------------------------------------------


def random_points(rng, n=50):
    """(t, q, qd, reference sample at t, any tau, any f) at n random states."""
    traj = ref.SinusoidReference()
    for q, qd in random_states(rng, n):
        t = rng.uniform(0, 20)
        sample = traj.sample(t)
        tau, f = rng.normal(size=2) * 5, rng.normal(size=2)
        yield t, q, qd, sample, tau, f


def test_backstepping_mu_satisfies_eq5():
    """(5): M qdd = tau - C z2 - Cbar alpha - Gbar + mu - f + M alpha_dot for any tau, f."""
    arm = ref.ArmParams()
    ctl = ref.BacksteppingController()
    for t, q, qd, sample, tau, f in random_points(np.random.default_rng(6)):
        mu = ctl.lumped_uncertainty(arm, t, q, qd, sample)
        k1 = (1 + 2 * 10.0) / 2
        alpha = sample.xd_dot - k1 * (q - sample.xd)
        alpha_dot = sample.xd_ddot - k1 * (qd - sample.xd_dot)
        z2 = qd - alpha
        nom = ctl.params.nominal
        lhs = ref.inertia(arm, q) @ ref.forward_dynamics(arm, q, qd, tau, f)
        rhs = (
            tau
            - ref.coriolis(arm, q, qd) @ z2
            - ref.coriolis(nom, q, qd) @ alpha
            - ref.gravity(nom, q)
            + mu
            - f
            + ref.inertia(arm, q) @ alpha_dot
        )
        np.testing.assert_allclose(lhs, rhs, atol=1e-10)


def test_fv_mu_bar_satisfies_eq17():
    """(17) before the s^T: M s_dot + C s = tau - f - Cbar qd - Gbar + Cbar s + Mbar L + mu_bar,
    with s_dot = qdd + L (the skew term 1/2 s^T Mdot s = s^T C s)."""
    arm = ref.ArmParams()
    ctl = ref.FVController()
    for t, q, qd, sample, tau, f in random_points(np.random.default_rng(7)):
        mu_bar = ctl.lumped_uncertainty(arm, t, q, qd, sample)
        e, edot = q - sample.xd, qd - sample.xd_dot
        s = 10.0 * e + edot
        qdd = ref.forward_dynamics(arm, q, qd, tau, f)
        s_dot = 10.0 * edot + qdd - sample.xd_ddot  # differentiate s directly
        L = s_dot - qdd
        nom = ctl.params.nominal
        lhs = ref.inertia(arm, q) @ s_dot + ref.coriolis(arm, q, qd) @ s
        rhs = (
            tau
            - f
            - ref.coriolis(nom, q, qd) @ qd
            - ref.gravity(nom, q)
            + ref.coriolis(nom, q, qd) @ s
            + ref.inertia(nom, q) @ L
            + mu_bar
        )
        np.testing.assert_allclose(lhs, rhs, atol=1e-9)


def test_backstepping_step_semantics():
    """tau (9) uses the current estimates; the laws then take one Euler step; reset()."""
    rng = np.random.default_rng(8)
    n = 7
    w0 = rng.normal(size=(n, 2))
    ctl = ref.BacksteppingController(W_hat0=w0, theta_hat0=0.4)
    assert ctl.n_adaptive_parameters == 2 * n + 1
    q, qd, dt, t = np.array([0.2, -0.4]), np.array([0.5, 1.0]), 1e-3, 0.3
    sample = ref.SinusoidReference().sample(t)
    tau = ctl.step(t, q, qd, sample, dt)
    it = ctl.internals
    assert set(it) == {"z1", "z2", "alpha", "alpha_dot", "nn_output", "theta_hat", "W_norm"}
    z_in = np.concatenate([q, qd, it["alpha"], it["alpha_dot"]])
    s = ctl.params.network.evaluate(z_in)
    np.testing.assert_allclose(it["nn_output"], w0.T @ s, rtol=1e-14)
    nom = ctl.params.nominal
    expected_tau = (
        -10.5 * it["z2"]
        + ref.coriolis(nom, q, qd) @ it["alpha"]
        + ref.gravity(nom, q)
        - w0.T @ s
        - 2 * 0.3 * (0.4 + 0.5) * it["z2"]
    )
    np.testing.assert_allclose(tau, expected_tau, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(
        ctl.W_hat, w0 + dt * (np.outer(s, it["z2"]) - 0.002 * w0), rtol=1e-14
    )
    assert ctl.theta_hat == pytest.approx(
        0.4 + dt * (2 * 0.3 * it["z2"] @ it["z2"] - 0.1 * 0.4), rel=1e-14
    )
    assert it["theta_hat"] == ctl.theta_hat
    assert it["W_norm"] == pytest.approx(np.linalg.norm(ctl.W_hat), rel=1e-14)
    ctl.reset()
    np.testing.assert_array_equal(ctl.W_hat, w0)
    assert ctl.theta_hat == 0.4
    assert ctl.internals == {}
    assert (
        np.all(ref.BacksteppingController().W_hat == 0)
        and ref.BacksteppingController().theta_hat == 0
    )


@pytest.mark.parametrize("law", ["consistent", "printed"])
def test_fv_step_semantics(law):
    ctl = ref.FVController(ref.FVParams(adaptive_law=law), a_hat0=0.7, theta_hat0=0.3)
    assert ctl.n_adaptive_parameters == 2
    q, qd, dt, t = np.array([0.2, -0.4]), np.array([0.5, 1.0]), 1e-3, 2.0
    sample = ref.SinusoidReference().sample(t)
    tau = ctl.step(t, q, qd, sample, dt)
    it = ctl.internals
    assert set(it) == {"e", "edot", "s", "phi", "a_phi", "a_hat", "theta_hat", "o"}
    s = it["s"]
    sn = np.linalg.norm(s)
    phi = np.linalg.norm(ctl.params.network.evaluate(np.concatenate([q, qd]))) + 1
    o = np.exp(-0.2 * t)
    assert it["phi"] == pytest.approx(phi, rel=1e-14)
    assert it["o"] == pytest.approx(o, rel=1e-15)
    assert it["a_phi"] == pytest.approx(0.7 * phi, rel=1e-14)  # a_hat before the update
    nom = ctl.params.nominal
    L = 10 * it["edot"] - sample.xd_ddot
    c_bar = ref.coriolis(nom, q, qd)
    expected_tau = (
        -10 * s
        + c_bar @ qd
        + ref.gravity(nom, q)
        - c_bar @ s
        - ref.inertia(nom, q) @ L
        - 2 * s * 0.3**2 / np.sqrt(sn**2 * 0.3**2 + o**2)
        - s * (0.7 * phi) ** 2 / np.sqrt(sn**2 * (0.7 * phi) ** 2 + o**2)
    )
    np.testing.assert_allclose(tau, expected_tau, rtol=1e-13, atol=1e-13)
    if law == "consistent":
        assert (ctl.theta_hat, ctl.a_hat) == pytest.approx(
            (0.3 + dt * 2 * sn, 0.7 + dt * sn * phi), rel=1e-14
        )
    else:
        assert (ctl.a_hat, ctl.theta_hat) == pytest.approx(
            (0.7 + dt * 2 * sn, 0.3 + dt * sn * phi), rel=1e-14
        )
    ctl.reset()
    assert (ctl.a_hat, ctl.theta_hat) == (0.7, 0.3)


def test_zero_controller():
    z = ref.ZeroController()
    sample = ref.SinusoidReference().sample(0.0)
    np.testing.assert_array_equal(z.step(0.0, np.zeros(2), np.zeros(2), sample, 1e-3), np.zeros(2))
    assert z.internals == {}
    np.testing.assert_array_equal(
        z.lumped_uncertainty(ref.ArmParams(), 0.0, np.zeros(2), np.zeros(2), sample), 0
    )


# ----------------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------------


# lc1, lc2 (and g) may be zero: see test_bad_input.test_arm_zero_allowed_negative_rejected.
@pytest.mark.parametrize("name", ["m1", "m2", "l1", "l2", "I1", "I2"])
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan")])
def test_arm_params_reject_non_physical(name, value):
    with pytest.raises(ValueError, match=name):
        ref.ArmParams(**{name: value})


def test_other_validation():
    with pytest.raises(ValueError, match="g"):
        ref.ArmParams(g=-9.8)
    with pytest.raises(ValueError, match="fraction"):
        ref.nominal(ref.ArmParams(), 0.0)
    with pytest.raises(ValueError, match="widths"):
        ref.RbfNetwork(np.zeros((4, 3)), np.array([1.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="width"):
        ref.RbfNetwork.default(4, 7, width=-2.0)
    with pytest.raises(ValueError, match="n_nodes"):
        ref.default_centres(4, 1)
    with pytest.raises(ValueError, match="network"):
        ref.BacksteppingParams(network=ref.RbfNetwork.default(4, 7))
    with pytest.raises(ValueError, match="adaptive_law"):
        ref.FVParams(adaptive_law="swapped")
    with pytest.raises(ValueError, match="o0"):
        ref.FVParams(o0=0.0)
    with pytest.raises(ValueError, match="dt"):
        ref.simulate(ref.ZeroController(), dt=0.0)
    with pytest.raises(ValueError, match="substeps"):
        ref.simulate(ref.ZeroController(), substeps=-1)
    with pytest.raises(ValueError, match="dt"):
        ref.FVController().step(
            0.0, np.zeros(2), np.zeros(2), ref.SinusoidReference().sample(0.0), -1e-3
        )


# ----------------------------------------------------------------------------------------
# simulator
# ----------------------------------------------------------------------------------------


def test_simulate_layout():
    r = ref.simulate(ref.BacksteppingController(), duration=0.05)
    n = 50
    assert r["status"] == "ok" and r["failed_step"] == -1
    np.testing.assert_array_equal(r["t"], np.arange(n + 1) * 1e-3)
    for key in (
        "q",
        "qd",
        "omega",
        "xd",
        "xd_dot",
        "xd_ddot",
        "tau",
        "f",
        "mu",
        "z1",
        "z2",
        "alpha",
        "alpha_dot",
        "nn_output",
    ):
        assert r[key].shape == (n + 1, 2), key
    for key in ("theta_hat", "W_norm"):
        assert r[key].shape == (n + 1,), key
    np.testing.assert_array_equal(r["q"][0], [0.3, 0.7])
    np.testing.assert_array_equal(r["qd"][0], [0.0, 0.0])
    np.testing.assert_array_equal(r["omega"][0], [1.0, 1.0])
    np.testing.assert_array_equal(r["z1"][0], r["q"][0] - r["xd"][0])
    np.testing.assert_allclose(r["f"][0], [30.0, 11.0 + 0.1], rtol=1e-15)  # F omega0 + f_d(0)
    # omega_dot = Mexo omega: exp(-0.5 t), exp(-0.1 t), to RK4 accuracy
    np.testing.assert_allclose(r["omega"], np.exp(np.outer(r["t"], [-0.5, -0.1])), rtol=1e-13)
    fv = ref.simulate(ref.FVController(), duration=0.01)
    assert set(fv) >= {"e", "edot", "s", "phi", "a_phi", "a_hat", "theta_hat", "o"}
    assert fv["phi"].shape == (11,) and fv["s"].shape == (11, 2)


def test_simulate_rk4_stage_times():
    """The held-torque RK4 evaluates f(t, omega) at the stage times: with a time-varying
    disturbance, 4 and 16 substeps agree to RK4 accuracy (~1e-12); a stage evaluated at
    the wrong time (e.g. all at the period start) leaves an O(h) error of ~2e-3."""
    arm = ref.ArmParams(g=0.0)
    dist = ref.DisturbanceParams(F=np.zeros((2, 2)), fd_amplitude=[0.5, 0.5], fd_frequency=20.0)
    a = ref.simulate(
        ref.ZeroController(), arm=arm, disturbance=dist, substeps=4, duration=1.0, q0=(0.0, 0.5)
    )
    b = ref.simulate(
        ref.ZeroController(), arm=arm, disturbance=dist, substeps=16, duration=1.0, q0=(0.0, 0.5)
    )
    np.testing.assert_allclose(a["q"], b["q"], atol=1e-11)
    np.testing.assert_allclose(a["qd"], b["qd"], atol=1e-10)


class _Blaster(ref.ZeroController):
    """Applies an absurd torque so that the plant overflows."""

    def step(self, t, q, qd, sample, dt):
        return np.full(2, 1e300)


def test_simulate_divergence_is_reported():
    """DESIGN.md stopping rule: the first non-finite plant state, at t_k, stops the run with
    failed_step = k and rows 0..k-1 kept (the state at t_0 is finite, so k >= 1)."""
    r = ref.simulate(_Blaster(), duration=1.0)
    assert r["status"] == "diverged"
    k = r["failed_step"]
    assert 1 <= k < 1000
    assert r["t"].shape == (k,) and r["q"].shape == (k, 2) and r["tau"].shape == (k, 2)
    np.testing.assert_array_equal(r["t"], np.arange(k) * 1e-3)
    assert np.all(np.isfinite(r["q"])) and np.all(np.isfinite(r["qd"]))


class _NaNTorque(ref.ZeroController):
    """A controller without try_step whose torque turns non-finite at t >= 0.0105."""

    def step(self, t, q, qd, sample, dt):
        return np.full(2, np.nan) if t >= 0.0105 else np.zeros(2)


def test_simulate_stops_on_failed_step():
    """A failing controller step at t_k stops the run with that status, failed_step = k and
    rows 0..k-1; a controller with try_step reports its own status."""
    r = ref.simulate(_NaNTorque(), duration=1.0)
    assert (r["status"], r["failed_step"]) == ("non_finite_output", 11)
    assert r["t"].shape == (11,) and r["q"].shape == (11, 2)
    # try_step's status: a controller whose step fails with non_finite_output (huge gain)
    ctl = ref.BacksteppingController(ref.BacksteppingParams(r2=1e308))
    r = ref.simulate(ctl, duration=1.0)
    assert r["status"] == "non_finite_output"
    assert r["failed_step"] == 0 and r["t"].shape == (0,)


# ----------------------------------------------------------------------------------------
# closed loop: sanity against DESIGN.md first runs
# ----------------------------------------------------------------------------------------


def test_backstepping_closed_loop_1khz():
    """DESIGN.md first runs: max|z1| over t >= 10 s = 0.023, 0.006 rad; max|tau| 13, 3.3 N m;
    theta_hat(20) = 1.6. This run: 0.0229, 0.0060; 13.1, 3.27; 1.59 (~8 s)."""
    r = ref.simulate(ref.BacksteppingController(), dt=1e-3, duration=20.0)
    assert r["status"] == "ok"
    for key in ("q", "qd", "tau", "nn_output", "theta_hat", "W_norm"):
        assert np.all(np.isfinite(r[key])), key
    late = r["t"] >= 10.0
    assert np.max(np.abs(r["z1"][late])) <= 0.05  # the must-hold
    # within 1.5x of the values of this run quoted above, both sides
    z1 = np.max(np.abs(r["z1"][late]), axis=0)
    assert np.all(z1 <= [0.034, 0.009]) and np.all(z1 >= [0.015, 0.004])
    assert 8.8 < np.max(np.abs(r["tau"][late])) < 19.7
    assert 1.06 <= r["theta_hat"][-1] <= 2.4


@pytest.mark.slow
def test_fv_closed_loop_10khz():
    """DESIGN.md first runs: max|e| over t >= 10 s = 0.0023, 0.0017 rad at 10 kHz. 200,000 control
    periods in plain Python: ~75 s, hence the slow mark (it still runs in CI)."""
    r = ref.simulate(ref.FVController(), dt=1e-4, duration=20.0)
    assert r["status"] == "ok"
    for key in ("q", "qd", "tau", "a_hat", "theta_hat"):
        assert np.all(np.isfinite(r[key])), key
    late = r["t"] >= 10.0
    assert np.max(np.abs(r["e"][late])) <= 0.005  # the must-hold
    # within 1.5x of what the run measures today (0.00228, 0.00170 rad; a_hat 9.09, theta_hat
    # 7.34 at 20 s), both sides
    e = np.max(np.abs(r["e"][late]), axis=0)
    assert np.all(e <= [0.0034, 0.0026]) and np.all(e >= [0.0015, 0.0011])
    assert 6.0 <= r["a_hat"][-1] <= 13.7 and 4.9 <= r["theta_hat"][-1] <= 11.0
