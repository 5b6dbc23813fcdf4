"""Python-side benchmark of one control step , all on the same inputs, in one run.

    PYTHONPATH=build/<dir>:python python3 bench/bench_python.py [--quick] [--json PATH]

For each controller (backstepping, FV) and node count N it times, per control step:

* ``cpp``        the C++ step in a C++ loop (``armctl_core.time_step``, GIL released);
* ``core_call``  ``armctl_core`` called once per step from Python (float64 arrays in, a new
  array out): what a Python control loop pays; ``core_call - cpp`` is the call overhead;
* ``numba``      the same step written as scalar code and jitted with Numba, in a jitted loop
  (kernel against kernel, the comparison with ``cpp``);
* ``numba_call`` the jitted one-step function called once per step from Python;
* ``reference``  the NumPy reference ``armctl.reference`` step (the specification in code);

and, per controller at N = 7, the whole 20 s closed loop inside ``armctl_core.simulate``
(per control period), and the same closed loop three ways in interleaved rounds: written in
Numba (``_closed_loop``: the plant, the disturbance and exosystem, RK4 with the same substeps,
logging q and tau), through ``armctl.simulate`` and through ``armctl_core.simulate``.
Every timing is a median over repeats; ratios are to ``cpp`` measured in the same run.
The inputs are ``armctl_core.bench_inputs`` (armctl/bench_inputs.hpp): the
reference trajectory plus small deterministic perturbations, cycled through a ring of
``armctl_core.BENCH_RING`` samples.

Before timing, the Numba kernels are checked against the NumPy reference (torques over a run
of steps agree to 1e-10 relative), so the Numba figure is of the same computation.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time

import armctl_core as core
import numpy as np
from armctl import reference as ref

try:
    import numba
    from numba import njit
except ImportError:  # pragma: no cover - numba is the `bench` extra
    numba = None

NODES = (7, 16, 32, 64, 128)
DT = 1e-3


# ---------------------------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------------------------


def load_inputs(n: int) -> dict:
    """The benchmark inputs as float64 arrays, plus per-step Python objects for call paths."""
    d = core.bench_inputs(n, DT)
    d["n"] = n
    d["t_list"] = [float(x) for x in d["t"]]
    d["q_rows"] = [np.ascontiguousarray(r) for r in d["q"]]
    d["qd_rows"] = [np.ascontiguousarray(r) for r in d["qd"]]
    d["core_refs"] = [
        core.ReferenceSample(d["xd"][k], d["xd_dot"][k], d["xd_ddot"][k]) for k in range(n)
    ]
    d["ref_refs"] = [
        ref.ReferenceSample(d["xd"][k].copy(), d["xd_dot"][k].copy(), d["xd_ddot"][k].copy())
        for k in range(n)
    ]
    return d


# ---------------------------------------------------------------------------------------------
# Numba kernels: the reference step written as scalar code (DESIGN.md equations)
# ---------------------------------------------------------------------------------------------


def _nominal_vector(arm) -> np.ndarray:
    return np.array([arm.m1, arm.m2, arm.l1, arm.lc1, arm.lc2, arm.I1, arm.I2, arm.g])


if numba is not None:

    @njit(cache=False, fastmath=False)
    def _bs_step(q0, q1, qd0, qd1, x0, x1, xd0, xd1, xdd0, xdd1, gains, arm, centres, nib, W,
                 theta, dt, tau):
        r1, r2, kappa, sigma1, sigma2 = gains[0], gains[1], gains[2], gains[3], gains[4]
        m2, l1, lc2 = arm[1], arm[2], arm[4]
        m1, lc1, g = arm[0], arm[3], arm[7]
        k1 = (1.0 + 2.0 * r1) / 2.0
        k2 = (1.0 + 2.0 * r2) / 2.0
        z10 = q0 - x0
        z11 = q1 - x1
        a0 = xd0 - k1 * z10  # (7)
        a1 = xd1 - k1 * z11
        ad0 = xdd0 - k1 * (qd0 - xd0)
        ad1 = xdd1 - k1 * (qd1 - xd1)
        z20 = qd0 - a0
        z21 = qd1 - a1
        n = centres.shape[1]
        nn0 = 0.0
        nn1 = 0.0
        S = np.empty(n)
        for j in range(n):
            d2 = ((q0 - centres[0, j]) ** 2 + (q1 - centres[1, j]) ** 2
                  + (qd0 - centres[2, j]) ** 2 + (qd1 - centres[3, j]) ** 2
                  + (a0 - centres[4, j]) ** 2 + (a1 - centres[5, j]) ** 2
                  + (ad0 - centres[6, j]) ** 2 + (ad1 - centres[7, j]) ** 2)
            s = math.exp(d2 * nib[j])
            S[j] = s
            nn0 += W[j, 0] * s
            nn1 += W[j, 1] * s
        s2 = math.sin(q1)
        c1 = math.cos(q0)
        c12 = math.cos(q0 + q1)
        h = m2 * l1 * lc2 * s2
        # C_bar alpha, G_bar (sec. 2.1, G1 corrected)
        ca0 = -h * qd1 * a0 - h * (qd0 + qd1) * a1
        ca1 = h * qd0 * a0
        g2 = m2 * lc2 * g * c12
        g1 = (m1 * lc1 + m2 * l1) * g * c1 + g2
        rob = 2.0 * kappa * (theta[0] + 0.5)
        tau[0] = -k2 * z20 + ca0 + g1 - nn0 - rob * z20  # (9)
        tau[1] = -k2 * z21 + ca1 + g2 - nn1 - rob * z21
        for j in range(n):  # (9), S z2^T (erratum), forward Euler
            W[j, 0] = W[j, 0] + dt * (S[j] * z20 - sigma1 * W[j, 0])
            W[j, 1] = W[j, 1] + dt * (S[j] * z21 - sigma1 * W[j, 1])
        theta[0] = theta[0] + dt * (2.0 * kappa * (z20 * z20 + z21 * z21) - sigma2 * theta[0])

    @njit(cache=False, fastmath=False)
    def _fv_step(t, q0, q1, qd0, qd1, x0, x1, xd0, xd1, xdd0, xdd1, gains, arm, centres, nib,
                 est, dt, tau):
        r1, beta, o0, o_rate = gains[0], gains[1], gains[2], gains[3]
        m1, m2, l1, lc1, lc2, I1, I2, g = (arm[0], arm[1], arm[2], arm[3], arm[4], arm[5],
                                           arm[6], arm[7])
        e0 = q0 - x0
        e1 = q1 - x1
        ed0 = qd0 - xd0
        ed1 = qd1 - xd1
        s0 = beta * e0 + ed0
        s1 = beta * e1 + ed1
        L0 = beta * ed0 - xdd0
        L1 = beta * ed1 - xdd1
        n = centres.shape[1]
        ss = 0.0
        for j in range(n):
            d2 = ((q0 - centres[0, j]) ** 2 + (q1 - centres[1, j]) ** 2
                  + (qd0 - centres[2, j]) ** 2 + (qd1 - centres[3, j]) ** 2)
            s = math.exp(d2 * nib[j])
            ss += s * s
        phi = math.sqrt(ss) + 1.0
        o = o0 * math.exp(-o_rate * t)
        ns2 = s0 * s0 + s1 * s1
        ns = math.sqrt(ns2)
        c2 = math.cos(q1)
        s2 = math.sin(q1)
        c1 = math.cos(q0)
        c12 = math.cos(q0 + q1)
        a = m2 * l1 * lc2
        m22 = m2 * lc2 * lc2 + I2
        m12 = m22 + a * c2
        m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + I1 + I2 + 2.0 * a * c2
        h = a * s2
        v0 = qd0 - s0
        v1 = qd1 - s1
        cv0 = -h * qd1 * v0 - h * (qd0 + qd1) * v1
        cv1 = h * qd0 * v0
        g2 = m2 * lc2 * g * c12
        g1 = (m1 * lc1 + m2 * l1) * g * c1 + g2
        th = est[1]
        ap = est[0] * phi
        k_th = 2.0 * th * th / math.sqrt(ns2 * th * th + o * o)
        k_a = ap * ap / math.sqrt(ns2 * ap * ap + o * o)
        tau[0] = -r1 * s0 + cv0 + g1 - (m11 * L0 + m12 * L1) - k_th * s0 - k_a * s0  # (19)
        tau[1] = -r1 * s1 + cv1 + g2 - (m12 * L0 + m22 * L1) - k_th * s1 - k_a * s1
        est[1] = est[1] + dt * 2.0 * ns  # the consistent adaptive laws (docs/DESIGN.md)
        est[0] = est[0] + dt * ns * phi

    @njit(cache=False)
    def _step_loop(kind, n_steps, t, q, qd, xd, xdd, xddd, gains, arm, centres, nib, W, theta,
                   est, dt, tau):
        # kind 0: backstepping (W, theta), 1: FV (est); the branch is loop-invariant (unswitched)
        K = q.shape[0]
        j = 0
        acc = 0.0
        for _ in range(n_steps):
            if kind == 0:
                _bs_step(q[j, 0], q[j, 1], qd[j, 0], qd[j, 1], xd[j, 0], xd[j, 1], xdd[j, 0],
                         xdd[j, 1], xddd[j, 0], xddd[j, 1], gains, arm, centres, nib, W, theta,
                         dt, tau)
            else:
                _fv_step(t[j], q[j, 0], q[j, 1], qd[j, 0], qd[j, 1], xd[j, 0], xd[j, 1],
                         xdd[j, 0], xdd[j, 1], xddd[j, 0], xddd[j, 1], gains, arm, centres, nib,
                         est, dt, tau)
            acc += tau[0]
            j += 1
            if j == K:
                j = 0
        return acc

    @njit(cache=False)
    def _step_call(kind, t, q, qd, xd, xdd, xddd, gains, arm, centres, nib, W, theta, est, dt):
        tau = np.empty(2)
        if kind == 0:
            _bs_step(q[0], q[1], qd[0], qd[1], xd[0], xd[1], xdd[0], xdd[1], xddd[0], xddd[1],
                     gains, arm, centres, nib, W, theta, dt, tau)
        else:
            _fv_step(t, q[0], q[1], qd[0], qd[1], xd[0], xd[1], xdd[0], xdd[1], xddd[0],
                     xddd[1], gains, arm, centres, nib, est, dt, tau)
        return tau

    # -----------------------------------------------------------------------------------------
    # The whole closed loop in Numba: the plant (closed-form 2-link model, F omega + f_d(t), the
    # exosystem omega' = Mexo omega), classical RK4 with `substeps` steps per period and tau held,
    # the reference x_d, and either law above; logs q and tau at every sample k = 0..n, as
    # simulator.hpp does (sec. 4). `plant` = [m1, m2, l1, lc1, lc2, I1, I2, g] of the true arm.
    # -----------------------------------------------------------------------------------------

    @njit(cache=False, fastmath=False)
    def _plant_rate(plant, F, Mx, fd0, fd1, q0, q1, v0, v1, w0, w1, tau, out):
        m1, m2, l1, lc1, lc2, I1, I2, g = (plant[0], plant[1], plant[2], plant[3], plant[4],
                                           plant[5], plant[6], plant[7])
        c1 = math.cos(q0)
        c12 = math.cos(q0 + q1)
        s2 = math.sin(q1)
        c2 = math.cos(q1)
        a = m2 * l1 * lc2
        m22 = m2 * lc2 * lc2 + I2
        m12 = m22 + a * c2
        m11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2) + I1 + I2 + 2.0 * a * c2
        h = a * s2
        g2 = m2 * lc2 * g * c12
        g1 = (m1 * lc1 + m2 * l1) * g * c1 + g2
        f0 = F[0, 0] * w0 + F[0, 1] * w1 + fd0  # (2): f = F omega + f_d
        f1 = F[1, 0] * w0 + F[1, 1] * w1 + fd1
        # (1): M q'' = tau - f - C q' - G, solved in closed form (2x2)
        b0 = tau[0] - f0 - (-h * v1 * v0 - h * (v0 + v1) * v1) - g1
        b1 = tau[1] - f1 - h * v0 * v0 - g2
        det = m11 * m22 - m12 * m12
        out[0] = v0
        out[1] = v1
        out[2] = (m22 * b0 - m12 * b1) / det
        out[3] = (m11 * b1 - m12 * b0) / det
        out[4] = Mx[0, 0] * w0 + Mx[0, 1] * w1
        out[5] = Mx[1, 0] * w0 + Mx[1, 1] * w1

    @njit(cache=False, fastmath=False)
    def _closed_loop(kind, n, dt, substeps, x0, plant, F, Mx, omega0, fd_amp, fd_freq, ref_p,
                     gains, arm, centres, nib, W, theta, est, q_log, tau_log):
        x = np.empty(6)  # q, qd, omega
        x[0], x[1], x[2], x[3], x[4], x[5] = x0[0], x0[1], x0[2], x0[3], omega0[0], omega0[1]
        k1 = np.empty(6)
        k2 = np.empty(6)
        k3 = np.empty(6)
        k4 = np.empty(6)
        y = np.empty(6)
        tau = np.empty(2)
        r = np.empty(6)
        h = dt / substeps
        for k in range(n + 1):
            t = k * dt
            # x_d = A sin(w t + phase) + offset and its closed-form derivatives (sec. 4)
            for i in range(2):
                arg = ref_p[1, i] * t + ref_p[2, i]
                sn, cs = math.sin(arg), math.cos(arg)
                r[i] = ref_p[0, i] * sn + ref_p[3, i]
                r[2 + i] = ref_p[0, i] * ref_p[1, i] * cs
                r[4 + i] = -ref_p[0, i] * ref_p[1, i] * ref_p[1, i] * sn
            if kind == 0:
                _bs_step(x[0], x[1], x[2], x[3], r[0], r[1], r[2], r[3], r[4], r[5], gains, arm,
                         centres, nib, W, theta, dt, tau)
            else:
                _fv_step(t, x[0], x[1], x[2], x[3], r[0], r[1], r[2], r[3], r[4], r[5], gains,
                         arm, centres, nib, est, dt, tau)
            q_log[k, 0] = x[0]
            q_log[k, 1] = x[1]
            tau_log[k, 0] = tau[0]
            tau_log[k, 1] = tau[1]
            if k == n:
                break
            for i in range(substeps):  # classical RK4, tau held (zero-order hold)
                ts = t + i * h
                a0, am, a1 = fd_freq * ts, fd_freq * (ts + 0.5 * h), fd_freq * (ts + h)
                _plant_rate(plant, F, Mx, fd_amp[0] * math.sin(a0), fd_amp[1] * math.cos(a0),
                            x[0], x[1], x[2], x[3], x[4], x[5], tau, k1)
                for j in range(6):
                    y[j] = x[j] + 0.5 * h * k1[j]
                _plant_rate(plant, F, Mx, fd_amp[0] * math.sin(am), fd_amp[1] * math.cos(am),
                            y[0], y[1], y[2], y[3], y[4], y[5], tau, k2)
                for j in range(6):
                    y[j] = x[j] + 0.5 * h * k2[j]
                _plant_rate(plant, F, Mx, fd_amp[0] * math.sin(am), fd_amp[1] * math.cos(am),
                            y[0], y[1], y[2], y[3], y[4], y[5], tau, k3)
                for j in range(6):
                    y[j] = x[j] + h * k3[j]
                _plant_rate(plant, F, Mx, fd_amp[0] * math.sin(a1), fd_amp[1] * math.cos(a1),
                            y[0], y[1], y[2], y[3], y[4], y[5], tau, k4)
                w = h / 6.0
                for j in range(6):
                    x[j] = x[j] + w * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        return n + 1


class NumbaCase:
    """The Numba kernel's constant arguments and fresh state for one (controller, N)."""

    def __init__(self, kind: str, n: int):
        self.kind = kind
        net = ref.RbfNetwork.default(8 if kind == "backstepping" else 4, n)
        self.centres = np.ascontiguousarray(net.centres)
        self.nib = -1.0 / (2.0 * net.widths**2)
        if kind == "backstepping":
            p = ref.BacksteppingParams(network=net)
            self.gains = np.array([p.r1, p.r2, p.kappa, p.sigma1, p.sigma2])
        else:
            p = ref.FVParams(network=net)
            self.gains = np.array([p.r1, p.beta, p.o0, p.o_rate])
        self.params = p
        self.arm = _nominal_vector(p.nominal)
        self.n = n
        self.reset()

    def reset(self):
        self.W = np.zeros((self.n, 2))
        self.theta = np.zeros(1)
        self.est = np.array([0.5, 0.5])  # a_hat, theta_hat (sec. 4.2)
        self.tau = np.empty(2)

    def loop(self, inp: dict, n_steps: int) -> float:
        return _step_loop(0 if self.kind == "backstepping" else 1, n_steps, inp["t"], inp["q"],
                          inp["qd"], inp["xd"], inp["xd_dot"], inp["xd_ddot"], self.gains,
                          self.arm, self.centres, self.nib, self.W, self.theta, self.est, DT,
                          self.tau)

    def call(self, inp: dict, k: int) -> np.ndarray:
        return _step_call(0 if self.kind == "backstepping" else 1, inp["t_list"][k],
                          inp["q_rows"][k], inp["qd_rows"][k], inp["xd"][k], inp["xd_dot"][k],
                          inp["xd_ddot"][k], self.gains, self.arm, self.centres, self.nib,
                          self.W, self.theta, self.est, DT)


