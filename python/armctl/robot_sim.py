"""The n-joint path of :func:`armctl.simulate`: ``armctl.simulate(controller, robot="panda")``.

A robot (a name of :data:`armctl.robots.ROBOTS`, a URDF path, a :class:`armctl.robots.Robot`
or ``{"urdf": path, "locked_joints": [...], "joints": [...]}``) is the plant; the controller
knows ``known_fraction`` of every inertial of the same URDF without the payload
(``PinocchioModel.scaled``, sec. 4's 60 %) or of another robot (``nominal=``). The plant is
armctl's own simulator on the Pinocchio model (``plant="armctl"``: RK4, the disturbance of
sec. 4 repeated over the joints, ``armctl_core.simulate`` with the sinusoid, a quintic or a
spline) or MuJoCo built from the same URDF with the same armature (``plant="mujoco"``,
:mod:`armctl.mujoco_plant`; its C++ loop when the controller and trajectory are compiled ones),
where joint damping and friction loss the controller does not know can be added (``damping=``,
``frictionloss=``). ``implementation="reference"`` runs the same configuration on the NumPy
reference instead (:mod:`armctl.robot_reference`: Python Pinocchio models, any trajectory incl.
callables). The result is the same :class:`armctl.simulation.SimulationResult` as the paper's
2-link runs, arrays (steps+1, n).

docs/ROBOTS.md, "From Python, the CLI, TOML and sweeps".
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from armctl import overrides, schema
from armctl.registry import REGISTRY

PLANTS = ("armctl", "mujoco")
IMPLEMENTATIONS = ("core", "reference")
TRAJECTORY_KINDS = ("sinusoid", "quintic", "spline")
#: The default reference about the middle of the joint range: x_d,i = q_mid,i + A_i sin(t +
#: phase_i) (the paper's x_d = [sin t, cos t] pattern, phase pi/2 on odd joints) with
#: A_i = min(0.2 rad, a quarter of joint i's half range). With 0.2 rad every joint of the
#: packaged robots stays at least 1.3 rad inside its limits (the Panda's narrowest range,
#: joint 4's 3.0 rad, leaves 1.5 - 0.2 = 1.3), and at 1 rad/s the demanded speeds (0.2 rad/s)
#: and accelerations (0.2 rad/s^2) are a tenth of the Panda's velocity limits (2.2-2.6 rad/s).
DEFAULT_AMPLITUDE = 0.2
DEFAULT_FREQUENCY = 1.0
#: The keys of a ``{"urdf": ...}`` robot table (and of the TOML ``[robot]`` table, plus
#: ``name``, ``armature``, ``payload`` and ``plant`` there).
ROBOT_KEYS = ("urdf", "locked_joints", "joints", "name", "gravity")


def resolve_robot(robot, armature=None):
    """The :class:`armctl.robots.Robot` of ``robot`` (see the module doc), with ``armature``
    (kg m^2, scalar or (n,); None: the record's, 0.1 for the packaged robots). Errors name
    ``robot`` (``robot: unknown robot 'pandaa'; known: paper2, panda, ...``), ``robot.urdf``
    or ``armature``."""
    from armctl import robots as rb

    if isinstance(robot, rb.Robot):
        out = robot
    elif isinstance(robot, (str, Path)):
        text = str(robot)
        if text in rb.ROBOTS:
            out = rb.load_robot(text)
        elif isinstance(robot, Path) or text.endswith(".urdf") or "/" in text:
            out = _from_urdf({"urdf": text}, "robot")
        else:
            raise ValueError(f"robot: unknown robot {text!r}; known: {', '.join(rb.ROBOTS)} "
                             "(or a path to a .urdf file)")
    elif isinstance(robot, Mapping):
        out = _from_urdf(robot, "robot")
    else:
        raise TypeError(f"robot: expected a robot name, a URDF path, an armctl.robots.Robot or "
                        f"a dict with 'urdf', got {type(robot).__name__}")
    if armature is not None:
        try:
            out = replace(out, armature=rb._per_joint(armature, out.n, "armature"))
        except (TypeError, ValueError) as exc:
            raise ValueError(str(exc) if str(exc).startswith("armature") else
                             f"armature: {exc}") from None
    return out


def _from_urdf(table: Mapping, where: str):
    from armctl import robots as rb

    unknown = [k for k in table if k not in ROBOT_KEYS]
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: unknown key (known: {', '.join(ROBOT_KEYS)})")
    if "urdf" not in table:
        raise ValueError(f"{where}: a robot table needs 'urdf' (a path to a URDF file)")
    path = Path(str(table["urdf"]))
    if not path.is_file():
        raise ValueError(f"{where}.urdf: no such URDF file {str(path)!r}")
    lists = {}
    for key in ("locked_joints", "joints"):
        value = table.get(key, ())
        if isinstance(value, str) or not all(isinstance(v, str) for v in value):
            raise TypeError(f"{where}.{key}: expected a list of joint names, got {value!r}")
        lists[key] = tuple(value)
    name = str(table.get("name", path.stem))
    gravity = table.get("gravity", (0.0, 0.0, -9.81))
    try:
        full = rb.robot_from_urdf(name, path, gravity=gravity)
        locked = lists["locked_joints"]
        if lists["joints"]:
            missing = [j for j in lists["joints"] if j not in full.joint_names]
            if missing:
                raise ValueError(f"joint {missing[0]!r} is not a movable joint of the URDF "
                                 f"(it has {', '.join(full.joint_names)})")
            locked = tuple(j for j in full.joint_names if j not in lists["joints"])
        return rb.robot_from_urdf(name, path, locked_joints=locked, gravity=gravity)
    except ValueError as exc:
        raise ValueError(f"{where}.urdf: {exc}") from None


def core_classes(controller: str, n: int, n_nodes: int = 7):
    """``(params class, controller class)`` of ``controller`` for ``n`` joints in
    ``armctl_core`` (``FVParams7`` ...); ValueError naming what is not bound."""
    import armctl_core as core

    spec = REGISTRY[controller]
    if spec.core_params is None:
        raise ValueError(f"controller: {controller!r} has no n-joint class in armctl_core "
                         f"(robot runs take {', '.join(robot_controllers())})")
    names = (f"{spec.core_params}{n}", f"{spec.core_controller}{n}")
    if not all(hasattr(core, x) for x in names):
        bound = ", ".join(str(k) for k in bound_joint_counts())
        raise ValueError(f"robot: armctl_core's n-joint controllers are bound for {bound} "
                         f"joints, this robot has {n}")
    if spec.has_network:
        table = getattr(core, names[0] + "_")
        if n_nodes not in table:
            raise ValueError(f"n_nodes: the n-joint core is built for N in {tuple(table)} "
                             f"(the CMake list ARMCTL_PY_ARM_NODE_COUNTS), got {n_nodes}")
        return table[n_nodes], getattr(core, names[1] + "_")[n_nodes]
    return getattr(core, names[0]), getattr(core, names[1])


def bound_joint_counts() -> tuple:
    """The joint counts n whose controllers armctl_core binds (``PDController6``,
    ``PDController7``: 6 and 7)."""
    import armctl_core as core

    return tuple(n for n in range(3, 65) if hasattr(core, f"PDController{n}"))


def robot_controllers() -> tuple:
    """The controllers a robot run takes (those with n-joint params)."""
    return tuple(n for n, s in REGISTRY.items() if s.core_params is not None)


def gain_fields(controller: str, n: int = 7, n_nodes: int = 7) -> dict:
    """The schema's fields ``gains=`` takes for ``controller`` on an n-joint robot (``{path:
    Field}``): the params' fields without the nominal model, the network and the initial
    estimates (``initial=``)."""
    spec = REGISTRY[controller]
    cls, _ = core_classes(controller, n, n_nodes)
    skip = ("nominal", "network", *spec.initial, *spec.initial_arrays)
    return {p: f for p, f in schema.field_map(cls).items() if p.split(".")[0] not in skip}


def group_fields(group: str, n: int = 7) -> dict:
    """Fields of the n-joint ``disturbance`` (DisturbanceParams<n>) or ``trajectory``
    (SinusoidReference<n>) groups."""
    import armctl_core as core

    classes = {"disturbance": f"DisturbanceParams{n}", "trajectory": f"SinusoidReference{n}"}
    return schema.field_map(getattr(core, classes[group]))


def trajectory_of(trajectory, robot, duration: float, n: int):
    """``(core reference or None, sampler)`` of a ``trajectory=`` argument (module doc of
    :func:`simulate_robot`): the core's SinusoidReference<n>, QuinticTrajectory<n> or
    SplineTrajectory<n> (what ``armctl_core.simulate`` takes for n joints; None for a
    callable or a trajectory of another kind), and an object with ``sample(t)`` for MuJoCo."""
    import armctl_core as core

    from armctl import trajectories as tr

    sin_cls = getattr(core, f"SinusoidReference{n}")
    core_kinds = tuple(getattr(core, f"{k}Trajectory_").get(n) for k in ("Quintic", "Spline"))
    core_kinds = tuple(c for c in core_kinds if c is not None)
    if trajectory is None or isinstance(trajectory, Mapping):
        table = dict(trajectory or {})
        kind = table.pop("kind", "sinusoid")
        if kind not in TRAJECTORY_KINDS:
            raise ValueError(f"trajectory.kind: expected one of {', '.join(TRAJECTORY_KINDS)}, "
                             f"got {kind!r}")
        if kind == "sinusoid":
            half = 0.5 * (robot.upper_position_limit - robot.lower_position_limit)
            base = {"amplitude": np.minimum(DEFAULT_AMPLITUDE, 0.25 * half).tolist(),
                    "frequency": [DEFAULT_FREQUENCY] * n, "offset": robot.q_mid.tolist()}
            values = overrides.check("trajectory", table, group_fields("trajectory", n))
            ref = overrides.build_core(sin_cls, {**base, **values}, where="trajectory.")
            return ref, ref
        try:
            if kind == "quintic":
                _only(table, ("goal", "start", "t0", "t1"), "trajectory")
                if "goal" not in table:
                    raise ValueError("trajectory.goal: a quintic needs its goal (n joint angles)")
                t1 = table.get("t1", 0.5 * duration)
                obj = tr.Quintic(table.get("start", robot.q_mid), table["goal"],
                                 table.get("t0", 0.0), t1)
            else:
                _only(table, ("times", "positions", "boundary"), "trajectory")
                obj = tr.Spline(table.get("times"), table.get("positions"),
                                table.get("boundary", "clamped"))
        except (TypeError, ValueError) as exc:
            text = str(exc)
            raise type(exc)(text if text.startswith("trajectory") else
                            f"trajectory: {text}") from None
    elif isinstance(trajectory, sin_cls):
        return trajectory, trajectory
    else:
        obj = trajectory
    checked = tr.as_trajectory(obj, n)
    impl = getattr(obj, "_impl", obj)  # an armctl.trajectories object runs its C++ class
    ref = impl if core_kinds and isinstance(impl, core_kinds) else None
    return ref, (obj if callable(getattr(obj, "sample", None)) else checked)


def _only(table: Mapping, keys, where: str) -> None:
    for k in table:
        if k not in keys:
            raise ValueError(f"{where}.{k}: unknown key (known: kind, {', '.join(keys)})")


def _vector(name: str, value, n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected {n} real numbers, got {value!r}") from None
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},) (the robot's joints), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or Inf")
    return arr


#: The MuJoCo-only joint properties a robot run takes (``damping=``, ``frictionloss=``), with
#: their units: plant properties the controller's nominal model does not know.
PLANT_ONLY = {"damping": "N m s/rad", "frictionloss": "N m"}


def plant_joint_values(name: str, value, n: int, plant: str) -> np.ndarray:
    """The per-joint ``damping`` (N m s/rad, viscous, τ_d = -b q̇) or ``frictionloss`` (N m,
    MuJoCo's Coulomb friction loss) of a robot run: a scalar (every joint) or shape (n,),
    finite and >= 0. MuJoCo's plant only: nonzero values on ``plant="armctl"`` (whose
    Pinocchio plant has neither) are refused. Errors name ``name``."""
    if isinstance(value, (bool, np.bool_, str)) or value is None:
        raise TypeError(f"{name}: expected a real number >= 0 or {n} of them, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}: expected a real number >= 0 or {n} of them, got "
                        f"{value!r}") from None
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name}: expected a scalar or shape ({n},) (the robot's joints), got "
                         f"shape {arr.shape}")
    what = name.rsplit(".", 1)[-1]  # "robot.damping" (a scenario) -> "damping"
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name}: must be finite and >= 0 {PLANT_ONLY[what]}, got "
                         f"{arr.tolist()}")
    if plant != "mujoco" and np.any(arr != 0):
        raise ValueError(f"{name}: applies to plant='mujoco' only (armctl's own plant, the "
                         f"Pinocchio model, has no joint {what}); got {arr.tolist()} with "
                         f"plant={plant!r}")
    return arr


#: The default disturbance of a robot run bounds |f_i(t)| by this fraction of joint i's
#: effort limit (see :func:`default_disturbance`).
DISTURBANCE_FRACTION = 0.1


def default_disturbance(robot):
    """The paper's disturbance f = F ω + f_d(t) (sec. 4) repeated over the robot's joints
    (``DisturbanceParams<n>()``), with row i of F and f_d's amplitude a_i scaled by
    ``min(1, 0.1 τ_max,i / (Σ_j |F_ij| |ω0_j| + |a_i|))``: since M_exo is diagonal and stable,
    |ω_j(t)| <= |ω0_j|, so |f_i(t)| <= 10 % of joint i's effort limit. The paper's 30 N·m on
    joint 1 (a 2-link arm's scale) would exceed the Panda's 12 N·m wrist limits, a disturbance
    no controller can reject; joints without a limit keep the paper's values."""
    import armctl_core as core

    n = robot.n
    cls = getattr(core, f"DisturbanceParams{n}")
    base = cls()
    F, amp = np.array(base.F), np.array(base.fd_amplitude)
    peak = np.abs(F) @ np.abs(np.asarray(base.omega0)) + np.abs(amp)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(peak > 0, DISTURBANCE_FRACTION * robot.torque_limit / peak, 1.0)
    scale = np.minimum(1.0, np.nan_to_num(scale, nan=1.0, posinf=1.0))
    return cls(F=F * scale[:, None], Mexo=base.Mexo, omega0=base.omega0,
               fd_amplitude=amp * scale, fd_frequency=base.fd_frequency)


def _disturbance(disturbance, robot):
    """DisturbanceParams<n> of ``disturbance=``: None (:func:`default_disturbance`), a dict of
    overrides on top of it, ``"none"`` (no disturbance) or a DisturbanceParams<n>."""
    import armctl_core as core

    n = robot.n
    cls = getattr(core, f"DisturbanceParams{n}")
    if isinstance(disturbance, cls):
        return disturbance
    base = default_disturbance(robot)
    if isinstance(disturbance, str) and disturbance == "none":
        return cls(F=np.zeros((n, n)), Mexo=base.Mexo, omega0=base.omega0,
                   fd_amplitude=np.zeros(n), fd_frequency=base.fd_frequency)
    if isinstance(disturbance, str):
        raise ValueError(f"disturbance: expected a dict of DisturbanceParams{n} fields, "
                         f"'none' or None, got {disturbance!r}")
    values = overrides.check("disturbance", disturbance, group_fields("disturbance", n))
    return overrides.build_core(cls, values, base, where="disturbance.")


def simulate_robot(controller: str, *, robot, plant: str = "armctl", payload: float = 0.0,
                   armature=None, trajectory=None, nominal=None, known_fraction: float = 0.6,
                   gains: dict | None = None, initial: dict | None = None,
                   hardened: bool = False, dt: float = 1e-3, substeps: int = 4,
                   duration: float = 20.0, q0=None, qd0=None, disturbance=None,
                   n_nodes: int = 7, memory_budget=None, record=None,
                   implementation: str = "core", damping=0.0, frictionloss=0.0):
    """One closed loop of ``controller`` on a robot; arguments as :func:`armctl.simulate`
    (which calls this when ``robot`` is given), plus:

    Args:
        robot: a name (``"panda"``, ``"ur5"``, ...), a URDF path, a Robot, or ``{"urdf":
            path, "locked_joints": [...], "joints": [...]}`` (``joints``: the ones to keep).
        plant: ``"armctl"`` (armctl's simulator on the Pinocchio model) or ``"mujoco"``.
        payload: kg, a point mass at the last link's frame, in the plant only
            (:func:`armctl.robots.with_payload`; the controller does not know it).
        armature: kg m^2 per joint (scalar or (n,)) in plant and nominal; default the
            Robot's (0.1).
        trajectory: None (a sinusoid about ``robot.q_mid``, :data:`DEFAULT_AMPLITUDE`), a
            dict ``{"kind": "sinusoid", amplitude=, frequency=, phase=, offset=}`` (overrides,
            (n,) each), ``{"kind": "quintic", "goal": (n,), "start": q_mid, "t0": 0, "t1":
            duration/2}``, ``{"kind": "spline", "times": (K+1,), "positions": (K+1, n),
            "boundary": "clamped"}``, an armctl.trajectories object, a core trajectory or a
            callable t -> (xd, xd_dot, xd_ddot). armctl's own simulator in the core takes
            every one but the callable (which runs on ``plant="mujoco"`` or with
            ``implementation="reference"``).
        nominal: None (the robot itself without payload) or another robot (same forms as
            ``robot``, same joint count): the controller's model is ``known_fraction`` of it.
        gains: any field of the n-joint params (``FVParams7`` ...), nested or dotted;
            ``safety.tau_max`` defaults to the URDF's effort limits (Panda: 87 x 4, 12 x 3).
        disturbance: None (the paper's, repeated over the joints and scaled to at most 10 %
            of each joint's effort limit: :func:`default_disturbance`), overrides of its
            ``DisturbanceParams<n>`` fields, or ``"none"``.
        q0, qd0: (n,); default the trajectory's start x_d(0) and rest.
        record: the signals kept (``armctl_core.simulate``'s ``record=``; None: all).
        implementation: ``"core"`` (the compiled controllers) or ``"reference"`` (the NumPy
            reference on Python Pinocchio models of the same URDFs, payload and armature,
            plant="armctl" only: :func:`armctl.robot_reference.simulate_reference`).
        damping, frictionloss: ``plant="mujoco"`` only: joint damping (N m s/rad) and
            Coulomb friction loss (N m) of MuJoCo's plant, scalar or (n,), finite, >= 0
            (:func:`plant_joint_values`); the controller does not know them (default 0).
    """
    from armctl import robots as rb
    from armctl.simulation import SIGNALS, SimulationResult, _jsonable

    if implementation not in IMPLEMENTATIONS:
        raise ValueError(f"implementation: expected one of {', '.join(IMPLEMENTATIONS)}, got "
                         f"{implementation!r}")
    o = robot_objects(controller, robot=robot, plant=plant, payload=payload, armature=armature,
                      trajectory=trajectory, nominal=nominal, known_fraction=known_fraction,
                      gains=gains, initial=initial, hardened=hardened, dt=dt,
                      substeps=substeps, duration=duration, q0=q0, qd0=qd0,
                      disturbance=disturbance, n_nodes=n_nodes, implementation=implementation,
                      damping=damping, frictionloss=frictionloss)
    if implementation == "reference":
        from armctl.robot_reference import simulate_reference

        if record is not None:
            raise ValueError("record: the reference implementation records every signal")
        return simulate_reference(controller, o, trajectory, memory_budget=memory_budget)
    ctrl, config, loaded, dist = o["controller"], o["config"], o["loaded"], o["disturbance"]
    q0, qd0, n = o["q0"], o["qd0"], o["robot"].n
    t0 = time.perf_counter()
    if plant == "armctl":
        import armctl_core as core

        settings = getattr(core, f"SimSettings{n}")(dt=dt, substeps=substeps,
                                                   duration=duration, q0=q0, qd0=qd0)
        raw = core.simulate(ctrl, o["plant_model"], dist, o["reference"], settings,
                            memory_budget=memory_budget, record=record)
        wall = time.perf_counter() - t0
        internals = {k: np.asarray(v) for k, v in raw.items()
                     if k not in SIGNALS and k not in ("status", "failed_step")}
        arrays = {name: np.asarray(raw[name]) for name in SIGNALS}
        status, failed = str(raw["status"]), int(raw["failed_step"])
    else:
        from armctl.mujoco_plant import MujocoPlant, simulate_mujoco

        # the C++ loop (armctl_mujoco) for the compiled controllers and trajectories, else
        # the Python loop; config["loop"] says which ran
        mj = MujocoPlant(rb.mujoco_model_from_urdf(loaded.urdf, armature=loaded.armature,
                                                    damping=o["damping"],
                                                    frictionloss=o["frictionloss"],
                                                    gravity=loaded.gravity,
                                                    timestep=dt / substeps))
        run = simulate_mujoco(ctrl, mj, o["sampler"], dt=dt, substeps=substeps,
                              duration=duration, q0=q0, qd0=qd0, disturbance=dist,
                              record_internals=True)
        wall = run.wall_time
        internals = dict(run.internals)
        arrays = {name: getattr(run, name) for name in SIGNALS}
        status, failed = run.status, run.failed_step
        config["loop"] = run.config["loop"]
        if record is not None:
            keep = set(record)
            arrays = {k: (v if k in keep or k == "t" else v[:0]) for k, v in arrays.items()}
            internals = internals if "internals" in keep else {}
    return SimulationResult(
        controller=controller, implementation="core", config=_jsonable(config),
        internals=internals, status=status, failed_step=failed, wall_time=wall,
        n_adaptive_parameters=int(ctrl.n_adaptive_parameters), **arrays)


def robot_objects(controller: str, *, robot, plant: str = "armctl", payload: float = 0.0,
                  armature=None, trajectory=None, nominal=None, known_fraction: float = 0.6,
                  gains=None, initial=None, hardened: bool = False, dt: float = 1e-3,
                  substeps: int = 4, duration: float = 20.0, q0=None, qd0=None,
                  disturbance=None, n_nodes: int = 7, implementation: str = "core",
                  damping=0.0, frictionloss=0.0) -> dict:
    """Everything :func:`simulate_robot` builds before it runs, checked (arguments as
    there): ``{"robot": Robot, "loaded": Robot with the payload, "nominal_robot",
    "plant_model", "nominal_model", "controller", "params", "reference" (core reference or
    None), "sampler", "disturbance", "q0", "qd0", "gains", "initial", "damping",
    "frictionloss" ((n,) each), "config"}`` (the core's objects also for
    ``implementation="reference"``: they validate the configuration)."""
    from armctl import robots as rb

    if plant not in PLANTS:
        raise ValueError(f"plant: expected one of {', '.join(PLANTS)}, got {plant!r}")
    spec = REGISTRY[controller]
    if hardened and "hardened" not in spec.presets:
        raise ValueError(
            f"hardened: only the FV controller has a hardened preset, not {controller!r}")
    rob = resolve_robot(robot, armature)
    n = rob.n
    friction = {name: plant_joint_values(name, value, n, plant)
                for name, value in (("damping", damping), ("frictionloss", frictionloss))}
    params_cls, ctrl_cls = core_classes(controller, n, n_nodes)
    loaded = rb.with_payload(rob, payload)
    if nominal is None:
        nominal_robot = rob
    else:
        nominal_robot = resolve_robot(nominal)
        if nominal_robot.n != n:
            raise ValueError(f"nominal: has {nominal_robot.n} joints, the robot {n}")
    if implementation == "reference" and plant != "armctl":
        raise ValueError("plant: implementation='reference' runs on armctl's own simulator "
                         f"(plant='armctl'), got {plant!r}")
    ref, sampler = trajectory_of(trajectory, rob, duration, n)
    if plant == "armctl" and ref is None and implementation == "core":
        raise ValueError("trajectory: the core's simulator (plant='armctl') runs the "
                         f"sinusoid, QuinticTrajectory{n} and SplineTrajectory{n}; a callable "
                         "trajectory runs on plant='mujoco' or with implementation='reference'")
    start = sampler.sample(0.0)
    xd0 = np.asarray(start.xd if hasattr(start, "xd") else start[0], dtype=float)
    q0 = xd0.copy() if q0 is None else _vector("q0", q0, n)
    qd0 = np.zeros(n) if qd0 is None else _vector("qd0", qd0, n)
    gains_v = overrides.check("gains", gains, gain_fields(controller, n, n_nodes))
    init_fields = {**spec.initial, **dict.fromkeys(spec.initial_arrays)}
    for k in initial or {}:
        if k not in init_fields:
            raise ValueError(f"initial: unknown field {k!r} (known: {', '.join(init_fields)})")
    init_v = overrides.check("initial", initial or {}, {
        p: f for p, f in schema.field_map(params_cls).items() if p in init_fields})
    if "safety.tau_max" not in gains_v:
        gains_v = {**gains_v, "safety.tau_max": rob.torque_limit.tolist()}
    dist = _disturbance(disturbance, rob)

    plant_model = loaded.core_model()
    nominal_model = nominal_robot.core_model().scaled(known_fraction)  # what the law knows
    base = params_cls(nominal_model)
    params = overrides.build_core(params_cls, {**gains_v, **init_v}, base, where="gains.")
    if hardened:
        params = params_cls.hardened(dt, params)
    ctrl = ctrl_cls(params)
    config = {"controller": controller, "robot": rob.name, "joints": list(rob.joint_names),
              "plant": plant, "payload": float(payload), "armature": rob.armature.tolist(),
              "nominal": nominal_robot.name, "known_fraction": float(known_fraction),
              "gains": gains_v, "initial": init_v, "hardened": bool(hardened),
              "n_nodes": int(n_nodes), "dt": float(dt), "substeps": int(substeps),
              "duration": float(duration), "q0": q0.tolist(), "qd0": qd0.tolist(),
              "trajectory": _describe(trajectory, ref), "disturbance": str(dist)}
    if plant == "mujoco":
        config.update({k: v.tolist() for k, v in friction.items()})
    return {**friction, "robot": rob, "loaded": loaded, "nominal_robot": nominal_robot,
            "plant_model": plant_model, "nominal_model": nominal_model, "controller": ctrl,
            "params": params, "reference": ref, "sampler": sampler, "disturbance": dist,
            "q0": q0, "qd0": qd0, "gains": gains_v, "initial": init_v, "config": config}


def _describe(trajectory, ref):
    if trajectory is None or isinstance(trajectory, Mapping):
        out = {"kind": "sinusoid", **dict(trajectory or {})}
        if ref is not None and out["kind"] == "sinusoid":
            out.update({k: np.asarray(getattr(ref, k)).tolist()
                        for k in ("amplitude", "frequency", "phase", "offset")})
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in out.items()}
    return {"kind": type(trajectory).__name__}

