"""Desired trajectory of the reference (C++ ``trajectory.hpp``): the per-joint sinusoid of
sec. 4 and the sample the controllers take."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.fields import _vec2


class ReferenceSample(NamedTuple):
    """Desired trajectory at one instant; each field has shape (2,).

    Attributes:
        xd: desired joint angles [rad].
        xd_dot: their first time derivative [rad/s].
        xd_ddot: their second time derivative [rad/s^2].
    """

    xd: np.ndarray
    xd_dot: np.ndarray
    xd_ddot: np.ndarray



def _finite2(default, unit, doc):
    return fl.vector(lambda: np.array(default), unit, doc, "sec. 4")


@dataclass(frozen=True, eq=False)
class SinusoidReference:
    """Per-joint sinusoid ``xd_i = amplitude_i sin(frequency_i t + phase_i) + offset_i``.

    The defaults give the paper's ``xd = [sin t, cos t]`` (sec. 4).  Every field is a finite
    array of shape (2,), stored as a read-only float copy.
    """

    amplitude: np.ndarray = _finite2([1.0, 1.0], "rad", "amplitude of x_d")
    frequency: np.ndarray = _finite2([1.0, 1.0], "rad/s", "angular frequency of x_d")
    phase: np.ndarray = _finite2([0.0, math.pi / 2], "rad", "phase of x_d")
    offset: np.ndarray = _finite2([0.0, 0.0], "rad", "offset of x_d")

    def __post_init__(self) -> None:
        fl.apply(self)

    def sample(self, t: float) -> ReferenceSample:
        """The desired angles and their first two derivatives, in closed form, at time t [s]."""
        arg = self.frequency * t + self.phase
        xd = self.amplitude * np.sin(arg) + self.offset
        xd_dot = self.amplitude * self.frequency * np.cos(arg)
        xd_ddot = -self.amplitude * self.frequency**2 * np.sin(arg)
        return ReferenceSample(xd, xd_dot, xd_ddot)


def _raw_sample(ref) -> ReferenceSample:
    """The reference sample with each field a (2,) float array, NaN/Inf allowed (the safety
    check looks at them); TypeError/ValueError naming the field otherwise."""
    if not all(hasattr(ref, f) for f in ReferenceSample._fields):
        raise TypeError(
            f"reference must be a ReferenceSample (xd, xd_dot, xd_ddot), got {type(ref).__name__}"
        )
    return ReferenceSample(*(_vec2(f"reference.{f}", getattr(ref, f))
                             for f in ReferenceSample._fields))