class NumbaClosedLoop:
    """The paper's closed loop (sec. 4) for one law at N = 7, written in Numba (``_closed_loop``).

    Same plant, disturbance, exosystem, reference, RK4 substeps and paper gains as
    ``armctl.simulate(kind)``; logs q and tau only. ``run(duration)`` returns (q, tau), each of
    shape (n + 1, 2), on fresh adaptive states.
    """

    def __init__(self, kind: str, n: int = 7, dt: float = DT, substeps: int = 4):
        self.case = NumbaCase(kind, n)
        self.kind, self.dt, self.substeps = kind, dt, substeps
        arm, dist, rf = ref.ArmParams(), ref.DisturbanceParams(), ref.SinusoidReference()
        self.plant = _nominal_vector(arm)  # the true arm (the laws use case.arm, 0.6 of it)
        self.F = np.ascontiguousarray(dist.F, dtype=float)
        self.Mx = np.ascontiguousarray(dist.Mexo, dtype=float)
        self.omega0 = np.array(dist.omega0, dtype=float)
        self.fd_amp = np.array(dist.fd_amplitude, dtype=float)
        self.fd_freq = float(dist.fd_frequency)
        self.ref_p = np.array([rf.amplitude, rf.frequency, rf.phase, rf.offset], dtype=float)
        self.x0 = np.array([0.3, 0.7, 0.0, 0.0])  # q(0), qd(0) (sec. 4.1)

    def run(self, duration: float = 20.0):
        n = int(round(duration / self.dt))
        q, tau = np.empty((n + 1, 2)), np.empty((n + 1, 2))
        c = self.case
        c.reset()
        _closed_loop(0 if self.kind == "backstepping" else 1, n, self.dt, self.substeps, self.x0,
                     self.plant, self.F, self.Mx, self.omega0, self.fd_amp, self.fd_freq,
                     self.ref_p, c.gains, c.arm, c.centres, c.nib, c.W, c.theta, c.est, q, tau)
        return q, tau


