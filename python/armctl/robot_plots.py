"""Figures of a robot run (``armctl simulate --robot``): one panel per joint, stacked, sharing
the time axis, so that 6 or 7 joints stay readable (the paper's figures draw 2 joints).

* ``robot_q``: q_i and x_d,i [rad] per joint;
* ``robot_e``: the tracking error e_i = q_i − x_d,i [rad] per joint;
* ``robot_tau``: τ_i [N·m] per joint, with the torque limit ±τ_max,i dashed where finite.
"""

from __future__ import annotations

from functools import partial

import numpy as np


def _panels(result, title: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = result.q.shape[1]
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(7.5, 1.3 * n + 1.0),
                             squeeze=False)
    joints = result.config.get("joints") or [f"joint {i + 1}" for i in range(n)]
    robot = result.config.get("robot", "robot")
    fig.suptitle(f"{robot}, {result.controller} ({result.config.get('plant', 'armctl')}): "
                 f"{title}", fontsize=10)
    axes = axes[:, 0]
    for i, ax in enumerate(axes):
        ax.set_ylabel(f"{i + 1}", rotation=0, labelpad=12, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
        ax.text(0.995, 0.9, joints[i], transform=ax.transAxes, ha="right", va="top",
                fontsize=7, alpha=0.7)
    axes[-1].set_xlabel("t [s]")
    return fig, axes


def joint_positions(result):
    fig, axes = _panels(result, "q (solid) and $x_d$ (dashed) [rad]")
    for i, ax in enumerate(axes):
        ax.plot(result.t, result.q[:, i], lw=1.0)
        ax.plot(result.t, result.xd[:, i], "k--", lw=0.8)
    fig.tight_layout()
    return fig


def joint_errors(result):
    fig, axes = _panels(result, "tracking error $e = q - x_d$ [rad]")
    for i, ax in enumerate(axes):
        ax.plot(result.t, result.error[:, i], lw=1.0)
    fig.tight_layout()
    return fig


def joint_torques(result):
    fig, axes = _panels(result, r"torque $\tau$ [N·m] (limits dashed)")
    limits = np.asarray(result.config.get("gains", {}).get("safety.tau_max",
                                                           [np.inf] * result.q.shape[1]),
                        dtype=float)
    for i, ax in enumerate(axes):
        ax.plot(result.t, result.tau[:, i], lw=1.0)
        if np.isfinite(limits[i]):
            for sign in (1, -1):
                ax.axhline(sign * limits[i], color="r", ls="--", lw=0.7)
    fig.tight_layout()
    return fig


def figure_specs(result) -> list[tuple[str, object]]:
    """``(stem, draw)`` of every robot figure (as :func:`armctl.plots.figure_specs`)."""
    return [("robot_q", partial(joint_positions)), ("robot_e", partial(joint_errors)),
            ("robot_tau", partial(joint_torques))]
