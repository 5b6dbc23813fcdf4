"""One front end over both implementations: ``armctl.simulate(...) -> SimulationResult``.

Every option is implementation-neutral (plain numbers, sequences and dicts), so the same call
runs the compiled core (``implementation="core"``, the default) or the NumPy reference
(``implementation="reference"``) and returns the same result object.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from armctl import _limits, overrides, schema
from armctl.registry import BASELINES, CONTROLLERS, REGISTRY  # noqa: F401  (re-exported)

IMPLEMENTATIONS = ("core", "reference")

#: Names of the plant/trajectory signals every result carries, each (n, 2) except ``t`` (n,).
SIGNALS = ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f", "mu")

def default_gains(controller: str | None = None) -> dict:
    """The design gains of a controller and their defaults (sec. 4.1 and 4.2 for the paper's
    two; this project's choice for the baselines, see pd_controller.hpp and
    computed_torque_controller.hpp), as accepted in ``gains=``: ``{name: default}``, or
    ``{controller: {name: default}}`` for every controller when ``controller`` is None.

    Read from the bound params class's ``__fields__`` (:mod:`armctl.schema`), the one field
    list beside the C++ struct: the gains are its top-level fields before its first group
    (every field list starts with the law's gains, then the nominal model, the network, the
    initial estimates and the options that are not in the paper). Enum defaults are given by
    their member name (``adaptive_law = "consistent"``)."""
    if controller is None:
        return {name: default_gains(name) for name in REGISTRY}
    if controller not in _GAINS:
        spec = REGISTRY[controller]
        gains: dict = {}
        if spec.core_params is not None:
            cls = spec.core_params_class(7 if spec.has_network else None)
            for d in schema.raw_fields(cls):
                if d["kind"] == "group":
                    break
                gains[d["name"]] = d["default"]
        _GAINS[controller] = gains
    return dict(_GAINS[controller])


_GAINS: dict[str, dict] = {}  # default_gains() by controller, read once from the core


def __getattr__(name: str):
    """``DEFAULT_GAINS``: :func:`default_gains` of every controller, read from the compiled
    core when first asked for (so importing this module does not import the core)."""
    if name == "DEFAULT_GAINS":
        return default_gains()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: Initial adaptive estimates and their defaults, as accepted in ``initial=`` (backstepping's
#: W_hat0 defaults to zeros (N, 2)).
DEFAULT_INITIAL = {name: dict(s.initial) for name, s in REGISTRY.items()}


@dataclass
class SimulationResult:
    """The outcome of one closed-loop run, whichever implementation ran.

    Arrays: ``t`` (n,), and ``q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu`` (n, 2): plant
    state, exosystem state, reference, torque, disturbance and the true lumped uncertainty (μ of
    eq. 5 for backstepping, μ̄ of eq. 17 for FV), sampled at the control instants t_k = k·dt.
    ``internals`` maps the controller's own signals (z1, z2, nn_output, theta_hat, W_norm for
    backstepping; e, edot, s, phi, a_phi, a_hat, theta_hat, o for FV) to arrays.
    """

    controller: str
    implementation: str
    config: dict
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    omega: np.ndarray
    xd: np.ndarray
    xd_dot: np.ndarray
    xd_ddot: np.ndarray
    tau: np.ndarray
    f: np.ndarray
    mu: np.ndarray
    internals: dict = field(default_factory=dict)
    status: str = "ok"
    failed_step: int = -1
    wall_time: float = float("nan")
    n_adaptive_parameters: int = 0

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def error(self) -> np.ndarray:
        """Tracking error q − x_d (n, 2): z1 of sec. 3.1, e of sec. 3.2."""
        return self.q - self.xd

    @property
    def error_rate(self) -> np.ndarray:
        """q̇ − ẋ_d (n, 2)."""
        return self.qd - self.xd_dot

    def signals(self) -> dict[str, np.ndarray]:
        """All arrays by name (plant signals and internals)."""
        out = {name: getattr(self, name) for name in SIGNALS}
        out.update(self.internals)
        return out

    def to_pandas(self, signals=None, include_internals: bool = True):
        """The run as a wide pandas DataFrame, as python-control's
        ``TimeResponseData.to_pandas()``: a ``time`` column, then one column per signal and
        joint (``q[0], q[1], ..., tau[1]``, then the internals). See
        :func:`armctl.dataframe.to_pandas`."""
        from armctl.dataframe import to_pandas

        return to_pandas(self, signals=signals, include_internals=include_internals)

    def to_pandas_long(self, signals=None, include_internals: bool = True):
        """The run as a long ("tidy") pandas DataFrame, columns ``time, signal, value``
        (one row per sample and scalar signal; 2-vectors become ``q1, q2``...). See
        :func:`armctl.dataframe.to_pandas_long`."""
        from armctl.dataframe import to_pandas_long

        return to_pandas_long(self, signals=signals, include_internals=include_internals)

    def to_dataframe(self, signals=None, include_internals: bool = True):
        """Deprecated: the former name of :meth:`to_pandas_long` (the long form)."""
        from armctl.dataframe import to_dataframe

        return to_dataframe(self, signals=signals, include_internals=include_internals)

    def plot(self, *, t_from: float | None = None, figsize=(8.0, 5.5)):
        """Tracking error and torque of each joint against time; returns the matplotlib
        Figure. See :func:`armctl.dataframe.plot`."""
        from armctl.dataframe import plot

        return plot(self, t_from=t_from, figsize=figsize)

    def save_npz(self, path: str | Path) -> Path:
        """Writes every array plus the metadata (JSON) to an ``.npz`` file; see :meth:`load_npz`."""
        import json

        path = Path(path)
        meta = {
            "controller": self.controller,
            "implementation": self.implementation,
            "config": self.config,
            "status": self.status,
            "failed_step": self.failed_step,
            "wall_time": self.wall_time,
            "n_adaptive_parameters": self.n_adaptive_parameters,
            "internals": list(self.internals),
        }
        arrays = {name: getattr(self, name) for name in SIGNALS}
        arrays.update({f"internal.{k}": v for k, v in self.internals.items()})
        np.savez_compressed(path, __meta__=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load_npz(cls, path: str | Path) -> SimulationResult:
        """Reads a file written by :meth:`save_npz`."""
        import json

        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["__meta__"]))
            arrays = {name: z[name] for name in SIGNALS}
            internals = {k: z[f"internal.{k}"] for k in meta["internals"]}
        return cls(
            controller=meta["controller"],
            implementation=meta["implementation"],
            config=meta["config"],
            internals=internals,
            status=meta["status"],
            failed_step=int(meta["failed_step"]),
            wall_time=float(meta["wall_time"]),
            n_adaptive_parameters=int(meta["n_adaptive_parameters"]),
            **arrays,
        )


#: Largest RBF node count N of a run (the reference's network; the core binds its own list,
#: ``armctl_core.NODE_COUNTS``).
MAX_NODES = 10_000


def _check_choice(name: str, value: str, allowed) -> str:
    if value not in allowed:
        raise ValueError(f"{name}: expected one of {', '.join(allowed)}, got {value!r}")
    return value


def _merge(name: str, defaults: dict, overrides: dict | None) -> dict:
    out = dict(defaults)
    if overrides is not None and not isinstance(overrides, Mapping):
        raise TypeError(f"{name}: expected a dict of field = value, got "
                        f"{type(overrides).__name__} {overrides!r}")
    for k, v in (overrides or {}).items():
        if k not in defaults:
            raise ValueError(f"{name}: unknown field {k!r} (known: {', '.join(defaults)})")
        out[k] = v
    return out


def group_fields(group: str, controller: str = "fv", n_nodes: int = 7) -> dict:
    """The schema's fields of one argument group of :func:`simulate` (``{path: Field}``):
    ``arm`` and ``nominal`` (ArmParams), ``disturbance``, ``reference``, ``settings``, or
    ``gains`` (the controller's params, without what other arguments set: ``nominal``,
    ``network`` and the initial estimates).

    A map depends on the bound classes' field lists only (fixed when the core is built), so
    it is walked once per (group, controller, node count) and kept: a run of :func:`simulate`
    checks five groups, and walking them again each time cost more than a 1 s run of the
    compiled loop. Each call returns a new dict (of frozen :class:`armctl.schema.Field`)."""
    key = (group, controller, n_nodes) if group == "gains" else (group,)
    fm = _FIELD_MAPS.get(key)
    if fm is None:
        fm = _FIELD_MAPS[key] = _group_fields(group, controller, n_nodes)
    return dict(fm)


_FIELD_MAPS: dict[tuple, dict] = {}  # group_fields() by (group, controller, n_nodes)


def _group_fields(group: str, controller: str, n_nodes: int) -> dict:
    import armctl_core as core

    if group == "gains":
        spec = REGISTRY[controller]
        if spec.core_params is None:
            return {}
        fm = schema.field_map(spec.core_params_class(n_nodes if spec.has_network else None))
        skip = ("nominal", "network", *spec.initial, *spec.initial_arrays)
        return {p: f for p, f in fm.items() if p.split(".")[0] not in skip}
    classes = {"arm": core.ArmParams, "nominal": core.ArmParams,
               "disturbance": core.DisturbanceParams, "reference": core.SinusoidReference,
               "settings": core.SimSettings}
    if group not in classes:
        raise ValueError(f"{group}: not a parameter group (known: gains, "
                         f"{', '.join(classes)})")
    return schema.field_map(classes[group])


def simulate(
    controller: str = "backstepping",
    *,
    implementation: str = "core",
    n_nodes: int = 7,
    gains: dict | None = None,
    initial: dict | None = None,
    known_fraction: float = 0.6,
    arm: dict | None = None,
    nominal: dict | None = None,
    disturbance: dict | None = None,
    reference: dict | None = None,
    dt: float = 1e-3,
    substeps: int = 0,
    duration: float = 20.0,
    q0=None,
    qd0=None,
    width: float = 2.0,
    centres=None,
    widths=None,
    hardened: bool = False,
    memory_budget: float | str | None = None,
    robot=None,
    plant: str = "armctl",
    payload: float = 0.0,
    armature=None,
    trajectory=None,
    record=None,
    damping=0.0,
    frictionloss=0.0,
) -> SimulationResult:
    """Runs one closed loop of the paper's scenario (sec. 4) or a variation of it.

    Args:
        controller: ``"backstepping"`` (sec. 3.1), ``"fv"`` (sec. 3.2) or ``"zero"`` (τ = 0).
        implementation: ``"core"`` (C++, ``armctl_core``) or ``"reference"`` (NumPy).
        n_nodes: RBF node count N (the core supports ``armctl_core.NODE_COUNTS``).
        gains: overrides of any field of the controller's params (``armctl_core.FVParams_[N]``
            and the others, docs/PARAMETERS.md), nested groups included: as nested dicts
            (``{"safety": {"tau_max": [50, 20]}}``) or dotted names (``{"safety.tau_max":
            [50, 20]}``), the two forms meaning the same.
        initial: overrides of :data:`DEFAULT_INITIAL` (``W_hat0`` (N, 2) allowed too).
        known_fraction: the fraction of M, C, G the controller knows (sec. 4: 0.6).
        arm: overrides of the plant's parameters (ArmParams, Table 1; lc_i = l_i/2 unless
            given).
        nominal: overrides of the controller's model of the arm (ArmParams), on top of
            ``known_fraction`` × the plant (sec. 4: 0.6 of M, C, G); the plant is unchanged.
        disturbance: overrides of DisturbanceParams (``F, Mexo, omega0, ...``, sec. 4).
        reference: overrides of SinusoidReference (``amplitude, frequency, ...`` of x_d).
        dt: control period (s); duration: simulated time (s).
        substeps: RK4 steps of the plant per control period; 0 (the default): from the rate,
            the fewest with h = dt/substeps <= 0.25 ms (4 at 1 kHz, 1 at 10 kHz, 2 at 3 kHz,
            40 at 100 Hz; docs/INTEGRATOR.md tabulates the accuracy). A count >= 1 is used as
            given. ``result.config["substeps"]`` is the count the run took.
        q0, qd0: initial joint angles and velocities (default (0.3, 0.7) and rest, sec. 4.1;
            with ``robot``: the trajectory's start and rest).
        width, centres, widths: the RBF network (default centres spread over [−1.5, 1.5]).
        hardened: FV only: the 1 kHz-safe preset ``FVParams.hardened(dt)`` of docs/REALTIME.md
            (robust gain capped inside the one-period bound, bounded estimates, disturbance
            observer) applied on top of ``gains``; the paper's design when False.
        memory_budget: bytes (or a size such as ``"2GiB"``) the run's outputs may take;
            default the environment variable ARMCTL_MEMORY_BUDGET, else 2 GiB. A run above it
            raises MemoryError before anything is allocated.
        robot: None (the paper's 2-link arm, closed form) or a robot: a name of
            ``armctl.robots.ROBOTS`` ("panda", "ur5", ...), a URDF path, an
            ``armctl.robots.Robot`` or ``{"urdf": path, "locked_joints": [...], "joints":
            [...]}``; the run is then :func:`armctl.robot_sim.simulate_robot`'s (arrays (m, n)),
            which also takes ``plant`` ("armctl" or "mujoco"), ``payload`` (kg, plant only),
            ``armature``, ``trajectory``, ``nominal`` (another robot) and ``record``; ``arm``,
            ``reference``, ``width``, ``centres`` and ``widths`` do not apply to it.
        record: core only: the signals to keep (``armctl_core.simulate``'s ``record=``).
        damping, frictionloss: robot runs on ``plant="mujoco"`` only: joint damping (N m s/rad)
            and friction loss (N m) of MuJoCo's plant, scalar or (n,), finite, >= 0; the
            controller does not know them (default 0; nonzero on ``plant="armctl"`` raises).

    Every argument is checked before anything runs, with the same rules for both
    implementations: int fields (``n_nodes``, ``substeps``) take ints only, ``hardened`` a
    bool only, numbers real numbers only (no silent coercion of ``7.9``, ``"7"`` or ``"no"``);
    errors name the argument.
    """
    _check_choice("controller", controller, CONTROLLERS)
    _check_choice("implementation", implementation, IMPLEMENTATIONS)
    if robot is not None:
        return _simulate_robot(locals())
    given = {"plant": not (isinstance(plant, str) and plant == "armctl"),
             "payload": not (isinstance(payload, (int, float)) and payload == 0),
             "armature": armature is not None, "trajectory": trajectory is not None,
             "damping": not (isinstance(damping, (int, float)) and damping == 0),
             "frictionloss": not (isinstance(frictionloss, (int, float)) and frictionloss == 0)}
    for name, is_given in given.items():
        if is_given:
            raise ValueError(f"{name}: applies to robot runs only (give robot=...)")
    q0 = (0.3, 0.7) if q0 is None else q0
    qd0 = (0.0, 0.0) if qd0 is None else qd0
    n_nodes = _int_arg("n_nodes", n_nodes)
    substeps = _int_arg("substeps", substeps)
    if not isinstance(hardened, (bool, np.bool_)):
        raise TypeError(f"hardened: expected a bool, got {type(hardened).__name__}")
    dt = _real_arg("dt", dt)
    duration = _real_arg("duration", duration)
    width = _real_arg("width", width)
    known_fraction = _real_arg("known_fraction", known_fraction)
    if not (math.isfinite(known_fraction) and 0 < known_fraction <= 1):
        raise ValueError(f"known_fraction: must be in (0, 1] (the fraction of M, C, G the "
                         f"controller knows), got {known_fraction!r}")
    if not 1 <= n_nodes <= MAX_NODES:
        raise ValueError(f"n_nodes: must be in [1, {MAX_NODES}], got {n_nodes}")
    if not (math.isfinite(width) and width >= _limits.MIN_WIDTH):
        raise ValueError(f"width: must be finite and >= {_limits.MIN_WIDTH:g}, got {width!r}")
    q0 = _vec_arg("q0", q0)
    qd0 = _vec_arg("qd0", qd0)
    _limits.check_settings(dt, substeps, duration)
    substeps = _limits.resolve_substeps(dt, substeps)  # 0: from the rate
    _limits.check_memory(dt, duration, _limits.INTERNALS[controller], memory_budget)
    spec = REGISTRY[controller]
    if hardened and "hardened" not in spec.presets:
        raise ValueError(
            f"hardened: only the FV controller has a hardened preset, not {controller!r}")
    n_fields = n_nodes if not spec.has_network or n_nodes in _node_counts() else 7
    gains_v = _check_group("gains", gains, controller, n_fields)
    init_fields = dict(DEFAULT_INITIAL[controller])
    init_fields.update(dict.fromkeys(spec.initial_arrays))
    init_v = _merge("initial", init_fields, initial)
    arm_v = _check_group("arm", arm)
    for i in ("1", "2"):  # the centre of mass in the middle of a link given alone (Table 1)
        if f"l{i}" in arm_v and f"lc{i}" not in arm_v:
            arm_v[f"lc{i}"] = arm_v[f"l{i}"] / 2
    nominal_v = _check_group("nominal", nominal)
    dist_v = _check_group("disturbance", disturbance)
    ref_v = _check_group("reference", reference)
    config: dict[str, Any] = {
        "controller": controller, "n_nodes": int(n_nodes), "gains": gains_v,
        "initial": {k: v for k, v in init_v.items() if v is not None},
        "known_fraction": float(known_fraction), "arm": arm_v, "nominal": nominal_v,
        "disturbance": dist_v,
        "reference": ref_v, "dt": float(dt), "substeps": int(substeps),
        "duration": float(duration), "q0": list(map(float, q0)), "qd0": list(map(float, qd0)),
        "width": float(width), "hardened": bool(hardened),
    }
    if record is not None and implementation != "core":
        raise ValueError("record: the reference implementation records every signal")
    runner = _run_core if implementation == "core" else _run_reference
    start = time.perf_counter()
    try:
        raw, n_params = runner(controller, config, centres, widths, init_v, memory_budget,
                               *(() if record is None else (record,)))
    except (ValueError, TypeError):  # a value the params refuse: named group.path there
        raise
    wall = time.perf_counter() - start
    config = _jsonable(config)
    internals = {k: np.asarray(v) for k, v in raw.items() if k not in SIGNALS
                 and k not in ("status", "failed_step")}
    return SimulationResult(
        controller=controller, implementation=implementation, config=config,
        internals=internals, status=str(raw["status"]), failed_step=int(raw["failed_step"]),
        wall_time=wall, n_adaptive_parameters=n_params,
        **{name: np.asarray(raw[name]) for name in SIGNALS},
    )


def _check_group(group: str, values, controller: str = "fv", n_nodes: int = 7) -> dict:
    """overrides.check of one argument group against its fields; None (nothing overridden,
    the common case) is {} without walking the field list."""
    if values is None:
        return {}
    return overrides.check(group, values, group_fields(group, controller, n_nodes))


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in np.asarray(x).tolist()] if isinstance(x, np.ndarray) \
            else [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    return x


def _int_arg(name: str, value) -> int:
    return schema.integer(name, value)


def _real_arg(name: str, value) -> float:
    return schema.real(name, value, finite=False)


def _vec_arg(name: str, value) -> list:
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name}: expected 2 real numbers, got {type(value).__name__} {value!r}")
    if isinstance(value, (list, tuple)) and any(isinstance(v, (bool, np.bool_)) for v in value):
        raise TypeError(f"{name}: expected 2 real numbers, got a bool in {value!r}")
    arr = np.asarray(value)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"{name}: expected 2 real numbers, got dtype {arr.dtype}")
    if arr.shape != (2,):
        raise ValueError(f"{name}: expected shape (2,), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or Inf")
    return [float(v) for v in arr]


def _run_core(controller, cfg, centres, widths, init, memory_budget=None, record=None):
    import armctl_core as core

    ctrl, arm, dist, ref, settings, n_params = core_objects(controller, cfg, centres, widths,
                                                            init)
    return core.simulate(ctrl, arm, dist, ref, settings, memory_budget=memory_budget,
                         record=record), n_params


def _simulate_robot(args: dict) -> SimulationResult:
    """:func:`simulate` with ``robot`` given: :func:`armctl.robot_sim.simulate_robot`."""
    from armctl import robot_sim

    for name in ("arm", "reference", "centres", "widths"):
        if args[name] is not None:
            raise ValueError(f"{name}: does not apply to robot runs (the plant is the robot's "
                             "URDF; the reference is trajectory=)")
    if args["width"] != 2.0:
        raise ValueError("width: does not apply to robot runs (the n-joint default network)")
    nominal = args["nominal"]
    if isinstance(nominal, Mapping) and "urdf" not in nominal:
        raise ValueError("nominal: with robot=, another robot (a name, a URDF path, a Robot or "
                         "{'urdf': ...}); known_fraction scales it")
    checked = {"dt": _real_arg("dt", args["dt"]), "duration": _real_arg("duration",
                                                                          args["duration"]),
               "substeps": _int_arg("substeps", args["substeps"]),
               "n_nodes": _int_arg("n_nodes", args["n_nodes"])}
    kf = _real_arg("known_fraction", args["known_fraction"])
    if not (math.isfinite(kf) and 0 < kf <= 1):
        raise ValueError(f"known_fraction: must be in (0, 1] (the fraction of M, C, G the "
                         f"controller knows), got {kf!r}")
    if not isinstance(args["hardened"], (bool, np.bool_)):
        raise TypeError(f"hardened: expected a bool, got {type(args['hardened']).__name__}")
    _limits.check_settings(checked["dt"], checked["substeps"], checked["duration"])
    checked["substeps"] = _limits.resolve_substeps(checked["dt"], checked["substeps"])
    return robot_sim.simulate_robot(
        args["controller"], robot=args["robot"], plant=args["plant"], payload=args["payload"],
        armature=args["armature"], trajectory=args["trajectory"], nominal=nominal,
        known_fraction=kf, gains=args["gains"], initial=args["initial"],
        hardened=bool(args["hardened"]), q0=args["q0"], qd0=args["qd0"],
        disturbance=args["disturbance"], memory_budget=args["memory_budget"],
        record=args["record"], implementation=args["implementation"], damping=args["damping"],
        frictionloss=args["frictionloss"], **checked)


def core_objects(controller, cfg, centres, widths, init):
    """The compiled controller, models and settings of a validated config (``result.config``
    of :func:`simulate`): ``(ctrl, arm, disturbance, reference, settings, n_adaptive)``."""
    import armctl_core as core

    arm = overrides.build_core(core.ArmParams, cfg["arm"], where="arm.")
    dist = overrides.build_core(core.DisturbanceParams, cfg["disturbance"],
                                where="disturbance.")
    ref = overrides.build_core(core.SinusoidReference, cfg["reference"], where="reference.")
    settings = core.SimSettings(dt=cfg["dt"], substeps=cfg["substeps"],
                                duration=cfg["duration"], q0=cfg["q0"], qd0=cfg["qd0"])
    spec = REGISTRY[controller]
    if spec.core_params is None:
        return spec.core_controller_class()(), arm, dist, ref, settings, 0
    n = cfg["n_nodes"] if spec.has_network else None
    cls = spec.core_params_class(n)
    base = cls()
    base.nominal = overrides.build_core(core.ArmParams, cfg.get("nominal", {}),
                                        core.nominal(arm, cfg["known_fraction"]),
                                        where="nominal.")
    if spec.has_network:
        net_cls = core.RbfNetwork_[(n, spec.network_inputs)]
        base.network = net_cls(centres=centres, widths=widths, width=cfg["width"])
    values = dict(cfg["gains"])
    values.update({k: v for k, v in init.items() if v is not None})
    params = overrides.build_core(cls, values, base, where="gains.")
    if cfg["hardened"]:
        params = cls.hardened(cfg["dt"], params)
    ctrl = spec.core_controller_class(n)(params)
    return ctrl, arm, dist, ref, settings, ctrl.n_adaptive_parameters


def _node_counts() -> tuple:
    import armctl_core as core

    return tuple(core.NODE_COUNTS)


def _run_reference(controller, cfg, centres, widths, init, memory_budget=None):
    from armctl import reference as R

    arm = overrides.build_reference(R.ArmParams, cfg["arm"])
    dist = overrides.build_reference(R.DisturbanceParams, cfg["disturbance"])
    ref = overrides.build_reference(R.SinusoidReference, cfg["reference"])
    n = cfg["n_nodes"]
    kw = dict(dt=cfg["dt"], substeps=cfg["substeps"], duration=cfg["duration"],
              q0=cfg["q0"], qd0=cfg["qd0"])
    spec = REGISTRY[controller]
    run = dict(arm=arm, disturbance=dist, reference=ref, memory_budget=memory_budget, **kw)
    if spec.reference_params is None:
        return R.simulate(spec.reference_controller_class()(), **run), 0
    fixed = {"nominal": overrides.build_reference(
        R.ArmParams, cfg.get("nominal", {}), R.nominal(arm, cfg["known_fraction"]))}
    if spec.has_network:
        fixed["network"] = _reference_network(R, spec.network_inputs, n, cfg["width"],
                                              centres, widths)
    params_cls = spec.reference_params_class()
    fields = overrides.reference_kwargs(params_cls, cfg["gains"], fixed)
    params = params_cls.hardened(cfg["dt"], **fields) if cfg["hardened"] \
        else params_cls(**fields)
    ctrl = spec.reference_controller_class()(params, **init)
    return R.simulate(ctrl, **run), ctrl.n_adaptive_parameters


def _reference_network(R, n_in, n, width, centres, widths):
    c = R._real("RbfNetwork.centres", centres) if centres is not None \
        else R.default_centres(n_in, n)
    if c.shape != (n_in, n):  # the core's message: centres named, with the shape it needs
        raise ValueError(f"RbfNetwork.centres: expected shape {(n_in, n)}, got {c.shape}")
    w = R._real("RbfNetwork.widths", widths) if widths is not None else np.full(n, width)
    if w.shape != (n,):
        raise ValueError(f"RbfNetwork.widths: expected shape {(n,)}, got {w.shape}")
    return R.RbfNetwork(c, w)
