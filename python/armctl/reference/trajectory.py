"""Desired trajectory of the reference (C++ ``trajectory.hpp``): the per-joint sinusoid of
sec. 4 and the sample the controllers take, for any joint count n.

A trajectory is any object with ``sample(t) -> ReferenceSample`` or any callable
``t -> (xd, xd_dot, xd_ddot)`` (:func:`sample_reference` takes either)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.dynamics import joint_vector


class ReferenceSample(NamedTuple):
    """Desired trajectory at one instant; each field has shape (n,) (n = 2: the paper's arm).

    Attributes:
        xd: desired joint angles [rad].
        xd_dot: their first time derivative [rad/s].
        xd_ddot: their second time derivative [rad/s^2].
    """

    xd: np.ndarray
    xd_dot: np.ndarray
    xd_ddot: np.ndarray



#: Every field has shape (n,), n the length most of them have (fields.joints).
_joints = fl.joints(("amplitude", "frequency", "phase", "offset"))


def _finite2(default, unit, doc):
    return fl.vector(lambda: np.array(default), unit, doc, "sec. 4", shape=_joints)


@dataclass(frozen=True, eq=False)
class SinusoidReference:
    """Per-joint sinusoid ``xd_i = amplitude_i sin(frequency_i t + phase_i) + offset_i``.

    The defaults give the paper's ``xd = [sin t, cos t]`` (sec. 4).  Every field is a finite
    array of shape (n,) (the same n for all; 2 by default), stored as a read-only float
    copy.
    """

    amplitude: np.ndarray = _finite2([1.0, 1.0], "rad", "amplitude of x_d")
    frequency: np.ndarray = _finite2([1.0, 1.0], "rad/s", "angular frequency of x_d")
    phase: np.ndarray = _finite2([0.0, math.pi / 2], "rad", "phase of x_d")
    offset: np.ndarray = _finite2([0.0, 0.0], "rad", "offset of x_d")

    def __post_init__(self) -> None:
        fl.apply(self)

    @classmethod
    def for_joints(cls, n: int, amplitude=1.0, frequency=1.0, offset=0.0) -> SinusoidReference:
        """The paper's pattern over n joints: joint i has phase 0 (sin) for even i and pi/2
        (cos) for odd i, as joints 1 and 2 of sec. 4; amplitude, frequency and offset are a
        scalar or a shape (n,) array (the defaults give [sin t, cos t, sin t, ...])."""
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n must be an integer >= 1, got {n!r}")
        n = int(n)
        phase = np.array([0.0 if i % 2 == 0 else math.pi / 2 for i in range(n)])
        return cls(amplitude=np.broadcast_to(np.asarray(amplitude, dtype=float), (n,)),
                   frequency=np.broadcast_to(np.asarray(frequency, dtype=float), (n,)),
                   phase=phase,
                   offset=np.broadcast_to(np.asarray(offset, dtype=float), (n,)))

    @property
    def dof(self) -> int:
        """The joint count n (C++ ``kDof``)."""
        return int(self.amplitude.shape[0])

    def sample(self, t: float) -> ReferenceSample:
        """The desired angles and their first two derivatives, in closed form, at time t [s]."""
        arg = self.frequency * t + self.phase
        xd = self.amplitude * np.sin(arg) + self.offset
        xd_dot = self.amplitude * self.frequency * np.cos(arg)
        xd_ddot = -self.amplitude * self.frequency**2 * np.sin(arg)
        return ReferenceSample(xd, xd_dot, xd_ddot)


def _raw_sample(ref, n: int = 2) -> ReferenceSample:
    """The reference sample with each field a (n,) float array, NaN/Inf allowed (the safety
    check looks at them); TypeError/ValueError naming the field otherwise."""
    if not all(hasattr(ref, f) for f in ReferenceSample._fields):
        raise TypeError(
            f"reference must be a ReferenceSample (xd, xd_dot, xd_ddot), got {type(ref).__name__}"
        )
    return ReferenceSample(*(joint_vector(f"reference.{f}", getattr(ref, f), n)
                             for f in ReferenceSample._fields))


def sample_reference(reference, t: float) -> ReferenceSample:
    """The sample at time t [s] of a trajectory: ``reference.sample(t)`` when it has that
    method (SinusoidReference, the quintic and spline trajectories), else ``reference(t)``
    of a callable returning (xd, xd_dot, xd_ddot)."""
    sample = getattr(reference, "sample", None)
    if callable(sample):
        return sample(t)
    if callable(reference):
        out = reference(t)
        if isinstance(out, ReferenceSample):
            return out
        try:
            xd, xd_dot, xd_ddot = out
        except (TypeError, ValueError):
            raise TypeError("reference: a callable trajectory must return (xd, xd_dot, "
                            f"xd_ddot), got {type(out).__name__}") from None
        return ReferenceSample(np.asarray(xd, dtype=float), np.asarray(xd_dot, dtype=float),
                               np.asarray(xd_ddot, dtype=float))
    raise TypeError("reference: must have sample(t) or be a callable t -> (xd, xd_dot, "
                    f"xd_ddot), got {type(reference).__name__}")
