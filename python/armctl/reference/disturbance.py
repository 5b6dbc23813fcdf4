"""Disturbance of the reference (C++ ``disturbance.hpp``): the multiple disturbance of
sec. 4, ``f = F omega + f_d(t)`` with the exogenous system ``omega_dot = Mexo omega``.

For an n-joint arm the paper's 2-joint pattern is repeated over the joints: joint i gets the
paper's component i mod 2, ``f_i = f_{i mod 2}`` (one exogenous state omega of shape (2,)
drives them all); n = 2 is the paper's disturbance, unchanged."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.fields import _vec2


# eq=False: the fields are arrays, so the generated __eq__/__hash__ would not work.
@dataclass(frozen=True, eq=False)
class DisturbanceParams:
    """Multiple disturbance of sec. 4 (every field finite; arrays stored as read-only float
    copies).  ``omega0``: the paper is silent; [1, 1] (DESIGN.md defaults)."""

    F: np.ndarray = fl.matrix(lambda: np.array([[10.0, 20.0], [5.0, 6.0]]), "N m",
                              "gain of the exogenous state in f = F omega + f_d", "sec. 4")
    Mexo: np.ndarray = fl.matrix(lambda: np.array([[-0.5, 0.0], [0.0, -0.1]]), "1/s",
                                 "the paper's script-M: omega_dot = Mexo omega", "sec. 4")
    omega0: np.ndarray = fl.vector(lambda: np.array([1.0, 1.0]), "1",
                                   "initial exogenous state omega(0) (not in the paper)")
    fd_amplitude: np.ndarray = fl.vector(lambda: np.array([0.1, 0.1]), "N m",
                                         "amplitudes of f_d = [a1 sin(w t), a2 cos(w t)]",
                                         "sec. 4")
    fd_frequency: float = fl.real(1.0, "rad/s", "frequency w of f_d", "sec. 4")

    def __post_init__(self) -> None:
        fl.apply(self)


def disturbance(dist: DisturbanceParams, t: float, omega, joints: int = 2) -> np.ndarray:
    """Disturbance torque ``f(t, omega) = F omega + f_d(t)`` (sec. 4).

    ``f_d(t) = [fd_amplitude1 sin(fd_frequency t), fd_amplitude2 cos(fd_frequency t)]``
    (the paper's ``[0.1 sin t, 0.1 cos t]``).

    Args:
        dist: the disturbance parameters.
        t: time [s].
        omega: exogenous state, shape (2,).
        joints: the joint count n (default 2, the paper's arm); joint i gets component
            i mod 2 of the paper's f.

    Returns:
        f [N m], shape (n,).
    """
    omega = _vec2("omega", omega)
    wt = dist.fd_frequency * t
    f_d = np.array([dist.fd_amplitude[0] * np.sin(wt), dist.fd_amplitude[1] * np.cos(wt)])
    f = dist.F @ omega + f_d
    if joints == 2:
        return f
    if isinstance(joints, bool) or int(joints) != joints or joints < 1:
        raise ValueError(f"joints must be an integer >= 1, got {joints!r}")
    return f[np.arange(int(joints)) % 2]  # joint i: the paper's pattern of joint i mod 2


def exo_rate(dist: DisturbanceParams, omega) -> np.ndarray:
    """Rate of the exogenous state, ``omega_dot = Mexo omega`` (sec. 4).

    Args:
        dist: the disturbance parameters.
        omega: exogenous state, shape (2,).

    Returns:
        omega_dot, shape (2,).
    """
    return dist.Mexo @ _vec2("omega", omega)
