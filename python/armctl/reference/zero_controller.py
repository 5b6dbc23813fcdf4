"""Zero controller of the reference (C++ ``zero_controller.hpp``): no torque, for open-loop
runs and energy tests."""

from __future__ import annotations

import numpy as np

from armctl.reference.model import ArmParams
from armctl.reference.trajectory import ReferenceSample


class ZeroController:
    """Applies no torque; for open-loop runs and energy tests."""

    n_adaptive_parameters = 0

    def reset(self) -> None:
        """Nothing to reset."""

    @property
    def internals(self) -> dict:
        """No internals."""
        return {}

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """Returns tau = 0, shape (2,)."""
        return np.zeros(2)

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """No model, no uncertainty: zeros, shape (2,)."""
        return np.zeros(2)
