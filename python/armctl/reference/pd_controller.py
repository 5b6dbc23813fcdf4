"""PD baseline of the reference (C++ ``pd_controller.hpp``; not in the paper, docs/STUDIES.md):
PD feedback plus nominal gravity compensation, with the safety layer of the adaptive
controllers.  Generic over the joint count n (the nominal model's): e, tau have shape (n,)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.controller import Controller
from armctl.reference.dynamics import Model, gravity, joint_vector
from armctl.reference.model import ArmParams, default_nominal
from armctl.reference.safety import SafetyParams, safety_group
from armctl.reference.trajectory import ReferenceSample


def baseline_fields(kp: float, kp_unit: str, kd: float, kd_unit: str, model: str):
    """kp > 0, kd >= 0, the nominal model and the safety layer of a baseline (defaults: this
    project's choice, not in the paper)."""
    return (
        fl.per_joint(kp, kp_unit, "proportional gain, per joint (not in the paper)", "",
                     min=0.0, min_inclusive=False),
        fl.per_joint(kd, kd_unit, "derivative gain, per joint (not in the paper)", "", min=0.0),
        fl.group(default_nominal, ArmParams, f"the known model ({model}; 60 %)", "sec. 4",
                 accepts=Model),
        safety_group(),
    )


class ForModel:
    """Mixin of the baselines' params: :meth:`for_model`."""

    @classmethod
    def for_model(cls, nominal, **overrides):
        """The defaults for the joint count n of ``nominal`` (any model): safety limits of
        shape (n,) (all off), then ``overrides``."""
        kw = {"nominal": nominal, "safety": SafetyParams.for_joints(nominal.dof)}
        return cls(**{**kw, **overrides})


_PD = baseline_fields(100.0, "N m/rad", 20.0, "N m s/rad", "Gbar")


@dataclass(eq=False)
class PDParams(ForModel, fl.Validated):
    """Gains and model of the PD + nominal gravity compensation baseline:
    ``tau = -kp e - kd e_dot + Gbar(q)``, ``e = q - xd``."""

    kp: float | np.ndarray = _PD[0]
    kd: float | np.ndarray = _PD[1]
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
        """``tau = -kp e - kd e_dot + Gbar(q)`` [N m], shape (n,), and the internals."""
        p = self.params
        e = q - ref.xd
        edot = qd - ref.xd_dot
        n = len(q)  # Kp = diag(kp), Kd = diag(kd): entrywise products
        tau = -fl.as_diagonal(p.kp, n) * e - fl.as_diagonal(p.kd, n) * edot + gravity(p.nominal, q)
        return tau, {"e": e, "edot": edot}

    def lumped_uncertainty(
        self, true_arm, t: float, q, qd, ref: ReferenceSample
    ):
        """The model error left uncompensated, ``mu = -(G(q) - Gbar(q))``, shape (n,)."""
        q = joint_vector("q", q, self.n)
        return -(gravity(true_arm, q) - gravity(self.params.nominal, q))
