"""Safety layer of the reference (C++ ``safety.hpp``; not in the paper, docs/REALTIME.md):
torque limits, accepted measurement ranges and the fault torque.  Every default is "off".

Every limit is a joint vector of shape (n,), n the same for all (2 by default; build the
limits of an n-joint arm with :meth:`SafetyParams.for_joints`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.trajectory import ReferenceSample

_INF = math.inf


def _inf2(sign: float = 1.0):
    return lambda: np.array([sign * _INF, sign * _INF])


#: Every limit has shape (n,), n the length most of them have (fields.joints).
_joints = fl.joints(("tau_max", "q_min", "q_max", "qd_max", "xd_max", "xd_dot_max",
                     "xd_ddot_max"))


def _limit(unit: str, doc: str, **bounds):
    """A per-joint limit, +-inf allowed (no limit), never NaN."""
    return fl.vector(_inf2(), unit, doc, "not in the paper", allow_inf=True, shape=_joints,
                     **bounds)


@dataclass(eq=False)
class SafetyParams(fl.Validated):
    """Torque limits and accepted measurement ranges (C++ ``armctl::SafetyParams``).

    ``freeze_on_saturation``: while any joint saturates the adaptive laws are frozen (the
    estimates keep their value for that sample: conditional integration, no wind-up).
    A bound that would reject every value (q_min = +inf, q_max = -inf, ...) is refused.
    """

    tau_max: np.ndarray = _limit("N m", "per-joint torque limit |tau_i| <= tau_max_i",
                                 min=0.0, min_inclusive=False)
    freeze_on_saturation: bool = fl.boolean(True, "freeze the adaptive laws while any joint "
                                            "saturates (not in the paper)")
    fault_torque: str = fl.enum("zero", "FaultTorque", ("zero", "last_good"),
                                "the torque a failed step returns (not in the paper)")
    q_min: np.ndarray = fl.vector(_inf2(-1.0), "rad", "accepted q_i >= q_min_i",
                                  "not in the paper", allow_inf=True, max=_INF,
                                  max_inclusive=False, shape=_joints)
    q_max: np.ndarray = _limit("rad", "accepted q_i <= q_max_i", min="q_min")
    qd_max: np.ndarray = _limit("rad/s", "accepted |qd_i| <= qd_max_i", min=0.0)
    t_min: float = fl.real(-_INF, "s", "accepted t >= t_min", "not in the paper",
                           allow_inf=True, max=_INF, max_inclusive=False)
    t_max: float = fl.real(_INF, "s", "accepted t <= t_max", "not in the paper",
                           allow_inf=True, min="t_min")
    xd_max: np.ndarray = _limit("rad", "accepted |xd_i| <= xd_max_i", min=0.0)
    xd_dot_max: np.ndarray = _limit("rad/s", "accepted |xd_dot_i| <= xd_dot_max_i", min=0.0)
    xd_ddot_max: np.ndarray = _limit("rad/s^2", "accepted |xd_ddot_i| <= xd_ddot_max_i",
                                     min=0.0)

    @classmethod
    def for_joints(cls, n: int, **overrides) -> SafetyParams:
        """Every limit off for an n-joint arm (arrays of shape (n,)), then ``overrides``."""
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n must be an integer >= 1, got {n!r}")
        inf = np.full(int(n), _INF)
        kw = {"tau_max": inf, "q_min": -inf, "q_max": inf, "qd_max": inf, "xd_max": inf,
              "xd_dot_max": inf, "xd_ddot_max": inf}
        return cls(**{**kw, **overrides})

    @property
    def n(self) -> int:
        """The joint count of the limits (the length of tau_max)."""
        return int(np.shape(self.tau_max)[0])

    def measurement_fault(self, t: float, q, qd, ref: ReferenceSample):
        """``None`` if the measurement is usable, else ``(status, field)``: status
        "non_finite_input" (NaN/Inf anywhere takes precedence) or "out_of_range_input"; field
        "t", "q", "qd", "reference.xd", "reference.xd_dot" or "reference.xd_ddot"."""
        fields = [("t", np.asarray(t, dtype=float)), ("q", q), ("qd", qd),
                  ("reference.xd", ref.xd), ("reference.xd_dot", ref.xd_dot),
                  ("reference.xd_ddot", ref.xd_ddot)]
        for name, value in fields:
            if not np.all(np.isfinite(value)):
                return "non_finite_input", name
        checks = [
            ("t", self.t_min <= t <= self.t_max),
            ("q", np.all((q >= self.q_min) & (q <= self.q_max))),
            ("qd", np.all(np.abs(qd) <= self.qd_max)),
            ("reference.xd", np.all(np.abs(ref.xd) <= self.xd_max)),
            ("reference.xd_dot", np.all(np.abs(ref.xd_dot) <= self.xd_dot_max)),
            ("reference.xd_ddot", np.all(np.abs(ref.xd_ddot) <= self.xd_ddot_max)),
        ]
        for name, ok in checks:
            if not ok:
                return "out_of_range_input", name
        return None

    def saturate(self, tau: np.ndarray) -> tuple[np.ndarray, bool]:
        """Clamp tau to +-tau_max per joint; returns (applied tau, whether any joint clamped)."""
        applied = np.clip(tau, -self.tau_max, self.tau_max)
        return applied, bool(np.any(applied != tau))

    def fault(self, last_tau: np.ndarray) -> np.ndarray:
        """The torque a failed step returns: zero, or the last good torque (fault_torque)."""
        if self.fault_torque == "last_good":
            return last_tau.copy()
        return np.zeros(np.shape(last_tau))


#: The extra rule of a controller's safety group: one limit per joint of its nominal model.
JOINTS_MATCH = ("with limits of shape (n,), n the nominal model's joint count",
                lambda v, p: v.n == int(getattr(p.nominal, "dof", 2)))


def safety_group():
    """The ``safety`` field of a controller's params (every controller's, C++ ``safety`` of
    its visit_fields): the safety layer, its limits one per joint of the nominal model."""
    return fl.group(SafetyParams, SafetyParams,
                    "torque limits and measurement ranges (not in the paper)", extra=JOINTS_MATCH)
