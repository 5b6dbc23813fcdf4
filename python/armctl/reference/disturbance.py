"""Disturbance of the reference (C++ ``disturbance.hpp``): the multiple disturbance of
sec. 4, ``f = F omega + f_d(t)`` with the exogenous system ``omega_dot = Mexo omega``.

For an n-joint arm the paper's 2-joint pattern is repeated over the joints (joint i uses the
pattern of joint i mod 2): ``f_d,i = A_i sin(w t)`` on even joints and ``A_i cos(w t)`` on odd
ones, and the defaults of F and Mexo are block diagonal with the paper's 2 x 2 blocks (a last
odd joint gets the first block's diagonal entry), omega(0) = 1, A_i = 0.1 N m
(:meth:`DisturbanceParams.for_joints`).  omega, F and Mexo have n rows, the same n for every
field (2 by default).  For n = 2 this is exactly the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.dynamics import joint_vector

#: The paper's 2 x 2 blocks (sec. 4).
PAPER_F = ((10.0, 20.0), (5.0, 6.0))
PAPER_MEXO = ((-0.5, 0.0), (0.0, -0.1))


_FIELDS = ("F", "Mexo", "omega0", "fd_amplitude")
#: (n, n) and (n,), n the length most of the fields have (fields.joints)
_square, _vector = fl.joints(_FIELDS, square=True), fl.joints(_FIELDS)


def repeat_blocks(block, n: int) -> np.ndarray:
    """The 2 x 2 ``block`` repeated block-diagonally over n joints (joint i: row i mod 2 of
    the block; a last odd joint gets ``block[0][0]``), shape (n, n)."""
    b = np.asarray(block, dtype=float)
    m = np.zeros((n, n))
    for i in range(n):
        for j in range((i // 2) * 2, min(n, (i // 2) * 2 + 2)):
            m[i, j] = b[i % 2, j % 2]
    return m


# eq=False: the fields are arrays, so the generated __eq__/__hash__ would not work.
@dataclass(frozen=True, eq=False)
class DisturbanceParams:
    """Multiple disturbance of sec. 4 (every field finite; arrays stored as read-only float
    copies).  ``omega0``: the paper is silent; [1, 1] (DESIGN.md defaults).  F and Mexo have
    shape (n, n), omega0 and fd_amplitude (n,)."""

    F: np.ndarray = fl.matrix(lambda: np.array(PAPER_F), "N m",
                              "gain of the exogenous state in f = F omega + f_d", "sec. 4",
                              shape=_square)
    Mexo: np.ndarray = fl.matrix(lambda: np.array(PAPER_MEXO), "1/s",
                                 "the paper's script-M: omega_dot = Mexo omega", "sec. 4",
                                 shape=_square)
    omega0: np.ndarray = fl.vector(lambda: np.array([1.0, 1.0]), "1",
                                   "initial exogenous state omega(0) (not in the paper)",
                                   shape=_vector)
    fd_amplitude: np.ndarray = fl.vector(lambda: np.array([0.1, 0.1]), "N m",
                                         "amplitudes of f_d = [a1 sin(w t), a2 cos(w t)]",
                                         "sec. 4", shape=_vector)
    fd_frequency: float = fl.real(1.0, "rad/s", "frequency w of f_d", "sec. 4")

    def __post_init__(self) -> None:
        fl.apply(self)

    @classmethod
    def for_joints(cls, n: int, **overrides) -> DisturbanceParams:
        """The paper's disturbance repeated over n joints (module docstring), then
        ``overrides``; n = 2 gives the defaults."""
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n must be an integer >= 1, got {n!r}")
        n = int(n)
        kw = {"F": repeat_blocks(PAPER_F, n), "Mexo": repeat_blocks(PAPER_MEXO, n),
              "omega0": np.ones(n), "fd_amplitude": np.full(n, 0.1)}
        return cls(**{**kw, **overrides})

    @property
    def n(self) -> int:
        """The joint count (the length of omega0)."""
        return int(self.omega0.shape[0])


def disturbance(dist: DisturbanceParams, t: float, omega) -> np.ndarray:
    """Disturbance torque ``f(t, omega) = F omega + f_d(t)`` (sec. 4).

    ``f_d(t) = [fd_amplitude1 sin(fd_frequency t), fd_amplitude2 cos(fd_frequency t)]``
    (the paper's ``[0.1 sin t, 0.1 cos t]``); for n joints, sin on even and cos on odd joints.

    Args:
        dist: the disturbance parameters.
        t: time [s].
        omega: exogenous state, shape (n,).

    Returns:
        f [N m], shape (n,).
    """
    omega = joint_vector("omega", omega, dist.n)
    wt = dist.fd_frequency * t
    if dist.n == 2:
        f_d = np.array([dist.fd_amplitude[0] * np.sin(wt), dist.fd_amplitude[1] * np.cos(wt)])
    else:  # joint i: the pattern of joint i mod 2
        trig = np.array([np.sin(wt), np.cos(wt)])[np.arange(dist.n) % 2]
        f_d = dist.fd_amplitude * trig
    return dist.F @ omega + f_d


def exo_rate(dist: DisturbanceParams, omega) -> np.ndarray:
    """Rate of the exogenous state, ``omega_dot = Mexo omega`` (sec. 4).

    Args:
        dist: the disturbance parameters.
        omega: exogenous state, shape (n,).

    Returns:
        omega_dot, shape (n,).
    """
    return dist.Mexo @ joint_vector("omega", omega, dist.n)


def exo_transition(dist: DisturbanceParams, s: float) -> np.ndarray:
    """Transition matrix ``e^{Mexo s}`` of the exogenous system (sec. 4): its exact solution
    over a time ``s`` is ``omega(t + s) = e^{Mexo s} omega(t)`` (C++ ``exo_transition``).

    Scaling and squaring: halve ``Mexo s`` until its largest row sum is at most 1/2, sum the
    Taylor series until a term no longer changes the sum, square back.

    Args:
        dist: the disturbance parameters.
        s: the time step [s], finite.

    Returns:
        e^{Mexo s}, shape (n, n).
    """
    a = np.asarray(dist.Mexo, dtype=float) * float(s)
    squarings = 0
    norm = float(np.max(np.sum(np.abs(a), axis=1))) if a.size else 0.0
    while norm > 0.5:
        a, norm, squarings = a / 2.0, norm / 2.0, squarings + 1
    e = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 40):
        term = term @ a / k
        if not np.any(term):
            break
        e = e + term
        if np.max(np.abs(term)) <= 1e-18 * np.max(np.abs(e)):
            break
    for _ in range(squarings):
        e = e @ e
    return e
