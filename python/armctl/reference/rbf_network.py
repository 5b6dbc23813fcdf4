"""RBF network of the reference (C++ ``rbf_network.hpp``): the Gaussian regressor of
sec. 2.2 that both controllers use."""

from __future__ import annotations

import math

import numpy as np

from armctl import _limits
from armctl.reference.fields import _real, _require_positive


def default_centres(n_inputs: int, n_nodes: int) -> np.ndarray:
    """Default RBF centres (DESIGN.md defaults): evenly spread over [-1.5, 1.5] in every input.

    Column j (j = 0..N-1) has every coordinate equal to ``-1.5 + 3 j / (N - 1)``.

    Args:
        n_inputs: input dimension In (>= 1).
        n_nodes: number of nodes N (>= 2; the paper requires N > 1).

    Returns:
        centres, shape (n_inputs, n_nodes).
    """
    if int(n_inputs) != n_inputs or n_inputs < 1:
        raise ValueError(f"n_inputs must be an integer >= 1, got {n_inputs!r}")
    if int(n_nodes) != n_nodes or n_nodes < 2:
        raise ValueError(f"n_nodes must be an integer >= 2, got {n_nodes!r}")
    centres = np.empty((int(n_inputs), int(n_nodes)))
    for j in range(int(n_nodes)):
        centres[:, j] = -1.5 + 3.0 * j / (n_nodes - 1)
    return centres


class RbfNetwork:
    """Gaussian radial-basis-function regressor S(x) of sec. 2.2.

    ``S_j(x) = exp(-||x - c_j||^2 / (2 b_j^2))``, j = 1..N.

    Erratum: the print has ``exp(-||x - iota_j|| / lambda_j)``, which the text calls
    Gaussian but is not (the norm is not squared); we use the usual Gaussian (DESIGN.md errata).

    Args:
        centres: c_j as columns, shape (In, N).
        widths: b_j, shape (N,), all > 0.
    """

    def __init__(self, centres, widths) -> None:
        centres = np.array(_real("RbfNetwork.centres", centres), dtype=float)
        widths = np.array(_real("RbfNetwork.widths", widths), dtype=float)
        if centres.ndim != 2 or centres.shape[0] < 1 or centres.shape[1] < 1:
            raise ValueError(
                f"RbfNetwork.centres: must have shape (n_inputs, n_nodes), got {centres.shape}")
        if not np.all(np.isfinite(centres)):
            raise ValueError("RbfNetwork.centres: must be finite")
        if widths.shape != (centres.shape[1],):
            raise ValueError(
                f"RbfNetwork.widths: must have shape ({centres.shape[1]},), got {widths.shape}")
        if not np.all(np.isfinite(widths)) or not np.all(widths >= _limits.MIN_WIDTH):
            raise ValueError("RbfNetwork.widths: every width must be finite and >= 1e-150 "
                             f"(kMinWidth), got {widths!r}")
        centres.setflags(write=False)
        widths.setflags(write=False)
        self.centres = centres
        self.widths = widths

    @classmethod
    def default(cls, n_inputs: int, n_nodes: int, width: float = 2.0) -> RbfNetwork:
        """Network with :func:`default_centres` and every width ``width`` (DESIGN.md defaults)."""
        _require_positive("width", width)
        return cls(default_centres(n_inputs, n_nodes), np.full(int(n_nodes), float(width)))

    @property
    def n_inputs(self) -> int:
        """Input dimension In."""
        return self.centres.shape[0]

    @property
    def n_nodes(self) -> int:
        """Number of nodes N."""
        return self.centres.shape[1]

    def evaluate(self, x) -> np.ndarray:
        """The regressor vector S(x).

        Args:
            x: network input, shape (In,).

        Returns:
            S, shape (N,), every entry in (0, 1].
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_inputs,):
            raise ValueError(f"x must have shape ({self.n_inputs},), got {x.shape}")
        s = np.empty(self.n_nodes)
        for j in range(self.n_nodes):
            d = x - self.centres[:, j]
            s[j] = math.exp(-(d @ d) / (2.0 * self.widths[j] ** 2))
        return s


def network_table(net: RbfNetwork) -> tuple[dict, ...]:
    """The field table of a network (the keys of :func:`armctl.reference.fields.table`): the
    centres c_j (columns) and the widths b_j >= 1e-150 (kMinWidth), both finite."""
    common = {"unit": "1", "max": None, "min_inclusive": True, "max_inclusive": True,
              "allow_inf": False, "choices": None, "equation": "sec. 2.2", "settable": True,
              "type": "ndarray"}
    return (
        {**common, "name": "centres", "kind": "matrix", "default": net.centres.tolist(),
         "shape": net.centres.shape, "rule": "finite", "min": None,
         "doc": "centres c_j of the Gaussian nodes, one column per node"},
        {**common, "name": "widths", "kind": "vector", "default": net.widths.tolist(),
         "shape": net.widths.shape, "rule": f"finite and >= {_limits.MIN_WIDTH:g}",
         "min": _limits.MIN_WIDTH, "doc": "widths b_j of the Gaussian nodes"},
    )
