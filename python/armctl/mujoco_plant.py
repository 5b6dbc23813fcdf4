"""MuJoCo as an independent plant: a closed loop in which MuJoCo (PyPI ``mujoco``) integrates
the robot and any armctl controller closes the loop at a control period ``dt``.

* :func:`arm_mjcf` writes the MJCF of the paper's 2-link arm (sec. 2.1, Table 1), equivalent to
  ``model.hpp``: joint axes z, links along x, gravity along -y (angles from the horizontal),
  each link's mass at ``lc_i`` with inertia ``I_i`` about its centre of mass; no contacts.
* :class:`MujocoPlant` loads an MJCF or URDF (string, path or ``mujoco.MjModel``) and sets what
  the controller does not know: joint damping, friction loss and armature, and the integrator
  (RK4 by default, ``substeps`` MuJoCo steps per control period).
* :func:`simulate_mujoco` runs the loop: at each ``t_k = k dt`` it reads q, q̇ from MuJoCo,
  samples the reference, calls the controller (``try_step(t, q, qd, ref, dt) -> (status, tau)``
  of the compiled and the reference controllers alike, or ``step``), then holds τ over the
  period while MuJoCo takes ``substeps`` steps, the paper's disturbance f(t, ω) = F ω + f_d(t)
  (sec. 4) applied as ``qfrc_applied = τ − f`` (eq. 1: M q̈ + C q̇ + G = τ − f) and refreshed
  at every substep, the exosystem ω̇ = M_exo ω advanced exactly (matrix exponential).
  For n joints, joint i takes the disturbance pattern of joint i mod 2.

The result carries the arrays of ``armctl.simulate``'s result that a plant defines (``t``,
``q``, ``qd``, ``omega``, ``xd``, ``xd_dot``, ``xd_ddot``, ``tau``, ``f``), the status, and
the loop's cost in µs per control period. docs/ROBOTS.md, "MuJoCo as the plant".
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from armctl.simulation import SimulationResult

__all__ = ["arm_mjcf", "MujocoPlant", "MujocoResult", "simulate_mujoco"]


def _arm_value(arm, name: str, default: float) -> float:
    if arm is None:
        return default
    if isinstance(arm, dict):
        return float(arm.get(name, default))
    return float(getattr(arm, name))


#: Table 1 with lc_i = l_i / 2 (model.hpp's defaults), used when no arm is given.
_TABLE1 = {"m1": 2.0, "m2": 0.85, "l1": 0.35, "l2": 0.31, "lc1": 0.175, "lc2": 0.155,
           "I1": 61.25e-3, "I2": 20.42e-3, "g": 9.8}


def arm_mjcf(arm=None, *, gravity_sign: float = 1.0) -> str:
    """MJCF of the paper's 2-link arm (eq. 1 with sec. 2.1's M, C, G; model.hpp).

    Args:
        arm: an ArmParams (compiled or reference) or a dict of its fields; default Table 1.
        gravity_sign: +1 for gravity along -y (the model's); -1 flips it (a wrong plant, for
            tests that must notice).

    Body i sits at the end of link i − 1 with a hinge about z; its mass m_i at (lc_i, 0, 0) and
    inertia I_i about its centre of mass (the z entry of diaginertia; x and y entries, which a
    planar arm never excites, equal to it so that MuJoCo's triangle inequality holds). Links
    carry no geoms and contacts are disabled, so the dynamics are exactly eq. (1).
    """
    p = {k: _arm_value(arm, k, v) for k, v in _TABLE1.items()}
    g = -gravity_sign * p["g"]
    return f"""<mujoco model="armctl_2link">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option gravity="0 {g!r} 0" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="link1" pos="0 0 0">
      <joint name="joint1" type="hinge" axis="0 0 1" pos="0 0 0"/>
      <inertial pos="{p['lc1']!r} 0 0" mass="{p['m1']!r}"
                diaginertia="{p['I1']!r} {p['I1']!r} {p['I1']!r}"/>
      <body name="link2" pos="{p['l1']!r} 0 0">
        <joint name="joint2" type="hinge" axis="0 0 1" pos="0 0 0"/>
        <inertial pos="{p['lc2']!r} 0 0" mass="{p['m2']!r}"
                  diaginertia="{p['I2']!r} {p['I2']!r} {p['I2']!r}"/>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def _per_joint(name: str, value, n: int) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)) if np.ndim(value) == 0 \
        else np.asarray(value, dtype=float)
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name}: must be finite and >= 0, got {arr.tolist()}")
    return arr.copy()


