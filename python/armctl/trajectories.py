"""The user's own desired trajectories for the Python-level loops: :class:`Quintic` (point to
point, minimum jerk), :class:`Spline` (cubic spline through timed waypoints) and
:func:`as_trajectory`, which accepts any callable ``t -> (xd, xd_dot, xd_ddot)`` or any object
with ``sample(t)`` and checks what it returns.

Every trajectory here has ``dof`` (the joint count n) and ``sample(t)`` returning a
:class:`armctl.reference.trajectory.ReferenceSample` of three float arrays (n,), which both
the compiled controllers' ``step`` and the NumPy reference controllers accept. ``Quintic`` and
``Spline`` run the C++ classes (``armctl_core.QuinticTrajectory_[n]``,
``armctl_core.SplineTrajectory_[n]``, bound for n in ``armctl_core.TRAJECTORY_JOINT_COUNTS``)
and fall back to the NumPy reference (:mod:`armctl.reference.quintic`,
:mod:`armctl.reference.spline`) for other joint counts; ``implementation=`` chooses
explicitly. docs/ROBOTS.md, "Trajectories".
"""

from __future__ import annotations

import math

import numpy as np

from armctl.reference.quintic import QuinticTrajectory as _RefQuintic
from armctl.reference.spline import BOUNDARIES, waypoint_arrays
from armctl.reference.spline import SplineTrajectory as _RefSpline
from armctl.reference.trajectory import ReferenceSample

IMPLEMENTATIONS = ("auto", "core", "reference")

__all__ = ["Quintic", "Spline", "as_trajectory", "CheckedTrajectory", "ReferenceSample"]


def _core_class(kind: str, n: int, implementation: str):
    """The bound C++ class for n joints, None for the reference, or ValueError."""
    if implementation not in IMPLEMENTATIONS:
        raise ValueError(f"implementation: expected one of {IMPLEMENTATIONS}, got "
                         f"{implementation!r}")
    if implementation == "reference":
        return None
    try:
        import armctl_core as core
    except ImportError:
        if implementation == "core":
            raise
        return None  # "auto" without the compiled core: the reference

    classes = getattr(core, f"{kind}Trajectory_")
    if n in classes:
        return classes[n]
    if implementation == "core":
        raise ValueError(f"implementation='core': {kind}Trajectory is bound for "
                         f"{tuple(core.TRAJECTORY_JOINT_COUNTS)} joints, not {n}")
    return None


