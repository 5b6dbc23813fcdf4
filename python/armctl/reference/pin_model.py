"""A model of the reference from a URDF, computed with Python Pinocchio (PyPI ``pin``): the
n-joint counterpart of the closed-form arm (C++ ``pinocchio_model.hpp``).

:class:`PinModel` has the model interface of :mod:`armctl.reference.dynamics`, so every law and
the simulator of the reference run on it unchanged.  Its terms are those of (1) for the rigid
bodies of the URDF plus a diagonal armature (rotor inertia reflected to the joint):

* ``inertia(q)``: ``pin.crba`` (which adds ``model.armature`` to the diagonal), the upper
  triangle mirrored to the lower one (crba fills only the upper triangle);
* ``coriolis(q, qd)``: ``pin.computeCoriolisMatrix``, the Christoffel form, so that
  ``Mdot - 2C`` is skew-symmetric (Lemma 2);
* ``gravity(q)``: ``pin.computeGeneralizedGravity``;
* ``forward_dynamics(q, qd, tau, f)``: ``pin.aba(q, qd, tau - f)`` (armature included), i.e.
  ``M^{-1}(tau - f - C qd - G)`` of (1)/(2).

Joints that are not controlled (a gripper's fingers) are locked at a configuration and removed
with ``pin.buildReducedModel``; every remaining joint must have one degree of freedom (nq = nv
= 1: revolute or prismatic).  The model is constant; its ``pin.Data`` is the workspace, built
once at construction (one thread owns a model, as a controller).
"""

from __future__ import annotations

import math
import os

import numpy as np

from armctl.reference.dynamics import DynamicsTerms, joint_vector

#: Configurations sampled for the lambda_min(M) estimate, the middle of the range first (the
#: C++ kDefaultEigenSamples).
N_EIG_SAMPLES = 512
_MASK = (1 << 64) - 1


def _pin():
    import pinocchio as pin  # a test dependency (PyPI pin); imported when a model is built

    return pin


def _is_xml(urdf: str) -> bool:
    return "<robot" in urdf


def _model_array(attribute: str, doc: str) -> property:
    """A read-only property of PinModel: a float64 copy of the Pinocchio model's array
    ``attribute`` (e.g. ``lowerPositionLimit``), documented by ``doc``."""

    def get(self: PinModel) -> np.ndarray:
        return np.array(getattr(self.model, attribute), dtype=float)

    get.__doc__ = doc
    return property(get)