class MujocoPlant:
    """A MuJoCo model used as the plant of a closed loop.

    Args:
        model: MJCF or URDF text, a path to such a file, or a ``mujoco.MjModel`` (copied).
        damping, frictionloss, armature: per joint (scalar or (n,)); None keeps the model's.
            These are plant properties the controller's nominal model does not know.
        gravity: the gravity vector (3,) [m/s^2]; None keeps the model's (a URDF has none:
            MuJoCo's default is (0, 0, -9.81); the paper's arm needs (0, -g, 0)).
        integrator: ``"RK4"`` (default), ``"Euler"``, ``"implicit"`` or ``"implicitfast"``.

    Raises:
        ValueError: the model does not load (the message names the file or says "model
            text"), has joints other than hinges/slides (one dof each), or an option is bad.
    """

    def __init__(self, model, *, damping=None, frictionloss=None, armature=None,
                 gravity=None, integrator: str = "RK4") -> None:
        import mujoco

        self._mj = mujoco
        if isinstance(model, mujoco.MjModel):
            m = model.__copy__() if hasattr(model, "__copy__") else model
            source = "MjModel"
        else:
            text, source = self._text(model)
            try:
                m = mujoco.MjModel.from_xml_string(text)
            except ValueError as exc:
                raise ValueError(f"{source}: MuJoCo could not load it: {exc}") from None
        if m.nq != m.nv or np.any(m.jnt_type == mujoco.mjtJoint.mjJNT_FREE) or \
                np.any(m.jnt_type == mujoco.mjtJoint.mjJNT_BALL):
            raise ValueError(f"{source}: only hinge and slide joints are supported (nq = nv), "
                             f"got nq = {m.nq}, nv = {m.nv}")
        names = {"RK4": mujoco.mjtIntegrator.mjINT_RK4, "Euler": mujoco.mjtIntegrator.mjINT_EULER,
                 "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                 "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}
        if integrator not in names:
            raise ValueError(f"integrator: expected one of {tuple(names)}, got {integrator!r}")
        m.opt.integrator = names[integrator]
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
        n = m.nv
        if damping is not None:
            m.dof_damping[:] = _per_joint("damping", damping, n)
        if frictionloss is not None:
            m.dof_frictionloss[:] = _per_joint("frictionloss", frictionloss, n)
        if armature is not None:
            m.dof_armature[:] = _per_joint("armature", armature, n)
        if gravity is not None:
            g = np.asarray(gravity, dtype=float)
            if g.shape != (3,) or not np.all(np.isfinite(g)):
                raise ValueError(f"gravity: expected 3 finite values, got {np.ravel(g).tolist()}")
            m.opt.gravity[:] = g
        self.model = m
        self.data = mujoco.MjData(m)
        self.dof = n
        self.source = source
        self.joint_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or f"joint{j}"
                            for j in range(m.njnt)]

    @staticmethod
    def _text(model) -> tuple[str, str]:
        if isinstance(model, Path) or (isinstance(model, str) and "<" not in model):
            path = Path(model)
            if not path.is_file():
                raise ValueError(f"{path}: no such model file")
            return path.read_text(), str(path)
        if isinstance(model, str):
            return model, "model text"
        raise TypeError(f"model: expected MJCF/URDF text, a path or a mujoco.MjModel, got "
                        f"{type(model).__name__}")

    def set_state(self, q, qd) -> None:
        """Sets q, q̇ (n,) and recomputes everything derived from them (mj_forward)."""
        d = self.data
        self._mj.mj_resetData(self.model, d)
        d.qpos[:] = q
        d.qvel[:] = qd
        self._mj.mj_forward(self.model, d)

    def inertia(self, q) -> np.ndarray:
        """MuJoCo's joint-space inertia M(q) (n, n), armature included."""
        self.set_state(q, np.zeros(self.dof))
        M = np.zeros((self.dof, self.dof))
        if hasattr(self.data, "qM"):  # MuJoCo 3: mj_fullM(m, dst, qM)
            self._mj.mj_fullM(self.model, M, self.data.qM)
        else:  # MuJoCo 4: mj_fullM(m, d, dst)
            self._mj.mj_fullM(self.model, self.data, M)
        return M

    def bias(self, q, qd) -> np.ndarray:
        """MuJoCo's bias force C(q, q̇) q̇ + G(q) (n,) (qfrc_bias; no damping or friction)."""
        self.set_state(q, qd)
        return self.data.qfrc_bias.copy()


