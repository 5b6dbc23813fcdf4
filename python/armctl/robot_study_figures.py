"""Figures of the Panda study (armctl.robot_study): one per controller (per-joint |e| on a log
axis and |tau| against the Panda's limits, both plants, nominal case) and one comparison figure
(max |e| and max |tau| / limit per controller, plant and case). Built on matplotlib's
``Figure`` (no pyplot state), 150 dpi."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from armctl.robot_study import CONTROLLERS, LABELS, PLANTS

DPI = 150
_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"]


def _thin(t, x, rows: int = 500):
    """Every k-th row so that a 10 s run at 1 kHz draws about ``rows`` points per line."""
    k = max(1, len(t) // rows)
    return t[::k], x[::k]


def controller_figure(name: str, runs: dict, case: str = "nominal") -> Figure:
    """Two rows (|e_i| on a log axis, |tau_i| with the limits dashed) by one column per plant,
    for the controller ``name``; ``runs`` maps "controller/plant/case" to run_one's arrays."""
    fig = Figure(figsize=(8.0, 4.8), dpi=DPI)
    axes = fig.subplots(2, len(PLANTS), sharex=True, squeeze=False)
    for col, plant in enumerate(PLANTS):
        run = runs.get(f"{name}/{plant}/{case}")
        ax_e, ax_t = axes[0, col], axes[1, col]
        ax_e.set_title(f"{plant} plant", fontsize=9)
        if run is not None:
            t, e = _thin(run["t"], np.abs(run["q"] - run["xd"]))
            _, tau = _thin(run["t"], np.abs(run["tau"]))
            for i in range(e.shape[1]):
                c = _COLOURS[i % len(_COLOURS)]
                ax_e.semilogy(t, np.maximum(e[:, i], 1e-8), lw=0.7, color=c, label=f"joint {i + 1}")
                ax_t.plot(t, tau[:, i], lw=0.7, color=c)
            for lim in np.unique(run["tau_max"]):
                ax_t.axhline(lim, color="k", ls="--", lw=0.8)
        ax_e.set_ylabel("|q_i − x_d,i| (rad)")
        ax_t.set_ylabel("|τ_i| (N·m)")
        ax_t.set_xlabel("t (s)")
        for ax in (ax_e, ax_t):
            ax.grid(True, lw=0.4, alpha=0.5)
    axes[0, 0].legend(fontsize=6, ncol=4, loc="lower left")
    fig.suptitle(f"Panda, {LABELS[name]}, 60 % nominal model ({case} case), 1 kHz; "
                 "dashed: torque limits", fontsize=10)
    fig.subplots_adjust(left=0.1, right=0.98, top=0.9, bottom=0.1, hspace=0.15, wspace=0.25)
    return fig


def comparison_figure(results: dict) -> Figure:
    """Max |e| over the tail (worst joint, log axis) and max |tau| / limit (worst joint) for
    every controller, plant and case."""
    fig = Figure(figsize=(9.0, 4.0), dpi=DPI)
    ax_e, ax_t = fig.subplots(1, 2, squeeze=True)
    combos = [(p, c) for p in PLANTS for c in ("nominal", "payload")]
    width = 0.8 / len(combos)
    x = np.arange(len(CONTROLLERS))
    rows = {(r["controller"], r["plant"], r["case"]): r for r in results["runs"]}
    for j, (plant, case) in enumerate(combos):
        e = [max(rows[(n, plant, case)]["max_e"]) if (n, plant, case) in rows else np.nan
             for n in CONTROLLERS]
        tr = [max(rows[(n, plant, case)]["max_tau_ratio"]) if (n, plant, case) in rows
              else np.nan for n in CONTROLLERS]
        off = x - 0.4 + width * (j + 0.5)
        ax_e.bar(off, e, width, label=f"{plant}, {case}", color=_COLOURS[j])
        ax_t.bar(off, tr, width, color=_COLOURS[j])
    ax_e.set_yscale("log")
    ax_e.set_ylabel("max |e_i| over the last 5 s, worst joint (rad)")
    ax_t.set_ylabel("max |τ_i| / τ_max,i, worst joint (1)")
    ax_t.axhline(1.0, color="k", ls="--", lw=0.8)
    for ax in (ax_e, ax_t):
        ax.set_xticks(x)
        ax.set_xticklabels([LABELS[n] for n in CONTROLLERS], rotation=20, fontsize=7)
        ax.set_xlabel("controller")
        ax.grid(True, axis="y", lw=0.4, alpha=0.5)
    ax_e.legend(fontsize=6)
    fig.suptitle("Panda at 1 kHz: tracking and torque against the limits", fontsize=10)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.9, bottom=0.22, wspace=0.3)
    return fig


def figures(results: dict, runs: dict) -> list[tuple[str, Figure]]:
    """(file name, figure) of every figure of the study."""
    out = [(f"robots_{name}.png", controller_figure(name, runs)) for name in CONTROLLERS]
    out.append(("robots_comparison.png", comparison_figure(results)))
    return out


def _shrink(path: Path) -> None:
    """Re-save the PNG with an adaptive 128-colour palette (the docs' figures stay <= 150 kB;
    the lines' colours are kept)."""
    from PIL import Image

    with Image.open(path) as im:
        small = im.convert("RGB").quantize(colors=128)
    small.save(path, optimize=True)


def write_figures(results: dict, runs: dict, folder: Path) -> list[Path]:
    """Writes :func:`figures` into ``folder`` (PNG, 150 dpi); returns the paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for fname, fig in figures(results, runs):
        path = folder / fname
        fig.savefig(path, dpi=DPI)
        _shrink(path)
        paths.append(path)
    return paths
