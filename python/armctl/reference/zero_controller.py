"""Zero controller of the reference (C++ ``zero_controller.hpp``): no torque, for open-loop
runs and energy tests, for any joint count n."""

from __future__ import annotations

import numpy as np

from armctl.reference.trajectory import ReferenceSample


class ZeroController:
    """Applies no torque; for open-loop runs and energy tests.

    Args:
        n: the joint count (default 2, the paper's arm).
    """

    n_adaptive_parameters = 0

    def __init__(self, n: int = 2) -> None:
        if isinstance(n, bool) or int(n) != n or n < 1:
            raise ValueError(f"n must be an integer >= 1, got {n!r}")
        self.n = int(n)

    def reset(self) -> None:
        """Nothing to reset."""

    @property
    def internals(self) -> dict:
        """No internals."""
        return {}

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """Returns tau = 0, shape (n,)."""
        return np.zeros(self.n)

    def lumped_uncertainty(
        self, true_arm, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """No model, no uncertainty: zeros, shape (n,)."""
        return np.zeros(self.n)