@dataclass
class MujocoResult(SimulationResult):
    """A closed loop with MuJoCo as the plant: a :class:`armctl.simulation.SimulationResult`
    (the same arrays, sampled at t_k = k dt: ``t`` (m,), ``q, qd, xd, xd_dot, xd_ddot, tau,
    f`` (m, n), ``omega`` (m, 2) for the paper's 2-joint disturbance, (m, n) for an n-joint
    one; ``mu`` is NaN: the true lumped uncertainty needs armctl's own model of the plant),
    plus ``us_per_period``: wall time of the loop per control period (µs), controller and
    MuJoCo together. ``status`` is "ok" or the first failure ("diverged" for a non-finite or
    MuJoCo-rejected plant state, else the controller's status name), ``failed_step`` -1 when
    ok; ``internals`` holds the controller's internals when the Python loop was asked to
    record them (``record_internals=True``)."""

    us_per_period: float = float("nan")


def _result(controller, raw: dict, internals: dict, status: str, failed: int, wall: float,
            kept: int, config: dict) -> MujocoResult:
    q = np.asarray(raw["q"])
    module = type(controller).__module__ or ""
    return MujocoResult(
        controller=type(controller).__name__,
        implementation="core" if module.startswith("armctl_core") else "reference",
        config=config, internals=internals, status=status, failed_step=failed, wall_time=wall,
        n_adaptive_parameters=int(getattr(controller, "n_adaptive_parameters", 0)),
        us_per_period=1e6 * wall / max(kept, 1), mu=np.full(q.shape, np.nan),
        **{k: np.asarray(raw[k]) for k in ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot",
                                           "tau", "f")})


def _status_name(status) -> str:
    return str(getattr(status, "name", status))


def _part(ref, i: int, name: str):
    return getattr(ref, name) if hasattr(ref, name) else ref[i]


