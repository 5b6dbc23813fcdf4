"""Lumped-disturbance observer of the reference (C++ ``disturbance_observer.hpp``; not in the
paper, docs/REALTIME.md "Observer"): a generalized-momentum observer on the nominal model.

With the nominal model, ``Mbar qdd + Cbar qd + Gbar + d = tau``; ``p = Mbar qd`` obeys
``p_dot = Cbar^T qd - Gbar + tau - d`` (Lemma 2), so over one period with tau held

    d_bar_k = tau_{k-1} + (g_{k-1} + g_k)/2 - (p_k - p_{k-1})/dt,   g = Cbar^T qd - Gbar
    d_hat_k = d_hat_{k-1} + gamma (d_bar_k - d_hat_{k-1}),   gamma = 1 - exp(-bandwidth dt)

and the controller adds d_hat to its torque.  The first sample only primes it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.dynamics import coriolis, gravity, inertia


@dataclass
class DisturbanceObserverParams(fl.Validated):
    """Parameters of the observer (off by default: the paper's controllers)."""

    enabled: bool = fl.boolean(False, "add d_hat to the controller's torque (not in the paper)")
    bandwidth: float = fl.real(50.0, "rad/s", "first-order bandwidth of d_hat (not in the "
                               "paper)", min=0.0, min_inclusive=False)
    d_max: float = fl.real(math.inf, "N m", "clamp |d_hat_i| <= d_max (not in the paper)",
                           min=0.0, min_inclusive=False, allow_inf=True)


def observer_initial(n: int = 2) -> dict:
    """The observer state before the first step (not primed), for n joints."""
    return {"d_hat": np.zeros(n), "p_prev": np.zeros(n), "g_prev": np.zeros(n),
            "tau_prev": np.zeros(n), "primed": False}


def observer_update(p: DisturbanceObserverParams, obs: dict, nom, q, qd,
                    dt: float) -> dict:
    """The candidate next observer state at (q, qd) (tau_prev set later by the caller).

    Args:
        p: the observer's parameters; obs: its state (:func:`observer_initial`).
        nom: the nominal model (any model of :mod:`armctl.reference.dynamics`).
        q, qd: measured joint angles [rad] and velocities [rad/s], shape (n,).
        dt: control period [s].
    """
    p_k = inertia(nom, q) @ qd
    g_k = coriolis(nom, q, qd).T @ qd - gravity(nom, q)
    nxt = dict(obs)
    if obs["primed"]:
        d_bar = obs["tau_prev"] + 0.5 * (obs["g_prev"] + g_k) - (p_k - obs["p_prev"]) / dt
        gamma = -math.expm1(-p.bandwidth * dt)
        nxt["d_hat"] = np.clip(obs["d_hat"] + gamma * (d_bar - obs["d_hat"]), -p.d_max, p.d_max)
    nxt["p_prev"], nxt["g_prev"], nxt["primed"] = p_k, g_k, True
    return nxt


def observer_group():
    """The ``observer`` field of an adaptive controller's params (FV and backstepping)."""
    return fl.group(DisturbanceObserverParams, DisturbanceObserverParams,
                    "lumped-disturbance observer (off by default; not in the paper)")
