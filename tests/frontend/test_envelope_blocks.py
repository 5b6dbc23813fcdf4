"""minmax_envelope's two paths (views of the full blocks for an all-finite signal, padded
copies when a signal holds NaN or an infinity) keep exactly the samples of the definition:
per block of ceil(n / n_columns) samples the first smallest and the first largest, plus the
first and last sample, in time order."""

from __future__ import annotations

import numpy as np
import pytest
from armctl import plots


def _by_definition(t, x, n_columns):
    n = len(t)
    if n <= 2 * n_columns:
        return t, x
    k = -(-n // n_columns)
    x2 = x.reshape(n, -1)
    keep = {0, n - 1}
    for j in range(x2.shape[1]):
        for start in range(0, n, k):
            block = x2[start:start + k, j]
            lo = np.where(np.isfinite(block), block, np.inf)
            hi = np.where(np.isfinite(block), block, -np.inf)
            keep |= {start + int(np.argmin(lo)), start + int(np.argmax(hi))}
            keep |= {start + int(i) for i in np.flatnonzero(~np.isfinite(block))}
    idx = np.array(sorted(keep))
    return t[idx], x[idx]


@pytest.mark.parametrize("n", [2161, 3000, 20001, 20000])
@pytest.mark.parametrize("kind", ["finite", "ties", "nonfinite"])
@pytest.mark.parametrize("shape", [1, 2])
def test_envelope_equals_its_definition(n, kind, shape):
    rng = np.random.default_rng(n)
    x = rng.standard_normal((n, shape))
    if kind == "ties":
        x = np.round(x)  # equal values in a block: the first one is kept
    if kind == "nonfinite":
        x[n // 3, 0], x[n - 1, -1] = np.nan, -np.inf
    x = x[:, 0] if shape == 1 else x
    t = np.arange(n) * 1e-3
    for cols in (7, 1080):
        td, xd = plots.minmax_envelope(t, x, cols)
        te, xe = _by_definition(t, x, cols)
        assert np.array_equal(td, te)
        assert np.array_equal(xd, xe, equal_nan=True)
