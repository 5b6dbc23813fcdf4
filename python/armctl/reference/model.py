"""Arm model of the reference (C++ ``model.hpp``): the planar 2-link arm of sec. 2.1.

Joint angles ``q = [q1, q2]`` are measured from the horizontal (gravity along -y), so the
gravity torque is proportional to ``cos q1``.  Vectors have shape (2,), matrices (2, 2).
Equation numbers are the paper's; departures from the print are marked "erratum".
:class:`ArmParams` is a model of :mod:`armctl.reference.dynamics` (``dof = 2``; its methods
are the closed-form functions of this module, so their numbers are exactly these).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from armctl.reference import fields as fl
from armctl.reference.dynamics import DynamicsTerms
from armctl.reference.fields import _require_positive, _vec2


def _pos(default, unit, doc, eq="Table 1"):
    """A finite, strictly positive physical constant."""
    return fl.real(default, unit, doc, eq, min=0.0, min_inclusive=False)


def _nonneg(default, unit, doc, eq=""):
    """A finite constant >= 0."""
    return fl.real(default, unit, doc, eq, min=0.0)


@dataclass(frozen=True)
class ArmParams:
    """Physical parameters of the planar 2-link arm (Table 1).

    ``lc1, lc2``: the paper is silent; ``l_i / 2`` as in Ge, Lee & Harris (1998), the source
    of Table 1 (DESIGN.md defaults).  ``I_i`` equal ``m_i l_i^2 / 4``.  A centre of mass on the
    joint axis (lc = 0) and no gravity (g = 0, an arm moving in a horizontal plane) are
    physical; the C++ core accepts the same ranges.
    """

    m1: float = _pos(2.0, "kg", "mass of link 1")
    m2: float = _pos(0.85, "kg", "mass of link 2")
    l1: float = _pos(0.35, "m", "length of link 1")
    l2: float = _pos(0.31, "m", "length of link 2 (enters only through lc2)")
    lc1: float = _nonneg(0.175, "m", "joint 1 to the centre of mass of link 1 (l1/2)")
    lc2: float = _nonneg(0.155, "m", "joint 2 to the centre of mass of link 2 (l2/2)")
    I1: float = _pos(61.25e-3, "kg m^2", "inertia of link 1 about its centre of mass")
    I2: float = _pos(20.42e-3, "kg m^2", "inertia of link 2 about its centre of mass")
    g: float = _nonneg(9.8, "m/s^2", "gravitational acceleration", "Table 1")

    #: joint count (the model interface of :mod:`armctl.reference.dynamics`; C++ ``kDof``)
    dof: ClassVar[int] = 2

    def __post_init__(self) -> None:
        fl.apply(self)

    # The model interface (armctl.reference.dynamics): the closed forms of this module.
    def inertia(self, q) -> np.ndarray:
        """M(q) of (1): :func:`inertia`."""
        return inertia(self, q)

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, qd) of (1): :func:`coriolis`."""
        return coriolis(self, q, qd)

    def gravity(self, q) -> np.ndarray:
        """G(q) of (1): :func:`gravity`."""
        return gravity(self, q)

    def forward_dynamics(self, q, qd, tau, f) -> np.ndarray:
        """qdd of (1)/(2): :func:`forward_dynamics`."""
        return forward_dynamics(self, q, qd, tau, f)

    def dynamics_terms(self, q, qd) -> DynamicsTerms:
        """M, C, G of (1) at once (each as its own function computes it)."""
        return DynamicsTerms(inertia(self, q), coriolis(self, q, qd), gravity(self, q))

    def min_inertia_eigenvalue(self) -> float:
        """lambda_min of M over every q: :func:`min_inertia_eigenvalue`."""
        return min_inertia_eigenvalue(self)

    def scaled(self, fraction: float) -> ArmParams:
        """The nominal model at ``fraction`` of the inertial parameters: :func:`nominal`."""
        return nominal(self, fraction)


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
        arm: the true arm (another model: its own ``scaled(fraction)``, e.g. PinModel).
        fraction: the known fraction, > 0 (the paper's 0.6).
    """
    _require_positive("fraction", fraction)
    if not isinstance(arm, ArmParams):
        return arm.scaled(fraction)
    return replace(
        arm,
        m1=arm.m1 * fraction,
        m2=arm.m2 * fraction,
        I1=arm.I1 * fraction,
        I2=arm.I2 * fraction,
    )


# ----------------------------------------------------------------------------------------


def min_inertia_eigenvalue(arm: ArmParams) -> float:
    """Smallest eigenvalue of M(q) over all q: M is affine in cos q2, so it is at q2 = 0 or pi."""
    return min(float(np.linalg.eigvalsh(inertia(arm, np.array([0.0, q2])))[0])
               for q2 in (0.0, math.pi))


def default_nominal() -> ArmParams:
    """The controllers' default known model: the true arm at 60 % (sec. 4)."""
    return nominal(ArmParams(), 0.6)
