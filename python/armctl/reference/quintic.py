"""Point-to-point minimum-jerk move (C++ ``quintic_trajectory.hpp``), written from its
boundary conditions rather than from the closed form the core uses.

The minimum-jerk move from ``q0`` at ``t0`` to ``q1`` at ``t1`` (Flash & Hogan 1985) is the
quintic ``p(u) = c0 + c1 u + ... + c5 u^5`` in ``u = t - t0`` with

    p(0) = q0,  p'(0) = 0,  p''(0) = 0,  p(T) = q1,  p'(T) = 0,  p''(T) = 0,   T = t1 - t0:

six linear conditions on the six coefficients, solved here per joint with ``numpy.linalg``.
Before ``t0`` the move holds ``q0``, after ``t1`` it holds ``q1`` (zero velocity and
acceleration).  The closed form ``q0 + (q1 - q0)(10 s^3 - 15 s^4 + 6 s^5)``, ``s = u / T``,
is the solution; the tests check it, this module does not use it.
"""

from __future__ import annotations

import numpy as np

from armctl.reference.trajectory import ReferenceSample


def _text(x: float) -> str:
    """Shortest text of x that reads back as x (the core's wording), NaN/inf spelled so."""
    if np.isnan(x):
        return "NaN"
    if np.isinf(x):
        return "inf" if x > 0 else "-inf"
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text


def _vector(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: expected a 1-D array of joint positions, got shape {arr.shape}")
    return arr.copy()


class QuinticTrajectory:
    """Minimum-jerk move of n joints from ``q0`` (n,) [rad] at ``t0`` [s] to ``q1`` (n,) [rad]
    at ``t1 > t0`` [s].  Invalid values raise ValueError with the core's wording
    (``"q1[4] is NaN"``, ``"t1 = 0.5 is not after t0 = 1"``)."""

    def __init__(self, q0, q1, t0: float, t1: float) -> None:
        q0 = _vector("q0", q0)
        q1 = _vector("q1", q1)
        if q1.shape != q0.shape:
            raise ValueError(f"q1: expected shape {q0.shape} like q0, got {q1.shape}")
        for j in range(q0.size):
            for name, q in (("q0", q0), ("q1", q1)):
                if not np.isfinite(q[j]):
                    raise ValueError(f"{name}[{j}] is {_text(q[j])}")
        t0, t1 = float(t0), float(t1)
        for name, t in (("t0", t0), ("t1", t1)):
            if not np.isfinite(t):
                raise ValueError(f"{name} is {_text(t)}")
        if not t1 > t0:
            raise ValueError(f"t1 = {_text(t1)} is not after t0 = {_text(t0)}")
        self.q0, self.q1, self.t0, self.t1 = q0, q1, t0, t1
        self.dof = q0.size
        T = t1 - t0
        # Rows: p(0), p'(0), p''(0), p(T), p'(T), p''(T) of the monomials u^0..u^5.
        A = np.array([
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, T, T**2, T**3, T**4, T**5],
            [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
            [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
        ], dtype=float)
        rhs = np.zeros((6, self.dof))
        rhs[0], rhs[3] = q0, q1
        self.coefficients = np.linalg.solve(A, rhs)  # (6, n): c_i per joint

    def sample(self, t: float) -> ReferenceSample:
        """(xd, xd_dot, xd_ddot), each (n,), at time t [s]; NaN for a NaN time."""
        t = float(t)
        zero = np.zeros(self.dof)
        if np.isnan(t):
            nan = np.full(self.dof, np.nan)
            return ReferenceSample(nan, nan.copy(), nan.copy())
        if t <= self.t0:
            return ReferenceSample(self.q0.copy(), zero, zero.copy())
        if t >= self.t1:
            return ReferenceSample(self.q1.copy(), zero, zero.copy())
        u = t - self.t0
        c = self.coefficients
        powers = u ** np.arange(6)
        p = powers @ c
        dp = (np.arange(1, 6) * powers[:5]) @ c[1:]
        ddp = (np.arange(2, 6) * np.arange(1, 5) * powers[:4]) @ c[2:]
        return ReferenceSample(p, dp, ddp)