def agreement_horizon(q_a: np.ndarray, q_b: np.ndarray, tol: float) -> float:
    """The time (s) up to which two sampled trajectories agree to `tol` rad at every sample."""
    bad = np.flatnonzero(np.max(np.abs(q_a - q_b), axis=1) > tol)
    return (len(q_a) - 1 if bad.size == 0 else int(bad[0]) - 1) * DT


def closed_loop_comparison(kind: str, duration: float, rounds: int) -> dict:
    """The same closed loop four ways, timed in interleaved rounds (medians over the rounds):
    the Numba loop above, ``armctl.simulate`` (the front end), ``armctl_core.simulate`` (every
    signal) and ``armctl_core.simulate(record=["q", "tau"])`` (the signals the Numba loop logs);
    plus the largest |q| and |tau| differences of the Numba loop to ``armctl.simulate``."""
    import armctl

    loop = NumbaClosedLoop(kind)
    loop.run(0.01)  # compilation
    q_nb, tau_nb = loop.run(duration)
    res = armctl.simulate(kind, duration=duration)
    settings = core.SimSettings(duration=duration)
    samples: dict = {"numba_ms": [], "simulate_ms": [], "core_ms": [], "core_q_tau_ms": []}
    for _ in range(rounds):
        t0 = time.perf_counter_ns()
        loop.run(duration)
        samples["numba_ms"].append((time.perf_counter_ns() - t0) * 1e-6)
        t0 = time.perf_counter_ns()
        armctl.simulate(kind, duration=duration)
        samples["simulate_ms"].append((time.perf_counter_ns() - t0) * 1e-6)
        c = core_controller(kind, 7)
        t0 = time.perf_counter_ns()
        core.simulate(c, settings=settings)
        samples["core_ms"].append((time.perf_counter_ns() - t0) * 1e-6)
        c = core_controller(kind, 7)
        t0 = time.perf_counter_ns()
        core.simulate(c, settings=settings, record=["q", "tau"])
        samples["core_q_tau_ms"].append((time.perf_counter_ns() - t0) * 1e-6)
    periods = int(round(duration / DT))
    row = {"controller": kind, "nodes": 7, "duration_s": duration, "periods": periods,
           "substeps": 4, "rounds": rounds, "samples_ms": samples,
           "max_abs_diff_q_rad": float(np.max(np.abs(q_nb - res.q))),
           "max_abs_diff_tau": float(np.max(np.abs(tau_nb - res.tau))),
           "max_abs_q_rad": float(np.max(np.abs(res.q))),
           "agree_1e12_until_s": agreement_horizon(q_nb, res.q, 1e-12)}
    for key, v in samples.items():
        med = statistics.median(v)
        row[key] = med
        row[key.replace("_ms", "_per_period_ns")] = med * 1e6 / periods
    row["ratio_numba_to_simulate"] = row["numba_ms"] / row["simulate_ms"]
    row["ratio_numba_to_core"] = row["numba_ms"] / row["core_ms"]
    row["ratio_numba_to_core_q_tau"] = row["numba_ms"] / row["core_q_tau_ms"]
    return row