class PinModel:
    """A model built with Pinocchio from a URDF (the model interface of
    :mod:`armctl.reference.dynamics`).

    Args:
        urdf: a path to a URDF file, or the URDF text itself (any string containing
            ``<robot``).
        joints: names of the joints to keep, in the URDF's order (default: every joint not in
            ``locked_joints``); the others are locked.
        locked_joints: names of joints to lock and remove (ignored when ``joints`` is given).
        q_locked: ``{joint name: position}`` at which locked joints are held (default: 0, or
            the middle of the joint's range when 0 is outside it).
        armature: rotor inertia added to M's diagonal [kg m^2], a scalar or shape (n,), >= 0
            (default 0).
        gravity: the gravity vector [m/s^2] in the world frame, shape (3,) (default: the
            URDF parser's, (0, 0, -9.81)).
        name: a label (default: the URDF robot's name).
        eigen_samples: configurations sampled for :meth:`min_inertia_eigenvalue` (>= 1, the
            middle of the range first; the C++ model's sequence).

    Raises:
        ValueError: a missing file, an unreadable URDF, an unknown joint, a joint that is not
            single-dof, a bad armature or gravity, or an inertia matrix that is not positive
            definite; the message names the file and, where one is at fault, the joint.
    """

    def __init__(self, urdf: str, *, joints=None, locked_joints=(), q_locked=None,
                 armature=0.0, gravity=None, name: str | None = None,
                 eigen_samples: int = N_EIG_SAMPLES) -> None:
        pin = _pin()
        source = "<URDF string>" if _is_xml(str(urdf)) else os.fspath(urdf)
        self.source = source
        full = self._parse(pin, str(urdf), source)
        names = [str(n) for n in full.names[1:]]  # names[0] is "universe"
        keep = list(names) if joints is None else [str(j) for j in joints]
        lock = [j for j in names if j not in keep] if joints is not None else [
            str(j) for j in locked_joints]
        for j in keep + lock:
            if j not in names:
                raise ValueError(f"{source}: joint {j!r}: no such joint (the URDF has "
                                 f"{', '.join(names)})")
        keep = [j for j in names if j not in lock]
        if not keep:
            raise ValueError(f"{source}: no joint left to control")
        q_ref = pin.neutral(full)
        q_locked = dict(q_locked or {})
        for j in lock:
            jid = full.getJointId(j)
            lo = full.lowerPositionLimit[full.idx_qs[jid]:full.idx_qs[jid] + full.nqs[jid]]
            hi = full.upperPositionLimit[full.idx_qs[jid]:full.idx_qs[jid] + full.nqs[jid]]
            if j in q_locked:
                value = np.atleast_1d(np.asarray(q_locked[j], dtype=float))
            else:
                value = q_ref[full.idx_qs[jid]:full.idx_qs[jid] + full.nqs[jid]]
                if np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and not (
                        np.all(value >= lo) and np.all(value <= hi)):
                    value = 0.5 * (lo + hi)
            q_ref[full.idx_qs[jid]:full.idx_qs[jid] + full.nqs[jid]] = value
        model = pin.buildReducedModel(full, [full.getJointId(j) for j in lock], q_ref) \
            if lock else full
        for jid in range(1, model.njoints):
            if model.nqs[jid] != 1 or model.nvs[jid] != 1:
                raise ValueError(f"{source}: joint {model.names[jid]!r}: has nq = "
                                 f"{model.nqs[jid]}, nv = {model.nvs[jid]}; only single-dof "
                                 "(revolute or prismatic) joints are supported (lock it)")
        if gravity is not None:
            g = np.asarray(gravity, dtype=float)
            if g.shape != (3,) or not np.all(np.isfinite(g)):
                raise ValueError(f"{source}: gravity must be a finite 3-vector, got {gravity!r}")
            model.gravity.linear = g
        self.model = model
        self.data = model.createData()  # the workspace (allocated once)
        self.name = str(model.name) if name is None else str(name)
        #: the joint count n (the model interface; C++ ``kDof``)
        self.dof = int(model.nv)
        self.joint_names = tuple(str(n) for n in model.names[1:])
        if isinstance(eigen_samples, bool) or int(eigen_samples) != eigen_samples \
                or eigen_samples < 1:
            raise ValueError(f"{source}: eigen_samples must be an integer >= 1, got "
                             f"{eigen_samples!r}")
        self.eigen_samples = int(eigen_samples)
        self.set_armature(armature)
        self._lambda_min = None
        self._check_positive_definite()

    @staticmethod
    def _parse(pin, urdf: str, source: str):
        if _is_xml(urdf):
            try:
                return pin.buildModelFromXML(urdf)
            except (RuntimeError, ValueError) as err:
                raise ValueError(f"{source}: not a valid URDF: {err}") from None
        if not os.path.isfile(urdf):
            raise ValueError(f"{source}: no such URDF file")
        try:
            return pin.buildModelFromUrdf(urdf)
        except (RuntimeError, ValueError) as err:
            raise ValueError(f"{source}: not a valid URDF: {err}") from None

    # -- configuration (configure time, not the real-time path) ---------------------------

    armature = _model_array("armature", "The armature [kg m^2], shape (n,) (a copy).")

    def set_armature(self, armature) -> None:
        """Set the armature: a scalar or shape (n,), finite and >= 0 [kg m^2]."""
        a = np.broadcast_to(np.asarray(armature, dtype=float), (self.dof,)).copy() \
            if np.ndim(armature) == 0 else np.asarray(armature, dtype=float)
        if a.shape != (self.dof,):
            raise ValueError(f"{self.source}: armature must be a scalar or have shape "
                             f"({self.dof},), got {a.shape}")
        bad = [j for j, v in zip(self.joint_names, a) if not (math.isfinite(v) and v >= 0)]
        if bad:
            raise ValueError(f"{self.source}: joint {bad[0]!r}: armature must be finite and "
                             f">= 0, got {a.tolist()}")
        self.model.armature = a
        self._lambda_min = None

    q_min = _model_array("lowerPositionLimit",
                         "Lower position limits [rad], shape (n,) (from the URDF).")
    q_max = _model_array("upperPositionLimit",
                         "Upper position limits [rad], shape (n,) (from the URDF).")

    @property
    def q_mid(self) -> np.ndarray:
        """The middle of the joint range [rad], shape (n,) (0 where a limit is infinite)."""
        lo, hi = self.q_min, self.q_max
        finite = np.isfinite(lo) & np.isfinite(hi)
        return np.where(finite, 0.5 * (np.where(finite, lo, 0.0) + np.where(finite, hi, 0.0)),
                        0.0)

    lower_position_limit = q_min  # the C++ names
    upper_position_limit = q_max

    @property
    def gravity_vector(self) -> np.ndarray:
        """The gravity vector [m/s^2] in the world frame, shape (3,)."""
        return np.array(self.model.gravity.linear, dtype=float)

    velocity_limit = _model_array("velocityLimit",
                                  "Velocity limits [rad/s], shape (n,) (from the URDF).")
    effort_limit = _model_array("effortLimit", "Torque limits [N m], shape (n,) (from the URDF).")

    def sample_configurations(self, count: int | None = None) -> np.ndarray:
        """The configurations of the lambda_min estimate, shape (count, n) (default
        ``eigen_samples``): the middle of the range, then uniform draws in the joint range
        (+-pi where a limit is infinite) from the 64-bit LCG of the C++ model
        (``state = state * 6364136223846793005 + 1442695040888963407``, ``u = (state >> 11)
        / 2^53``, one draw per joint in order), so both implementations sample the same q."""
        count = self.eigen_samples if count is None else int(count)
        lo, hi = self.q_min, self.q_max
        bad = ~(np.isfinite(lo) & np.isfinite(hi))
        lo, hi = np.where(bad, -math.pi, lo), np.where(bad, math.pi, hi)
        out = np.empty((count, self.dof))
        out[0] = self.q_mid
        state = 0x9E3779B97F4A7C15
        for s in range(1, count):
            for i in range(self.dof):
                state = (state * 6364136223846793005 + 1442695040888963407) & _MASK
                out[s, i] = lo[i] + (hi[i] - lo[i]) * ((state >> 11) * (1.0 / 9007199254740992.0))
        return out

    def _check_positive_definite(self) -> None:
        for q in self.sample_configurations(min(16, self.eigen_samples)):
            w, v = np.linalg.eigh(self.inertia(q))
            if not (w[0] > 0 and math.isfinite(w[0])):
                joint = self.joint_names[int(np.argmax(np.abs(v[:, 0])))]
                raise ValueError(f"{self.source}: joint {joint!r}: the inertia matrix is not "
                                 f"positive definite at q = {q.tolist()} (smallest eigenvalue "
                                 f"{w[0]:g}); give the link a mass and inertia or the joint "
                                 "an armature")

    def scaled(self, fraction: float, armature_fraction: float | None = None) -> PinModel:
        """The nominal model: every link's mass and rotational inertia (and the armature, by
        ``armature_fraction``, default ``fraction``) multiplied by ``fraction``, centres of
        mass unchanged; M, C and G are linear in those, so ``Mbar = fraction M`` etc. (sec. 4:
        "only 60 % of C, G, M known")."""
        if not (isinstance(fraction, (int, float)) and math.isfinite(fraction) and fraction > 0):
            raise ValueError(f"fraction must be a finite positive number, got {fraction!r}")
        pin = _pin()
        af = fraction if armature_fraction is None else armature_fraction
        out = object.__new__(PinModel)
        out.__dict__.update(self.__dict__)
        out.model = self.model.copy()
        for i in range(len(out.model.inertias)):
            y = out.model.inertias[i]
            out.model.inertias[i] = pin.Inertia(fraction * y.mass, y.lever.copy(),
                                                fraction * y.inertia.copy())
        out.data = out.model.createData()
        out.name = f"{self.name} x {fraction:g}"
        out.set_armature(af * self.armature)
        return out

    def min_inertia_eigenvalue(self) -> float:
        """lambda_min of M over the joint range, estimated over :meth:`sample_configurations`
        (armature included): the FV one-period gain bound ``lambda_min(Mbar)/dt`` (computed
        once, at configure time).  A sampled minimum, not a guaranteed lower bound."""
        if self._lambda_min is None:
            self._lambda_min = min(float(np.linalg.eigvalsh(self.inertia(q))[0])
                                   for q in self.sample_configurations())
        return self._lambda_min

    # -- the model interface (armctl.reference.dynamics) -----------------------------------

    def bias(self, q, qd) -> np.ndarray:
        """``C(q, qd) qd + G(q)`` [N m], shape (n,), by one RNEA pass with zero acceleration."""
        pin = _pin()
        return np.array(pin.rnea(self.model, self.data, self._q("q", q), self._q("qd", qd),
                                 np.zeros(self.dof)))

    def _q(self, name, value):
        return joint_vector(name, value, self.dof)

    def inertia(self, q) -> np.ndarray:
        """M(q) of (1) (armature on the diagonal), shape (n, n), symmetric."""
        pin = _pin()
        m = pin.crba(self.model, self.data, self._q("q", q))
        upper = np.triu(m)
        return upper + np.triu(m, 1).T  # crba fills the upper triangle only

    def coriolis(self, q, qd) -> np.ndarray:
        """C(q, qd) of (1), Christoffel form (Lemma 2), shape (n, n)."""
        pin = _pin()
        return np.array(pin.computeCoriolisMatrix(self.model, self.data, self._q("q", q),
                                                  self._q("qd", qd)))

    def gravity(self, q) -> np.ndarray:
        """G(q) of (1) [N m], shape (n,)."""
        pin = _pin()
        return np.array(pin.computeGeneralizedGravity(self.model, self.data, self._q("q", q)))

    def forward_dynamics(self, q, qd, tau, f) -> np.ndarray:
        """``qdd = M^{-1}(tau - f - C qd - G)`` of (1)/(2) by ABA (armature included)."""
        pin = _pin()
        u = self._q("tau", tau) - self._q("f", f)
        return np.array(pin.aba(self.model, self.data, self._q("q", q), self._q("qd", qd), u))

    def dynamics_terms(self, q, qd) -> DynamicsTerms:
        """M, C and G of (1) at (q, qd) at once."""
        return DynamicsTerms(self.inertia(q), self.coriolis(q, qd), self.gravity(q))

    def __repr__(self) -> str:
        return f"PinModel({self.name!r}, dof={self.dof}, source={self.source!r})"
