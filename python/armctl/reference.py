"""NumPy reference implementation of armctl: the specification in code.

This module implements, plainly and without optimisation, the contract written in
``docs/DESIGN.md``: the planar 2-link arm of Zhao, Song & Ai (2025), "Adaptive Robust
Control Schemes for an Uncertain 2-dof Manipulator Subjected to Disturbances", its
disturbance and reference, the RBF network, the backstepping controller (sec. 3.1,
eqs. 7 and 9), the filtered-variable (FV) controller (sec. 3.2, eq. 19) and the
closed-loop simulator.  The C++ core implements the same contract and is compared with
this module to 1e-12.

Equation numbers are the paper's.  Where the code departs from the print it says so
("erratum") and why; the errata are collected in docs/DESIGN.md.

Conventions
-----------
* Joint angles ``q = [q1, q2]`` are measured from the horizontal (gravity along -y), so
  the gravity torque is proportional to ``cos q1``.
* Every vector is a NumPy array of shape (2,) unless stated; matrices are (2, 2).
* The controllers are sampled: ``step`` computes the torque with the *current*
  estimates, then advances the adaptive laws by one forward-Euler step of length ``dt``.
* The simulator holds the torque over each control period and advances the plant
  ``x = (q, qd, omega)`` by ``substeps`` classical RK4 steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from armctl import _limits

__all__ = [
    "ArmParams",
    "inertia",
    "coriolis",
    "gravity",
    "potential_energy",
    "kinetic_energy",
    "forward_dynamics",
    "nominal",
    "DisturbanceParams",
    "disturbance",
    "exo_rate",
    "ReferenceSample",
    "SinusoidReference",
    "default_centres",
    "RbfNetwork",
    "SafetyParams",
    "DisturbanceObserverParams",
    "min_inertia_eigenvalue",
    "max_loop_gain",
    "BacksteppingParams",
    "BacksteppingController",
    "FVParams",
    "FVController",
    "ZeroController",
    "simulate",
]


# ----------------------------------------------------------------------------------------
# small helpers
# ----------------------------------------------------------------------------------------


def _require_positive(name: str, value: float) -> None:
    """Raise ValueError naming ``name`` unless ``value`` is a finite number > 0 (not a bool)."""
    if not (
        isinstance(value, (int, float, np.floating, np.integer))
        and not isinstance(value, (bool, np.bool_))
        and math.isfinite(value)
        and value > 0
    ):
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")


def _require_non_negative(name: str, value: float) -> None:
    """Raise ValueError naming ``name`` unless ``value`` is a finite number >= 0 (not a bool)."""
    if not (
        isinstance(value, (int, float, np.floating, np.integer))
        and not isinstance(value, (bool, np.bool_))
        and math.isfinite(value)
        and value >= 0
    ):
        raise ValueError(f"{name} must be a finite non-negative number, got {value!r}")


def _real(name: str, value) -> np.ndarray:
    """``value`` as a float array; TypeError naming ``name`` unless its entries are real
    numbers (float or integer: not bool, complex, str or object)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be a real (float) array, got dtype {arr.dtype}")
    return arr.astype(float, copy=False)


def _scalar(name: str, value) -> float:
    """``value`` as a float (NaN/Inf allowed; the callers check them); TypeError naming
    ``name`` unless it is a real number (not bool, complex, str or an array)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.floating, np.integer)
    ):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__}")
    return float(value)


def _as_array(name: str, value, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``value`` as a read-only float array of the given shape (ValueError otherwise)."""
    arr = np.array(_real(name, value), dtype=float)  # a copy: the caller's array is not aliased
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr!r}")
    arr.setflags(write=False)
    return arr