def reference_controller(kind: str, n: int):
    net = ref.RbfNetwork.default(8 if kind == "backstepping" else 4, n)
    if kind == "backstepping":
        return ref.BacksteppingController(ref.BacksteppingParams(network=net))
    return ref.FVController(ref.FVParams(network=net))


def core_controller(kind: str, n: int):
    cls = core.BacksteppingController_[n] if kind == "backstepping" else core.FVController_[n]
    return cls()


def check_numba(inp: dict, kind: str, n: int, steps: int) -> float:
    """Max relative difference of the Numba torques to the NumPy reference over `steps` steps."""
    case = NumbaCase(kind, n)
    rc = reference_controller(kind, n)
    worst = 0.0
    for k in range(steps):
        a = case.call(inp, k)
        b = rc.step(inp["t_list"][k], inp["q_rows"][k], inp["qd_rows"][k], inp["ref_refs"][k], DT)
        worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b))))))
    return worst


# ---------------------------------------------------------------------------------------------
# The run
# ---------------------------------------------------------------------------------------------


def run(quick: bool) -> dict:
    K = core.BENCH_RING
    inp = load_inputs(K)
    nodes = (7, 64) if quick else NODES
    rounds = 3 if quick else 15
    cpp_steps = 20000 if quick else 50000  # per round
    call_steps = 2000 if quick else K
    numba_steps = 20000 if quick else 50000
    ref_steps = 50 if quick else 200

    out: dict = {
        "tool": "bench_python",
        "quick": quick,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": getattr(numba, "__version__", None),
        "armctl_core": getattr(core, "__version__", None),
        "armctl_core_file": os.path.abspath(core.__file__),
        "dt": DT,
        "ring": K,
        "steps": [],
        "loops": [],
        "numba_check": [],
        "closed_loops": [],
    }
    for kind in ("backstepping", "fv"):
        for n in nodes:
            row: dict = {"controller": kind, "nodes": n}
            cc = core_controller(kind, n)

            # armctl_core, one call per step from Python
            def core_calls(m, c=cc):
                step = c.step
                ts, qs, qds, rs = inp["t_list"], inp["q_rows"], inp["qd_rows"], inp["core_refs"]
                for i in range(m):
                    k = i % K
                    step(ts[k], qs[k], qds[k], rs[k], DT)

            # The Python loop's own cost (range, modulo, indexing), measured and subtracted.
            def empty_calls(m):
                ts, qs, qds, rs = inp["t_list"], inp["q_rows"], inp["qd_rows"], inp["core_refs"]
                for i in range(m):
                    k = i % K
                    (ts[k], qs[k], qds[k], rs[k], DT)

            rctl = reference_controller(kind, n)

            def ref_calls(m, rc=rctl):
                ts, qs, qds, rs = inp["t_list"], inp["q_rows"], inp["qd_rows"], inp["ref_refs"]
                for i in range(m):
                    k = i % K
                    rc.step(ts[k], qs[k], qds[k], rs[k], DT)

            # Interleaved rounds: every implementation is timed once per round, so all of them
            # see the same load of the shared machine; each figure is the median over rounds.
            impls = {
                "cpp_ns": lambda m: None,  # placeholder, timed by armctl_core.time_step below
                "core_call_ns": core_calls,
                "python_loop_ns": empty_calls,
                "reference_ns": ref_calls,
            }
            steps_of = {"core_call_ns": call_steps, "python_loop_ns": call_steps,
                        "reference_ns": ref_steps}
            if numba is not None:
                case, case2 = NumbaCase(kind, n), NumbaCase(kind, n)

                def numba_calls(m, c=case2):
                    for i in range(m):
                        c.call(inp, i % K)

                impls["numba_ns"] = lambda m, c=case: c.loop(inp, m)
                impls["numba_call_ns"] = numba_calls
                steps_of["numba_ns"] = numba_steps
                steps_of["numba_call_ns"] = call_steps
            samples: dict = {key: [] for key in impls}
            for key, fn in impls.items():  # warm-up (and Numba's compilation)
                if key != "cpp_ns":
                    fn(min(steps_of[key], 200))
            for _ in range(rounds):
                r = core.time_step(cc, n_steps=cpp_steps, repeats=1, dt=DT)
                samples["cpp_ns"].append(r["median_ns"])
                for key, fn in impls.items():
                    if key == "cpp_ns":
                        continue
                    m = steps_of[key]
                    fn(max(1, m // 5))  # re-warm caches and predictors after the other impls
                    t0 = time.perf_counter_ns()
                    fn(m)
                    samples[key].append((time.perf_counter_ns() - t0) / m)
            for key, v in samples.items():
                row[key] = statistics.median(v)
            row["cpp_samples_ns"] = samples["cpp_ns"]
            row["rounds"] = rounds
            row["call_overhead_ns"] = row["core_call_ns"] - row["python_loop_ns"] - row["cpp_ns"]
            cpp = row["cpp_ns"]
            row["ratio_reference_to_cpp"] = row["reference_ns"] / cpp
            if "numba_ns" in row:
                row["ratio_numba_to_cpp"] = row["numba_ns"] / cpp
                row["ratio_numba_call_to_cpp"] = row["numba_call_ns"] / cpp
            row["ratio_core_call_to_cpp"] = row["core_call_ns"] / cpp
            out["steps"].append(row)
            print(f"{kind:12s} N={n:3d}  cpp {cpp:8.1f} ns  core_call {row['core_call_ns']:8.1f}"
                  f"  numba {row.get('numba_ns', float('nan')):8.1f}"
                  f"  reference {row['reference_ns']:10.1f}", file=sys.stderr)

        if numba is not None:
            out["numba_check"].append(
                {"controller": kind, "nodes": 7,
                 "max_rel_diff": check_numba(inp, kind, 7, 50 if quick else 500)})

        # Whole closed loop inside armctl_core (N = 7), per control period.
        duration = 2.0 if quick else 20.0
        settings = core.SimSettings(duration=duration)
        periods = int(round(duration / DT))
        reps = 2 if quick else 7
        samples = []
        core.simulate(core_controller(kind, 7), settings=settings)  # warm-up
        status = None
        for _ in range(reps):
            c = core_controller(kind, 7)
            t0 = time.perf_counter_ns()
            res = core.simulate(c, settings=settings)
            samples.append(time.perf_counter_ns() - t0)
            status = res["status"]
        med = statistics.median(samples)
        out["loops"].append({
            "controller": kind, "nodes": 7, "duration_s": duration, "periods": periods,
            "substeps": 4, "median_ms": med * 1e-6, "per_period_ns": med / periods,
            "samples_ms": [s * 1e-6 for s in samples], "status": status,
        })
        if numba is not None:
            row = closed_loop_comparison(kind, 2.0 if quick else 20.0, 3 if quick else 15)
            out["closed_loops"].append(row)
            print(f"{kind:12s} closed loop: numba {row['numba_ms']:.2f} ms, armctl.simulate "
                  f"{row['simulate_ms']:.2f} ms, core.simulate {row['core_ms']:.2f} ms, "
                  f"max |dq| {row['max_abs_diff_q_rad']:.1e}", file=sys.stderr)
    out["loadavg"] = list(os.getloadavg())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few seconds, for CI")
    ap.add_argument("--json", help="write the results here (default: stdout)")
    args = ap.parse_args(argv)
    result = run(args.quick)
    text = json.dumps(result, indent=2)
    if args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
