"""The Numba kernels of bench/bench_python.py: the two laws' steps (as a user would write them
in Numba, with the paper's equation numbers), their loops over the benchmark inputs, and the
paper's whole closed loop (both laws, the closed-form 2-link plant, the disturbance, RK4 with
tau held). Imported only when numba is installed (the `bench` extra)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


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
# The whole closed loop in Numba: the plant (closed-form 2-link model, f = F omega + f_d(t)),
# the same integrator as simulator.hpp (classical RK4 with `substeps` steps per period and tau
# held; the linear exosystem omega' = Mexo omega advanced exactly by Eh = e^{Mexo h/2} and
# Ef = e^{Mexo h}, so f is known at the three stage times), the reference x_d and either law
# above; logs q and tau at every sample k = 0..n (sec. 4). `plant` = [m1, m2, l1, lc1, lc2,
# I1, I2, g] of the true arm.
# -----------------------------------------------------------------------------------------

@njit(cache=False, fastmath=False)
def _accel(plant, f0, f1, q0, q1, v0, v1, tau, out):
    """(1): M q'' = tau - f - C q' - G at one stage, solved in closed form (2x2)."""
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
    b0 = tau[0] - f0 - (-h * v1 * v0 - h * (v0 + v1) * v1) - g1
    b1 = tau[1] - f1 - h * v0 * v0 - g2
    det = m11 * m22 - m12 * m12
    out[0] = (m22 * b0 - m12 * b1) / det
    out[1] = (m11 * b1 - m12 * b0) / det


@njit(cache=False, fastmath=False)
def _closed_loop(kind, n, dt, substeps, x0, plant, F, Eh, Ef, omega0, fd_amp, fd_freq, ref_p,
                 gains, arm, centres, nib, W, theta, est, q_log, tau_log):
    q0, q1, v0, v1 = x0[0], x0[1], x0[2], x0[3]
    w0, w1 = omega0[0], omega0[1]
    a1 = np.empty(2)
    a2 = np.empty(2)
    a3 = np.empty(2)
    a4 = np.empty(2)
    tau = np.empty(2)
    r = np.empty(6)
    h = dt / substeps
    hh = 0.5 * h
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
            _bs_step(q0, q1, v0, v1, r[0], r[1], r[2], r[3], r[4], r[5], gains, arm,
                     centres, nib, W, theta, dt, tau)
        else:
            _fv_step(t, q0, q1, v0, v1, r[0], r[1], r[2], r[3], r[4], r[5], gains,
                     arm, centres, nib, est, dt, tau)
        q_log[k, 0] = q0
        q_log[k, 1] = q1
        tau_log[k, 0] = tau[0]
        tau_log[k, 1] = tau[1]
        if k == n:
            break
        for i in range(substeps):  # classical RK4, tau held (zero-order hold)
            ts = t + i * h
            a0, am, ae = fd_freq * ts, fd_freq * (ts + hh), fd_freq * (ts + h)
            wm0, wm1 = Eh[0, 0] * w0 + Eh[0, 1] * w1, Eh[1, 0] * w0 + Eh[1, 1] * w1
            we0, we1 = Ef[0, 0] * w0 + Ef[0, 1] * w1, Ef[1, 0] * w0 + Ef[1, 1] * w1
            # (2): f = F omega + f_d at t, t + h/2 and t + h
            fs0 = F[0, 0] * w0 + F[0, 1] * w1 + fd_amp[0] * math.sin(a0)
            fs1 = F[1, 0] * w0 + F[1, 1] * w1 + fd_amp[1] * math.cos(a0)
            fm0 = F[0, 0] * wm0 + F[0, 1] * wm1 + fd_amp[0] * math.sin(am)
            fm1 = F[1, 0] * wm0 + F[1, 1] * wm1 + fd_amp[1] * math.cos(am)
            fe0 = F[0, 0] * we0 + F[0, 1] * we1 + fd_amp[0] * math.sin(ae)
            fe1 = F[1, 0] * we0 + F[1, 1] * we1 + fd_amp[1] * math.cos(ae)
            _accel(plant, fs0, fs1, q0, q1, v0, v1, tau, a1)
            u0, u1 = v0 + hh * a1[0], v1 + hh * a1[1]
            _accel(plant, fm0, fm1, q0 + hh * v0, q1 + hh * v1, u0, u1, tau, a2)
            y0, y1 = v0 + hh * a2[0], v1 + hh * a2[1]
            _accel(plant, fm0, fm1, q0 + hh * u0, q1 + hh * u1, y0, y1, tau, a3)
            z0, z1 = v0 + h * a3[0], v1 + h * a3[1]
            _accel(plant, fe0, fe1, q0 + h * y0, q1 + h * y1, z0, z1, tau, a4)
            w = h / 6.0
            q0 = q0 + w * (v0 + 2.0 * u0 + 2.0 * y0 + z0)
            q1 = q1 + w * (v1 + 2.0 * u1 + 2.0 * y1 + z1)
            v0 = v0 + w * (a1[0] + 2.0 * a2[0] + 2.0 * a3[0] + a4[0])
            v1 = v1 + w * (a1[1] + 2.0 * a2[1] + 2.0 * a3[1] + a4[1])
            w0, w1 = we0, we1
    return n + 1
