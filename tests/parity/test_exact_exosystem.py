"""The closed loop's exosystem advanced exactly (simulator.hpp, reference/simulator.py): the
transition matrix against scipy.linalg.expm, the recorded omega of the core's loop against
expm(Mexo t) omega0, and the new RK4 period against classical RK4 on the whole state
(q, qd, omega) written out here (both fourth order: they differ by far less than their
integration error, and by the amount BENCHMARKS.md states)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from armctl import reference as R
from armctl.reference.disturbance import exo_transition
from armctl.reference.dynamics import forward_dynamics
from armctl.reference.simulator import _rk4_period


def _with_mexo(mexo) -> R.DisturbanceParams:
    return dataclasses.replace(R.DisturbanceParams.for_joints(len(mexo)),
                               Mexo=np.asarray(mexo, dtype=float))


@pytest.mark.parametrize("s", [1.25e-4, 2.5e-4, 1e-3, 0.5, 20.0])
@pytest.mark.parametrize("mexo", [
    [[-0.5, 0.0], [0.0, -0.1]],           # the paper's
    [[-0.2, 1.0], [0.0, -0.2]],           # a Jordan block (ramp-like)
    [[0.0, 2.0], [-2.0, 0.0]],            # a rotation generator (sinusoid)
    [[3.0, -7.0], [11.0, -4.0]],          # non-normal, large norm: squarings
], ids=["paper", "jordan", "rotation", "nonnormal"])
def test_reference_transition_matches_scipy_expm(mexo, s):
    d = _with_mexo(mexo)
    want = scipy.linalg.expm(np.asarray(mexo) * s)
    got = exo_transition(d, s)
    assert np.max(np.abs(got - want)) <= 1e-13 * max(1.0, np.max(np.abs(want)))


def test_reference_transition_seven_joints():
    rng = np.random.default_rng(7)
    m = rng.normal(size=(7, 7))
    d = _with_mexo(m)
    for s in (2.5e-4, 1.0, 5.0):
        want = scipy.linalg.expm(m * s)
        assert np.max(np.abs(exo_transition(d, s) - want)) <= 1e-12 * np.max(np.abs(want))


def test_core_loop_omega_is_the_exact_exosystem():
    """The core's recorded omega(t_k) equals expm(Mexo t_k) omega0 at every sample (rounding
    only): an error in the C++ transition matrix or its use fails here."""
    import armctl_core as core

    settings = core.SimSettings(duration=2.0)
    r = core.simulate(core.ZeroController(), settings=settings, record=["t", "omega"])
    d = R.DisturbanceParams()
    t, omega = np.asarray(r["t"]), np.asarray(r["omega"])
    want = np.array([scipy.linalg.expm(d.Mexo * tk) @ d.omega0 for tk in t[::50]])
    assert np.max(np.abs(omega[::50] - want)) <= 1e-12


def _classical_period(arm, dist, t0, x, tau, dt, substeps):
    """Classical RK4 on the whole state x = [q, qd, omega], omega_dot = Mexo omega (the
    scheme before the exosystem was advanced exactly)."""
    n = arm.dof

    def rate(t, y):
        q, qd, om = y[:n], y[n:2 * n], y[2 * n:]
        qdd = forward_dynamics(arm, q, qd, tau, R.disturbance(dist, t, om))
        return np.concatenate([qd, qdd, dist.Mexo @ om])

    h = dt / substeps
    for i in range(substeps):
        t = t0 + i * h
        k1 = rate(t, x)
        k2 = rate(t + h / 2, x + h / 2 * k1)
        k3 = rate(t + h / 2, x + h / 2 * k2)
        k4 = rate(t + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def test_exact_exosystem_against_classical_rk4():
    """200 periods of 1 ms (4 substeps) with a torque held per period: the new period and the
    classical one differ (they are not the same arithmetic) by far less than either's error
    against the same scheme at 16x the substeps."""
    arm, dist = R.ArmParams(), R.DisturbanceParams()
    x_new = x_old = x_fine = np.array([0.3, 0.7, 0.0, 0.0, 1.0, 1.0])
    for k in range(200):
        t = k * 1e-3
        tau = np.array([2.0 * np.sin(3 * t), -1.0 + np.cos(2 * t)])
        x_new = _rk4_period(arm, dist, t, x_new, tau, 1e-3, 4)
        x_old = _classical_period(arm, dist, t, x_old, tau, 1e-3, 4)
        x_fine = _rk4_period(arm, dist, t, x_fine, tau, 1e-3, 64)
    diff = np.max(np.abs(x_new[:2] - x_old[:2]))
    err = np.max(np.abs(x_old[:2] - x_fine[:2]))
    assert 0.0 < diff < 1e-12
    assert np.max(np.abs(x_new[:2] - x_fine[:2])) <= 1.5 * err + 1e-15
    # omega against expm: 800 products by e^{Mexo h}, rounding only
    om = scipy.linalg.expm(dist.Mexo * 0.2) @ dist.omega0
    assert np.max(np.abs(x_new[4:] - om)) <= 1e-13


def test_stage_disturbance_is_direct_evaluation():
    """The stage torques use f at t, t + h/2 (stages 2 and 3) and t + h, each F omega(t_i) +
    f_d(t_i) with omega(t_i) = expm(Mexo (t_i - t)) omega(t): one RK4 step written out with
    R.disturbance at those times gives the same state."""
    arm, dist = R.ArmParams(), R.DisturbanceParams(fd_frequency=3.0)
    h, t = 0.01, 0.37
    q, qd, om = np.array([0.3, 0.7]), np.array([0.5, -0.4]), np.array([1.0, -2.0])
    tau = np.array([3.0, -1.0])
    f = {s: R.disturbance(dist, t + s, scipy.linalg.expm(dist.Mexo * s) @ om)
         for s in (0.0, h / 2, h)}
    a1 = forward_dynamics(arm, q, qd, tau, f[0.0])
    a2 = forward_dynamics(arm, q + h / 2 * qd, qd + h / 2 * a1, tau, f[h / 2])
    a3 = forward_dynamics(arm, q + h / 2 * (qd + h / 2 * a1), qd + h / 2 * a2, tau, f[h / 2])
    a4 = forward_dynamics(arm, q + h * (qd + h / 2 * a2), qd + h * a3, tau, f[h])
    v = (qd, qd + h / 2 * a1, qd + h / 2 * a2, qd + h * a3)
    q_want = q + h / 6 * (v[0] + 2 * v[1] + 2 * v[2] + v[3])
    qd_want = qd + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
    x = _rk4_period(arm, dist, t, np.concatenate([q, qd, om]), tau, h, 1)
    np.testing.assert_allclose(x[:2], q_want, rtol=0, atol=1e-14)
    np.testing.assert_allclose(x[2:4], qd_want, rtol=0, atol=1e-13)
