"""The figures of the simulation study (sec. 4, Figs. 3-13), drawn headless with matplotlib.

Each figure is a bare :class:`matplotlib.figure.Figure` rendered by the Agg canvas, so nothing
here touches pyplot's global backend or needs a display. One function per paper figure, in the
paper's order; :func:`paper_figures` draws the whole set for one control rate, and
:func:`error_comparison` the figure the paper lacks (‖e‖ of both controllers at both rates on
one log axis).

The paper's own numbering repeats "Fig. 11" for the FV adaptive parameters; here that figure
is "Fig. 12b" (between Fig. 12 and Fig. 13, where the paper places it).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

FIGSIZE = (7.0, 4.2)
DPI = 90
JOINT_COLOURS = ("tab:blue", "tab:orange")
REF_STYLE = {"color": "k", "ls": "--", "lw": 1.0}


def rate_label(dt: float) -> str:
    """'10 kHz', '1 kHz', '2.5 kHz', '500 Hz' for a control period dt (s)."""
    rate = 1.0 / dt
    if rate >= 1000:
        k = rate / 1000
        return f"{k:g} kHz"
    return f"{rate:g} Hz"


def rate_tag(dt: float) -> str:
    """File-name tag for a control period: '10kHz', '1kHz', '500Hz'."""
    return rate_label(dt).replace(" ", "")


def _title(fig: Figure, number: str, what: str, result) -> None:
    name = {"backstepping": "backstepping (sec. 3.1)", "fv": "FV (sec. 3.2)"}.get(
        result.controller, result.controller)
    status = "" if result.ok else f" — run stopped: {result.status} at t = {result.t[-1]:.3g} s"
    prefix = f"Fig. {number}: " if number else ""
    fig.suptitle(f"{prefix}{what} — {name}, {rate_label(result.config['dt'])}{status}",
                 fontsize=10)


def _new(nrows: int = 1, ncols: int = 1, figsize=FIGSIZE):
    fig = Figure(figsize=figsize, dpi=DPI, layout="constrained")
    axes = fig.subplots(nrows, ncols, sharex=True, squeeze=False)
    for ax in axes.flat:
        ax.grid(True, lw=0.4, alpha=0.5)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    return fig, axes


def _two_joint_lines(ax, t, x, symbol: str, unit: str) -> None:
    for i in range(2):
        ax.plot(t, x[:, i], color=JOINT_COLOURS[i], lw=1.0, label=f"${{{symbol}}}_{{{i + 1}}}$")
    ax.set_ylabel(f"${symbol}$ ({unit})")
    ax.legend(loc="upper right", fontsize=8)


def states(result, number: str) -> Figure:
    """Figs. 3 and 9: q against x_d and q̇ against ẋ_d, per joint."""
    fig, axes = _new(2, 2, figsize=(8.0, 5.0))
    t = result.t
    for i in range(2):
        ax = axes[0, i]
        ax.plot(t, result.q[:, i], color=JOINT_COLOURS[i], lw=1.2, label=f"$q_{i + 1}$")
        ax.plot(t, result.xd[:, i], label=f"$x_{{d,{i + 1}}}$", **REF_STYLE)
        ax.set_ylabel(f"$q_{i + 1}$ (rad)")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[1, i]
        ax.plot(t, result.qd[:, i], color=JOINT_COLOURS[i], lw=1.2,
                label=f"$\\dot q_{i + 1}$")
        ax.plot(t, result.xd_dot[:, i], label=f"$\\dot x_{{d,{i + 1}}}$", **REF_STYLE)
        ax.set_ylabel(f"$\\dot q_{i + 1}$ (rad/s)")
        ax.legend(loc="upper right", fontsize=8)
    _title(fig, number, "states against the reference", result)
    return fig


def signal(result, number: str, key: str, symbol: str, unit: str, what: str) -> Figure:
    """Figs. 4, 5, 10, 11 (and 8, 13 with key 'tau'): one two-joint signal."""
    fig, axes = _new()
    x = result.tau if key == "tau" else np.asarray(result.internals[key])
    _two_joint_lines(axes[0, 0], result.t, x, symbol, unit)
    _title(fig, number, what, result)
    return fig


def mu_estimate(result, number: str = "6") -> Figure:
    """Fig. 6: the lumped uncertainty μ (eq. 5) against its NN estimate ŴᵀS, per joint."""
    fig, axes = _new(2, 1)
    est = np.asarray(result.internals["nn_output"])
    for i in range(2):
        ax = axes[i, 0]
        ax.plot(result.t, result.mu[:, i], color=JOINT_COLOURS[i], lw=1.2,
                label=f"$\\mu_{i + 1}$")
        ax.plot(result.t, est[:, i], label=f"$(\\hat W^T S)_{i + 1}$", **REF_STYLE)
        ax.set_ylabel(f"$\\mu_{i + 1}$ (N·m)")
        ax.legend(loc="upper right", fontsize=8)
    _title(fig, number, "μ and its RBF estimate", result)
    return fig


def bs_adaptive(result, number: str = "7") -> Figure:
    """Fig. 7: the adaptive parameters ‖Ŵ‖_F and θ̂ of the backstepping controller."""
    fig, axes = _new(2, 1)
    axes[0, 0].plot(result.t, result.internals["W_norm"], color="tab:green", lw=1.2)
    axes[0, 0].set_ylabel("$\\|\\hat W\\|_F$ (–)")
    axes[1, 0].plot(result.t, result.internals["theta_hat"], color="tab:purple", lw=1.2)
    axes[1, 0].set_ylabel("$\\hat\\theta$ (–)")
    _title(fig, number, "adaptive parameters", result)
    return fig


def fv_bound(result, number: str = "12") -> Figure:
    """Fig. 12: ‖μ̄‖ (eq. 17) against its adaptive bound â φ."""
    fig, axes = _new()
    ax = axes[0, 0]
    ax.plot(result.t, np.linalg.norm(result.mu, axis=1), color="tab:red", lw=1.0,
            label="$\\|\\bar\\mu\\|$")
    ax.plot(result.t, result.internals["a_phi"], color="tab:blue", lw=1.2,
            label="$\\hat a\\,\\varphi$")
    ax.set_ylabel("$\\|\\bar\\mu\\|$, $\\hat a\\,\\varphi$ (N·m)")
    ax.legend(loc="center right", fontsize=8)
    _title(fig, number, "$\\|\\bar\\mu\\|$ against $\\hat a\\varphi$", result)
    return fig


def fv_adaptive(result, number: str = "12b") -> Figure:
    """The FV adaptive parameters â and θ̂ (the paper's second "Fig. 11")."""
    fig, axes = _new()
    ax = axes[0, 0]
    ax.plot(result.t, result.internals["a_hat"], color="tab:blue", lw=1.2, label="$\\hat a$")
    ax.plot(result.t, result.internals["theta_hat"], color="tab:purple", lw=1.2,
            label="$\\hat\\theta$")
    ax.set_ylabel("estimate (–)")
    ax.legend(loc="upper left", fontsize=8)
    _title(fig, number, "adaptive parameters", result)
    return fig


def figures_for(result) -> list[tuple[str, Figure]]:
    """The paper's figures for one run, in the paper's order, as (stem, figure)."""
    if result.controller == "backstepping":
        return [
            ("fig03_bs_states", states(result, "3")),
            ("fig04_bs_z1", signal(result, "4", "z1", "z_1", "rad", "tracking error $z_1$")),
            ("fig05_bs_z2", signal(result, "5", "z2", "z_2", "rad/s", "error $z_2$")),
            ("fig06_bs_mu", mu_estimate(result, "6")),
            ("fig07_bs_adaptive", bs_adaptive(result, "7")),
            ("fig08_bs_tau", signal(result, "8", "tau", "\\tau", "N·m", "control torque")),
        ]
    if result.controller == "fv":
        return [
            ("fig09_fv_states", states(result, "9")),
            ("fig10_fv_e", signal(result, "10", "e", "e", "rad", "tracking error $e$")),
            ("fig11_fv_edot", signal(result, "11", "edot", "\\dot e", "rad/s",
                                     "tracking error $\\dot e$")),
            ("fig12_fv_mu_bound", fv_bound(result, "12")),
            ("fig12b_fv_adaptive", fv_adaptive(result, "12b")),
            ("fig13_fv_tau", signal(result, "13", "tau", "\\tau", "N·m", "control torque")),
        ]
    # controllers the paper does not have (baselines): states and torque, unnumbered
    c = result.controller
    return [(f"{c}_states", states(result, "")),
            (f"{c}_tau", signal(result, "", "tau", "\\tau", "N·m", "control torque"))]


def error_comparison(results: Iterable) -> Figure:
    """‖e‖ = ‖q − x_d‖ of every run on one log axis (the figure the paper lacks)."""
    fig, axes = _new(figsize=(7.5, 4.5))
    ax = axes[0, 0]
    colours = {"backstepping": "tab:blue", "fv": "tab:red"}
    for r in results:
        fast = r.config["dt"] < 5e-4
        name = {"backstepping": "backstepping", "fv": "FV"}.get(r.controller, r.controller)
        norm = np.linalg.norm(r.error, axis=1)
        ax.semilogy(r.t, np.maximum(norm, 1e-12), color=colours.get(r.controller, "k"),
                    ls="-" if fast else ":", lw=1.0 if fast else 1.3,
                    label=f"{name}, {rate_label(r.config['dt'])}")
    ax.set_ylabel("$\\|e\\| = \\|q - x_d\\|$ (rad)")
    ax.legend(loc="upper right", fontsize=8)
    fig.suptitle("Tracking error of both controllers at both control rates (not in the paper)",
                 fontsize=10)
    return fig


def save(fig: Figure, out_dir: Path, stem: str, formats=("png",)) -> list[Path]:
    """Writes ``fig`` as ``out_dir/stem.<fmt>`` for each format; returns the paths."""
    paths = []
    for fmt in formats:
        path = Path(out_dir) / f"{stem}.{fmt}"
        fig.savefig(path, format=fmt)
        paths.append(path)
    return paths