def _vec2(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array of shape (2,) (ValueError otherwise; TypeError for a
    non-real dtype)."""
    arr = _real(name, value)
    if arr.shape != (2,):
        raise ValueError(f"{name} must have shape (2,), got {arr.shape}")
    return arr


# ----------------------------------------------------------------------------------------
# Arm model (sec. 2.1, Table 1)
# ----------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ArmParams:
    """Physical parameters of the planar 2-link arm (Table 1).

    Attributes:
        m1, m2: link masses [kg] (Table 1).
        l1, l2: link lengths [m] (Table 1).  ``l2`` does not enter the dynamics.
        lc1, lc2: distances from each joint to its link's centre of mass [m].  The paper
            is silent; ``l_i / 2`` as in Ge, Lee & Harris (1998), the source of Table 1
            (DESIGN.md defaults).
        I1, I2: link moments of inertia about their centres of mass [kg m^2]
            (Table 1; equal to ``m_i l_i^2 / 4``).
        g: gravitational acceleration [m/s^2] (Table 1).
    """

    m1: float = 2.0
    m2: float = 0.85
    l1: float = 0.35
    l2: float = 0.31
    lc1: float = 0.175
    lc2: float = 0.155
    I1: float = 61.25e-3
    I2: float = 20.42e-3
    g: float = 9.8

    def __post_init__(self) -> None:
        for name in ("m1", "m2", "l1", "l2", "I1", "I2"):
            _require_positive(name, getattr(self, name))
        # A centre of mass on the joint axis (lc = 0) and no gravity (g = 0, an arm moving in a
        # horizontal plane) are physical; the C++ core accepts the same ranges.
        for name in ("lc1", "lc2", "g"):
            _require_non_negative(name, getattr(self, name))


def inertia(arm: ArmParams, q) -> np.ndarray:
    """Inertia matrix M(q) of (1), sec. 2.1.

    Args:
        arm: the arm parameters.
        q: joint angles [rad], shape (2,).

    Returns:
        M, shape (2, 2), symmetric positive definite.
    """
    q = _vec2("q", q)
    c2 = np.cos(q[1])
    m11 = (
        arm.m1 * arm.lc1**2
        + arm.m2 * (arm.l1**2 + arm.lc2**2 + 2.0 * arm.l1 * arm.lc2 * c2)
        + arm.I1
        + arm.I2
    )
    m12 = arm.m2 * (arm.lc2**2 + arm.l1 * arm.lc2 * c2) + arm.I2
    m22 = arm.m2 * arm.lc2**2 + arm.I2
    return np.array([[m11, m12], [m12, m22]])


def coriolis(arm: ArmParams, q, qd) -> np.ndarray:
    """Centripetal and Coriolis matrix C(q, qd) of (1), sec. 2.1 (Christoffel form).

    With ``h = m2 l1 lc2``: C11 = -h s2 qd2, C12 = -h s2 (qd1 + qd2), C21 = h s2 qd1,
    C22 = 0.  This choice makes ``Mdot - 2C`` skew-symmetric (Lemma 2).

    Args:
        arm: the arm parameters.
        q: joint angles [rad], shape (2,).
        qd: joint velocities [rad/s], shape (2,).

    Returns:
        C, shape (2, 2).
    """
    q = _vec2("q", q)
    qd = _vec2("qd", qd)
    h = arm.m2 * arm.l1 * arm.lc2
    s2 = np.sin(q[1])
    return np.array(
        [
            [-h * s2 * qd[1], -h * s2 * (qd[0] + qd[1])],
            [h * s2 * qd[0], 0.0],
        ]
    )


def gravity(arm: ArmParams, q) -> np.ndarray:
    """Gravity torque G(q) of (1), sec. 2.1.

    Erratum: the print has ``(m1 lc2 + m2 l1) g cos q1`` in G1; the Lagrangian of the arm
    (and ``G = dP/dq``) gives ``m1 lc1`` (DESIGN.md errata).

    Args:
        arm: the arm parameters.
        q: joint angles [rad] from the horizontal, shape (2,).

    Returns:
        G, shape (2,) [N m].
    """
    q = _vec2("q", q)
    c1 = np.cos(q[0])
    c12 = np.cos(q[0] + q[1])
    g1 = (arm.m1 * arm.lc1 + arm.m2 * arm.l1) * arm.g * c1 + arm.m2 * arm.lc2 * arm.g * c12
    g2 = arm.m2 * arm.lc2 * arm.g * c12
    return np.array([g1, g2])


def potential_energy(arm: ArmParams, q) -> float:
    """Potential energy P(q) [J], zero with both links horizontal; G = dP/dq.

    Args:
        arm: the arm parameters.
        q: joint angles [rad], shape (2,).
    """
    q = _vec2("q", q)
    return float(
        (arm.m1 * arm.lc1 + arm.m2 * arm.l1) * arm.g * np.sin(q[0])
        + arm.m2 * arm.lc2 * arm.g * np.sin(q[0] + q[1])
    )


def kinetic_energy(arm: ArmParams, q, qd) -> float:
    """Kinetic energy ``1/2 qd^T M(q) qd`` [J].

    Args:
        arm: the arm parameters.
        q: joint angles [rad], shape (2,).
        qd: joint velocities [rad/s], shape (2,).
    """
    qd = _vec2("qd", qd)
    return float(0.5 * qd @ inertia(arm, q) @ qd)


def forward_dynamics(arm: ArmParams, q, qd, tau, f) -> np.ndarray:
    """Joint accelerations from (1)/(2): ``qdd = M^{-1} (tau - f - C qd - G)``.

    The 2x2 system is solved in closed form (Cramer's rule), which is exact up to rounding
    and keeps this function free of any linear-algebra library.

    Args:
        arm: the arm parameters.
        q: joint angles [rad], shape (2,).
        qd: joint velocities [rad/s], shape (2,).
        tau: control torque [N m], shape (2,).
        f: disturbance torque [N m], shape (2,) (enters (1) with a minus sign).

    Returns:
        qdd [rad/s^2], shape (2,).
    """
    q = _vec2("q", q)
    qd = _vec2("qd", qd)
    tau = _vec2("tau", tau)
    f = _vec2("f", f)
    m = inertia(arm, q)
    rhs = tau - f - coriolis(arm, q, qd) @ qd - gravity(arm, q)
    det = m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]
    return np.array(
        [
            (m[1, 1] * rhs[0] - m[0, 1] * rhs[1]) / det,
            (m[0, 0] * rhs[1] - m[1, 0] * rhs[0]) / det,
        ]
    )


def nominal(arm: ArmParams, fraction: float) -> ArmParams:
    """The controllers' nominal ("known") model, sec. 4: "only 60 % of C, G, M known".

    Returns ``arm`` with ``m1, m2, I1, I2`` multiplied by ``fraction`` (lengths and ``g``
    unchanged).  M, C and G are linear in those four parameters, so the result gives
    ``Mbar = fraction M``, ``Cbar = fraction C`` and ``Gbar = fraction G`` (up to rounding).

    Args:
        arm: the true arm.
        fraction: the known fraction, > 0 (the paper's 0.6).
    """
    _require_positive("fraction", fraction)
    return replace(
        arm,
        m1=arm.m1 * fraction,
        m2=arm.m2 * fraction,
        I1=arm.I1 * fraction,
        I2=arm.I2 * fraction,
    )


# ----------------------------------------------------------------------------------------
# Disturbance (sec. 4)
# ----------------------------------------------------------------------------------------


# eq=False: the fields are arrays, so the generated __eq__/__hash__ would not work.
@dataclass(frozen=True, eq=False)
class DisturbanceParams:
    """Multiple disturbance of sec. 4: ``f = F omega + f_d(t)``, ``omega_dot = Mexo omega``.

    Attributes:
        F: gain of the exogenous state, shape (2, 2) (sec. 4).
        Mexo: the paper's script-M, dynamics of the exogenous state, shape (2, 2) (sec. 4).
        omega0: initial exogenous state, shape (2,).  Paper silent; [1, 1] (DESIGN.md defaults).
        fd_amplitude: amplitudes of ``f_d = [a1 sin(w t), a2 cos(w t)]`` [N m], shape (2,).
        fd_frequency: the frequency ``w`` of ``f_d`` [rad/s].
    All arrays are stored as read-only float copies.
    """

    F: np.ndarray = field(default_factory=lambda: np.array([[10.0, 20.0], [5.0, 6.0]]))
    Mexo: np.ndarray = field(default_factory=lambda: np.array([[-0.5, 0.0], [0.0, -0.1]]))
    omega0: np.ndarray = field(default_factory=lambda: np.array([1.0, 1.0]))
    fd_amplitude: np.ndarray = field(default_factory=lambda: np.array([0.1, 0.1]))
    fd_frequency: float = 1.0

    def __post_init__(self) -> None:
        # frozen dataclass: fields are set through object.__setattr__
        object.__setattr__(self, "F", _as_array("F", self.F, (2, 2)))
        object.__setattr__(self, "Mexo", _as_array("Mexo", self.Mexo, (2, 2)))
        object.__setattr__(self, "omega0", _as_array("omega0", self.omega0, (2,)))
        object.__setattr__(self, "fd_amplitude", _as_array("fd_amplitude", self.fd_amplitude, (2,)))
        if not math.isfinite(self.fd_frequency):
            raise ValueError(f"fd_frequency must be finite, got {self.fd_frequency!r}")
        object.__setattr__(self, "fd_frequency", float(self.fd_frequency))


def disturbance(dist: DisturbanceParams, t: float, omega) -> np.ndarray:
    """Disturbance torque ``f(t, omega) = F omega + f_d(t)`` (sec. 4).

    ``f_d(t) = [fd_amplitude1 sin(fd_frequency t), fd_amplitude2 cos(fd_frequency t)]``
    (the paper's ``[0.1 sin t, 0.1 cos t]``).

    Args:
        dist: the disturbance parameters.
        t: time [s].
        omega: exogenous state, shape (2,).

    Returns:
        f [N m], shape (2,).
    """
    omega = _vec2("omega", omega)
    wt = dist.fd_frequency * t
    f_d = np.array([dist.fd_amplitude[0] * np.sin(wt), dist.fd_amplitude[1] * np.cos(wt)])
    return dist.F @ omega + f_d


# simulate() has a parameter called ``disturbance``; this alias keeps the function reachable.
_disturbance_torque = disturbance


def exo_rate(dist: DisturbanceParams, omega) -> np.ndarray:
    """Rate of the exogenous state, ``omega_dot = Mexo omega`` (sec. 4).

    Args:
        dist: the disturbance parameters.
        omega: exogenous state, shape (2,).

    Returns:
        omega_dot, shape (2,).
    """
    return dist.Mexo @ _vec2("omega", omega)


# ----------------------------------------------------------------------------------------
# Reference trajectory (sec. 4)
# ----------------------------------------------------------------------------------------


class ReferenceSample(NamedTuple):
    """Desired trajectory at one instant; each field has shape (2,).

    Attributes:
        xd: desired joint angles [rad].
        xd_dot: their first time derivative [rad/s].
        xd_ddot: their second time derivative [rad/s^2].
    """

    xd: np.ndarray
    xd_dot: np.ndarray
    xd_ddot: np.ndarray


@dataclass(frozen=True, eq=False)
class SinusoidReference:
    """Per-joint sinusoid ``xd_i = amplitude_i sin(frequency_i t + phase_i) + offset_i``.

    The defaults give the paper's ``xd = [sin t, cos t]`` (sec. 4).  Every field is an
    array of shape (2,), stored as a read-only float copy.
    """

    amplitude: np.ndarray = field(default_factory=lambda: np.array([1.0, 1.0]))
    frequency: np.ndarray = field(default_factory=lambda: np.array([1.0, 1.0]))
    phase: np.ndarray = field(default_factory=lambda: np.array([0.0, math.pi / 2]))
    offset: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0]))

    def __post_init__(self) -> None:
        for name in ("amplitude", "frequency", "phase", "offset"):
            object.__setattr__(self, name, _as_array(name, getattr(self, name), (2,)))

    def sample(self, t: float) -> ReferenceSample:
        """The desired angles and their first two derivatives, in closed form, at time t [s]."""
        arg = self.frequency * t + self.phase
        xd = self.amplitude * np.sin(arg) + self.offset
        xd_dot = self.amplitude * self.frequency * np.cos(arg)
        xd_ddot = -self.amplitude * self.frequency**2 * np.sin(arg)
        return ReferenceSample(xd, xd_dot, xd_ddot)


# ----------------------------------------------------------------------------------------
# RBF network (sec. 2.2)
# ----------------------------------------------------------------------------------------


def default_centres(n_inputs: int, n_nodes: int) -> np.ndarray:
    """Default RBF centres (DESIGN.md defaults): evenly spread over [-1.5, 1.5] in every input.

    Column j (j = 0..N-1) has every coordinate equal to ``-1.5 + 3 j / (N - 1)``.

    Args:
        n_inputs: input dimension In (>= 1).
        n_nodes: number of nodes N (>= 2; the paper requires N > 1).

    Returns:
        centres, shape (n_inputs, n_nodes).
    """
    if int(n_inputs) != n_inputs or n_inputs < 1:
        raise ValueError(f"n_inputs must be an integer >= 1, got {n_inputs!r}")
    if int(n_nodes) != n_nodes or n_nodes < 2:
        raise ValueError(f"n_nodes must be an integer >= 2, got {n_nodes!r}")
    centres = np.empty((int(n_inputs), int(n_nodes)))
    for j in range(int(n_nodes)):
        centres[:, j] = -1.5 + 3.0 * j / (n_nodes - 1)
    return centres


class RbfNetwork:
    """Gaussian radial-basis-function regressor S(x) of sec. 2.2.

    ``S_j(x) = exp(-||x - c_j||^2 / (2 b_j^2))``, j = 1..N.

    Erratum: the print has ``exp(-||x - iota_j|| / lambda_j)``, which the text calls
    Gaussian but is not (the norm is not squared); we use the usual Gaussian (DESIGN.md errata).

    Args:
        centres: c_j as columns, shape (In, N).
        widths: b_j, shape (N,), all > 0.
    """

    def __init__(self, centres, widths) -> None:
        centres = np.array(_real("centres", centres), dtype=float)
        widths = np.array(_real("widths", widths), dtype=float)
        if centres.ndim != 2 or centres.shape[0] < 1 or centres.shape[1] < 1:
            raise ValueError(f"centres must have shape (n_inputs, n_nodes), got {centres.shape}")
        if not np.all(np.isfinite(centres)):
            raise ValueError("centres must be finite")
        if widths.shape != (centres.shape[1],):
            raise ValueError(f"widths must have shape ({centres.shape[1]},), got {widths.shape}")
        if not np.all(np.isfinite(widths)) or not np.all(widths >= _limits.MIN_WIDTH):
            raise ValueError(f"widths: every width must be finite and >= 1e-150 (kMinWidth), "
                             f"got {widths!r}")
        centres.setflags(write=False)
        widths.setflags(write=False)
        self.centres = centres
        self.widths = widths

    @classmethod
    def default(cls, n_inputs: int, n_nodes: int, width: float = 2.0) -> RbfNetwork:
        """Network with :func:`default_centres` and every width ``width`` (DESIGN.md defaults)."""
        _require_positive("width", width)
        return cls(default_centres(n_inputs, n_nodes), np.full(int(n_nodes), float(width)))

    @property
    def n_inputs(self) -> int:
        """Input dimension In."""
        return self.centres.shape[0]

    @property
    def n_nodes(self) -> int:
        """Number of nodes N."""
        return self.centres.shape[1]

    def evaluate(self, x) -> np.ndarray:
        """The regressor vector S(x).

        Args:
            x: network input, shape (In,).

        Returns:
            S, shape (N,), every entry in (0, 1].
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_inputs,):
            raise ValueError(f"x must have shape ({self.n_inputs},), got {x.shape}")
        s = np.empty(self.n_nodes)
        for j in range(self.n_nodes):
            d = x - self.centres[:, j]
            s[j] = math.exp(-(d @ d) / (2.0 * self.widths[j] ** 2))
        return s


# ----------------------------------------------------------------------------------------
# Real-time layer (not in the paper; docs/REALTIME.md): safety checks, torque limits,
# the lumped-disturbance observer and the one-period gain bound.  Every default is "off".
# ----------------------------------------------------------------------------------------

_INF = math.inf


def _limit2(name: str, value) -> np.ndarray:
    """A (2,) float array of limits: +-inf allowed, NaN not."""
    arr = np.array(value, dtype=float)
    if arr.shape != (2,):
        raise ValueError(f"{name} must have shape (2,), got {arr.shape}")
    if np.any(np.isnan(arr)):
        raise ValueError(f"{name} must not be NaN, got {arr!r}")
    return arr


@dataclass
class SafetyParams:
    """Torque limits and accepted measurement ranges (C++ ``armctl::SafetyParams``).

    Attributes:
        tau_max: per-joint torque limit ``|tau_i| <= tau_max_i`` [N m], > 0 (inf: none).
        freeze_on_saturation: while any joint saturates, the adaptive laws are frozen (the
            estimates keep their value for that sample: conditional integration, no wind-up).
        fault_torque: "zero" or "last_good": the torque a failed step returns.
        q_min, q_max: accepted joint angles [rad]; qd_max: accepted ``|qd_i|`` [rad/s].
        t_min, t_max: accepted sample times [s].
        xd_max, xd_dot_max, xd_ddot_max: accepted ``|x_d,i|`` and its derivatives.
    """

    tau_max: tuple = (_INF, _INF)
    freeze_on_saturation: bool = True
    fault_torque: str = "zero"
    q_min: tuple = (-_INF, -_INF)
    q_max: tuple = (_INF, _INF)
    qd_max: tuple = (_INF, _INF)
    t_min: float = -_INF
    t_max: float = _INF
    xd_max: tuple = (_INF, _INF)
    xd_dot_max: tuple = (_INF, _INF)
    xd_ddot_max: tuple = (_INF, _INF)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        if not np.all(_limit2("tau_max", self.tau_max) > 0):
            raise ValueError(f"tau_max must be > 0, got {self.tau_max!r}")
        if not np.all(_limit2("q_min", self.q_min) < _INF):
            raise ValueError("q_min must not be NaN or +inf")
        if not np.all((_limit2("q_min", self.q_min) <= _limit2("q_max", self.q_max))
                      & (_limit2("q_max", self.q_max) > -_INF)):
            raise ValueError("q_max must be >= q_min and not -inf")
        for name in ("qd_max", "xd_max", "xd_dot_max", "xd_ddot_max"):
            if not np.all(_limit2(name, getattr(self, name)) >= 0):
                raise ValueError(f"{name} must be >= 0")
        if not self.t_min < _INF:
            raise ValueError("t_min must not be NaN or +inf")
        if not (self.t_min <= self.t_max and self.t_max > -_INF):
            raise ValueError("t_max must be >= t_min and not -inf")
        if self.fault_torque not in ("zero", "last_good"):
            raise ValueError(
                f"fault_torque must be 'zero' or 'last_good', got {self.fault_torque!r}"
            )

    def measurement_fault(self, t: float, q, qd, ref: ReferenceSample):
        """``None`` if the measurement is usable, else ``(status, field)``: status
        "non_finite_input" (NaN/Inf anywhere takes precedence) or "out_of_range_input"; field
        "t", "q", "qd", "reference.xd", "reference.xd_dot" or "reference.xd_ddot"."""
        fields = [("t", np.asarray(t, dtype=float)), ("q", q), ("qd", qd),
                  ("reference.xd", ref.xd), ("reference.xd_dot", ref.xd_dot),
                  ("reference.xd_ddot", ref.xd_ddot)]
        for name, value in fields:
            if not np.all(np.isfinite(value)):
                return "non_finite_input", name
        checks = [
            ("t", self.t_min <= t <= self.t_max),
            ("q", np.all((q >= _limit2("q_min", self.q_min))
                         & (q <= _limit2("q_max", self.q_max)))),
            ("qd", np.all(np.abs(qd) <= _limit2("qd_max", self.qd_max))),
            ("reference.xd",
             np.all(np.abs(ref.xd) <= _limit2("xd_max", self.xd_max))),
            ("reference.xd_dot",
             np.all(np.abs(ref.xd_dot) <= _limit2("xd_dot_max", self.xd_dot_max))),
            ("reference.xd_ddot",
             np.all(np.abs(ref.xd_ddot) <= _limit2("xd_ddot_max", self.xd_ddot_max))),
        ]
        for name, ok in checks:
            if not ok:
                return "out_of_range_input", name
        return None

    def saturate(self, tau: np.ndarray) -> tuple[np.ndarray, bool]:
        """Clamp tau to +-tau_max per joint; returns (applied tau, whether any joint clamped)."""
        lim = _limit2("tau_max", self.tau_max)
        applied = np.clip(tau, -lim, lim)
        return applied, bool(np.any(applied != tau))


@dataclass
class DisturbanceObserverParams:
    """Generalized-momentum observer of the lumped disturbance (REALTIME.md, "Observer").

    With the nominal model, ``Mbar qdd + Cbar qd + Gbar + d = tau``; ``p = Mbar qd`` obeys
    ``p_dot = Cbar^T qd - Gbar + tau - d`` (Lemma 2), so over one period with tau held

        d_bar_k = tau_{k-1} + (g_{k-1} + g_k)/2 - (p_k - p_{k-1})/dt,   g = Cbar^T qd - Gbar
        d_hat_k = d_hat_{k-1} + gamma (d_bar_k - d_hat_{k-1}),   gamma = 1 - exp(-bandwidth dt)

    and the controller adds d_hat to its torque.  The first sample only primes it.

    Attributes:
        enabled: use the observer (default False: the paper's controllers).
        bandwidth: first-order bandwidth of d_hat [rad/s], > 0.
        d_max: clamp ``|d_hat_i| <= d_max`` [N m], > 0 (inf: none).
    """

    enabled: bool = False
    bandwidth: float = 50.0
    d_max: float = _INF

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        _require_positive("bandwidth", self.bandwidth)
        if not self.d_max > 0:
            raise ValueError(f"d_max must be > 0, got {self.d_max!r}")


def _observer_initial() -> dict:
    return {"d_hat": np.zeros(2), "p_prev": np.zeros(2), "g_prev": np.zeros(2),
            "tau_prev": np.zeros(2), "primed": False}


def _observer_update(p: DisturbanceObserverParams, obs: dict, nom: ArmParams, q, qd,
                     dt: float) -> dict:
    """The candidate next observer state at (q, qd) (tau_prev set later by the caller)."""
    p_k = inertia(nom, q) @ qd
    g_k = coriolis(nom, q, qd).T @ qd - gravity(nom, q)
    nxt = dict(obs)
    if obs["primed"]:
        d_bar = obs["tau_prev"] + 0.5 * (obs["g_prev"] + g_k) - (p_k - obs["p_prev"]) / dt
        gamma = -math.expm1(-p.bandwidth * dt)
        nxt["d_hat"] = np.clip(obs["d_hat"] + gamma * (d_bar - obs["d_hat"]), -p.d_max, p.d_max)
    nxt["p_prev"], nxt["g_prev"], nxt["primed"] = p_k, g_k, True
    return nxt


def min_inertia_eigenvalue(arm: ArmParams) -> float:
    """Smallest eigenvalue of M(q) over all q: M is affine in cos q2, so it is at q2 = 0 or pi."""
    return min(float(np.linalg.eigvalsh(inertia(arm, np.array([0.0, q2])))[0])
               for q2 in (0.0, math.pi))


def max_loop_gain(nominal: ArmParams, dt: float, factor: float = 1.0) -> float:
    """The largest total gain K on s one period allows: ``factor * lambda_min(Mbar) / dt``.

    The sampled loop ``s_{k+1} ~ (I - dt M^-1 K) s_k`` is stable for ``dt K / lambda_min(M) <
    2`` (REALTIME.md); factor 1 is dead-beat on the nominal inertia.
    """
    _require_positive("dt", dt)
    return factor * min_inertia_eigenvalue(nominal) / dt


def _raw2(name: str, value) -> np.ndarray:
    """A (2,) float array, NaN/Inf allowed (the safety check looks at them)."""
    return _vec2(name, value)


def _raw_sample(ref) -> ReferenceSample:
    """The reference sample with each field a (2,) float array, NaN/Inf allowed (the safety
    check looks at them); TypeError/ValueError naming the field otherwise."""
    if not all(hasattr(ref, f) for f in ReferenceSample._fields):
        raise TypeError(
            f"reference must be a ReferenceSample (xd, xd_dot, xd_ddot), got {type(ref).__name__}"
        )
    return ReferenceSample(*(_raw2(f"reference.{f}", getattr(ref, f))
                             for f in ReferenceSample._fields))


# ----------------------------------------------------------------------------------------
# Backstepping controller (sec. 3.1, eqs. 5, 7, 9)
# ----------------------------------------------------------------------------------------


def _default_nominal() -> ArmParams:
    return nominal(ArmParams(), 0.6)


@dataclass
class BacksteppingParams:
    """Gains and models of the backstepping controller (sec. 3.1, values of sec. 4.1).

    Attributes:
        r1: design gain of the virtual control (7); ``k1 = (1 + 2 r1) / 2``.
        r2: design gain of (9); ``k2 = (1 + 2 r2) / 2``.
        kappa: robust gain of (9).  The paper calls it ``l1``, a clash with the link
            length; renamed (DESIGN.md errata).
        sigma1: leakage of the NN weight law (9).
        sigma2: leakage of the disturbance-bound law (9).
        nominal: the known part of the model (``Cbar``, ``Gbar``); default: the true arm
            at 60 % (sec. 4).
        network: the RBF network, with In = 8 inputs ``[q, qd, alpha, alpha_dot]``.
        theta_min, theta_max: projection interval of theta_hat (default: none).
        W_projection: "none" (default), "box" (``|W_ij| <= W_bound``) or "ball"
            (``||W||_F <= W_bound``, radial scaling), applied after each Euler step.
        W_bound: half-width of the box / radius of the ball.
        observer: the lumped-disturbance observer (off by default).
        safety: torque limits and accepted measurement ranges (off by default).
    """

    r1: float = 10.0
    r2: float = 10.0
    kappa: float = 0.3
    sigma1: float = 0.002
    sigma2: float = 0.1
    nominal: ArmParams = field(default_factory=_default_nominal)
    network: RbfNetwork = field(default_factory=lambda: RbfNetwork.default(8, 7))
    theta_min: float = -_INF
    theta_max: float = _INF
    W_projection: str = "none"
    W_bound: float = _INF
    observer: DisturbanceObserverParams = field(default_factory=DisturbanceObserverParams)
    safety: SafetyParams = field(default_factory=SafetyParams)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range field."""
        _require_positive("r1", self.r1)
        _require_positive("r2", self.r2)
        _require_positive("kappa", self.kappa)
        _require_non_negative("sigma1", self.sigma1)
        _require_non_negative("sigma2", self.sigma2)
        if not isinstance(self.nominal, ArmParams):
            raise ValueError("nominal must be an ArmParams")
        if not isinstance(self.network, RbfNetwork) or self.network.n_inputs != 8:
            raise ValueError(
                "network must be an RbfNetwork with 8 inputs [q, qd, alpha, alpha_dot]"
            )
        if not self.theta_min < math.inf:
            raise ValueError("theta_min must not be NaN or +inf")
        if not (self.theta_min <= self.theta_max and self.theta_max > -math.inf):
            raise ValueError("theta_max must be >= theta_min and not -inf")
        if self.W_projection not in ("none", "box", "ball"):
            raise ValueError(
                f"W_projection must be 'none', 'box' or 'ball', got {self.W_projection!r}"
            )
        if not self.W_bound > 0:
            raise ValueError(f"W_bound must be > 0, got {self.W_bound!r}")
        self.observer.validate()
        self.safety.validate()


class BacksteppingController:
    """NN-based adaptive backstepping controller, sec. 3.1, eqs. (7) and (9).

    Args:
        params: gains and models (default :class:`BacksteppingParams`).
        W_hat0: initial NN weights, shape (N, 2), one column per joint (default zeros,
            sec. 4.1).
        theta_hat0: initial estimate of the disturbance bound (default 0, sec. 4.1).

    Attributes:
        W_hat: current weight estimate, shape (N, 2).
        theta_hat: current disturbance-bound estimate.
    """

    def __init__(
        self, params: BacksteppingParams | None = None, W_hat0=None, theta_hat0: float = 0.0
    ) -> None:
        self.params = BacksteppingParams() if params is None else params
        self.params.validate()
        n = self.params.network.n_nodes
        if W_hat0 is None:
            W_hat0 = np.zeros((n, 2))
        self._W_hat0 = _as_array("W_hat0", W_hat0, (n, 2))
        if not math.isfinite(theta_hat0):
            raise ValueError(f"theta_hat0 must be finite, got {theta_hat0!r}")
        self._theta_hat0 = float(theta_hat0)
        self.reset()

    def reset(self) -> None:
        """Return the estimates to their initial values and forget the last step."""
        self.W_hat = self._W_hat0.copy()  # writable copy
        self.theta_hat = self._theta_hat0
        self.observer_state = _observer_initial()
        self.last_tau = np.zeros(2)
        self.saturated = False
        self._internals: dict = {}

    @property
    def n_adaptive_parameters(self) -> int:
        """Number of adapted scalars: 2N weights plus theta_hat."""
        return 2 * self.params.network.n_nodes + 1

    @property
    def internals(self) -> dict:
        """Values of the last step: z1, z2, alpha, alpha_dot, nn_output (used to compute
        tau) and theta_hat, W_norm (after the update).  Empty before the first step."""
        return dict(self._internals)

    def _errors(self, q, qd, ref: ReferenceSample):
        """Tracking errors and virtual control, (7): returns z1, z2, alpha, alpha_dot."""
        p = self.params
        k1 = (1.0 + 2.0 * p.r1) / 2.0
        z1 = q - ref.xd
        alpha = ref.xd_dot - k1 * z1  # (7)
        # d/dt of (7) with z1_dot = qd - xd_dot (exact, no differentiation of signals)
        alpha_dot = ref.xd_ddot - k1 * (qd - ref.xd_dot)
        z2 = qd - alpha
        return z1, z2, alpha, alpha_dot

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """As :meth:`try_step`, but raises ValueError naming the field on a non-finite or
        out-of-range measurement or a bad dt (state unchanged) and returns only tau."""
        status, tau = self._step(t, q, qd, ref, dt, raise_on_fault=True)
        if status != "ok":
            raise ValueError(f"step at t={t}: {status} (state left unchanged)")
        return tau

    def try_step(self, t: float, q, qd, ref: ReferenceSample, dt: float):
        """One control step that never raises for bad values: ``(status, tau)`` with status
        "ok", "invalid_dt", "non_finite_input", "out_of_range_input" or "non_finite_output"
        (the names of ``armctl_core.Status``); on failure tau is the fault torque and the
        state is exactly as it was."""
        return self._step(t, q, qd, ref, dt, raise_on_fault=False)

    def _step(self, t, q, qd, ref, dt, raise_on_fault):
        """One control period: torque (9) with the current estimates, then one forward-Euler
        step of the adaptive laws (9).

        Args:
            t: sample time [s] (unused: the law is time-invariant).
            q: measured joint angles [rad], shape (2,).
            qd: measured joint velocities [rad/s], shape (2,).
            ref: desired trajectory sample at t.
            dt: control period [s], > 0 (the Euler step of the adaptive laws).

        Returns:
            (status, tau [N m], shape (2,)).
        """
        p = self.params
        t, dt = _scalar("t", t), _scalar("dt", dt)
        q, qd, ref = _raw2("q", q), _raw2("qd", qd), _raw_sample(ref)
        fault = self._fault_torque()
        if not (math.isfinite(dt) and 0 < dt <= _limits.MAX_DT):
            if raise_on_fault:
                raise ValueError(f"dt: must be finite, > 0 and <= 3600 s (kMaxDt), got {dt!r}")
            return "invalid_dt", fault
        bad = p.safety.measurement_fault(t, q, qd, ref)
        if bad is not None:
            if raise_on_fault:
                raise ValueError(f"{bad[1]}: {bad[0]} (state left unchanged)")
            return bad[0], fault
        k2 = (1.0 + 2.0 * p.r2) / 2.0

        z1, z2, alpha, alpha_dot = self._errors(q, qd, ref)
        Z = np.concatenate([q, qd, alpha, alpha_dot])  # NN input (8-vector), DESIGN.md defaults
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

        # Real-time layer (REALTIME.md; no-ops by default): observer, saturation.
        obs = self.observer_state
        if p.observer.enabled:
            obs = _observer_update(p.observer, obs, p.nominal, q, qd, dt)
            tau = tau + obs["d_hat"]
        tau, saturated = p.safety.saturate(tau)

        if saturated and p.safety.freeze_on_saturation:
            W_new, theta_new = self.W_hat, self.theta_hat  # frozen: no wind-up
        else:
            # Adaptive laws (9), forward Euler, after tau.
            # Erratum: the print has W_dot = z2^T S - sigma1 W; W is N x 2 (one column per
            # joint), so the law is S z2^T - sigma1 W, which cancels z2^T W~^T S in V2_dot.
            W_new = self.W_hat + dt * (np.outer(S, z2) - p.sigma1 * self.W_hat)
            theta_new = self.theta_hat + dt * (
                2.0 * p.kappa * (z2 @ z2) - p.sigma2 * self.theta_hat
            )
            # Projection (off by default).
            theta_new = min(max(theta_new, p.theta_min), p.theta_max)
            if p.W_projection == "box":
                W_new = np.clip(W_new, -p.W_bound, p.W_bound)
            elif p.W_projection == "ball":
                norm = math.sqrt(float(np.sum(W_new * W_new)))
                if norm > p.W_bound:
                    W_new = W_new * (p.W_bound / norm)
        if not (np.all(np.isfinite(tau)) and np.all(np.isfinite(W_new))
                and math.isfinite(theta_new) and np.all(np.isfinite(obs["d_hat"]))):
            if raise_on_fault:
                raise ValueError(f"step at t={t}: non_finite_output (state left unchanged)")
            return "non_finite_output", fault
        self.W_hat, self.theta_hat = W_new, theta_new
        if p.observer.enabled:
            obs["tau_prev"] = tau.copy()
            self.observer_state = obs
        self.last_tau = tau.copy()
        self.saturated = saturated

        self._internals = {
            "z1": z1,
            "z2": z2,
            "alpha": alpha,
            "alpha_dot": alpha_dot,
            "nn_output": nn_output,
            "theta_hat": self.theta_hat,
            "W_norm": math.sqrt(float(np.sum(self.W_hat * self.W_hat))),  # Frobenius
        }
        return "ok", tau

    def _fault_torque(self) -> np.ndarray:
        """The torque a failed step returns (SafetyParams.fault_torque)."""
        if self.params.safety.fault_torque == "last_good":
            return self.last_tau.copy()
        return np.zeros(2)

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """The function the NN estimates, (5): ``mu = -dC(q, qd) alpha - dG(q) - M(q) alpha_dot``.

        ``dX = X(true_arm) - X(nominal)``; alpha and alpha_dot as in :meth:`step` (7).

        Args:
            true_arm: the true plant parameters.
            t: time [s] (unused).
            q, qd: joint angles and velocities, shape (2,).
            ref: desired trajectory sample at t.

        Returns:
            mu, shape (2,).
        """
        q = _vec2("q", q)
        qd = _vec2("qd", qd)
        nom = self.params.nominal
        _, _, alpha, alpha_dot = self._errors(q, qd, ref)
        delta_c = coriolis(true_arm, q, qd) - coriolis(nom, q, qd)
        delta_g = gravity(true_arm, q) - gravity(nom, q)
        return -delta_c @ alpha - delta_g - inertia(true_arm, q) @ alpha_dot


# ----------------------------------------------------------------------------------------
# FV controller (sec. 3.2, eqs. 17, 19)
# ----------------------------------------------------------------------------------------


@dataclass
class FVParams:
    """Gains and models of the filtered-variable controller (sec. 3.2, values of sec. 4.2).

    Attributes:
        r1: feedback gain on s in (19).
        beta: the paper's beta1, filter gain of ``s = beta e + e_dot``.
        o0, o_rate: ``o(t) = o0 exp(-o_rate t)`` (sec. 4.2: exp(-0.2 t)); o0 > 0 keeps
            the robust terms of (19) smooth; o_rate >= 0.
        adaptive_law: "consistent" (default: laws matching the proof (21)-(22)) or
            "printed" (the laws as printed in (19), with the two right-hand sides swapped).
        nominal: the known part of the model (Mbar, Cbar, Gbar); default 60 % (sec. 4).
        network: the RBF network of phi, with In = 4 inputs ``[q, qd]``.

    Real-time options (not in the paper; docs/REALTIME.md; all off by default):
        a_min, a_max, theta_min, theta_max: projection intervals of a_hat and theta_hat,
            applied (as clipping) after each Euler step.
        sigma_a, sigma_theta: leakage, ``a_hat_dot = ||s|| phi - sigma_a a_hat``,
            ``theta_hat_dot = 2||s|| - sigma_theta theta_hat`` (consistent law).
        o_min: floor on o(t).
        robust_gain_max: cap on the small-||s|| gain ``(2 theta^2 + a^2 phi^2) / o`` of the
            robust terms, enforced by raising o; inf = off.
        observer: the lumped-disturbance observer; safety: limits and measurement ranges.
    """

    r1: float = 10.0
    beta: float = 10.0
    o0: float = 1.0
    o_rate: float = 0.2
    adaptive_law: str = "consistent"
    nominal: ArmParams = field(default_factory=_default_nominal)
    network: RbfNetwork = field(default_factory=lambda: RbfNetwork.default(4, 7))
    a_min: float = -_INF
    a_max: float = _INF
    theta_min: float = -_INF
    theta_max: float = _INF
    sigma_a: float = 0.0
    sigma_theta: float = 0.0
    o_min: float = 0.0
    robust_gain_max: float = _INF
    observer: DisturbanceObserverParams = field(default_factory=DisturbanceObserverParams)
    safety: SafetyParams = field(default_factory=SafetyParams)

    @classmethod
    def hardened(cls, dt: float, **overrides) -> FVParams:
        """The hardened preset for control period ``dt`` (REALTIME.md, "Hardened preset"),
        the same as C++ ``FVParams<N>::hardened(dt)``: the loop gain ``r1 + (2 theta^2 +
        a^2 phi^2)/o`` capped at ``max_loop_gain(nominal, dt)`` (factor 1), o >= 1e-3,
        a_hat and theta_hat projected onto [0, 10] with leakage 0.01, observer on at 50 rad/s.
        No torque limits (set ``safety``)."""
        p = cls(**overrides)
        p.robust_gain_max = max(max_loop_gain(p.nominal, dt) - p.r1, 0.1)
        p.o_min = 1e-3
        p.a_min, p.a_max, p.theta_min, p.theta_max = 0.0, 10.0, 0.0, 10.0
        p.sigma_a = p.sigma_theta = 0.01
        p.observer = DisturbanceObserverParams(enabled=True, bandwidth=50.0)
        p.validate()
        return p

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range field."""
        _require_positive("r1", self.r1)
        _require_positive("beta", self.beta)
        _require_positive("o0", self.o0)
        _require_non_negative("o_rate", self.o_rate)
        if self.adaptive_law not in ("consistent", "printed"):
            raise ValueError(
                f"adaptive_law must be 'consistent' or 'printed', got {self.adaptive_law!r}"
            )
        if not isinstance(self.nominal, ArmParams):
            raise ValueError("nominal must be an ArmParams")
        if not isinstance(self.network, RbfNetwork) or self.network.n_inputs != 4:
            raise ValueError("network must be an RbfNetwork with 4 inputs [q, qd]")
        if not self.a_min < math.inf:
            raise ValueError("a_min must not be NaN or +inf")
        if not (self.a_min <= self.a_max and self.a_max > -math.inf):
            raise ValueError("a_max must be >= a_min and not -inf")
        if not self.theta_min < math.inf:
            raise ValueError("theta_min must not be NaN or +inf")
        if not (self.theta_min <= self.theta_max and self.theta_max > -math.inf):
            raise ValueError("theta_max must be >= theta_min and not -inf")
        _require_non_negative("sigma_a", self.sigma_a)
        _require_non_negative("sigma_theta", self.sigma_theta)
        _require_non_negative("o_min", self.o_min)
        if not self.robust_gain_max > 0:
            raise ValueError(f"robust_gain_max must be > 0, got {self.robust_gain_max!r}")
        self.observer.validate()
        self.safety.validate()


class FVController:
    """Adaptive robust controller based on the filtered variable s, sec. 3.2, eq. (19).

    Args:
        params: gains and models (default :class:`FVParams`).
        a_hat0: initial estimate of the uncertainty bound a (sec. 4.2: 0.5).
        theta_hat0: initial estimate of the disturbance bound theta (sec. 4.2: 0.5).

    Attributes:
        a_hat, theta_hat: current estimates.
    """

    def __init__(
        self, params: FVParams | None = None, a_hat0: float = 0.5, theta_hat0: float = 0.5
    ) -> None:
        self.params = FVParams() if params is None else params
        self.params.validate()
        if not math.isfinite(a_hat0):
            raise ValueError(f"a_hat0 must be finite, got {a_hat0!r}")
        if not math.isfinite(theta_hat0):
            raise ValueError(f"theta_hat0 must be finite, got {theta_hat0!r}")
        self._a_hat0 = float(a_hat0)
        self._theta_hat0 = float(theta_hat0)
        self.reset()

    def reset(self) -> None:
        """Return the estimates to their initial values and forget the last step."""
        self.a_hat = self._a_hat0
        self.theta_hat = self._theta_hat0
        self.observer_state = _observer_initial()
        self.last_tau = np.zeros(2)
        self.saturated = False
        self._internals: dict = {}

    @property
    def n_adaptive_parameters(self) -> int:
        """Number of adapted scalars: a_hat and theta_hat."""
        return 2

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

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """As :meth:`try_step`, but raises ValueError naming the field on a non-finite or
        out-of-range measurement or a bad dt (state unchanged) and returns only tau."""
        status, tau = self._step(t, q, qd, ref, dt, raise_on_fault=True)
        if status != "ok":
            raise ValueError(f"step at t={t}: {status} (state left unchanged)")
        return tau

    def try_step(self, t: float, q, qd, ref: ReferenceSample, dt: float):
        """One control step that never raises for bad values: ``(status, tau)``, status one
        of the names of ``armctl_core.Status``; on failure tau is the fault torque and the
        state is exactly as it was."""
        return self._step(t, q, qd, ref, dt, raise_on_fault=False)

    def _fault_torque(self) -> np.ndarray:
        """The torque a failed step returns (SafetyParams.fault_torque)."""
        if self.params.safety.fault_torque == "last_good":
            return self.last_tau.copy()
        return np.zeros(2)

    def _step(self, t, q, qd, ref, dt, raise_on_fault):
        """One control period: torque (19) with the current estimates, then one
        forward-Euler step of the adaptive laws.

        Args:
            t: sample time [s] (enters through o(t)).
            q: measured joint angles [rad], shape (2,).
            qd: measured joint velocities [rad/s], shape (2,).
            ref: desired trajectory sample at t.
            dt: control period [s], > 0 (the Euler step of the adaptive laws).

        Returns:
            (status, tau [N m], shape (2,)).
        """
        p = self.params
        t, dt = _scalar("t", t), _scalar("dt", dt)
        q, qd, ref = _raw2("q", q), _raw2("qd", qd), _raw_sample(ref)
        fault = self._fault_torque()
        if not (math.isfinite(dt) and 0 < dt <= _limits.MAX_DT):
            if raise_on_fault:
                raise ValueError(f"dt: must be finite, > 0 and <= 3600 s (kMaxDt), got {dt!r}")
            return "invalid_dt", fault
        bad = p.safety.measurement_fault(t, q, qd, ref)  # before anything is updated
        if bad is not None:
            if raise_on_fault:
                raise ValueError(f"{bad[1]}: {bad[0]} (state left unchanged)")
            return bad[0], fault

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
        # (19)
        tau = (
            -p.r1 * s
            + c_bar @ qd
            + g_bar
            - c_bar @ s
            - m_bar @ L
            - 2.0 * s * th**2 / math.sqrt(s_norm**2 * th**2 + o**2)
            - s * a_phi**2 / math.sqrt(s_norm**2 * a_phi**2 + o**2)
        )

        # Real-time layer (REALTIME.md; no-ops by default): observer, saturation.
        obs = self.observer_state
        if p.observer.enabled:
            obs = _observer_update(p.observer, obs, p.nominal, q, qd, dt)
            tau = tau + obs["d_hat"]
        tau, saturated = p.safety.saturate(tau)

        # Adaptive laws, forward Euler, after tau.
        if saturated and p.safety.freeze_on_saturation:
            a_new, theta_new = self.a_hat, self.theta_hat  # frozen: no wind-up
        else:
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
        if not (np.all(np.isfinite(tau)) and math.isfinite(a_new) and math.isfinite(theta_new)
                and np.all(np.isfinite(obs["d_hat"]))):
            if raise_on_fault:
                raise ValueError(f"step at t={t}: non_finite_output (state left unchanged)")
            return "non_finite_output", fault
        self.a_hat, self.theta_hat = a_new, theta_new
        if p.observer.enabled:
            obs["tau_prev"] = tau.copy()
            self.observer_state = obs
        self.last_tau = tau.copy()
        self.saturated = saturated

        self._internals = {
            "e": e,
            "edot": edot,
            "s": s,
            "phi": phi,
            "a_phi": a_phi,
            "a_hat": self.a_hat,
            "theta_hat": self.theta_hat,
            "o": o,
        }
        return "ok", tau

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """The lumped uncertainty of (17): ``mu_bar = -dC qd - dG + dC s + dM L``.

        ``dX = X(true_arm) - X(nominal)``, all at (q, qd); s and L as in :meth:`step`.

        Args:
            true_arm: the true plant parameters.
            t: time [s] (unused).
            q, qd: joint angles and velocities, shape (2,).
            ref: desired trajectory sample at t.

        Returns:
            mu_bar, shape (2,).
        """
        q = _vec2("q", q)
        qd = _vec2("qd", qd)
        nom = self.params.nominal
        _, _, s, L = self._filtered(q, qd, ref)
        delta_m = inertia(true_arm, q) - inertia(nom, q)
        delta_c = coriolis(true_arm, q, qd) - coriolis(nom, q, qd)
        delta_g = gravity(true_arm, q) - gravity(nom, q)
        return -delta_c @ qd - delta_g + delta_c @ s + delta_m @ L


# ----------------------------------------------------------------------------------------
# Zero controller (open loop)
# ----------------------------------------------------------------------------------------


class ZeroController:
    """Applies no torque; for open-loop runs and energy tests."""

    n_adaptive_parameters = 0

    def reset(self) -> None:
        """Nothing to reset."""

    @property
    def internals(self) -> dict:
        """No internals."""
        return {}

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """Returns tau = 0, shape (2,)."""
        return np.zeros(2)

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """No model, no uncertainty: zeros, shape (2,)."""
        return np.zeros(2)


# ----------------------------------------------------------------------------------------
# Closed-loop simulator
# ----------------------------------------------------------------------------------------


def _plant_rate(
    arm: ArmParams, dist: DisturbanceParams, t: float, x: np.ndarray, tau: np.ndarray
) -> np.ndarray:
    """Right-hand side of the plant (2) with the exogenous system, x = [q, qd, omega] (6,).

    ``d/dt q = qd``, ``d/dt qd = M^{-1}(tau - f(t, omega) - C qd - G)``,
    ``d/dt omega = Mexo omega``.
    """
    q, qd, omega = x[0:2], x[2:4], x[4:6]
    f = _disturbance_torque(dist, t, omega)
    qdd = forward_dynamics(arm, q, qd, tau, f)
    return np.concatenate([qd, qdd, exo_rate(dist, omega)])


def _rk4_period(
    arm: ArmParams,
    dist: DisturbanceParams,
    t0: float,
    x: np.ndarray,
    tau: np.ndarray,
    dt: float,
    substeps: int,
) -> np.ndarray:
    """Advance x from t0 to t0 + dt by ``substeps`` classical RK4 steps, tau held."""
    h = dt / substeps
    for i in range(substeps):
        t = t0 + i * h
        k1 = _plant_rate(arm, dist, t, x, tau)
        k2 = _plant_rate(arm, dist, t + 0.5 * h, x + 0.5 * h * k1, tau)
        k3 = _plant_rate(arm, dist, t + 0.5 * h, x + 0.5 * h * k2, tau)
        k4 = _plant_rate(arm, dist, t + h, x + h * k3, tau)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


def _controller_step(controller, t: float, q, qd, ref: ReferenceSample, dt: float):
    """``(status, tau)`` of one controller step, for the simulator's stopping rule.

    Controllers with ``try_step`` report their own status; for any other object (e.g. the
    zero controller) a non-finite torque counts as "non_finite_output".
    """
    try_step = getattr(controller, "try_step", None)
    if try_step is not None:
        status, tau = try_step(t, q, qd, ref, dt)
        return status, np.asarray(tau, dtype=float)
    with np.errstate(all="ignore"):
        tau = np.asarray(controller.step(t, q, qd, ref, dt), dtype=float)
    return ("ok" if np.all(np.isfinite(tau)) else "non_finite_output"), tau


#: The core's internal columns per controller class (Output::kInternals), for the budget.
_CORE_INTERNALS = {"BacksteppingController": 12, "FVController": 11, "PDController": 4,
                   "ComputedTorqueController": 6, "ZeroController": 0}


def simulate(
    controller,
    arm: ArmParams | None = None,
    disturbance: DisturbanceParams | None = None,
    reference=None,
    dt: float = 1e-3,
    substeps: int = 4,
    duration: float = 20.0,
    q0=(0.3, 0.7),
    qd0=(0.0, 0.0),
    *,
    memory_budget=None,
) -> dict:
    """Closed-loop simulation, DESIGN.md "Closed-loop simulator".

    For k = 0..n (n = round(duration / dt), t_k = k dt): record the plant state at t_k;
    sample the reference; tau_k = controller.step(t_k, q, qd, ref, dt); record tau_k, the
    disturbance f(t_k, omega_k), the true lumped uncertainty at t_k and the internals; if
    k < n, advance (q, qd, omega) to t_{k+1} by ``substeps`` RK4 steps with tau_k held.

    The controller is used as given (it is not reset): pass a fresh one, or call its
    ``reset()``, for a run from the initial estimates.

    Args:
        controller: a BacksteppingController, FVController, ZeroController or any object
            with ``step``, ``internals`` and ``lumped_uncertainty`` of the same form.
        arm: the true plant (default ArmParams()).
        disturbance: the disturbance (default DisturbanceParams()); omega(0) = omega0.
        reference: any object with ``sample(t) -> ReferenceSample`` (default
            SinusoidReference(), the paper's [sin t, cos t]).
        dt: control period [s], > 0.
        substeps: RK4 steps per control period, integer >= 1.
        duration: simulated time [s], >= dt, at most 1e9 periods (the core's rules).
        q0, qd0: initial joint angles [rad] and velocities [rad/s], shape (2,) (sec. 4.1).
        memory_budget: bytes (or a size such as "2GiB") the outputs may take, as the core
            counts them (float64 arrays); default ARMCTL_MEMORY_BUDGET, else 2 GiB. A run
            above it raises MemoryError before anything runs (armctl._limits).

    Returns:
        dict of numpy arrays with one row per recorded sample: ``t`` (n+1,), ``q``,
        ``qd``, ``omega``, ``xd``, ``xd_dot``, ``xd_ddot``, ``tau``, ``f``, ``mu`` (each
        (n+1, 2)), one key per controller internal ((n+1,) or (n+1, 2)), plus
        ``status`` and ``failed_step`` (int; -1 when ok).  Stopping rule (DESIGN.md): if
        the plant state at t_k is non-finite, the run stops with status "diverged" and
        failed_step = k; if the controller's step at t_k fails (``try_step`` returns a
        status other than "ok", or a controller without ``try_step`` returns a non-finite
        torque: "non_finite_output"), the run stops with that status and failed_step = k.
        Either way rows 0..k-1 (the last good samples) are kept.
    """
    arm = ArmParams() if arm is None else arm
    dist = DisturbanceParams() if disturbance is None else disturbance
    reference = SinusoidReference() if reference is None else reference
    # The core's rules and caps (simulator.hpp, armctl._limits), checked before anything runs.
    dt = _scalar("SimSettings.dt", dt)
    duration = _scalar("SimSettings.duration", duration)
    if isinstance(substeps, (bool, np.bool_)) or not isinstance(substeps, (int, np.integer)):
        raise TypeError(f"SimSettings.substeps: expected an int, got {type(substeps).__name__}")
    substeps = int(substeps)
    _limits.check_settings(dt, substeps, duration)
    q0 = _as_array("SimSettings.q0", q0, (2,))
    qd0 = _as_array("SimSettings.qd0", qd0, (2,))
    _limits.check_memory(dt, duration, _CORE_INTERNALS.get(type(controller).__name__, 0),
                         memory_budget)

    n = round(duration / dt)
    x = np.concatenate([q0, qd0, dist.omega0])
    rows: dict[str, list] = {
        k: [] for k in ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f", "mu")
    }
    internal_rows: dict[str, list] = {}
    status, failed_step = "ok", -1

    for k in range(n + 1):
        t = k * dt
        if not np.all(np.isfinite(x)):  # the state at t_k: rows 0..k-1 are kept
            status, failed_step = "diverged", k
            break
        q, qd, omega = x[0:2].copy(), x[2:4].copy(), x[4:6].copy()
        ref = reference.sample(t)
        step_status, tau = _controller_step(controller, t, q, qd, ref, dt)
        if step_status != "ok":  # the step failed at t_k: rows 0..k-1 are kept
            status, failed_step = step_status, k
            break

        rows["t"].append(t)
        rows["q"].append(q)
        rows["qd"].append(qd)
        rows["omega"].append(omega)
        rows["xd"].append(np.asarray(ref.xd, dtype=float))
        rows["xd_dot"].append(np.asarray(ref.xd_dot, dtype=float))
        rows["xd_ddot"].append(np.asarray(ref.xd_ddot, dtype=float))
        rows["tau"].append(tau)
        rows["f"].append(_disturbance_torque(dist, t, omega))
        rows["mu"].append(controller.lumped_uncertainty(arm, t, q, qd, ref))
        for name, value in controller.internals.items():
            if name in rows:
                raise ValueError(f"controller internal {name!r} clashes with a simulator key")
            internal_rows.setdefault(name, []).append(np.array(value, dtype=float))

        if k < n:
            with np.errstate(all="ignore"):  # a diverging run may overflow; checked at k + 1
                x = _rk4_period(arm, dist, t, x, tau, dt, substeps)

    # (n_rows,) for t, (n_rows, 2) for the rest, also when no row was kept
    result: dict = {
        name: np.array(values, dtype=float).reshape((len(values),) + (() if name == "t" else (2,)))
        for name, values in rows.items()
    }
    result.update({name: np.array(values) for name, values in internal_rows.items()})
    result["status"] = status
    result["failed_step"] = failed_step
    return result


# ----------------------------------------------------------------------------------------
# Baselines (not in the paper; docs/STUDIES.md): PD + gravity compensation, computed torque
# ----------------------------------------------------------------------------------------


class _BaselineController:
    """The step/try_step pair of the baselines, with the safety layer of the adaptive
    controllers (SafetyParams: measurement checks first, then the law, then the torque limit;
    on failure the fault torque and the state untouched).  Subclasses give ``_law``."""

    n_adaptive_parameters = 0

    def reset(self) -> None:
        """Forget the last step (there are no estimates)."""
        self.last_tau = np.zeros(2)
        self.saturated = False
        self._internals: dict = {}

    @property
    def internals(self) -> dict:
        """Values of the last step (see the subclass).  Empty before the first step."""
        return dict(self._internals)

    def step(self, t: float, q, qd, ref: ReferenceSample, dt: float) -> np.ndarray:
        """As :meth:`try_step`, but raises ValueError naming the field on a non-finite or
        out-of-range measurement or a bad dt (state unchanged) and returns only tau."""
        status, tau = self._step(t, q, qd, ref, dt, raise_on_fault=True)
        if status != "ok":
            raise ValueError(f"step at t={t}: {status} (state left unchanged)")
        return tau

    def try_step(self, t: float, q, qd, ref: ReferenceSample, dt: float):
        """``(status, tau)``, never raising for bad values; on failure tau is the fault
        torque (SafetyParams.fault_torque) and the state is exactly as it was."""
        return self._step(t, q, qd, ref, dt, raise_on_fault=False)

    def _fault_torque(self) -> np.ndarray:
        if self.params.safety.fault_torque == "last_good":
            return self.last_tau.copy()
        return np.zeros(2)

    def _step(self, t, q, qd, ref, dt, raise_on_fault):
        p = self.params
        t, dt = _scalar("t", t), _scalar("dt", dt)
        q, qd, ref = _raw2("q", q), _raw2("qd", qd), _raw_sample(ref)
        fault = self._fault_torque()
        if not (math.isfinite(dt) and 0 < dt <= _limits.MAX_DT):
            if raise_on_fault:
                raise ValueError(f"dt: must be finite, > 0 and <= 3600 s (kMaxDt), got {dt!r}")
            return "invalid_dt", fault
        bad = p.safety.measurement_fault(t, q, qd, ref)
        if bad is not None:
            if raise_on_fault:
                raise ValueError(f"{bad[1]}: {bad[0]} (state left unchanged)")
            return bad[0], fault
        with np.errstate(all="ignore"):  # an overflow is caught just below
            tau, internals = self._law(q, qd, ref)
        tau, saturated = p.safety.saturate(tau)
        if not np.all(np.isfinite(tau)):
            if raise_on_fault:
                raise ValueError(f"step at t={t}: non_finite_output (state left unchanged)")
            return "non_finite_output", fault
        self.last_tau = tau.copy()
        self.saturated = saturated
        self._internals = internals
        return "ok", tau


@dataclass
class PDParams:
    """Gains and model of the PD + nominal gravity compensation baseline.

    ``tau = -kp e - kd e_dot + Gbar(q)``, ``e = q - xd``.  The defaults (kp = 100 N m/rad,
    kd = 20 N m s/rad) are this project's choice (cpp/include/armctl/pd_controller.hpp).

    Attributes:
        kp: proportional gain [N m/rad], > 0.
        kd: derivative gain [N m s/rad], >= 0.
        nominal: the known model (``Gbar``); default the true arm at 60 % (sec. 4).
        safety: torque limits and accepted measurement ranges (off by default).
    """

    kp: float = 100.0
    kd: float = 20.0
    nominal: ArmParams = field(default_factory=_default_nominal)
    safety: SafetyParams = field(default_factory=SafetyParams)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range field."""
        _require_positive("kp", self.kp)
        _require_non_negative("kd", self.kd)
        if not isinstance(self.nominal, ArmParams):
            raise ValueError("nominal must be an ArmParams")
        if not isinstance(self.safety, SafetyParams):
            raise ValueError("safety must be a SafetyParams")
        self.safety.validate()


class PDController(_BaselineController):
    """Baseline: PD feedback plus nominal gravity compensation (nothing is adapted).
    Internals: e, edot."""

    def __init__(self, params: PDParams | None = None) -> None:
        self.params = PDParams() if params is None else params
        self.params.validate()
        self.reset()

    def _law(self, q, qd, ref: ReferenceSample):
        """``tau = -kp e - kd e_dot + Gbar(q)`` [N m], shape (2,), and the internals."""
        p = self.params
        e = q - ref.xd
        edot = qd - ref.xd_dot
        tau = -p.kp * e - p.kd * edot + gravity(p.nominal, q)
        return tau, {"e": e, "edot": edot}

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """The model error left uncompensated, ``mu = -(G(q) - Gbar(q))``, shape (2,)."""
        q = _vec2("q", q)
        return -(gravity(true_arm, q) - gravity(self.params.nominal, q))


@dataclass
class ComputedTorqueParams:
    """Gains and model of the computed-torque baseline on the nominal model.

    ``tau = Mbar (xd_ddot - kd e_dot - kp e) + Cbar qd + Gbar``.  The defaults (kp = 400
    1/s^2, kd = 40 1/s: omega_n = 20 rad/s, zeta = 1 for the exact model) are this project's
    choice (cpp/include/armctl/computed_torque_controller.hpp).

    Attributes:
        kp: proportional gain on the acceleration [1/s^2], > 0.
        kd: derivative gain on the acceleration [1/s], >= 0.
        nominal: the known model (``Mbar, Cbar, Gbar``); default the true arm at 60 %.
        safety: torque limits and accepted measurement ranges (off by default).
    """

    kp: float = 400.0
    kd: float = 40.0
    nominal: ArmParams = field(default_factory=_default_nominal)
    safety: SafetyParams = field(default_factory=SafetyParams)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range field."""
        _require_positive("kp", self.kp)
        _require_non_negative("kd", self.kd)
        if not isinstance(self.nominal, ArmParams):
            raise ValueError("nominal must be an ArmParams")
        if not isinstance(self.safety, SafetyParams):
            raise ValueError("safety must be a SafetyParams")
        self.safety.validate()


class ComputedTorqueController(_BaselineController):
    """Baseline: computed torque (inverse dynamics) on the nominal model (nothing adapted).
    Internals: e, edot, v (commanded acceleration)."""

    def __init__(self, params: ComputedTorqueParams | None = None) -> None:
        self.params = ComputedTorqueParams() if params is None else params
        self.params.validate()
        self.reset()

    def _command(self, q, qd, ref: ReferenceSample):
        p = self.params
        e = q - ref.xd
        edot = qd - ref.xd_dot
        v = ref.xd_ddot - p.kd * edot - p.kp * e
        return e, edot, v

    def _law(self, q, qd, ref: ReferenceSample):
        """``tau = Mbar(q) v + Cbar(q, qd) qd + Gbar(q)``, ``v = xd_ddot - kd e_dot - kp e``
        [N m], shape (2,), and the internals."""
        nom = self.params.nominal
        e, edot, v = self._command(q, qd, ref)
        tau = inertia(nom, q) @ v + coriolis(nom, q, qd) @ qd + gravity(nom, q)
        return tau, {"e": e, "edot": edot, "v": v}

    def lumped_uncertainty(
        self, true_arm: ArmParams, t: float, q, qd, ref: ReferenceSample
    ) -> np.ndarray:
        """The model error ``mu = -dM v - dC qd - dG`` (``dX = X(true) - X(nominal)``), so
        that ``M (e_ddot + kd e_dot + kp e) = mu - f``; shape (2,)."""
        q = _vec2("q", q)
        qd = _vec2("qd", qd)
        nom = self.params.nominal
        _, _, v = self._command(q, qd, ref)
        d_m = inertia(true_arm, q) - inertia(nom, q)
        d_c = coriolis(true_arm, q, qd) - coriolis(nom, q, qd)
        d_g = gravity(true_arm, q) - gravity(nom, q)
        return -d_m @ v - d_c @ qd - d_g


__all__ += ["PDParams", "PDController", "ComputedTorqueParams", "ComputedTorqueController"]
