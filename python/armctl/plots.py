"""The figures of the simulation study (sec. 4, Figs. 3-13), drawn headless with matplotlib.

Each figure is a bare :class:`matplotlib.figure.Figure` rendered by the Agg canvas, so nothing
here touches pyplot's global backend or needs a display. One function per paper figure, in the
paper's order; :func:`figures_for` draws the whole set for one run, and
:func:`error_comparison` the figure the paper lacks (‖e‖ of every run on log axes).

One style for all of them (:data:`DPI`, :data:`FIGSIZE`): every axis carries a label with its
SI unit in parentheses ("(1)" for a dimensionless quantity), every joint gets its own panel
where one joint's signal would hide the other's, tracking errors get a log-scale panel of
|e| so a steady-state error of millirad stays visible next to the initial 0.3 rad, and
legends sit outside the data area.

A 10 kHz, 20 s run has 200,001 samples per signal, far more than a figure has pixel columns.
Every curve goes through :func:`minmax_envelope` first: per pixel column it keeps the smallest
and the largest sample, in time order, so the drawn line covers exactly the band the full
signal would cover (chattering stays visible as a band) at a fraction of the drawing cost.
matplotlib itself is imported when the first figure is drawn (:data:`MATPLOTLIB_MODULES`), not
with this module, so the command line starts without it. Drawing many figures in turn,
:func:`reusing_figures` recycles one figure per layout (its axes,
ticks, Agg canvas and renderer with its text caches), with the same pixels as new figures at
about a fifth less CPU time. PNGs are written by :mod:`armctl.png` (the pixels savefig would
write, without Pillow's per-row filter search).

The paper's own numbering repeats "Fig. 11" for the FV adaptive parameters; here that figure
is "Fig. 12b" (between Fig. 12 and Fig. 13, where the paper places it).
"""

from __future__ import annotations

from collections.abc import Iterable
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # matplotlib is imported when the first figure is drawn (see _new)
    from matplotlib.figure import Figure

from armctl import registry
from armctl.output import rate_label, rate_tag  # noqa: F401  (part of this module's API)
from armctl.registry import PAPER_CONTROLLERS, PRESET_COLOURS, REGISTRY

#: The matplotlib modules a figure needs (the figure, the Agg canvas that writes the PNG),
#: imported on first use; :mod:`armctl.paper` imports them ahead on a thread.
MATPLOTLIB_MODULES = ("matplotlib.figure", "matplotlib.backends.backend_agg")
#: Resolution of every written figure (dots per inch).
DPI = 150
#: Default figure size (inches): 1080 x 690 px at :data:`DPI`.
FIGSIZE = (7.2, 4.6)
JOINT_COLOURS = ("tab:blue", "tab:orange")
REF_STYLE = {"color": "k", "ls": "--", "lw": 1.0}
LEGEND = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": 8,
          "borderaxespad": 0.0, "frameon": False}
#: Floor of log-scale error panels (rad): values below are drawn at the floor.
LOG_FLOOR = 1e-7


# --------------------------------------------------------------------------------------------
# decimation


