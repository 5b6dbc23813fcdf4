"""FV controller of the reference (C++ ``fv_controller.hpp``): the adaptive robust controller
based on the filtered variable s of sec. 3.2, eqs. (17) and (19), with the real-time options
of docs/REALTIME.md (projection, leakage, floor and cap of o, observer, hardened preset).

Generic over the joint count n and the model: the nominal model is any model of
:mod:`armctl.reference.dynamics` (the 2-link arm by default), the network has 2n inputs
x = [q, qd], phi is a scalar and s, L, tau have shape (n,)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from armctl import _limits
from armctl.reference import fields as fl
from armctl.reference.controller import Controller
from armctl.reference.disturbance_observer import DisturbanceObserverParams, observer_group
from armctl.reference.dynamics import (
    Model,
    coriolis,
    gravity,
    inertia,
    is_model,
    min_inertia_eigenvalue,
)
from armctl.reference.fields import _require_positive
from armctl.reference.model import ArmParams, default_nominal
from armctl.reference.rbf_network import RbfNetwork
from armctl.reference.safety import SafetyParams, safety_group
from armctl.reference.trajectory import ReferenceSample

_INF = math.inf
_OFF = "not in the paper"
#: The hardened preset's gain factor and smallest robust gain (kHardenedGainFactor,
#: kHardenedMinRobustGain of the C++ header).
HARDENED_GAIN_FACTOR = 1.0
HARDENED_MIN_ROBUST_GAIN = 0.1


def max_loop_gain(nominal, dt: float, factor: float = 1.0) -> float:
    """The largest total gain K on s one period allows: ``factor * lambda_min(Mbar) / dt``.

    The sampled loop ``s_{k+1} ~ (I - dt M^-1 K) s_k`` is stable for ``dt K / lambda_min(M) <
    2`` (REALTIME.md); factor 1 is dead-beat on the nominal inertia.  ``nominal``: any model
    (lambda_min exact for the 2-link arm, over sampled configurations for a PinModel).
    """
    _require_positive("dt", dt)
    return factor * min_inertia_eigenvalue(nominal) / dt


def _largest_r1(p) -> float:
    """The largest joint's r1 (the robust terms' gain is one scalar on every joint, so the
    joint with the largest r1 leaves the least room under the bound)."""
    return float(np.max(np.asarray(p.r1, dtype=float)))


def _hardened_cap(p) -> float:
    """The robust-gain cap of the hardened preset for p.nominal, p.r1 and p.hardened_dt:
    ``max(lambda_min(Mbar)/dt - max_i r1_i, 0.1)``."""
    return max(max_loop_gain(p.nominal, p.hardened_dt, HARDENED_GAIN_FACTOR) - _largest_r1(p),
               HARDENED_MIN_ROBUST_GAIN)


def _r1_valid(r1) -> bool:
    try:
        arr = np.asarray(r1, dtype=float)
    except (TypeError, ValueError):
        return False
    return arr.ndim <= 1 and arr.size >= 1 and bool(np.all(np.isfinite(arr) & (arr > 0)))


def _cap_not_stale(value, p) -> bool:
    """While hardened_dt > 0, robust_gain_max may not exceed the preset's cap (a stale cap
    after the nominal model or r1 changed)."""
    dt = getattr(p, "hardened_dt", 0.0)
    if not (fl._is_real_scalar(dt) and 0.0 < dt <= _limits.MAX_DT and _r1_valid(p.r1)
            and is_model(p.nominal)):
        return True  # hardened_dt itself is checked on its own line
    return bool(value <= _hardened_cap(p) * (1.0 + 1e-12))


def _bound(default, doc, **b):
    return fl.real(default, "1", doc, _OFF, allow_inf=True, **b)


def _rate(default, unit, doc, eq=_OFF):
    return fl.real(default, unit, doc, eq, min=0.0)


@dataclass(eq=False)
class FVParams(fl.Validated):
    """Gains and models of the filtered-variable controller (sec. 3.2, values of sec. 4.2).

    ``o(t) = max(o0 exp(-o_rate t), o_min)`` (sec. 4.2: exp(-0.2 t)); o0 > 0 keeps the robust
    terms of (19) smooth.  ``adaptive_law``: "consistent" (the laws matching the proof
    (21)-(22)) or "printed" (the laws as printed in (19), right-hand sides swapped).
    The real-time options (projection intervals, leakage, o_min, robust_gain_max, observer,
    safety) are all off by default.
    """

    r1: float | np.ndarray = fl.per_joint(
        10.0, "N m s/rad", "feedback gain on s, per joint (a real: every joint)", "(19)",
        min=0.0, min_inclusive=False)
    beta: float = fl.real(10.0, "1/s", "the paper's beta1 in s = beta e + e_dot", "sec. 3.2",
                          min=0.0, min_inclusive=False)
    o0: float = fl.real(1.0, "N m", "o(0) of o(t) = o0 exp(-o_rate t)", "sec. 4.2", min=0.0,
                        min_inclusive=False)
    o_rate: float = _rate(0.2, "1/s", "decay rate of o(t)", "sec. 4.2")
    adaptive_law: str = fl.enum("consistent", "AdaptiveLaw", ("consistent", "printed"),
                                "the adaptive laws of the proof or as printed", "(19)")
    nominal: ArmParams = fl.group(default_nominal, ArmParams,
                                  "the known part of the model (Mbar, Cbar, Gbar; 60 %)",
                                  "sec. 4", accepts=Model)
    network: RbfNetwork = fl.group(
        lambda: RbfNetwork.default(4, 7), RbfNetwork, "RBF network of phi on x = [q, qd]",
        "Lemma 4", extra=("with 2n inputs [q, qd] (n = nominal.dof)",
                          lambda v, p: v.n_inputs == 2 * p.nominal.dof))
    a_hat0: float = fl.real(0.5, "1", "initial estimate a_hat(0)", "sec. 4.2")
    theta_hat0: float = fl.real(0.5, "N m", "initial estimate theta_hat(0)", "sec. 4.2")
    a_min: float = _bound(-_INF, "projection of a_hat: lower end", max=_INF,
                          max_inclusive=False)
    a_max: float = _bound(_INF, "projection of a_hat: upper end", min="a_min")
    theta_min: float = _bound(-_INF, "projection of theta_hat: lower end", max=_INF,
                              max_inclusive=False)
    theta_max: float = _bound(_INF, "projection of theta_hat: upper end", min="theta_min")
    sigma_a: float = _rate(0.0, "1/s", "leakage of a_hat")
    sigma_theta: float = _rate(0.0, "1/s", "leakage of theta_hat")
    o_min: float = _rate(0.0, "N m", "floor on o(t)")
    robust_gain_max: float = fl.real(
        _INF, "N m s/rad", "cap on the small-||s|| gain (2 theta^2 + a^2 phi^2)/o", _OFF,
        min=0.0, min_inclusive=False, allow_inf=True,
        extra=("<= the hardened cap while hardened_dt > 0", _cap_not_stale))
    observer: DisturbanceObserverParams = observer_group()
    safety: SafetyParams = safety_group()
    hardened_dt: float = fl.real(0.0, "s", "the control period of the hardened preset (0: not "
                                 "the preset; not in the paper)", _OFF, min=0.0,
                                 max=_limits.MAX_DT)

    @classmethod
    def for_model(cls, nominal, n_nodes: int = 7, **overrides) -> FVParams:
        """The defaults for the joint count n of ``nominal`` (any model): the default network
        with 2n inputs and ``n_nodes`` nodes and safety limits of shape (n,) (all off), then
        ``overrides``.  For the 2-link arm the result equals ``FVParams(nominal=nominal)``."""
        n = nominal.dof
        kw = {"nominal": nominal, "network": RbfNetwork.default(2 * n, n_nodes),
              "safety": SafetyParams.for_joints(n)}
        return cls(**{**kw, **overrides})

    @classmethod
    def hardened(cls, dt: float, **overrides) -> FVParams:
        """The hardened preset for control period ``dt`` (REALTIME.md, "Hardened preset"),
        the same as C++ ``FVParams<N>::hardened(dt)``: the loop gain ``r1 + (2 theta^2 +
        a^2 phi^2)/o`` capped at ``max_loop_gain(nominal, dt)`` (factor 1), o >= 1e-3,
        a_hat and theta_hat projected onto [0, 10] with leakage 0.01, observer on at 50 rad/s.
        No torque limits (set ``safety``)."""
        p = cls(**overrides)
        return replace(p, robust_gain_max=max(max_loop_gain(p.nominal, dt) - _largest_r1(p),
                                              HARDENED_MIN_ROBUST_GAIN),
                       o_min=1e-3, a_min=0.0, a_max=10.0, theta_min=0.0, theta_max=10.0,
                       sigma_a=0.01, sigma_theta=0.01, hardened_dt=float(dt),
                       observer=DisturbanceObserverParams(enabled=True, bandwidth=50.0))


class FVController(Controller):
    """Adaptive robust controller based on the filtered variable s, sec. 3.2, eq. (19).

    Args:
        params: gains and models (default :class:`FVParams`).
        a_hat0: initial estimate of the uncertainty bound a (default ``params.a_hat0``,
            sec. 4.2: 0.5).
        theta_hat0: initial estimate of the disturbance bound theta (default
            ``params.theta_hat0``, sec. 4.2: 0.5).

    Attributes:
        a_hat, theta_hat: current estimates.
    """

    n_adaptive_parameters = 2  #: a_hat and theta_hat

    def __init__(self, params: FVParams | None = None, a_hat0: float | None = None,
                 theta_hat0: float | None = None) -> None:
        self.params = FVParams() if params is None else params
        self.params.validate()
        a_hat0 = self.params.a_hat0 if a_hat0 is None else a_hat0
        theta_hat0 = self.params.theta_hat0 if theta_hat0 is None else theta_hat0
        if not math.isfinite(a_hat0):
            raise ValueError(f"a_hat0 must be finite, got {a_hat0!r}")
        if not math.isfinite(theta_hat0):
            raise ValueError(f"theta_hat0 must be finite, got {theta_hat0!r}")
        self._a_hat0 = float(a_hat0)
        self._theta_hat0 = float(theta_hat0)
        self.reset()

    def _reset_estimates(self) -> None:
        self.a_hat = self._a_hat0
        self.theta_hat = self._theta_hat0

    @property
    def internals(self) -> dict:
        """Values of the last step: e, edot, s, phi, a_phi (= a_hat phi with a_hat before
        the update), o (used to compute tau) and a_hat, theta_hat (after the update).
        Empty before the first step."""
        return dict(self._internals)

    def _filtered(self, q, qd, ref: ReferenceSample):
        """e, e_dot, s = beta e + e_dot and L (sec. 3.2)."""
        beta = self.params.beta
        e = q - ref.xd
        edot = qd - ref.xd_dot
        s = beta * e + edot
        # Erratum: the print has L = yd_ddot + beta1 e_dot; from s_dot = beta1 e_dot +
        # x_ddot - xd_ddot, the term added to x_ddot is L = beta1 e_dot - xd_ddot.
        L = beta * edot - ref.xd_ddot
        return e, edot, s, L

    def _torque(self, t, q, qd, ref: ReferenceSample):
        """Torque (19) with the current estimates (t enters through o(t))."""
        p = self.params
        e, edot, s, L = self._filtered(q, qd, ref)
        S = p.network.evaluate(np.concatenate([q, qd]))  # x = (q, qd), DESIGN.md defaults
        phi = math.sqrt(float(S @ S)) + 1.0  # Lemma 4: phi = ||S(x)|| + 1
        o = p.o0 * math.exp(-p.o_rate * t)  # sec. 4.2: o(t) = exp(-0.2 t)
        o = max(o, p.o_min)  # floor (REALTIME.md; off: o_min = 0)
        if math.isfinite(p.robust_gain_max):
            # gain cap (REALTIME.md): (2 theta^2 + a^2 phi^2) / o <= robust_gain_max
            o = max(o, (2.0 * self.theta_hat**2 + (self.a_hat * phi) ** 2) / p.robust_gain_max)
        s_norm = math.sqrt(float(s @ s))

        m_bar = inertia(p.nominal, q)
        c_bar = coriolis(p.nominal, q, qd)
        g_bar = gravity(p.nominal, q)
        th = self.theta_hat
        a_phi = self.a_hat * phi
        r1 = fl.as_diagonal(p.r1, len(s))  # R1 = diag(r1): R1 s is r1 * s entrywise
        # (19)
        tau = (
            -r1 * s
            + c_bar @ qd
            + g_bar
            - c_bar @ s
            - m_bar @ L
            - 2.0 * s * th**2 / math.sqrt(s_norm**2 * th**2 + o**2)
            - s * a_phi**2 / math.sqrt(s_norm**2 * a_phi**2 + o**2)
        )
        return tau, {"e": e, "edot": edot, "s": s, "phi": phi, "a_phi": a_phi, "o": o,
                     "s_norm": s_norm}

    def _adapt(self, ctx: dict, dt: float) -> dict:
        """Adaptive laws, forward Euler, after tau; leakage and projection (off by default)."""
        p = self.params
        s_norm, phi = ctx["s_norm"], ctx["phi"]
        if p.adaptive_law == "consistent":
            # Erratum: the proof (21)-(22) cancels 2||s|| theta~ with theta~ theta_hat_dot
            # and ||s|| a~ phi with a~ a_hat_dot, so theta_hat_dot = 2||s|| and
            # a_hat_dot = ||s|| phi; the print (19) has them swapped.
            theta_new = self.theta_hat + dt * 2.0 * s_norm
            a_new = self.a_hat + dt * s_norm * phi
        else:  # "printed": (19) exactly as printed
            a_new = self.a_hat + dt * 2.0 * s_norm
            theta_new = self.theta_hat + dt * s_norm * phi
        # sigma-modification (leakage) and projection (off by default)
        theta_new -= dt * p.sigma_theta * self.theta_hat
        a_new -= dt * p.sigma_a * self.a_hat
        theta_new = min(max(theta_new, p.theta_min), p.theta_max)
        a_new = min(max(a_new, p.a_min), p.a_max)
        return {"a_hat": a_new, "theta_hat": theta_new}

    def _internals_of(self, ctx: dict) -> dict:
        return {"e": ctx["e"], "edot": ctx["edot"], "s": ctx["s"], "phi": ctx["phi"],
                "a_phi": ctx["a_phi"], "a_hat": self.a_hat, "theta_hat": self.theta_hat,
                "o": ctx["o"]}

    def lumped_uncertainty(
        self, true_arm, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """The lumped uncertainty of (17): ``mu_bar = -dC qd - dG + dC s + dM L``.

        ``dX = X(true_arm) - X(nominal)``, all at (q, qd); s and L as in :meth:`step`;
        ``true_arm``: the plant, any model with the nominal model's joint count.
        Returns mu_bar, shape (n,) (t unused).
        """
        q, qd, d = self._model_error(true_arm, q, qd)
        _, _, s, L = self._filtered(q, qd, ref)
        return -d.C @ qd - d.G + d.C @ s + d.M @ L
