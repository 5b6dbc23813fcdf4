"""The configure-time check of the one-period gain bound, for any model (C++ ``gain_bound.hpp``;
not in the paper, docs/REALTIME.md "One-period bound").

A sampled loop applying a linear gain K to the filtered variable (s of (19), z2 of (9)) over one
control period dt behaves, for small errors, like ``s_{k+1} ~ (I - dt M^-1 K) s_k``; it is
stable only while ``dt K / lambda_min(M) < 2``.  With the nominal model's lambda_min (exact for
the 2-link arm, over sampled configurations for a PinModel):

    K <= KGAIN_BOUND_FACTOR * lambda_min(Mbar) / dt,   KGAIN_BOUND_FACTOR = 2.

The gains checked, per joint i (r1, r2 are per-joint gains; the bound is the same for every
joint, which makes it sufficient: ``max_i K_i <= 2 lambda_min / dt`` bounds
``lambda_max(Mbar^-1 K)``): FV (19): r1_i, then r1_i + robust_gain_max when the cap is finite;
backstepping (9): k2_i = (1 + 2 r2_i)/2, then k2_i + 2 kappa (theta_hat0 + 1/2).  The message
names the gain and the joint with the largest gain, ``r1[j]``; a gain equal on every joint is
named ``r1`` with the joint dominating the eigenvector of lambda_min(Mbar(q = 0)), the mode
that leaves the bound first.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from armctl import _limits
from armctl.reference.dynamics import inertia
from armctl.reference.fv_controller import max_loop_gain

#: The stability factor of the one-period bound (kGainBoundFactor).
KGAIN_BOUND_FACTOR = 2.0


class GainBoundProblem(NamedTuple):
    """The first gain over the bound: the params field, the joint (0-based) whose gain is over
    (for a gain equal on every joint: the one dominating the limiting mode), the total linear
    gain K on it and the bound [N m s/rad], and whether the gain is equal on every joint."""

    gain: str
    joint: int
    gain_value: float
    bound: float
    uniform: bool = True


def limiting_joint(nominal) -> int:
    """The joint with the largest component of the lambda_min eigenvector of Mbar(0)."""
    _, v = np.linalg.eigh(inertia(nominal, np.zeros(nominal.dof)))
    return int(np.argmax(np.abs(v[:, 0])))


def _exceeds(gain: str, k, bound: float, nominal):
    """The problem when some joint's total gain ``k`` (a real: every joint, or shape (n,)) is
    over ``bound``."""
    k = np.broadcast_to(np.asarray(k, dtype=float), (nominal.dof,))
    j = int(np.argmax(k))
    if not k[j] > bound:
        return None
    uniform = bool(np.all(k == k[j]))
    return GainBoundProblem(gain, limiting_joint(nominal) if uniform else j, float(k[j]),
                            float(bound), uniform)


def gain_bound_problem(params, dt: float) -> GainBoundProblem | None:
    """The first gain of ``params`` (FVParams or BacksteppingParams) over the one-period bound
    at control period dt [s], or None (also for an invalid dt or another params class)."""
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= _limits.MAX_DT):
        return None
    name = type(params).__name__
    if name not in ("FVParams", "BacksteppingParams"):
        return None
    bound = max_loop_gain(params.nominal, dt, KGAIN_BOUND_FACTOR)
    if name == "FVParams":
        r1 = np.asarray(params.r1, dtype=float)
        prob = _exceeds("r1", r1, bound, params.nominal)
        if prob is None and math.isfinite(params.robust_gain_max):
            prob = _exceeds("robust_gain_max", r1 + params.robust_gain_max, bound,
                            params.nominal)
        return prob
    k2 = 0.5 + np.asarray(params.r2, dtype=float)
    prob = _exceeds("r2", k2, bound, params.nominal)
    if prob is None:
        prob = _exceeds("kappa", k2 + 2.0 * params.kappa * (params.theta_hat0 + 0.5), bound,
                        params.nominal)
    return prob


def describe(prob: GainBoundProblem | None, root: str = "") -> str:
    """The message of the check (the core's wording): ``"<root>.<gain>: the loop gain ..."``;
    empty for None."""
    if prob is None:
        return ""
    head = f"{root}.{prob.gain}" if root else prob.gain
    if not prob.uniform:
        return (f"{head}[{prob.joint}]: the loop gain {prob.gain_value:g} N m s/rad of joint "
                f"{prob.joint} (counted from 0) exceeds the one-period bound 2 "
                f"lambda_min(M_bar)/dt = {prob.bound:g} N m s/rad (the sampled loop would "
                "diverge): lower the gain or the control period")
    return (f"{head}: the loop gain {prob.gain_value:g} N m s/rad exceeds the one-period bound "
            f"2 lambda_min(M_bar)/dt = {prob.bound:g} N m s/rad (the sampled loop would "
            f"diverge; the limiting mode moves mostly joint {prob.joint}, counted from 0): "
            "lower the gain or the control period")


def check_gain_bound(params, dt: float) -> None:
    """Raise ValueError with :func:`describe`'s message when a gain exceeds the bound."""
    prob = gain_bound_problem(params, dt)
    if prob is not None:
        raise ValueError(describe(prob, type(params).__name__))
