"""Cubic spline through timed waypoints (C++ ``spline_trajectory.hpp``), written in the slope
(Hermite) form rather than the core's second-derivative form.

On ``[t_k, t_{k+1}]``, ``h_k = t_{k+1} - t_k``, ``u = (t - t_k) / h_k``, the spline is the cubic
Hermite interpolant of the positions ``y_k, y_{k+1}`` and the knot slopes ``m_k, m_{k+1}``:

    S(t) = h00(u) y_k + h10(u) h_k m_k + h01(u) y_{k+1} + h11(u) h_k m_{k+1},
    h00 = 2u^3 - 3u^2 + 1,  h10 = u^3 - 2u^2 + u,  h01 = -2u^3 + 3u^2,  h11 = u^3 - u^2.

Continuity of S'' at the interior knots k = 1..K-1 gives, with ``d_k = (y_{k+1} - y_k) / h_k``,

    h_k m_{k-1} + 2 (h_{k-1} + h_k) m_k + h_{k-1} m_{k+1} = 3 (h_k d_{k-1} + h_{k-1} d_k),

closed by ``m_0 = m_K = 0`` (clamped, the default) or ``S''(t_0) = S''(t_K) = 0`` (natural):
``2 m_0 + m_1 = 3 d_0`` and ``m_{K-1} + 2 m_K = 3 d_{K-1}``.  The (K+1) x (K+1) system is
solved densely with ``numpy.linalg.solve`` (one right-hand side per joint).  Outside
``[t_0, t_K]`` the spline holds the end positions with zero velocity and acceleration.
Invalid waypoints raise ValueError with the core's wording
(``"waypoint 3: time 0.2 is not after waypoint 2's time 0.4"``, ``"waypoint 1: q[4] is NaN"``).
"""

from __future__ import annotations

import numpy as np

from armctl.reference.quintic import _text
from armctl.reference.trajectory import ReferenceSample

BOUNDARIES = ("clamped", "natural")


def waypoint_arrays(times, positions) -> tuple[np.ndarray, np.ndarray]:
    """``times`` (K+1,) and ``positions`` (K+1, n) as float arrays, or ValueError naming the
    argument of the wrong shape (the values are checked by :func:`validate`)."""
    t = np.asarray(times, dtype=float)
    y = np.asarray(positions, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"times: expected a 1-D array (one time per waypoint), got shape "
                         f"{t.shape}")
    if y.ndim != 2 or y.shape[0] != t.shape[0]:
        raise ValueError(f"positions: expected shape ({t.shape[0]}, n) (one row of joint "
                         f"positions per waypoint), got {y.shape}")
    return t, y


def validate(times, positions) -> tuple[np.ndarray, np.ndarray]:
    """The waypoints as float arrays ``times`` (K+1,) and ``positions`` (K+1, n), or
    ValueError naming the first bad waypoint (or the wrong shape)."""
    t, y = waypoint_arrays(times, positions)
    if t.size < 2:
        raise ValueError(f"a spline needs at least 2 waypoints, got {t.size}")
    for k in range(t.size):
        if not np.isfinite(t[k]):
            raise ValueError(f"waypoint {k}: time is {_text(t[k])}")
        if k > 0 and not t[k] > t[k - 1]:
            raise ValueError(f"waypoint {k}: time {_text(t[k])} is not after waypoint {k - 1}'s "
                             f"time {_text(t[k - 1])}")
        for j in range(y.shape[1]):
            if not np.isfinite(y[k, j]):
                raise ValueError(f"waypoint {k}: q[{j}] is {_text(y[k, j])}")
    return t.copy(), y.copy()


class SplineTrajectory:
    """Cubic spline of n joints through ``times`` (K+1,) [s] and ``positions`` (K+1, n) [rad];
    ``boundary`` ``"clamped"`` (zero end velocities) or ``"natural"`` (zero end
    accelerations)."""

    def __init__(self, times, positions, boundary: str = "clamped") -> None:
        if boundary not in BOUNDARIES:
            raise ValueError(f"boundary: expected 'clamped' or 'natural', got {boundary!r}")
        self.times, self.positions = validate(times, positions)
        self.boundary = boundary
        self.dof = self.positions.shape[1]
        self.slopes = self._solve_slopes()

    def _solve_slopes(self) -> np.ndarray:
        t, y = self.times, self.positions
        K = t.size - 1
        h = np.diff(t)
        d = np.diff(y, axis=0) / h[:, None]
        A = np.zeros((K + 1, K + 1))
        b = np.zeros((K + 1, self.dof))
        for k in range(1, K):
            A[k, k - 1] = h[k]
            A[k, k] = 2.0 * (h[k - 1] + h[k])
            A[k, k + 1] = h[k - 1]
            b[k] = 3.0 * (h[k] * d[k - 1] + h[k - 1] * d[k])
        if self.boundary == "clamped":
            A[0, 0] = A[K, K] = 1.0  # m_0 = m_K = 0
        else:
            A[0, 0], A[0, 1], b[0] = 2.0, 1.0, 3.0 * d[0]
            A[K, K - 1], A[K, K], b[K] = 1.0, 2.0, 3.0 * d[K - 1]
        return np.linalg.solve(A, b)

    def sample(self, t: float) -> ReferenceSample:
        """(xd, xd_dot, xd_ddot), each (n,), at time t [s]; NaN for a NaN time."""
        t = float(t)
        n = self.dof
        if np.isnan(t):
            nan = np.full(n, np.nan)
            return ReferenceSample(nan, nan.copy(), nan.copy())
        if t < self.times[0]:
            return ReferenceSample(self.positions[0].copy(), np.zeros(n), np.zeros(n))
        if t > self.times[-1]:
            return ReferenceSample(self.positions[-1].copy(), np.zeros(n), np.zeros(n))
        k = min(int(np.searchsorted(self.times, t, side="right")) - 1, self.times.size - 2)
        h = self.times[k + 1] - self.times[k]
        u = (t - self.times[k]) / h
        y0, y1 = self.positions[k], self.positions[k + 1]
        m0, m1 = self.slopes[k], self.slopes[k + 1]
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, \
            u**3 - u**2
        d00, d10, d01, d11 = 6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1, -6 * u**2 + 6 * u, \
            3 * u**2 - 2 * u
        e00, e10, e01, e11 = 12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2
        xd = h00 * y0 + h10 * h * m0 + h01 * y1 + h11 * h * m1
        xd_dot = (d00 * y0 + d10 * h * m0 + d01 * y1 + d11 * h * m1) / h
        xd_ddot = (e00 * y0 + e10 * h * m0 + e01 * y1 + e11 * h * m1) / h**2
        return ReferenceSample(xd, xd_dot, xd_ddot)
