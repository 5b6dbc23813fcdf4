"""The model interface of the reference (C++ ``model.hpp`` free functions): what a plant or a
nominal model is, for any joint count n.

A *model* is any object with

* ``dof``: the joint count n (an int; the C++ ``dof_v<Model>``);
* ``inertia(q)``: M(q) of (1), shape (n, n), symmetric positive definite;
* ``coriolis(q, qd)``: C(q, qd) of (1) in Christoffel form (``Mdot - 2C`` skew, Lemma 2),
  shape (n, n);
* ``gravity(q)``: G(q) of (1), shape (n,);
* ``forward_dynamics(q, qd, tau, f)``: ``qdd = M^{-1}(tau - f - C qd - G)`` of (1)/(2),
  shape (n,);
* ``dynamics_terms(q, qd)``: :class:`DynamicsTerms` (M, C, G) at once;
* ``min_inertia_eigenvalue()``: the smallest eigenvalue of M over the joint range (the FV
  one-period gain bound ``lambda_min(Mbar)/dt``, REALTIME.md).

``q``, ``qd``, ``tau`` and ``f`` are joint vectors of shape (n,) [rad, rad/s, N m, N m].
Two models implement it: the paper's closed-form 2-link arm :class:`armctl.reference.model.
ArmParams` (n = 2) and :class:`armctl.reference.pin_model.PinModel` (any URDF, Python
Pinocchio).  The free functions below are what the laws call (``inertia(p.nominal, q)``), so a
law reads the same whatever the model.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

#: What an object needs to be a model (the methods of the module docstring).
MODEL_METHODS = ("inertia", "coriolis", "gravity", "forward_dynamics", "dynamics_terms",
                 "min_inertia_eigenvalue")


class DynamicsTerms(NamedTuple):
    """M(q) (n, n), C(q, qd) (n, n) and G(q) (n,) of (1) at one state (C++ ``DynamicsTerms``)."""

    M: np.ndarray
    C: np.ndarray
    G: np.ndarray


class _ModelMeta(type):
    def __instancecheck__(cls, obj) -> bool:
        return is_model(obj)


class Model(metaclass=_ModelMeta):
    """``isinstance(x, Model)`` is true for every object with the model interface (duck typed:
    ArmParams, PinModel, or any user class with ``dof`` and the methods of the module
    docstring)."""


def is_model(obj) -> bool:
    """Whether ``obj`` has the model interface: an int ``dof`` >= 1 and every method."""
    n = getattr(obj, "dof", None)
    return (isinstance(n, (int, np.integer)) and not isinstance(n, bool) and n >= 1
            and all(callable(getattr(obj, m, None)) for m in MODEL_METHODS))


def dof(model) -> int:
    """The joint count n of a model (C++ ``dof_v<Model>``)."""
    return int(model.dof)


def inertia(model, q) -> np.ndarray:
    """M(q) of (1), shape (n, n), SPD; q: joint angles [rad], shape (n,)."""
    return model.inertia(q)


def coriolis(model, q, qd) -> np.ndarray:
    """C(q, qd) of (1) (Christoffel form, Lemma 2), shape (n, n); q [rad], qd [rad/s], (n,)."""
    return model.coriolis(q, qd)


def gravity(model, q) -> np.ndarray:
    """G(q) of (1) [N m], shape (n,); q: joint angles [rad], shape (n,)."""
    return model.gravity(q)


def forward_dynamics(model, q, qd, tau, f) -> np.ndarray:
    """``qdd = M^{-1}(tau - f - C qd - G)`` of (1)/(2) [rad/s^2], shape (n,).

    Args:
        model: the plant.
        q, qd: joint angles [rad] and velocities [rad/s], shape (n,).
        tau: control torque [N m], shape (n,).
        f: disturbance torque [N m], shape (n,) (enters (1) with a minus sign).
    """
    return model.forward_dynamics(q, qd, tau, f)


def dynamics_terms(model, q, qd) -> DynamicsTerms:
    """M, C and G of (1) at (q, qd) at once (C++ ``dynamics_terms``)."""
    return model.dynamics_terms(q, qd)


def model_error(true_arm, nominal, q, qd, *, with_inertia: bool = True) -> DynamicsTerms:
    """``dX = X(true_arm) - X(nominal)`` for X = M(q), C(q, qd), G(q): what the lumped
    uncertainties of (5), (17) and of the computed-torque baseline are made of (shapes as in
    :class:`DynamicsTerms`; ``M`` is None with ``with_inertia=False``, for a caller that needs
    only dC and dG). q [rad], qd [rad/s], shape (n,)."""
    d_m = inertia(true_arm, q) - inertia(nominal, q) if with_inertia else None
    return DynamicsTerms(d_m, coriolis(true_arm, q, qd) - coriolis(nominal, q, qd),
                         gravity(true_arm, q) - gravity(nominal, q))


def min_inertia_eigenvalue(model) -> float:
    """lambda_min of M over the joint range (closed form: exact; PinModel: sampled)."""
    return float(model.min_inertia_eigenvalue())


def joint_vector(name: str, value, n: int) -> np.ndarray:
    """``value`` as a float array of shape (n,) (ValueError naming ``name`` otherwise; a
    TypeError for a non-real dtype); NaN/Inf allowed (the safety check looks at them)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be a real (float) array, got dtype {arr.dtype}")
    arr = arr.astype(float, copy=False)
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    return arr