def _joint_vector(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: expected a 1-D array of joint positions, got shape {arr.shape}")
    return arr


class _Wrapped:
    """Shared front of Quintic and Spline: the implementation object and the sample type."""

    _impl: object
    dof: int
    implementation: str

    def sample(self, t: float) -> ReferenceSample:
        """(xd, xd_dot, xd_ddot), each (n,), at time t [s]."""
        return ReferenceSample(*self._impl.sample(t))

    __call__ = sample

    def sample_many(self, t) -> ReferenceSample:
        """The samples at the times t (m,): three arrays (m, n)."""
        ts = np.asarray(t, dtype=float)
        if ts.ndim != 1:
            raise ValueError(f"t: expected a 1-D array of times, got shape {ts.shape}")
        many = getattr(self._impl, "sample_many", None)
        if many is not None:
            return ReferenceSample(*many(ts))
        rows = [self._impl.sample(x) for x in ts]
        return ReferenceSample(*(np.array([r[i] for r in rows]).reshape(len(ts), self.dof)
                                 for i in range(3)))


class Quintic(_Wrapped):
    """Minimum-jerk move from ``q0`` (n,) [rad] at ``t0`` [s] to ``q1`` (n,) [rad] at
    ``t1 > t0`` [s]: ``x_d = q0 + (q1 - q0)(10u^3 - 15u^4 + 6u^5)``, ``u = (t - t0)/(t1 - t0)``;
    holds ``q0`` before ``t0`` and ``q1`` after ``t1`` (C++ ``quintic_trajectory.hpp``).

    Raises ValueError naming the field (``"q1[4] is NaN"``, ``"t1 = 0.5 is not after t0 = 1"``,
    ``"q1: expected shape (7,) like q0, got (6,)"``); nothing is constructed."""

    def __init__(self, q0, q1, t0: float, t1: float, *, implementation: str = "auto") -> None:
        q0 = _joint_vector("q0", q0)
        q1 = _joint_vector("q1", q1)
        if q1.shape != q0.shape:
            raise ValueError(f"q1: expected shape {q0.shape} like q0, got {q1.shape}")
        cls = _core_class("Quintic", q0.size, implementation)
        self._impl = (cls or _RefQuintic)(q0, q1, t0, t1)
        self.dof = int(q0.size)
        self.implementation = "core" if cls is not None else "reference"
        self.q0, self.q1, self.t0, self.t1 = q0.copy(), q1.copy(), float(t0), float(t1)

    def __repr__(self) -> str:
        return f"Quintic(n={self.dof}, t0={self.t0!r}, t1={self.t1!r}, {self.implementation})"


class Spline(_Wrapped):
    """Cubic spline through waypoints: ``times`` (K+1,) strictly increasing [s] and
    ``positions`` (K+1, n) [rad]; ``boundary`` ``"clamped"`` (zero end velocities, default) or
    ``"natural"`` (zero end accelerations); holds the end positions outside ``[t_0, t_K]``
    (C++ ``spline_trajectory.hpp``).

    Raises ValueError naming the waypoint (``"waypoint 3: time 0.2 is not after waypoint 2's
    time 0.4"``, ``"waypoint 1: q[4] is NaN"``) or the wrong shape; nothing is constructed."""

    def __init__(self, times, positions, boundary: str = "clamped", *,
                 implementation: str = "auto") -> None:
        if not isinstance(boundary, str) or boundary not in BOUNDARIES:
            raise ValueError(f"boundary: expected 'clamped' or 'natural', got {boundary!r}")
        t, y = waypoint_arrays(times, positions)
        cls = _core_class("Spline", y.shape[1], implementation)
        self._impl = (cls or _RefSpline)(t, y, boundary)
        self.dof = int(y.shape[1])
        self.implementation = "core" if cls is not None else "reference"
        self.times, self.positions, self.boundary = t.copy(), y.copy(), boundary

    def __repr__(self) -> str:
        return (f"Spline(n={self.dof}, waypoints={self.times.size}, boundary={self.boundary!r}, "
                f"{self.implementation})")


class CheckedTrajectory:
    """A trajectory given as a callable or a ``sample`` object, with each sample checked:
    three arrays (xd, xd_dot, xd_ddot) of shape (dof,), finite. Made by :func:`as_trajectory`."""

    def __init__(self, fn, dof: int, name: str) -> None:
        self._fn, self.dof, self.name = fn, dof, name

    def sample(self, t: float) -> ReferenceSample:
        """The checked sample at time t [s]; TypeError/ValueError naming what is wrong."""
        return _checked(self._fn(t), t, self.dof, self.name)

    __call__ = sample

    def __repr__(self) -> str:
        return f"CheckedTrajectory({self.name}, dof={self.dof})"


def _checked(out, t: float, dof: int | None, name: str) -> ReferenceSample:
    where = f"{name}(t={t!r})"
    if all(hasattr(out, f) for f in ReferenceSample._fields):
        parts = [getattr(out, f) for f in ReferenceSample._fields]
    elif isinstance(out, (tuple, list)):
        if len(out) != 3:
            raise ValueError(f"{where}: returned {len(out)} values; expected 3 "
                             f"(xd, xd_dot, xd_ddot)")
        parts = list(out)
    else:
        raise TypeError(f"{where}: expected a tuple (xd, xd_dot, xd_ddot), got "
                        f"{type(out).__name__}")
    arrays = []
    for field, value in zip(ReferenceSample._fields, parts):
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{where}: {field} is not an array of numbers "
                            f"({type(value).__name__})") from None
        want = (dof,) if dof is not None else (arrays[0].shape if arrays else None)
        if arr.ndim != 1 or (want is not None and arr.shape != want):
            raise ValueError(f"{where}: {field} has shape {arr.shape}, expected "
                             f"{want if want is not None else '(n,)'}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{where}: {field} contains NaN or Inf")
        arrays.append(arr)
    return ReferenceSample(*arrays)


def as_trajectory(obj, dof: int | None = None, *, t_check: float = 0.0) -> CheckedTrajectory:
    """Any trajectory as a checked one with ``dof`` and ``sample(t)``.

    Args:
        obj: a callable ``t -> (xd, xd_dot, xd_ddot)`` (each array-like (n,)), or any object
            with ``sample(t)`` returning such a triple or a ReferenceSample (Quintic, Spline,
            the sinusoid, the bound C++ classes, the reference classes).
        dof: the joint count n the loop expects; default: taken from ``obj.dof`` or from the
            first sample.
        t_check: the time [s] of the sample taken now, so that a wrong shape fails here, not
            in the middle of a run.

    Raises:
        TypeError: obj is neither callable nor has ``sample``, or returns something else.
        ValueError: a sample has the wrong number of parts, a wrong shape, a non-finite value,
            or a joint count other than ``dof`` (the message names the part and the time).
    """
    if isinstance(obj, CheckedTrajectory) and (dof is None or dof == obj.dof):
        return obj
    fn = getattr(obj, "sample", None)
    if fn is None or not callable(fn):
        if not callable(obj):
            raise TypeError(f"trajectory: expected a callable t -> (xd, xd_dot, xd_ddot) or an "
                            f"object with sample(t), got {type(obj).__name__}")
        fn = obj
    name = getattr(obj, "__name__", None) or type(obj).__name__
    declared = getattr(obj, "dof", None)
    if dof is not None:
        if isinstance(dof, bool) or not isinstance(dof, (int, np.integer)) or dof < 1:
            raise ValueError(f"dof: expected a positive int, got {dof!r}")
        if isinstance(declared, (int, np.integer)) and declared != dof:
            raise ValueError(f"trajectory: has {declared} joints, the loop expects {dof}")
    if not (isinstance(t_check, (int, float)) and math.isfinite(t_check)):
        raise ValueError(f"t_check: expected a finite time, got {t_check!r}")
    first = _checked(fn(t_check), float(t_check), dof, name)
    return CheckedTrajectory(fn, int(first.xd.size), name)
