"""Backstepping controller of the reference (C++ ``backstepping_controller.hpp``): the
NN-based adaptive backstepping controller of sec. 3.1, eqs. (5), (7) and (9).

Generic over the joint count n and the model: the nominal model is any model of
:mod:`armctl.reference.dynamics` (the 2-link arm by default), the network has 4n inputs
Z = [q, qd, alpha, alpha_dot], W_hat is N x n and z1, z2, alpha, tau have shape (n,)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.controller import Controller
from armctl.reference.disturbance_observer import DisturbanceObserverParams, observer_group
from armctl.reference.dynamics import Model, coriolis, gravity, inertia
from armctl.reference.fields import _as_array
from armctl.reference.model import ArmParams, default_nominal
from armctl.reference.rbf_network import RbfNetwork
from armctl.reference.safety import SafetyParams, safety_group
from armctl.reference.trajectory import ReferenceSample

_INF = math.inf
_OFF = "not in the paper"


def _gain(default, doc, eq="(9)", positive=True):
    return fl.real(default, "1", doc, eq, min=0.0, min_inclusive=not positive)


def _joint_gain(default, doc, eq="(9)"):
    return fl.per_joint(default, "1", doc + ", per joint (a real: every joint)", eq, min=0.0,
                        min_inclusive=False)


@dataclass(eq=False)
class BacksteppingParams(fl.Validated):
    """Gains and models of the backstepping controller (sec. 3.1, values of sec. 4.1).

    ``kappa`` is the paper's ``l1`` (a clash with the link length; renamed, DESIGN.md
    errata).  ``W_projection``: "none", "box" (``|W_ij| <= W_bound``) or "ball"
    (``||W||_F <= W_bound``, radial scaling), applied after each Euler step.
    """

    r1: float | np.ndarray = _joint_gain(
        10.0, "design gain of the virtual control, k1 = (1 + 2 r1)/2", "(7)")
    r2: float | np.ndarray = _joint_gain(10.0, "design gain of the z2 feedback, k2 = (1 + 2 r2)/2")
    kappa: float = _gain(0.3, "robust gain (the paper's l1)")
    sigma1: float = _gain(0.002, "leakage of the NN weight law", positive=False)
    sigma2: float = _gain(0.1, "leakage of the disturbance-bound law", positive=False)
    nominal: ArmParams = fl.group(default_nominal, ArmParams,
                                  "the known part of the model (Cbar, Gbar; 60 %)", "sec. 4",
                                  accepts=Model)
    network: RbfNetwork = fl.group(
        lambda: RbfNetwork.default(8, 7), RbfNetwork,
        "RBF network on Z = [q, qd, alpha, alpha_dot]", "sec. 2.2",
        extra=("with 4n inputs [q, qd, alpha, alpha_dot] (n = nominal.dof)",
               lambda v, p: v.n_inputs == 4 * p.nominal.dof))
    W_hat0: np.ndarray = fl.matrix(lambda: None, "N m", "initial NN weights (N x n; zeros)",
                                   "sec. 4.1",
                                   shape=lambda p: (p.network.n_nodes, p.nominal.dof))
    theta_hat0: float = fl.real(0.0, "1", "initial disturbance-bound estimate", "sec. 4.1")
    theta_min: float = fl.real(-_INF, "1", "projection of theta_hat: lower end", _OFF,
                               allow_inf=True, max=_INF, max_inclusive=False)
    theta_max: float = fl.real(_INF, "1", "projection of theta_hat: upper end", _OFF,
                               allow_inf=True, min="theta_min")
    W_projection: str = fl.enum("none", "WeightProjection", ("none", "box", "ball"),
                                "projection of W_hat (not in the paper)")
    W_bound: float = fl.real(_INF, "1", "box half-width / ball radius of W_hat", _OFF,
                             allow_inf=True, min=0.0, min_inclusive=False)
    observer: DisturbanceObserverParams = observer_group()
    safety: SafetyParams = safety_group()

    def _prepare(self) -> None:
        if self.W_hat0 is None and isinstance(self.network, RbfNetwork):
            n = int(getattr(self.nominal, "dof", 2))
            self.W_hat0 = np.zeros((self.network.n_nodes, n))  # sec. 4.1: W_hat(0) = 0

    @classmethod
    def for_model(cls, nominal, n_nodes: int = 7, **overrides) -> BacksteppingParams:
        """The defaults for the joint count n of ``nominal`` (any model): the default network
        with 4n inputs and ``n_nodes`` nodes, W_hat0 = 0 (N x n) and safety limits of shape
        (n,) (all off), then ``overrides``.  For the 2-link arm the result equals
        ``BacksteppingParams(nominal=nominal)``."""
        n = nominal.dof
        kw = {"nominal": nominal, "network": RbfNetwork.default(4 * n, n_nodes),
              "safety": SafetyParams.for_joints(n)}
        return cls(**{**kw, **overrides})


class BacksteppingController(Controller):
    """NN-based adaptive backstepping controller, sec. 3.1, eqs. (7) and (9).

    Args:
        params: gains and models (default :class:`BacksteppingParams`).
        W_hat0: initial NN weights, shape (N, n), one column per joint (default
            ``params.W_hat0``, zeros: sec. 4.1).
        theta_hat0: initial estimate of the disturbance bound (default ``params.theta_hat0``).

    Attributes:
        W_hat: current weight estimate, shape (N, n).
        theta_hat: current disturbance-bound estimate.
    """

    def __init__(self, params: BacksteppingParams | None = None, W_hat0=None,
                 theta_hat0: float | None = None) -> None:
        self.params = BacksteppingParams() if params is None else params
        self.params.validate()
        shape = (self.params.network.n_nodes, self.params.nominal.dof)
        self._W_hat0 = _as_array("W_hat0", self.params.W_hat0 if W_hat0 is None else W_hat0,
                                 shape)
        theta_hat0 = self.params.theta_hat0 if theta_hat0 is None else theta_hat0
        if not math.isfinite(theta_hat0):
            raise ValueError(f"theta_hat0 must be finite, got {theta_hat0!r}")
        self._theta_hat0 = float(theta_hat0)
        self.reset()

    def _reset_estimates(self) -> None:
        self.W_hat = self._W_hat0.copy()  # writable copy
        self.theta_hat = self._theta_hat0

    @property
    def n_adaptive_parameters(self) -> int:  # type: ignore[override]
        """Number of adapted scalars: n N weights plus theta_hat."""
        return self.n * self.params.network.n_nodes + 1

    @property
    def internals(self) -> dict:
        """Values of the last step: z1, z2, alpha, alpha_dot, nn_output (used to compute
        tau) and theta_hat, W_norm (after the update).  Empty before the first step."""
        return dict(self._internals)

    def _errors(self, q, qd, ref: ReferenceSample):
        """Tracking errors and virtual control, (7): returns z1, z2, alpha, alpha_dot."""
        p = self.params
        k1 = (1.0 + 2.0 * fl.as_diagonal(p.r1, len(q))) / 2.0  # per joint, entrywise
        z1 = q - ref.xd
        alpha = ref.xd_dot - k1 * z1  # (7)
        # d/dt of (7) with z1_dot = qd - xd_dot (exact, no differentiation of signals)
        alpha_dot = ref.xd_ddot - k1 * (qd - ref.xd_dot)
        z2 = qd - alpha
        return z1, z2, alpha, alpha_dot

    def _torque(self, t, q, qd, ref: ReferenceSample):
        """Torque (9) with the current estimates (t unused: the law is time-invariant)."""
        p = self.params
        k2 = (1.0 + 2.0 * fl.as_diagonal(p.r2, len(q))) / 2.0  # per joint, entrywise
        z1, z2, alpha, alpha_dot = self._errors(q, qd, ref)
        Z = np.concatenate([q, qd, alpha, alpha_dot])  # NN input (4n-vector), DESIGN.md defaults
        S = p.network.evaluate(Z)
        nn_output = self.W_hat.T @ S  # estimate of mu (5)

        c_bar = coriolis(p.nominal, q, qd)
        g_bar = gravity(p.nominal, q)
        # (9): tau = -(1+2 r2)/2 z2 + Cbar alpha + Gbar - W^T S - 2 kappa (theta + 1/2) z2
        tau = (
            -k2 * z2
            + c_bar @ alpha
            + g_bar
            - nn_output
            - 2.0 * p.kappa * (self.theta_hat + 0.5) * z2
        )
        return tau, {"z1": z1, "z2": z2, "alpha": alpha, "alpha_dot": alpha_dot,
                     "nn_output": nn_output, "S": S}

    def _adapt(self, ctx: dict, dt: float) -> dict:
        """Adaptive laws (9), forward Euler, after tau; then the projections (off by default).

        Erratum: the print has W_dot = z2^T S - sigma1 W; W is N x n (one column per joint),
        so the law is S z2^T - sigma1 W, which cancels z2^T W~^T S in V2_dot."""
        p = self.params
        S, z2 = ctx["S"], ctx["z2"]
        W_new = self.W_hat + dt * (np.outer(S, z2) - p.sigma1 * self.W_hat)
        theta_new = self.theta_hat + dt * (
            2.0 * p.kappa * (z2 @ z2) - p.sigma2 * self.theta_hat
        )
        theta_new = min(max(theta_new, p.theta_min), p.theta_max)
        if p.W_projection == "box":
            W_new = np.clip(W_new, -p.W_bound, p.W_bound)
        elif p.W_projection == "ball":
            norm = math.sqrt(float(np.sum(W_new * W_new)))
            if norm > p.W_bound:
                W_new = W_new * (p.W_bound / norm)
        return {"W_hat": W_new, "theta_hat": theta_new}

    def _internals_of(self, ctx: dict) -> dict:
        out = {k: ctx[k] for k in ("z1", "z2", "alpha", "alpha_dot", "nn_output")}
        out["theta_hat"] = self.theta_hat
        out["W_norm"] = math.sqrt(float(np.sum(self.W_hat * self.W_hat)))  # Frobenius
        return out

    def lumped_uncertainty(
        self, true_arm, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """The function the NN estimates, (5): ``mu = -dC(q, qd) alpha - dG(q) - M(q) alpha_dot``.

        ``dX = X(true_arm) - X(nominal)``; alpha and alpha_dot as in :meth:`step` (7);
        ``true_arm``: the plant, any model with the nominal model's joint count.
        Returns mu, shape (n,) (t unused).
        """
        q, qd, d = self._model_error(true_arm, q, qd, with_inertia=False)
        _, _, alpha, alpha_dot = self._errors(q, qd, ref)
        return -d.C @ alpha - d.G - inertia(true_arm, q) @ alpha_dot