class _Disturbance:
    """f(t, ω) = F ω + f_d(t) of sec. 4, the exosystem ω̇ = M_exo ω advanced exactly over a
    substep h by Φ = exp(M_exo h). The paper's 2-joint DisturbanceParams on n joints: joint i
    takes the pattern of joint i mod 2 (plain floats: it runs at every substep of the Python
    loop, where small NumPy operations would dominate); an n-joint one (``F`` (n, n), e.g.
    ``armctl_core.DisturbanceParams7``): ω has n entries, f_d,i = A_i sin(w t) on even and
    A_i cos(w t) on odd joints (``disturbance.hpp``)."""

    def __init__(self, dist, n: int, h: float) -> None:
        from scipy.linalg import expm

        self.off = dist is None
        self.n = n
        self.w1 = self.w2 = 0.0
        self.general = False
        if self.off:
            return
        F = np.asarray(dist.F, dtype=float)
        if F.shape == (n, n) and n != 2:
            self.general = True
            self.Fn = F
            self.w = np.asarray(dist.omega0, dtype=float).copy()
            self.amp = np.asarray(dist.fd_amplitude, dtype=float)
            self.freq = float(dist.fd_frequency)
            self.even = np.arange(n) % 2 == 0
            self.phin = expm(np.asarray(dist.Mexo, dtype=float) * h)
            self.phi = self.phin
            return
        F = F.reshape(2, 2)
        self.F = [float(x) for x in F.ravel()]
        self.w1, self.w2 = (float(x) for x in np.asarray(dist.omega0, dtype=float).reshape(2))
        self.a1, self.a2 = (float(x) for x in np.asarray(dist.fd_amplitude).reshape(2))
        self.freq = float(dist.fd_frequency)
        phi = expm(np.asarray(dist.Mexo, dtype=float).reshape(2, 2) * h)
        self.phi = [float(x) for x in phi.ravel()]

    @property
    def width(self) -> int:
        """Entries of ω."""
        return self.n if self.general else 2

    @property
    def omega(self):
        return self.w.copy() if self.general else (self.w1, self.w2)

    def force(self, t: float):
        if self.off:
            return [0.0] * self.n
        wt = self.freq * t
        if self.general:
            return self.Fn @ self.w + self.amp * np.where(self.even, math.sin(wt), math.cos(wt))
        F = self.F
        f1 = F[0] * self.w1 + F[1] * self.w2 + self.a1 * math.sin(wt)
        f2 = F[2] * self.w1 + F[3] * self.w2 + self.a2 * math.cos(wt)
        return [f1, f2] * (self.n // 2) + [f1] * (self.n % 2)

    def advance(self) -> None:
        if self.off:
            return
        if self.general:
            self.w = self.phin @ self.w
            return
        p = self.phi
        self.w1, self.w2 = p[0] * self.w1 + p[1] * self.w2, p[2] * self.w1 + p[3] * self.w2


def simulate_mujoco(controller, plant: MujocoPlant, reference, *, dt: float = 1e-3,
                    substeps: int = 4, duration: float = 20.0, q0=None, qd0=None,
                    disturbance="paper", loop: str = "auto",
                    record_internals: bool = False) -> MujocoResult:
    """Closed loop of ``controller`` on the MuJoCo ``plant``.

    Args:
        controller: an object with ``try_step(t, q, qd, reference, dt) -> (status, tau)`` (the
            compiled controllers of armctl_core and the NumPy reference ones) or ``step`` (its
            torque; a non-finite one counts as "non_finite_output"). Used as given (not reset).
        plant: the MuJoCo plant (its joint count n must be the controller's).
        reference: an object with ``sample(t)`` (SinusoidReference, armctl.trajectories'
            Quintic/Spline, ...) or a callable t -> (xd, xd_dot, xd_ddot); the first sample is
            checked (armctl.trajectories.as_trajectory), later ones are passed on as they are.
        dt: control period [s]; substeps: MuJoCo steps per period (timestep dt / substeps);
            duration: simulated time [s] (round(duration/dt) + 1 samples).
        q0, qd0: initial joint angles and velocities (n,); default (0.3, 0.7) for the 2-link
            arm (sec. 4.1), zeros otherwise.
        disturbance: "paper" (the default DisturbanceParams of sec. 4), a DisturbanceParams
            (compiled or reference), or None for none.
        loop: "python" (any controller and reference), "cpp" (the module armctl_mujoco: the
            same loop in C++ with the GIL released, for armctl_core's controllers of n joints
            — on the 2-link arm FVController and BacksteppingController with N = 7, the
            baselines and ZeroController; on a PinocchioModel<n> (a robot) FVController<n>,
            BacksteppingController<n> (N = 7), PDController<n>, ComputedTorqueController<n> —
            with the compiled SinusoidReference<n> / QuinticTrajectory<n> /
            SplineTrajectory<n> (or armctl.trajectories' wrappers of them) and no disturbance,
            the paper's (2 joints) or a DisturbanceParams<n> (n joints); it runs on its own
            MjData, leaving ``plant.data`` as it was), or "auto" (default): "cpp" where it
            applies, else "python" (a callable controller or reference, a Python-only
            disturbance, armctl_mujoco not built). ``result.config["loop"]`` says which ran.
        record_internals: also record the controller's ``internals`` (a dict of arrays, one
            row per period, as the controller's ``internals`` property names them) into
            ``result.internals`` (both loops).

    Returns:
        MujocoResult; the loop stops at the first failure, keeping the rows before it.
    """
    from armctl.trajectories import as_trajectory

    mj, m, d, n = plant._mj, plant.model, plant.data, plant.dof
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ValueError(f"substeps: expected an int >= 1, got {substeps!r}")
    for name, v in (("dt", dt), ("duration", duration)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name}: expected a finite number > 0, got {v!r}")
    if duration < dt:
        raise ValueError(f"duration: must be >= dt = {dt!r}, got {duration!r}")
    q0 = np.array([0.3, 0.7] if q0 is None and n == 2 else (np.zeros(n) if q0 is None else q0),
                  dtype=float)
    qd0 = np.zeros(n) if qd0 is None else np.asarray(qd0, dtype=float)
    for name, v in (("q0", q0), ("qd0", qd0)):
        if v.shape != (n,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: expected {n} finite values (the plant's joints), got "
                             f"{v.tolist()}")
    if isinstance(disturbance, str):
        if disturbance != "paper":
            raise ValueError(f"disturbance: expected 'paper', None or a DisturbanceParams, got "
                             f"{disturbance!r}")
        from armctl.reference.disturbance import DisturbanceParams

        disturbance = DisturbanceParams()
    if loop not in ("auto", "python", "cpp"):
        raise ValueError(f"loop: expected 'auto', 'python' or 'cpp', got {loop!r}")
    checked = as_trajectory(reference, n)
    sample = reference.sample if callable(getattr(reference, "sample", None)) else checked.sample
    h = dt / substeps
    m.opt.timestep = h
    dist = _Disturbance(disturbance, n, h)
    plant.set_state(q0, qd0)
    steps = round(duration / dt)
    config = {"dt": float(dt), "substeps": int(substeps), "duration": float(duration),
              "q0": q0.tolist(), "qd0": qd0.tolist(), "plant": plant.source,
              "integrator": int(m.opt.integrator)}
    if loop != "python":
        cpp = _cpp_loop(controller, plant, reference, disturbance, dt, substeps, steps, q0, qd0,
                        dist, required=loop == "cpp", record_internals=record_internals)
        if cpp is not None:
            raw, wall = cpp
            internals = {k: np.asarray(v) for k, v in raw["internals"].items()}
            return _result(controller, raw, internals, str(raw["status"]),
                           int(raw["failed_step"]), wall, len(raw["t"]),
                           {**config, "loop": "cpp"})
    step_fn = getattr(controller, "try_step", None)
    rows = steps + 1
    out = {k: np.full((rows, n), np.nan) for k in ("q", "qd", "xd", "xd_dot", "xd_ddot", "tau",
                                                    "f")}
    out["omega"] = np.full((rows, dist.width), np.nan)
    internals: dict[str, list] = {}
    t_out = np.full(rows, np.nan)
    status, failed = "ok", -1
    bad_qacc = mj.mjtWarning.mjWARN_BADQACC
    qpos, qvel, qfrc = d.qpos, d.qvel, d.qfrc_applied
    start = time.perf_counter()
    k = 0
    for k in range(rows):
        t = k * dt
        q, qd = qpos.copy(), qvel.copy()
        if d.warning[bad_qacc].number > 0 or not (np.all(np.isfinite(q)) and
                                                  np.all(np.isfinite(qd))):
            status, failed = "diverged", k
            break
        ref = sample(t)
        if step_fn is not None:
            st, tau = step_fn(t, q, qd, ref, dt)
            st = _status_name(st)
        else:
            with np.errstate(all="ignore"):
                tau = np.asarray(controller.step(t, q, qd, ref, dt), dtype=float)
            st = "ok" if np.all(np.isfinite(tau)) else "non_finite_output"
        if st != "ok":
            status, failed = st, k
            break
        t_out[k] = t
        out["q"][k], out["qd"][k], out["tau"][k] = q, qd, tau
        out["xd"][k] = _part(ref, 0, "xd")
        out["xd_dot"][k] = _part(ref, 1, "xd_dot")
        out["xd_ddot"][k] = _part(ref, 2, "xd_ddot")
        out["omega"][k] = dist.omega
        out["f"][k] = dist.force(t)
        if record_internals:
            for name, value in controller.internals.items():
                internals.setdefault(name, []).append(np.array(value, dtype=float))
        if k == steps:
            break
        for i in range(substeps):
            qfrc[:] = tau - dist.force(t + i * h)
            mj.mj_step(m, d)
            dist.advance()
    wall = time.perf_counter() - start
    kept = k + 1 if status == "ok" else failed
    raw = {name: out[name][:kept] for name in out}
    raw["t"] = t_out[:kept]
    kept_internals = {name: np.array(v[:kept]) for name, v in internals.items()}
    return _result(controller, raw, kept_internals, status, failed, wall, kept,
                   {**config, "loop": "python"})


def _core_disturbance(disturbance, dist, n: int):
    """(armctl_core disturbance, Φ) for the C++ loop, or None when it takes no such
    disturbance: the paper's 2-joint one (compiled or reference) on 2 joints, a compiled
    DisturbanceParams<n> on n joints. (None, None) for no disturbance."""
    import armctl_core as core

    if disturbance is None:
        return None, None
    if n == 2 and not dist.general:
        core_dist = disturbance if isinstance(disturbance, core.DisturbanceParams) else \
            core.DisturbanceParams(**{f["name"]: getattr(disturbance, f["name"])
                                      for f in core.DisturbanceParams.__fields__})
        return core_dist, np.array(dist.phi, dtype=float).reshape(2, 2)
    cls = getattr(core, f"DisturbanceParams{n}", None)
    if dist.general and cls is not None and isinstance(disturbance, cls):
        return disturbance, np.asarray(dist.phin, dtype=float)
    return None


def _cpp_loop(controller, plant, reference, disturbance, dt, substeps, steps, q0, qd0, dist,
              required: bool, record_internals: bool = False):
    """(raw result dict, wall time) of the C++ loop, or None when it does not apply and is
    not required (the module is missing, or the controller, the reference or the disturbance
    is not one of the compiled types it takes)."""
    try:
        import armctl_mujoco
    except ImportError as exc:
        if required:
            raise ImportError(f"loop='cpp': the module armctl_mujoco is not built ({exc}); "
                              f"rebuild armctl with the mujoco wheel installed") from None
        return None
    n = plant.dof
    if n != 2 and not getattr(armctl_mujoco, "WITH_PINOCCHIO", False):
        if required:
            raise ValueError(f"loop='cpp': armctl_mujoco was built without Pinocchio: it takes "
                             f"the 2-joint arm, the plant has {n} joints")
        return None
    both = _core_disturbance(disturbance, dist, n)
    if both is None:
        if required:
            raise TypeError(f"disturbance: the C++ loop of {n} joints takes "
                            + ("the paper's DisturbanceParams" if n == 2 else
                               f"armctl_core.DisturbanceParams{n} (n entries of omega); the "
                               f"paper's 2-joint pattern on {n} joints runs in the Python loop")
                            + " or None")
        return None
    core_dist, phi = both
    ref = getattr(reference, "_impl", reference)  # armctl.trajectories' wrappers: the C++ one
    start = time.perf_counter()
    try:
        raw = armctl_mujoco.run_loop(controller, plant.model._address, ref, float(dt),
                                     int(substeps), int(steps), q0, qd0, core_dist, phi,
                                     record_internals=bool(record_internals))
    except TypeError:
        if required:
            raise
        return None
    return raw, time.perf_counter() - start


def loop_costs(duration: float = 2.0, dt: float = 1e-4, substeps: int = 4) -> dict:
    """Where the loop's time goes, per control period (µs): the whole loop of the FV
    controller on the paper's arm (:func:`simulate_mujoco`) in Python and in C++
    (armctl_mujoco), the controller's step alone (through the binding), ``substeps`` MuJoCo
    steps alone from Python, the same steps inside MuJoCo's C loop (``mj_step(m, d, nstep)``),
    and armctl's own simulator (RK4 on the closed form) for scale.
    """
    import mujoco

    import armctl
    from armctl.simulation import core_objects

    own = armctl.simulate("fv", dt=dt, duration=duration)
    cfg = own.config
    periods = round(duration / dt)

    def fresh():
        return core_objects("fv", cfg, None, None, cfg["initial"])

    loops = {}
    for loop in ("python", "cpp"):
        ctrl, _, dist, ref, _, _ = fresh()
        plant = MujocoPlant(arm_mjcf())
        try:
            loops[loop] = simulate_mujoco(ctrl, plant, ref, dt=dt, substeps=substeps,
                                          duration=duration, q0=cfg["q0"], qd0=cfg["qd0"],
                                          disturbance=dist, loop=loop).us_per_period
        except ImportError:  # armctl_mujoco not built
            loops[loop] = float("nan")
    ctrl, _, _, ref, _, _ = fresh()
    samples = [ref.sample(k * dt) for k in range(periods)]
    q, qd = np.asarray(own.q), np.asarray(own.qd)
    start = time.perf_counter()
    for k in range(periods):
        ctrl.try_step(k * dt, q[k], qd[k], samples[k], dt)
    step_us = 1e6 * (time.perf_counter() - start) / periods
    m, d = plant.model, plant.data
    plant.set_state(cfg["q0"], cfg["qd0"])
    start = time.perf_counter()
    for _ in range(periods * substeps):
        mujoco.mj_step(m, d)
    py_mj_us = 1e6 * (time.perf_counter() - start) / periods
    plant.set_state(cfg["q0"], cfg["qd0"])
    start = time.perf_counter()
    mujoco.mj_step(m, d, periods * substeps)
    c_mj_us = 1e6 * (time.perf_counter() - start) / periods
    own_us = 1e6 * own.wall_time / len(own.t)
    return {"python_loop_us": loops["python"], "cpp_loop_us": loops["cpp"],
            "controller_step_us": step_us,
            "mujoco_steps_from_python_us": py_mj_us, "mujoco_steps_in_c_us": c_mj_us,
            "armctl_simulate_us": own_us, "periods": periods, "substeps": substeps,
            "mujoco": mujoco.__version__}


if __name__ == "__main__":  # python -m armctl.mujoco_plant [duration]
    import json
    import sys

    print(json.dumps(loop_costs(float(sys.argv[1]) if len(sys.argv) > 1 else 2.0), indent=1))
