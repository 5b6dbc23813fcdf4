"""Computed-torque baseline of the reference (C++ ``computed_torque_controller.hpp``; not in
the paper, docs/STUDIES.md): inverse dynamics on the nominal model, with the safety layer of
the adaptive controllers.  Generic over the joint count n (the nominal model's)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.controller import Controller
from armctl.reference.dynamics import coriolis, gravity, inertia
from armctl.reference.model import ArmParams
from armctl.reference.pd_controller import ForModel, baseline_fields
from armctl.reference.safety import SafetyParams
from armctl.reference.trajectory import ReferenceSample

# kp = 400 1/s^2, kd = 40 1/s: omega_n = 20 rad/s, zeta = 1 for the exact model
_CT = baseline_fields(400.0, "1/s^2", 40.0, "1/s", "Mbar, Cbar, Gbar")


@dataclass(eq=False)
class ComputedTorqueParams(ForModel, fl.Validated):
    """Gains and model of the computed-torque baseline on the nominal model:
    ``tau = Mbar (xd_ddot - kd e_dot - kp e) + Cbar qd + Gbar``."""

    kp: float | np.ndarray = _CT[0]
    kd: float | np.ndarray = _CT[1]
    nominal: ArmParams = _CT[2]
    safety: SafetyParams = _CT[3]


class ComputedTorqueController(Controller):
    """Baseline: computed torque (inverse dynamics) on the nominal model (nothing adapted).
    Internals: e, edot, v (commanded acceleration)."""

    def __init__(self, params: ComputedTorqueParams | None = None) -> None:
        self.params = ComputedTorqueParams() if params is None else params
        self.params.validate()
        self.reset()

    def _command(self, q, qd, ref: ReferenceSample):
        p = self.params
        e = q - ref.xd
        edot = qd - ref.xd_dot
        n = len(q)  # Kp = diag(kp), Kd = diag(kd): entrywise products
        v = ref.xd_ddot - fl.as_diagonal(p.kd, n) * edot - fl.as_diagonal(p.kp, n) * e
        return e, edot, v

    def _torque(self, t, q, qd, ref: ReferenceSample):
        """``tau = Mbar(q) v + Cbar(q, qd) qd + Gbar(q)``, ``v = xd_ddot - kd e_dot - kp e``
        [N m], shape (n,), and the internals."""
        nom = self.params.nominal
        e, edot, v = self._command(q, qd, ref)
        tau = inertia(nom, q) @ v + coriolis(nom, q, qd) @ qd + gravity(nom, q)
        return tau, {"e": e, "edot": edot, "v": v}

    def lumped_uncertainty(
        self, true_arm, t: float, q, qd, ref: ReferenceSample
    ):
        """The model error ``mu = -dM v - dC qd - dG`` (``dX = X(true) - X(nominal)``), so
        that ``M (e_ddot + kd e_dot + kp e) = mu - f``; shape (n,)."""
        q, qd, d = self._model_error(true_arm, q, qd)
        _, _, v = self._command(q, qd, ref)
        return -d.M @ v - d.C @ qd - d.G
