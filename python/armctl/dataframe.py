"""A :class:`~armctl.SimulationResult` as a pandas DataFrame in long ("tidy") form.

One row per sample and scalar signal, columns ``time, signal, value`` — the shape
python-control's time responses take in ``to_pandas`` users' hands before plotting with
seaborn or grouping with pandas. 2-column signals are split per joint with the paper's
1-based names (``q`` -> ``q1, q2``; ``tau`` -> ``tau1, tau2``); scalar internals
(``theta_hat``, ``a_hat``, ...) keep their name. The wide form is one call away::

    wide = df.pivot(index="time", columns="signal", values="value")

The run's metadata (controller, implementation, status, failed_step, config) is kept in
``df.attrs``.
"""

from __future__ import annotations

import numpy as np

from armctl.simulation import SIGNALS

__all__ = ["to_dataframe", "signal_columns"]


def signal_columns(result, signals=None, include_internals: bool = True) -> dict:
    """The scalar columns of a result by name, in order: ``{"q1": array, "q2": array, ...}``.

    ``signals`` selects arrays by name (``"q"``, ``"tau"``, ``"theta_hat"``, ...; default all
    but ``t``); ValueError names an unknown one.
    """
    available = {name: getattr(result, name) for name in SIGNALS if name != "t"}
    if include_internals:
        available.update(result.internals)
    names = list(available) if signals is None else list(signals)
    out: dict[str, np.ndarray] = {}
    for name in names:
        if name not in available:
            raise ValueError(f"signals: unknown signal {name!r} (known: {', '.join(available)})")
        a = np.asarray(available[name], dtype=float)
        if a.ndim == 1:
            out[name] = a
        elif a.ndim == 2:
            for j in range(a.shape[1]):
                out[f"{name}{j + 1}"] = a[:, j]
        else:
            raise ValueError(f"signals: {name!r} has shape {a.shape}, expected (n,) or (n, k)")
    return out


def to_dataframe(result, signals=None, include_internals: bool = True):
    """Long-form DataFrame of a run: columns ``time`` (float64, s), ``signal`` (categorical,
    in :func:`signal_columns` order), ``value`` (float64); signal-major row order."""
    import pandas as pd

    cols = signal_columns(result, signals, include_internals)
    t = np.asarray(result.t, dtype=float)
    n = len(t)
    names = list(cols)
    codes = np.repeat(np.arange(len(names), dtype=np.int32), n)
    df = pd.DataFrame({
        "time": np.tile(t, len(names)),
        "signal": pd.Categorical.from_codes(codes, categories=names),
        "value": np.concatenate([cols[k] for k in names]) if names else np.empty(0),
    })
    df.attrs.update({
        "controller": result.controller,
        "implementation": result.implementation,
        "status": result.status,
        "failed_step": int(result.failed_step),
        "config": result.config,
    })
    return df
