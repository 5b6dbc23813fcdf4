"""PD baseline of the reference (C++ ``pd_controller.hpp``; not in the paper, docs/STUDIES.md):
PD feedback plus nominal gravity compensation, with the safety layer of the adaptive
controllers."""

from __future__ import annotations

from dataclasses import dataclass

from armctl.reference import fields as fl
from armctl.reference.controller import Controller
from armctl.reference.fields import _vec2
from armctl.reference.model import ArmParams, default_nominal, gravity
from armctl.reference.safety import SafetyParams
from armctl.reference.trajectory import ReferenceSample


def baseline_fields(kp: float, kp_unit: str, kd: float, kd_unit: str, model: str):
    """kp > 0, kd >= 0, the nominal model and the safety layer of a baseline (defaults: this
    project's choice, not in the paper)."""
    return (
        fl.real(kp, kp_unit, "proportional gain (not in the paper)", "", min=0.0,
                min_inclusive=False),
        fl.real(kd, kd_unit, "derivative gain (not in the paper)", "", min=0.0),
        fl.group(default_nominal, ArmParams, f"the known model ({model}; 60 %)", "sec. 4"),
        fl.group(SafetyParams, SafetyParams,
                 "torque limits and measurement ranges (not in the paper)"),
    )


_PD = baseline_fields(100.0, "N m/rad", 20.0, "N m s/rad", "Gbar")


@dataclass(eq=False)
class PDParams(fl.Validated):
    """Gains and model of the PD + nominal gravity compensation baseline:
    ``tau = -kp e - kd e_dot + Gbar(q)``, ``e = q - xd``."""

    kp: float = _PD[0]
    kd: float = _PD[1]
    nominal: ArmParams = _PD[2]
    safety: SafetyParams = _PD[3]


class PDController(Controller):
    """Baseline: PD feedback plus nominal gravity compensation (nothing is adapted).
    Internals: e, edot."""

    def __init__(self, params: PDParams | None = None) -> None:
        self.params = PDParams() if params is None else params
        self.params.validate()
        self.reset()

    def _torque(self, t, q, qd, ref: ReferenceSample):
        """``tau = -kp e - kd e_dot + Gbar(q)`` [N m], shape (2,), and the internals."""
        p = self.params
        e = q - ref.xd
        edot = qd - ref.xd_dot
        tau = -p.kp * e - p.kd * edot + gravity(p.nominal, q)
        return tau, {"e": e, "edot": edot}

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ):
        """The model error left uncompensated, ``mu = -(G(q) - Gbar(q))``, shape (2,)."""
        q = _vec2("q", q)
        return -(gravity(true_arm, q) - gravity(self.params.nominal, q))
