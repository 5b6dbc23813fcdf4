"""The vectorised metrics of :func:`armctl.metrics.summarize` (one min/max pass per signal, the
tracking error computed once, windows as slices of the time-ordered samples) give the values of
their definitions, written out here the plain way (a boolean mask per window, max |x| of every
signal), including runs with a NaN or an infinity in a signal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from armctl import metrics, simulate


def _plain_windows(result, window=metrics.WINDOW):
    t, e = result.t, result.q - result.xd
    out, start = [], 0.0
    while start < t[-1] - 1e-9:
        stop = start + window
        m = (t >= start - 1e-9) & (t < stop - 1e-9)
        if stop >= t[-1] - 1e-9:
            m = t >= start - 1e-9
        if m.any():
            out.append({"from": start, "to": min(stop, float(t[-1])),
                        "max_abs_e": [float(v) for v in np.max(np.abs(e[m]), axis=0)]})
        start = stop
    return out


def _plain_peak_and_bounded(result, bound):
    arrays = [np.asarray(v, dtype=float) for v in result.signals().values()]
    arrays = [a for a in arrays if a.size]
    peaks = [float(np.max(np.abs(a))) for a in arrays]
    peak = 0.0
    for p in peaks:  # NaN peaks are passed over, as max() does
        peak = max(peak, p)
    bounded = result.ok and all(bool(np.all(np.isfinite(a))) and p < bound
                                for a, p in zip(arrays, peaks))
    return peak, bounded


def _corrupt(result, how):
    if how == "nan":
        result.tau[5, 0] = np.nan
    elif how == "inf":
        result.q[9, 1] = np.inf
    elif how == "-inf":
        result.internals["theta_hat"][100] = -np.inf
    elif how == "large":
        result.tau[50, 1] = -2e6  # a negative peak: |min| > max
    return result


@pytest.mark.parametrize("how", ["none", "nan", "inf", "-inf", "large"])
@pytest.mark.parametrize("duration", [7.3, 10.0])
def test_summarize_matches_the_plain_definitions(how, duration):
    r = _corrupt(simulate(controller="backstepping", dt=1e-3, duration=duration), how)
    s = metrics.summarize(r, t_from=5.0)
    peak, bounded = _plain_peak_and_bounded(r, metrics.BOUND)
    assert s["bounded"] is bounded
    assert s["bounded"] == (how == "none")
    assert s["max_abs_signal"] == peak
    if how == "large":
        assert s["max_abs_signal"] == 2e6
    assert s["windows"] == _plain_windows(r)
    assert len(s["windows"]) == math.ceil(duration / metrics.WINDOW - 1e-9)
    assert metrics.is_bounded(r, metrics.BOUND) is bounded
    assert metrics.max_abs_signal(r) == peak
