"""A :class:`~armctl.SimulationResult` as a pandas DataFrame, wide or long, and its plot.

**Wide** (:func:`to_pandas`, ``SimulationResult.to_pandas()``), the shape of python-control's
``TimeResponseData.to_pandas()``: one row per sample, a ``time`` column (s) first, then one
column per scalar signal. Like python-control's default signal labels (``u[0]``, ``y[0]``,
``x[0]``), the entry i of a vector signal is ``name[i]``, 0-based: ``q[0], q[1]`` are joints 1
and 2 of q; scalar internals (``theta_hat``, ``a_hat``, ...) keep their name. A 10 kHz, 20 s
run is 200,001 rows.

**Long** ("tidy", :func:`to_pandas_long`, ``SimulationResult.to_pandas_long()``): one row per
sample and scalar signal, columns ``time, signal, value``, the joints with the paper's 1-based
names (``q`` -> ``q1, q2``; ``tau`` -> ``tau1, tau2``) — the form seaborn and ``groupby``
take. It is ``n_signals`` times longer than the wide form. ``to_dataframe`` is its former
name, kept as a deprecated alias.

Both keep the run's metadata (controller, implementation, status, failed_step, config) in
``df.attrs``. :func:`plot` draws the tracking error and the torque of each joint.
"""

from __future__ import annotations

import warnings

import numpy as np

from armctl.simulation import SIGNALS

__all__ = ["to_pandas", "to_pandas_long", "to_dataframe", "signal_columns", "plot"]


def _arrays(result, signals, include_internals: bool) -> dict:
    available = {name: getattr(result, name) for name in SIGNALS if name != "t"}
    if include_internals:
        available.update(result.internals)
    if isinstance(signals, str):
        signals = [signals]
    names = list(available) if signals is None else list(signals)
    out = {}
    for name in names:
        if name not in available:
            raise ValueError(f"signals: unknown signal {name!r} (known: {', '.join(available)})")
        a = np.asarray(available[name], dtype=float)
        if a.ndim not in (1, 2):
            raise ValueError(f"signals: {name!r} has shape {a.shape}, expected (n,) or (n, k)")
        out[name] = a
    return out


def signal_columns(result, signals=None, include_internals: bool = True,
                   style: str = "paper") -> dict:
    """The scalar columns of a result by name, in order.

    ``signals`` selects arrays by name (``"q"``, ``"tau"``, ``"theta_hat"``, ...; default all
    but ``t``); ValueError names an unknown one. ``style="paper"`` names entry j of a vector
    ``q1, q2`` (1-based, the long form's names); ``style="control"`` names it ``q[0], q[1]``
    (0-based, python-control's labels, the wide form's names).
    """
    if style not in ("paper", "control"):
        raise ValueError(f"style: expected 'paper' or 'control', got {style!r}")
    out: dict[str, np.ndarray] = {}
    for name, a in _arrays(result, signals, include_internals).items():
        if a.ndim == 1:
            out[name] = a
        else:
            for j in range(a.shape[1]):
                out[f"{name}{j + 1}" if style == "paper" else f"{name}[{j}]"] = a[:, j]
    return out


def _attrs(df, result):
    df.attrs.update({
        "controller": result.controller,
        "implementation": result.implementation,
        "status": result.status,
        "failed_step": int(result.failed_step),
        "config": result.config,
    })
    return df


def to_pandas(result, signals=None, include_internals: bool = True):
    """Wide DataFrame of a run, as python-control's ``TimeResponseData.to_pandas()``:
    column ``time`` (float64, s), then one float64 column per scalar signal (``q[0]``,
    ``q[1]``, ``qd[0]``, ..., ``tau[1]``, ..., then the internals), one row per sample."""
    import pandas as pd

    cols = signal_columns(result, signals, include_internals, style="control")
    data = {"time": np.asarray(result.t, dtype=float)}
    data.update(cols)
    return _attrs(pd.DataFrame(data), result)


def to_pandas_long(result, signals=None, include_internals: bool = True):
    """Long-form DataFrame of a run: columns ``time`` (float64, s), ``signal`` (categorical,
    in :func:`signal_columns` order, paper names ``q1, q2``), ``value`` (float64);
    signal-major row order."""
    import pandas as pd

    cols = signal_columns(result, signals, include_internals, style="paper")
    t = np.asarray(result.t, dtype=float)
    n = len(t)
    names = list(cols)
    codes = np.repeat(np.arange(len(names), dtype=np.int32), n)
    df = pd.DataFrame({
        "time": np.tile(t, len(names)),
        "signal": pd.Categorical.from_codes(codes, categories=names),
        "value": np.concatenate([cols[k] for k in names]) if names else np.empty(0),
    })
    return _attrs(df, result)


def to_dataframe(result, signals=None, include_internals: bool = True):
    """Deprecated name of :func:`to_pandas_long` (the long form)."""
    warnings.warn("to_dataframe() is the long form and is now called to_pandas_long(); "
                  "to_pandas() gives the wide form (time column, one column per signal)",
                  DeprecationWarning, stacklevel=3)
    return to_pandas_long(result, signals=signals, include_internals=include_internals)


def plot(result, *, t_from: float | None = None, figsize=(8.0, 5.5)):
    """The tracking error e = q − x_d (rad) and the torque τ (N·m) of each joint against
    time, one panel per quantity (joints 1 and 2 as two lines), from ``t_from`` (s; default
    the whole run). Returns the matplotlib Figure (not shown; ``fig.savefig(...)``, or it
    displays in a notebook)."""
    import matplotlib.pyplot as plt

    t = np.asarray(result.t, dtype=float)
    if t_from is not None:
        if isinstance(t_from, bool) or not isinstance(t_from, (int, float)) \
                or not np.isfinite(t_from):
            raise ValueError(f"t_from: expected a finite number of seconds, got {t_from!r}")
        mask = t >= t_from
        if not mask.any():
            raise ValueError(f"t_from: {t_from:g} s is after the end of the run "
                             f"({t[-1] if len(t) else 0:g} s)")
    else:
        mask = np.ones(len(t), bool)
    fig, (ax_e, ax_tau) = plt.subplots(2, 1, sharex=True, figsize=figsize,
                                       constrained_layout=True)
    err, tau = np.asarray(result.error)[mask], np.asarray(result.tau)[mask]
    for j, style in enumerate(("-", "--")):
        ax_e.plot(t[mask], err[:, j], style, lw=1.0, label=f"joint {j + 1}")
        ax_tau.plot(t[mask], tau[:, j], style, lw=1.0, label=f"joint {j + 1}")
    ax_e.set_ylabel("tracking error e = q − x_d (rad)")
    ax_tau.set_ylabel("torque τ (N·m)")
    ax_tau.set_xlabel("time t (s)")
    for ax in (ax_e, ax_tau):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    rate = 1.0 / result.config["dt"] if result.config.get("dt") else float("nan")
    fig.suptitle(f"{result.controller} ({result.implementation}) at {rate:g} Hz: "
                 f"{result.status}")
    return fig
