"""The summary plots of a sweep (``error_vs_<p>.png``, ``tracking_region.png``); see
:mod:`armctl.sweep`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from armctl import registry
from armctl.sweep_study import Study

#: Axis labels (with units) of the parameters in plots.
PARAMETER_LABELS = {
    "known_fraction": "known fraction of M, C, G (1)",
    "disturbance_scale": "disturbance scale (1)",
    "omega0_1": "exosystem state $\\omega_1(0)$ (1)",
    "omega0_2": "exosystem state $\\omega_2(0)$ (1)",
    "q0_1": "initial angle $q_1(0)$ (rad)",
    "q0_2": "initial angle $q_2(0)$ (rad)",
    "qd0_1": "initial velocity $\\dot q_1(0)$ (rad/s)",
    "qd0_2": "initial velocity $\\dot q_2(0)$ (rad/s)",
    "rate_hz": "control rate (Hz)",
    "n_nodes": "RBF node count N (1)",
}
#: The same in plain text, for --help.
PARAMETER_TEXT = {
    "known_fraction": "fraction of M, C, G the controller knows",
    "disturbance_scale": "factor on F and the amplitude of f_d",
    "omega0_1": "exosystem state omega_1(0)",
    "omega0_2": "exosystem state omega_2(0)",
    "q0_1": "initial angle q_1(0) in rad",
    "q0_2": "initial angle q_2(0) in rad",
    "qd0_1": "initial velocity of joint 1 in rad/s",
    "qd0_2": "initial velocity of joint 2 in rad/s",
    "rate_hz": "control rate in Hz (dt = 1/rate)",
    "n_nodes": "RBF node count N (adaptive controllers only)",
}
CONTROLLER_LABELS = {name: s.label for name, s in registry.REGISTRY.items()}


def _param_axis(ax, which: str, p: str, values) -> None:
    """Label, scale and ticks of a parameter axis: the swept values as ticks when few."""
    set_label = ax.set_xlabel if which == "x" else ax.set_ylabel
    set_label(PARAMETER_LABELS.get(p, p))
    axis = ax.xaxis if which == "x" else ax.yaxis
    vals = np.unique(np.asarray(values, dtype=float))
    if p == "rate_hz":
        (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    if 1 < len(vals) <= 8:
        from matplotlib.ticker import FixedLocator, NullLocator

        axis.set_major_locator(FixedLocator(vals))
        axis.set_minor_locator(NullLocator())
        axis.set_major_formatter(lambda v, _pos: f"{v:g}")


def plot_summary(table, study: Study, out: str | Path) -> list[Path]:
    """Error against each swept parameter per controller (``error_vs_<p>.png``), and where
    each controller tracks (``tracking_region.png``: green where
    :func:`armctl.metrics.tracks` holds, red where it does not, with the reason in the
    legend). Returns the files written."""
    from matplotlib.figure import Figure

    dpi = 150
    out = Path(out)
    files = []
    swept = [p for p in study.swept if p in table and table[p].nunique() > 1]
    err = table[["max_abs_e1", "max_abs_e2"]].max(axis=1)
    colours = {c: registry.colour(c) for c in study.controllers}
    markers = dict(zip(study.controllers, "osD^v<>ph*"))
    tol = f"{study.track_tol:g} rad, {study.track_tau:g} N·m"
    for p in swept:
        fig = Figure(figsize=(8.0, 4.8), dpi=dpi)
        fig.subplots_adjust(left=0.11, right=0.7, bottom=0.12, top=0.9)
        ax = fig.subplots()
        ax.grid(True, lw=0.4, alpha=0.5)
        for c in study.controllers:
            name = registry.label(c)
            sel = (table["controller"] == c) & table["tracks"]
            if sel.any():
                ax.scatter(table.loc[sel, p], err[sel], s=16, label=f"{name}: tracks",
                           color=colours[c], marker=markers[c], alpha=0.8)
            lost = (table["controller"] == c) & ~table["tracks"] & np.isfinite(err)
            if lost.any():
                ax.scatter(table.loc[lost, p], err[lost], s=22, marker="x", color=colours[c],
                           label=f"{name}: does not track ({int(lost.sum())})")
            failed = (table["controller"] == c) & ~np.isfinite(err)
            if failed.any():
                ax.plot([], [], " ", label=f"{name}: {int(failed.sum())} run(s) stopped")
        if np.any(np.isfinite(err) & (err > 0)):
            ax.set_yscale("log")
        ax.axhline(study.track_tol, color="k", lw=0.8, ls=":", label="tracking tolerance")
        _param_axis(ax, "x", p, table[p])
        ax.set_ylabel(f"max |e| over t ≥ {study.t_from:g} s, worse joint (rad)")
        ax.set_title(f"tracking error against {PARAMETER_LABELS.get(p, p).split(' (')[0]}",
                     fontsize=10)
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
        path = out / f"error_vs_{p}.png"
        fig.savefig(path, dpi=dpi)
        files.append(path)

    n = len(study.controllers)
    fig = Figure(figsize=(max(3.0 * n, 6.0), 3.8), dpi=dpi)
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.2, top=0.8, wspace=0.35)
    axes = fig.subplots(1, n, squeeze=False, sharex=True, sharey=True)
    for ax, c in zip(axes[0], study.controllers):
        ax.grid(True, lw=0.4, alpha=0.5)
        sub = table[table["controller"] == c]
        ok = sub["tracks"].to_numpy(bool)
        if len(swept) >= 2:
            x, y = sub[swept[0]].to_numpy(), sub[swept[1]].to_numpy()
            ax.scatter(x[ok], y[ok], s=18, color="tab:green", label="tracks")
            ax.scatter(x[~ok], y[~ok], s=22, marker="x", color="tab:red",
                       label="does not track")
            _param_axis(ax, "x", swept[0], table[swept[0]])
            _param_axis(ax, "y", swept[1], table[swept[1]])
        elif len(swept) == 1:
            g = sub.groupby(swept[0])["tracks"].mean()
            ax.plot(g.index, g.to_numpy(), "o-", color="tab:green")
            _param_axis(ax, "x", swept[0], table[swept[0]])
            ax.set_ylabel("fraction of runs that track (1)")
            ax.set_ylim(-0.05, 1.05)
        else:
            ax.bar(["tracks", "does not"], [ok.sum(), (~ok).sum()],
                   color=["tab:green", "tab:red"])
            ax.set_ylabel("runs (1)")
        ax.set_title(registry.label(c), fontsize=9)
    if len(swept) >= 2:
        axes[0][0].legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.12),
                          ncols=2, frameon=False)
    fig.suptitle(f"where each controller tracks (late max |e| and max |τ| within {tol})",
                 fontsize=10)
    path = out / "tracking_region.png"
    fig.savefig(path, dpi=dpi)
    files.append(path)
    return files