def minmax_envelope(t, x, n_columns: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduces the samples ``(t, x)`` to at most about ``2 * n_columns`` points: the samples
    are cut into ``n_columns`` consecutive blocks of equal length (equal time spans for the
    uniformly sampled runs here) and each block keeps its smallest and its largest sample,
    each at its own sample time and in time order.

    A line through the result covers, in every block, the same vertical band as a line
    through all samples, so spikes and chattering survive as a band; the first and last
    samples are kept. ``x`` is (n,) or (n, k) (each column reduced on its own, then the
    union of kept indices used so all columns share the returned times). A non-finite
    sample is kept (matplotlib breaks the line there). Signals with at most
    ``2 * n_columns`` samples are returned unchanged.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    n = len(t)
    if n_columns < 1:
        raise ValueError(f"n_columns: must be at least 1, got {n_columns}")
    if x.shape[0] != n:
        raise ValueError(f"x: expected {n} samples like t, got {x.shape[0]}")
    if n <= 2 * n_columns:
        return t, x
    k = -(-n // n_columns)  # block length
    n_blocks = -(-n // k)
    pad = n_blocks * k - n
    x2 = x.reshape(n, -1)
    base = np.arange(n_blocks) * k
    keep = [np.array([0, n - 1])]
    n_full = n // k  # blocks of k samples; a shorter last block when pad > 0
    for j in range(x2.shape[1]):
        xj = x2[:, j]
        finite = np.isfinite(xj)
        if finite.all():  # the usual case: views of the full blocks, no padded copies
            full = xj[:n_full * k].reshape(n_full, k)
            lo_i, hi_i = np.argmin(full, axis=1), np.argmax(full, axis=1)
            if pad:
                last = xj[n_full * k:]
                lo_i = np.append(lo_i, np.argmin(last))
                hi_i = np.append(hi_i, np.argmax(last))
            keep += [base + lo_i, base + hi_i]
            continue
        lo = np.concatenate([np.where(finite, xj, np.inf), np.full(pad, np.inf)])
        hi = np.concatenate([np.where(finite, xj, -np.inf), np.full(pad, -np.inf)])
        keep.append(base + np.argmin(lo.reshape(n_blocks, k), axis=1))
        keep.append(base + np.argmax(hi.reshape(n_blocks, k), axis=1))
        if not finite.all():
            keep.append(np.flatnonzero(~finite))
    idx = np.unique(np.concatenate(keep))
    idx = idx[idx < n]
    return t[idx], x[idx]


def _columns(fig: Figure) -> int:
    """Pixel columns of a full-width axis of ``fig``."""
    return int(fig.get_figwidth() * fig.dpi)


def _plot(ax, t, x, **kw):
    """``ax.plot`` of the min/max envelope of (t, x) at the figure's pixel columns."""
    td, xd = minmax_envelope(t, x, _columns(ax.figure))
    return ax.plot(td, xd, **kw)


# --------------------------------------------------------------------------------------------
# layout


CONTROLLER_NAMES = {name: s.title for name, s in REGISTRY.items()}


def _title(fig: Figure, number: str, what: str, result) -> None:
    name = CONTROLLER_NAMES.get(result.controller, result.controller)
    if result.config.get("hardened"):
        name += ", hardened"
    status = "" if result.ok else f" — run stopped: {result.status} at t = {result.t[-1]:.3g} s"
    prefix = f"Fig. {number}: " if number else ""
    fig.suptitle(f"{prefix}{what} — {name}, {rate_label(result.config['dt'])}{status}",
                 fontsize=10)


#: Fixed margins (figure fractions) for every figure: room on the right for the legends.
#: Fixed rather than matplotlib's constrained layout, which draws each figure twice.
MARGINS = {"left": 0.1, "right": 0.8, "bottom": 0.09, "top": 0.9, "hspace": 0.3,
           "wspace": 0.3}


#: Figures kept for reuse by layout while :func:`reusing_figures` is active (else None).
_REUSE: dict | None = None


@contextmanager
def reusing_figures():
    """Within this block every figure function draws on a recycled figure of the same layout
    (rows, columns, size) when one was drawn before in the block, instead of a new one.

    Creating the axes and their tick objects is a third of a figure's cost; a recycled figure
    keeps them (and its canvas, whose renderer caches the text layout) and loses only its
    curves, legends, titles and labels, so the next figure is drawn with exactly the pixels a
    new figure would have (``tests/frontend/test_outputs.py`` compares the PNGs). Only for
    draw-then-save use: a figure function returns the same object for every figure of one
    layout, so save each figure before drawing the next."""
    global _REUSE
    previous, _REUSE = _REUSE, {}
    try:
        yield
    finally:
        _REUSE = previous


def _recycle(fig: Figure, nrows: int, ncols: int):
    """Strips a figure of :func:`_new` back to what :func:`_new` returns: its axes with
    grids and x labels, but no curves, legends, titles, y labels or suptitle."""
    fig.subplots_adjust(**MARGINS)
    if fig._suptitle is not None:
        fig._suptitle.set_text("")
    axes = np.array(fig.axes, dtype=object).reshape(nrows, ncols)
    for ax in axes.flat:
        for line in list(ax.lines):
            line.remove()
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        ax.set_title("")
        ax.set_ylabel("")
        if ax.get_yscale() != "linear":
            ax.set_yscale("linear")
        ax.relim()
    return axes


def _new(nrows: int = 1, ncols: int = 1, figsize=FIGSIZE, sharex: bool = True):
    key = (nrows, ncols, tuple(figsize), sharex)
    if _REUSE is not None and key in _REUSE:
        fig = _REUSE[key]
        return fig, _recycle(fig, nrows, ncols)
    # here, so `import armctl.plots` stays light
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=DPI)
    # the Agg canvas from the start: savefig then draws on it instead of a new canvas per
    # save, so a recycled figure keeps its renderer, whose text-metrics and mathtext caches
    # are keyed by the renderer
    FigureCanvasAgg(fig)
    fig.subplots_adjust(**MARGINS)
    axes = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
    for ax in axes.flat:
        ax.grid(True, lw=0.4, alpha=0.5)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    for ax in axes[:-1].flat:
        # an empty x label (the rows above the last, sharing its time axis): a fixed position
        # spares matplotlib placing it below tick labels it recomputes for that at every draw
        ax.xaxis.set_label_coords(0.5, 0.0)
    if _REUSE is not None:
        _REUSE[key] = fig
    return fig, axes


def _panel_title(ax, text: str) -> None:
    """A panel title at the top of the axes (``y=1``): where matplotlib would put it for
    these panels (no tick labels or offset text above them), without the search for what it
    could overlap that an automatic position costs at every draw."""
    ax.set_title(text, fontsize=9, y=1.0)


def _sub(symbol: str, index) -> str:
    """TeX of ``symbol`` with a joint index: 'e' -> 'e_{1}', 'z_2' -> 'z_{2,1}'."""
    if "_" in symbol:
        base, sub = symbol.split("_", 1)
        return f"{base}_{{{sub.strip('{}')},{index}}}"
    return f"{symbol}_{{{index}}}"


def _per_joint(axes, t, x, symbol: str, unit: str) -> None:
    """One panel per joint (own y-scale), the joint named in the axis label."""
    for i in range(2):
        ax = axes[i]
        _plot(ax, t, x[:, i], color=JOINT_COLOURS[i], lw=0.8)
        ax.set_ylabel(f"${_sub(symbol, i + 1)}$ ({unit})")


def _log_abs(ax, t, x, symbol: str, unit: str) -> None:
    """|x_i| of both joints on a log axis (floor :data:`LOG_FLOOR`), joints by line style."""
    for i, ls in enumerate(("-", "--")):
        _plot(ax, t, np.maximum(np.abs(x[:, i]), LOG_FLOOR), color=JOINT_COLOURS[i], lw=0.8,
              ls=ls, label=f"$|{_sub(symbol, i + 1)}|$")
    ax.set_yscale("log")
    ax.set_ylabel(f"$|{_sub(symbol, 'i')}|$ ({unit}, log)")
    ax.legend(**LEGEND)


# --------------------------------------------------------------------------------------------
# the paper's figures


def states(result, number: str) -> Figure:
    """Figs. 3 and 9: q against x_d and q̇ against ẋ_d, per joint."""
    fig, axes = _new(2, 2, figsize=(8.4, 5.0))
    fig.subplots_adjust(right=0.97)  # no legend: solid and dashed are named in the title
    t = result.t
    for i in range(2):
        ax = axes[0, i]
        _plot(ax, t, result.q[:, i], color=JOINT_COLOURS[i], lw=1.2, label=f"$q_{i + 1}$")
        _plot(ax, t, result.xd[:, i], label=f"$x_{{d,{i + 1}}}$", **REF_STYLE)
        ax.set_ylabel(f"$q_{i + 1}$, $x_{{d,{i + 1}}}$ (rad)")
        _panel_title(ax, f"joint {i + 1}")
        ax = axes[1, i]
        _plot(ax, t, result.qd[:, i], color=JOINT_COLOURS[i], lw=1.2,
              label=f"$\\dot q_{i + 1}$")
        _plot(ax, t, result.xd_dot[:, i], label=f"$\\dot x_{{d,{i + 1}}}$", **REF_STYLE)
        ax.set_ylabel(f"$\\dot q_{i + 1}$, $\\dot x_{{d,{i + 1}}}$ (rad/s)")
    _title(fig, number, "states (solid) against the reference (dashed)", result)
    return fig


def _two_joint_signal(result, key: str):
    return result.tau if key == "tau" else np.asarray(result.internals[key])


def signal(result, number: str, key: str, symbol: str, unit: str, what: str) -> Figure:
    """Figs. 5, 8, 11, 13: one two-joint signal, one panel per joint (so one joint's
    chattering band cannot hide the other joint)."""
    fig, axes = _new(2, 1)
    _per_joint(axes[:, 0], result.t, _two_joint_signal(result, key), symbol, unit)
    _title(fig, number, what, result)
    return fig


def error_signal(result, number: str, key: str, symbol: str, unit: str, what: str) -> Figure:
    """Figs. 4 and 10: a tracking error per joint (linear), and |error| of both joints on a
    log axis so the steady-state error stays readable beside the initial transient."""
    fig, axes = _new(3, 1, figsize=(7.2, 5.8))
    x = _two_joint_signal(result, key)
    _per_joint(axes[:2, 0], result.t, x, symbol, unit)
    _log_abs(axes[2, 0], result.t, x, symbol, unit)
    _title(fig, number, what, result)
    return fig


def mu_estimate(result, number: str = "6") -> Figure:
    """Fig. 6: the lumped uncertainty μ (eq. 5) against its NN estimate ŴᵀS, per joint."""
    fig, axes = _new(2, 1)
    est = np.asarray(result.internals["nn_output"])
    for i in range(2):
        ax = axes[i, 0]
        _plot(ax, result.t, result.mu[:, i], color=JOINT_COLOURS[i], lw=1.2,
              label=f"$\\mu_{i + 1}$")
        _plot(ax, result.t, est[:, i], label=f"$(\\hat{{W}}{{}}^{{T}} S)_{i + 1}$", **REF_STYLE)
        ax.set_ylabel(f"$\\mu_{i + 1}$, $(\\hat{{W}}{{}}^{{T}} S)_{i + 1}$ (N·m)")
        ax.legend(**LEGEND)
    _title(fig, number, "μ and its RBF estimate", result)
    return fig


def bs_adaptive(result, number: str = "7") -> Figure:
    """Fig. 7: the adaptive parameters ‖Ŵ‖_F and θ̂ of the backstepping controller.

    Ŵᵀ S estimates μ (N·m) with S dimensionless, so Ŵ is in N·m; θ̂ enters τ as
    2 κ (θ̂ + ½) z2, beside a pure number, so it is dimensionless."""
    fig, axes = _new(2, 1)
    _plot(axes[0, 0], result.t, result.internals["W_norm"], color="tab:green", lw=1.2)
    axes[0, 0].set_ylabel("$\\|\\hat W\\|_F$ (N·m)")
    _plot(axes[1, 0], result.t, result.internals["theta_hat"], color="tab:purple", lw=1.2)
    axes[1, 0].set_ylabel("$\\hat\\theta$ (1)")
    _title(fig, number, "adaptive parameters", result)
    return fig


def _estimate_pair(result, number: str, what: str, ylabel: str, solid, dashed,
                   solid_lw: float = 1.2) -> Figure:
    """One panel of two curves, ``solid`` and ``dashed`` = (signal, colour, label); the
    dashed one 1.2 pt wide."""
    fig, axes = _new()
    ax = axes[0, 0]
    for (x, colour, label), style in ((solid, {"lw": solid_lw}),
                                      (dashed, {"lw": 1.2, "ls": "--"})):
        _plot(ax, result.t, x, color=colour, label=label, **style)
    ax.set_ylabel(ylabel)
    ax.legend(**LEGEND)
    _title(fig, number, what, result)
    return fig


def fv_bound(result, number: str = "12") -> Figure:
    """Fig. 12: ‖μ̄‖ (eq. 17) against its adaptive bound â φ."""
    return _estimate_pair(result, number, "$\\|\\bar\\mu\\|$ against $\\hat a\\varphi$",
                          "$\\|\\bar\\mu\\|$, $\\hat a\\,\\varphi$ (N·m)",
                          (np.linalg.norm(result.mu, axis=1), "tab:red", "$\\|\\bar\\mu\\|$"),
                          (result.internals["a_phi"], "tab:blue", "$\\hat a\\,\\varphi$"),
                          solid_lw=0.8)


def fv_adaptive(result, number: str = "12b") -> Figure:
    """The FV adaptive parameters â and θ̂ (the paper's second "Fig. 11").

    â φ bounds ‖μ̄‖ (N·m) with φ a pure number, and θ̂ bounds a disturbance term of τ, so both
    are in N·m."""
    return _estimate_pair(result, number, "adaptive parameters",
                          "$\\hat a$, $\\hat\\theta$ (N·m)",
                          (result.internals["a_hat"], "tab:blue", "$\\hat a$"),
                          (result.internals["theta_hat"], "tab:purple", "$\\hat\\theta$"))


def figure_specs(result) -> list[tuple[str, object]]:
    """The paper's figures for one run, in the paper's order, as (stem, draw) where
    ``draw(result)`` returns the figure (so each can be drawn on its own, e.g. in a worker)."""
    from functools import partial as p

    figure_set = REGISTRY[result.controller].figures if result.controller in REGISTRY \
        else "basic"
    if figure_set == "bs":
        return [
            ("fig03_bs_states", p(states, number="3")),
            ("fig04_bs_z1", p(error_signal, number="4", key="z1", symbol="z_1", unit="rad",
                              what="tracking error $z_1$")),
            ("fig05_bs_z2", p(signal, number="5", key="z2", symbol="z_2", unit="rad/s",
                              what="error $z_2$")),
            ("fig06_bs_mu", p(mu_estimate, number="6")),
            ("fig07_bs_adaptive", p(bs_adaptive, number="7")),
            ("fig08_bs_tau", p(signal, number="8", key="tau", symbol="\\tau", unit="N·m",
                               what="control torque")),
        ]
    if figure_set == "fv":
        return [
            ("fig09_fv_states", p(states, number="9")),
            ("fig10_fv_e", p(error_signal, number="10", key="e", symbol="e", unit="rad",
                             what="tracking error $e$")),
            ("fig11_fv_edot", p(signal, number="11", key="edot", symbol="\\dot e",
                                unit="rad/s", what="tracking error $\\dot e$")),
            ("fig12_fv_mu_bound", p(fv_bound, number="12")),
            ("fig12b_fv_adaptive", p(fv_adaptive, number="12b")),
            ("fig13_fv_tau", p(signal, number="13", key="tau", symbol="\\tau", unit="N·m",
                               what="control torque")),
        ]
    # controllers the paper does not have (baselines): states and torque, unnumbered
    c = result.controller
    return [(f"{c}_states", p(states, number="")),
            (f"{c}_tau", p(signal, number="", key="tau", symbol="\\tau", unit="N·m",
                           what="control torque"))]


def figures_for(result) -> list[tuple[str, Figure]]:
    """The paper's figures for one run, in the paper's order, as (stem, figure)."""
    return [(stem, draw(result)) for stem, draw in figure_specs(result)]


# --------------------------------------------------------------------------------------------
# the comparison figure


def run_label(r) -> str:
    """'FV, 1 kHz', 'FV hardened, 1 kHz', 'PD + gravity, 1 kHz' ..."""
    name = registry.label(r.controller)
    if r.config.get("hardened"):
        name += " hardened"
    return f"{name}, {rate_label(r.config['dt'])}"


_COMPARISON_COLOURS = {name: s.colour for name, s in REGISTRY.items()}
_COMPARISON_COLOURS.update({f"{c}_{p}": colour for (c, p), colour in PRESET_COLOURS.items()})


def _comparison_key(r) -> str:
    spec = REGISTRY.get(r.controller)
    hardened = r.config.get("hardened") and spec is not None and "hardened" in spec.presets
    return f"{r.controller}_hardened" if hardened else r.controller


#: Size (inches) of the comparison figure.
COMPARISON_FIGSIZE = (8.4, 6.2)


def comparison_stand_in(r):
    """What :func:`error_comparison` draws of the run ``r``, small enough to send to another
    process: its controller and config, and ``t`` and ``error`` at only the samples the
    figure's envelope of ‖e‖ keeps. :func:`error_comparison` draws the stand-in with exactly
    the points (and pixels) of the run itself."""
    from types import SimpleNamespace

    norm = np.maximum(np.linalg.norm(r.error, axis=1), LOG_FLOOR)
    td, _ = minmax_envelope(r.t, norm, int(COMPARISON_FIGSIZE[0] * DPI))
    idx = np.searchsorted(r.t, td)  # the kept samples (t increases strictly)
    return SimpleNamespace(t=np.asarray(r.t)[idx], error=np.asarray(r.error)[idx],
                           controller=r.controller, config=dict(r.config))


def error_comparison(results: Iterable) -> Figure:
    """‖e‖ = ‖q − x_d‖ of every run on log axes (the figure the paper lacks).

    Top: the paper's two controllers at each of their rates (the rate by line style: the
    fastest rate a wide pale line, slower rates thin dark lines on top, so coincident curves
    stay visible). Bottom: every run at the slowest rate present — the rate real loops run —
    including the hardened FV and the baselines when given.
    """
    results = list(results)
    fig, axes = _new(2, 1, figsize=COMPARISON_FIGSIZE)
    fig.subplots_adjust(right=0.78)  # room for its longest labels ("computed torque, 1 kHz")
    paper = [r for r in results if r.controller in PAPER_CONTROLLERS
             and not r.config.get("hardened")]
    slow_dt = max(r.config["dt"] for r in results) if results else 1e-3
    fast_dt = min((r.config["dt"] for r in paper), default=slow_dt)
    top, bottom = axes[0, 0], axes[1, 0]
    for r in paper:
        fast = r.config["dt"] == fast_dt and fast_dt != slow_dt
        norm = np.maximum(np.linalg.norm(r.error, axis=1), LOG_FLOOR)
        _plot(top, r.t, norm, color=_COMPARISON_COLOURS[r.controller],
              lw=3.0 if fast else 0.9, alpha=0.35 if fast else 1.0, ls="-" if fast else "--",
              label=run_label(r), zorder=1 if fast else 2)
    styles = ("-", "--", "-.", ":")
    for k, r in enumerate(r for r in results if r.config["dt"] == slow_dt):
        norm = np.maximum(np.linalg.norm(r.error, axis=1), LOG_FLOOR)
        _plot(bottom, r.t, norm, color=_COMPARISON_COLOURS.get(_comparison_key(r), "k"),
              lw=1.0, ls=styles[k % len(styles)], label=run_label(r))
    _panel_title(top, "the paper's controllers at each control rate")
    _panel_title(bottom, f"every controller at {rate_label(slow_dt)}")
    for ax in (top, bottom):
        ax.set_yscale("log")
        ax.set_ylabel("$\\|e\\| = \\|q - x_d\\|$ (rad, log)")
        ax.legend(**LEGEND)
    fig.suptitle("Tracking error of the paper's scenario (not in the paper)", fontsize=10)
    return fig


def save(fig: Figure, out_dir: Path, stem: str, formats=("png",)) -> list[Path]:
    """Writes ``fig`` as ``out_dir/stem.<fmt>`` for each format; returns the paths."""
    from armctl import png

    paths = []
    for fmt in formats:
        path = Path(out_dir) / f"{stem}.{fmt}"
        if fmt == "png" and fig.dpi == DPI:
            # the pixels savefig would write, encoded without Pillow's per-row filter search
            # (armctl.png: 10 instead of 20 ms a figure, files about a tenth larger)
            png.write_figure(fig, path)
        else:
            fig.savefig(path, format=fmt, dpi=DPI)
        paths.append(path)
    return paths
