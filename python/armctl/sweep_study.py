"""The specification of a study of ``armctl sweep`` (see :mod:`armctl.sweep`): its options,
the sweepable parameters and how their values are given, checked, drawn and expanded into runs.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from armctl.registry import run_names, split_preset
from armctl.simulation import IMPLEMENTATIONS

#: Sweepable parameters and their sec. 4 values, in the order random draws use.
PARAMETERS: dict[str, float] = {
    "known_fraction": 0.6,
    "disturbance_scale": 1.0,
    "omega0_1": 1.0,
    "omega0_2": 1.0,
    "q0_1": 0.3,
    "q0_2": 0.7,
    "qd0_1": 0.0,
    "qd0_2": 0.0,
    "rate_hz": 1000.0,
    "n_nodes": 7,
    "payload": 0.0,  # kg at a robot's last link (robot runs only)
}
INT_PARAMETERS = ("n_nodes",)
#: The four controllers a study compares by default (``zero`` is allowed too).
DEFAULT_CONTROLLERS = ("pd", "computed_torque", "backstepping", "fv")

#: Metrics columns of a row (NaN when the run did not complete). Per joint j = 1, 2:
#: max |e_j| and RMS e_j over t ≥ t_from; max |τ_j| over the run and over t ≥ t_from;
#: total variation of τ_j per second over t ≥ t_from (chattering); ``bounded`` as
#: :func:`armctl.metrics.is_bounded` (the theorems' notion); ``tracks`` as
#: :func:`armctl.metrics.tracks` with the study's ``track_tol`` and ``track_tau`` (late
#: max |e| and max |τ| within limits: what the green region of the plots shows).
METRICS = (
    "max_abs_e1", "max_abs_e2", "rms_e1", "rms_e2",
    "max_abs_tau1", "max_abs_tau2", "max_abs_tau_steady1", "max_abs_tau_steady2",
    "tau_tv1", "tau_tv2", "max_abs_e_all", "max_abs_tau_all",
)
#: ``robot``: the robot of a run (empty: the paper's 2-link arm, closed form); ``joints`` its
#: joint count. For a robot, the columns ``*1``, ``*2`` are its joints 1 and 2, and
#: ``max_abs_e_all`` / ``max_abs_tau_all`` the largest over all its joints; ``tracks`` holds
#: every joint to track_tol and to the robot's effort limits (not track_tau).
_ID_COLUMNS = ("run_id", "draw", "controller", "seed", "robot", "joints")
_STATUS_COLUMNS = ("status", "failed_step", "failed_time", "message")
#: The groups whose numeric fields a study may set or sweep as ``"<group>.<path>"``
#: (``"gains.r1"``, ``"gains.safety.tau_rate_max"``, ``"arm.m1"``, ``"nominal.m2"``): the
#: arguments of :func:`armctl.simulate` of the same name (docs/PARAMETERS.md). Their values
#: are the row's ``fields`` column (JSON), in the order of their names.
FIELD_GROUPS = ("gains", "arm", "nominal", "disturbance", "reference")
#: ``substeps``: the RK4 steps per control period the run took (the study's ``substeps``, or
#: with 0 the count the rule gives at the run's rate, :func:`armctl._limits.resolve_substeps`).
COLUMNS = (_ID_COLUMNS + tuple(PARAMETERS) + ("fields", "substeps") + _STATUS_COLUMNS
           + METRICS + ("bounded", "tracks"))

JOURNAL = "journal.csv"
STUDY_FILE = "study.json"

#: Most runs (draws x controllers) one study may have, and most values one grid range
#: (``num``) may give: larger studies are refused up front, before any list is built (a study
#: of this size already needs hours on a cluster and a journal of tens of MB).
MAX_RUNS = 100_000
#: Most workers a local pool may start.
MAX_WORKERS = 1024


# ---------------------------------------------------------------------------------------------
# Study specification
# ---------------------------------------------------------------------------------------------


@dataclass
class Study:
    """A normalised study: what to run, independent of how.

    ``t_from`` starts the steady window of the metrics: by default 10 s (the reproduction's
    t ≥ 10 s) or half the duration when the runs are shorter than 20 s; it must be below the
    duration (an empty window would make every metric NaN).

    ``parameters`` maps a parameter name to a fixed value, a list of values (grid: the values;
    random: a uniform choice among them) or ``{"low": a, "high": b}`` (random: uniform on
    [a, b]; grid: needs ``"num"`` and means ``linspace(a, b, num)``). Parameters not given keep
    their sec. 4 value (:data:`PARAMETERS`).

    ``substeps`` is the RK4 steps of the plant per control period of every run; 0 (the
    default) takes the rule of :func:`armctl.simulate` and the core (docs/INTEGRATOR.md): the
    fewest with h = dt/substeps <= 0.25 ms at the run's rate (4 at 1 kHz, 1 at 10 kHz). The
    count each run took is its row's ``substeps`` column.
    """

    controllers: tuple = DEFAULT_CONTROLLERS
    mode: str = "grid"
    runs: int = 1
    seed: int = 0
    parameters: dict = None  # type: ignore[assignment]
    gains: dict = None  # type: ignore[assignment]
    duration: float = 20.0
    substeps: int = 0
    implementation: str = "core"
    t_from: float | None = None
    bound: float = 1e6
    track_tol: float = 0.2
    track_tau: float = 100.0
    robots: tuple = ()

    def __post_init__(self) -> None:
        if self.parameters is None:
            self.parameters = {}
        if not isinstance(self.parameters, dict):
            raise ValueError(f"parameters: expected a table of parameter = spec, got "
                             f"{self.parameters!r}")
        self.parameters = dict(self.parameters)
        if self.gains is None:
            self.gains = {}
        if not isinstance(self.gains, dict):
            raise ValueError(f"gains: expected a table of [gains.<controller>] tables, got "
                             f"{self.gains!r}")
        for c, g in self.gains.items():
            if not isinstance(g, dict):
                raise ValueError(f"gains.{c}: expected a table of name = value, got {g!r}")
        self.gains = {k: dict(v) for k, v in self.gains.items()}
        if isinstance(self.controllers, str) or not isinstance(self.controllers,
                                                                 (list, tuple)):
            raise ValueError(f"controllers: expected a list of names, got {self.controllers!r}")
        self.controllers = tuple(self.controllers)
        if isinstance(self.robots, str):
            self.robots = (self.robots,)
        if not isinstance(self.robots, (list, tuple)):
            raise ValueError(f"robots: expected a list of robot names or URDF paths, got "
                             f"{self.robots!r}")
        self.robots = tuple(self.robots)
        self.validate()

    def validate(self) -> None:
        """ValueError naming the first bad field."""
        for c in self.controllers:
            if not isinstance(c, str):
                raise ValueError(f"controllers: expected names, got {c!r}")
        if not self.controllers:
            raise ValueError("controllers: at least one controller is needed")
        for c in self.controllers:
            split_preset(c)
        if len(set(self.controllers)) != len(self.controllers):
            raise ValueError("controllers: listed twice")
        if not isinstance(self.mode, str) or self.mode not in ("grid", "random"):
            raise ValueError(f"mode: expected 'grid' or 'random', got {self.mode!r}")
        self.runs = _integer("runs", self.runs, 1, MAX_RUNS)
        self.seed = _integer("seed", self.seed, 0, 2**128 - 1)
        for name, value in (("duration", self.duration), ("t_from", self.t_from),
                            ("bound", self.bound), ("track_tol", self.track_tol),
                            ("track_tau", self.track_tau)):
            if value is None and name == "t_from":
                continue
            if not (isinstance(value, (int, float)) and not isinstance(value, bool)
                    and _finite(value) and value >= 0):
                raise ValueError(f"{name}: expected a finite number >= 0, got {value!r}")
        if self.t_from is None:
            self.t_from = min(10.0, 0.5 * float(self.duration))
        if self.duration <= 0:
            raise ValueError("duration: must be > 0")
        if not self.t_from < self.duration:
            raise ValueError(f"t_from: must be < duration ({self.duration:g} s), got "
                             f"{self.t_from:g}: the metrics window t >= t_from would be empty")
        from armctl.scenario import MAX_SUBSTEPS, check_gains

        self.substeps = _integer("substeps", self.substeps, 0, MAX_SUBSTEPS)
        if not isinstance(self.implementation, str) \
                or self.implementation not in IMPLEMENTATIONS:
            raise ValueError(f"implementation: expected one of {', '.join(IMPLEMENTATIONS)}, "
                             f"got {self.implementation!r}")
        _check_robots(self)
        for c, g in self.gains.items():
            if c not in run_names():
                raise ValueError(f"gains.{c}: unknown controller "
                                 f"(known: {', '.join(run_names())})")
            # types and names; values kept as given, so the fingerprint does not change
            check_gains(split_preset(c)[0], g, key=f"gains.{c}")
        for name, spec in self.parameters.items():
            if name not in PARAMETERS:
                _check_field_parameter(name, self.controllers)
            self.parameters[name] = _normalise_spec(name, spec, self.mode)
        n_runs = self.n_runs()
        if n_runs > MAX_RUNS:
            raise ValueError(f"{self._size_key()}: the study would have {n_runs:.3g} runs, more "
                             f"than the {MAX_RUNS} a study may have (MAX_RUNS)")
        _check_periods(self)

    def n_draws(self) -> int:
        """Number of parameter sets: the grid's size, or ``runs`` in random mode (each run on
        every robot of ``robots``)."""
        if self.mode != "grid":
            return self.runs
        return math.prod(len(self.parameters[p]) for p in self.swept)

    def n_runs(self) -> int:
        """Number of closed loops: draws x robots x controllers (computed without building
        them)."""
        return self.n_draws() * max(len(self.robots), 1) * len(self.controllers)

    def _size_key(self) -> str:
        if self.mode != "grid":
            return "runs"
        return "parameters." + ",".join(self.swept) if self.swept else "controllers"

    @property
    def swept(self) -> list[str]:
        """Names of the parameters that vary, in :data:`PARAMETERS` order."""
        return [p for p in parameter_names(self) if not isinstance(self.parameters[p],
                                                                   (int, float))]

    def as_dict(self) -> dict:
        return {"controllers": list(self.controllers), "mode": self.mode, "runs": self.runs,
                "seed": self.seed, "parameters": self.parameters, "gains": self.gains,
                "duration": float(self.duration), "substeps": int(self.substeps),
                "implementation": self.implementation, "t_from": float(self.t_from),
                "bound": float(self.bound), "track_tol": float(self.track_tol),
                "track_tau": float(self.track_tau),
                **({"robots": list(self.robots)} if self.robots else {})}

    def fingerprint(self) -> str:
        """SHA-256 of the canonical JSON of the study: a resumed sweep must match it."""
        blob = json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    @classmethod
    def from_dict(cls, d: dict) -> Study:
        known = {"controllers", "mode", "runs", "seed", "parameters", "gains", "duration",
                 "substeps", "implementation", "t_from", "bound", "track_tol", "track_tau",
                 "robots"}
        if not isinstance(d, dict):
            raise ValueError(f"study: expected a table of options, got {d!r}")
        for k in d:
            if k not in known:
                raise ValueError(f"study: unknown field {k!r} (known: {', '.join(sorted(known))})")
        return cls(**d)

    @classmethod
    def from_toml(cls, path: str | Path) -> Study:
        """Reads a TOML study: top-level options, ``[parameters]`` and ``[gains.<controller>]``
        (an optional ``[study]`` table holds the options too)."""
        return cls.from_dict(read_toml(path))


def read_toml(path: str | Path) -> dict:
    """The raw study dict of a TOML file (an optional ``[study]`` table merged in).
    ValueError names the file: missing, unreadable, not TOML, too large or nested too deep
    (the limits of :func:`armctl.scenario.read_toml_file`), or ``study`` not a table."""
    from armctl.scenario import read_toml_file

    d = dict(read_toml_file(path, "study"))
    extra = d.pop("study", {})
    if not isinstance(extra, dict):
        raise ValueError(f"{path}: study: expected a [study] table of options, got {extra!r}")
    twice = sorted(set(extra) & set(d))
    if twice:
        raise ValueError(f"{path}: study.{twice[0]}: given both in [study] and at the top")
    d.update(extra)
    return d


def _check_robots(study) -> None:
    """ValueError naming ``robots`` unless each is a packaged robot or a URDF file, listed
    once, with the core's n-joint controllers for its joint count; the parameters that set
    the 2-link arm's state (q0_*, qd0_*, omega0_*) do not apply to robots."""
    if not study.robots:
        return
    from armctl import robot_sim

    if len(set(study.robots)) != len(study.robots):
        raise ValueError("robots: listed twice")
    for name in study.robots:
        if not isinstance(name, str) or not name:
            raise ValueError(f"robots: expected robot names or URDF paths, got {name!r}")
        try:
            rob = robot_sim.resolve_robot(name)
            for c in study.controllers:
                robot_sim.core_classes(split_preset(c)[0], rob.n)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"robots: {name}: {exc}") from None
    for p in study.parameters:
        if p.startswith(("q0_", "qd0_", "omega0_")) or p.split(".")[0] in ("arm", "nominal",
                                                                          "reference"):
            raise ValueError(f"parameters.{p}: does not apply to robot runs (robots = ...)")


def parameter_names(study) -> list[str]:
    """The study's parameters in draw order: :data:`PARAMETERS`, then its field parameters
    (``"gains.r1"``...) by name."""
    return [p for p in PARAMETERS if p in study.parameters] + sorted(
        p for p in study.parameters if p not in PARAMETERS)


def field_parameters(study) -> list[str]:
    """The study's field parameters (``"<group>.<path>"``), by name."""
    return sorted(p for p in study.parameters if p not in PARAMETERS)


def _field_of(name: str, controller: str):
    from armctl.simulation import group_fields

    group, _, path = name.partition(".")
    return group_fields(group, controller).get(path)


def _check_field_parameter(name: str, controllers) -> None:
    """ValueError naming ``parameters.<name>`` unless it is a numeric field of its group for
    every controller of the study (a gain every controller has)."""
    group = name.partition(".")[0]
    if "." not in name or group not in FIELD_GROUPS:
        raise ValueError(f"parameters.{name}: unknown parameter (known: "
                         f"{', '.join(PARAMETERS)}, or a numeric field "
                         f"{'|'.join(FIELD_GROUPS)}.<field> of docs/PARAMETERS.md)")
    for c in controllers:
        f = _field_of(name, split_preset(c)[0])
        if f is None or not f.numeric or not f.settable:
            what = "not a field" if f is None else "not a numeric field"
            raise ValueError(f"parameters.{name}: {what} of {c} (a study sweeps numbers; "
                             "see docs/PARAMETERS.md)")


def _is_int(name: str) -> bool:
    if name in PARAMETERS:
        return name in INT_PARAMETERS
    from armctl.registry import CONTROLLERS

    for c in CONTROLLERS:
        f = _field_of(name, c)
        if f is not None:
            return f.kind == "int"
    return False


def _finite(v) -> bool:
    try:
        return math.isfinite(v)
    except OverflowError:  # an integer beyond float range
        return False


def _integer(name: str, v, low: int, high: int) -> int:
    """An integer field: a Python or NumPy integer (never a float, a string or a bool) in
    [low, high]."""
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {v!r}")
    if not low <= v <= high:
        raise ValueError(f"{name}: expected an integer in [{low}, {high}], got {v!r}")
    return int(v)


def _spec_range(spec) -> tuple[float, float]:
    if isinstance(spec, dict):
        return spec["low"], spec["high"]
    if isinstance(spec, list):
        return min(spec), max(spec)
    return spec, spec


def _check_periods(study) -> None:
    """Every run at least one control period long (duration >= dt), within the simulator's
    cap on control periods and within the memory budget (as ``armctl simulate``). A node
    count the core is not built for stays a run-time error row, as any failing run."""
    from armctl.scenario import MAX_PERIODS, ScenarioError, check_memory

    low, rate = _spec_range(study.parameters.get("rate_hz", PARAMETERS["rate_hz"]))
    if study.duration * low < 1.0:
        raise ValueError(f"parameters.rate_hz: {low:g} Hz over duration = {study.duration:g} s "
                         "is less than one control period (the run needs duration >= 1/rate)")
    if study.duration * rate > MAX_PERIODS:
        raise ValueError(f"parameters.rate_hz: {rate:g} Hz over duration = "
                         f"{study.duration:g} s is {study.duration * rate:.3g} control periods, "
                         f"more than the {MAX_PERIODS:.0e} a run may have")
    try:
        check_memory(study.duration, 1.0 / rate, key="parameters.rate_hz")
    except ScenarioError as exc:
        raise ValueError(str(exc)) from None


#: What each parameter accepts beyond "a finite number": (test, text of the rule).
_PARAMETER_RULES = {
    # > 0 as the nominal model requires, <= 1 as in a scenario: a fraction of the arm
    "known_fraction": (lambda v: 0.0 < v <= 1.0, "in (0, 1]"),
    "disturbance_scale": (lambda v: v >= 0.0, ">= 0"),
    "rate_hz": (lambda v: 0.0 < v <= 1e300, "> 0 Hz"),
    "n_nodes": (lambda v: 1 <= v <= 10_000, "an integer in [1, 10000]"),
    "payload": (lambda v: v >= 0.0, ">= 0 kg"),
}


def _number(name: str, v):
    if _is_int(name):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"parameters.{name}: expected integers, got {v!r}")
    elif isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"parameters.{name}: expected finite numbers, got {v!r}")
    if not _finite(v):
        raise ValueError(f"parameters.{name}: expected finite numbers, got {v!r}")
    rule = _PARAMETER_RULES.get(name)
    if rule is not None and not rule[0](v):
        raise ValueError(f"parameters.{name}: must be {rule[1]}, got {v!r}")
    return int(v) if _is_int(name) else float(v)


def _normalise_spec(name: str, spec, mode: str):
    if isinstance(spec, dict):
        spec = dict(spec)
        if "values" in spec:
            if set(spec) != {"values"}:
                raise ValueError(f"parameters.{name}: 'values' goes alone")
            return _normalise_spec(name, spec["values"], mode)
        if not {"low", "high"} <= set(spec) or not set(spec) <= {"low", "high", "num"}:
            raise ValueError(f"parameters.{name}: expected a value, a list of values or "
                             "{low, high[, num]}")
        low, high = _number(name, spec["low"]), _number(name, spec["high"])
        if not high >= low:
            raise ValueError(f"parameters.{name}: high must be >= low")
        if "num" in spec or mode == "grid":
            if "num" not in spec:
                raise ValueError(f"parameters.{name}: a grid range needs 'num' (low:high:num)")
            num = _integer(f"parameters.{name}.num", spec["num"], 1, MAX_RUNS)
            # 12 significant digits: 0.2:1.0:5 gives 0.6, not linspace's 0.6000000000000001
            values = [float(f"{v:.12g}") for v in np.linspace(low, high, num)]
            if _is_int(name):
                if not all(v.is_integer() for v in values):
                    raise ValueError(f"parameters.{name}: low:high:num = {low}:{high}:{num} "
                                     "gives values that are not integers")
                values = [int(v) for v in values]
            return _normalise_spec(name, values, mode)
        if _is_int(name):
            raise ValueError(f"parameters.{name}: an integer parameter takes a list of values")
        return {"low": float(low), "high": float(high)}
    if isinstance(spec, (list, tuple)):
        if not spec:
            raise ValueError(f"parameters.{name}: empty list")
        if len(spec) > MAX_RUNS:
            raise ValueError(f"parameters.{name}: {len(spec)} values, more than the "
                             f"{MAX_RUNS} a study may have (MAX_RUNS)")
        values = [_number(name, v) for v in spec]
        return values[0] if len(values) == 1 else values
    return _number(name, spec)


def draw_parameters(study: Study, seed: int, grid_point: dict | None = None) -> dict:
    """The parameters of one draw: sec. 4 values, overridden by the study's fixed values, then
    by the grid point (grid mode) or by draws from ``default_rng(seed)`` in
    :data:`PARAMETERS` order (random mode). Reproduces any row of a table from its seed."""
    rng = np.random.default_rng(seed)
    out = {}
    defaults = {**PARAMETERS, **{p: None for p in field_parameters(study)}}
    for name, default in defaults.items():
        spec = study.parameters.get(name, default)
        if grid_point is not None and name in grid_point:
            value = grid_point[name]
        elif isinstance(spec, dict):
            value = float(rng.uniform(spec["low"], spec["high"]))
        elif isinstance(spec, list):
            if study.mode == "grid":
                raise ValueError(f"draw_parameters: grid point misses {name!r}")
            value = spec[int(rng.integers(len(spec)))]
        else:
            value = spec
        out[name] = int(value) if _is_int(name) else float(value)
    return out


def _seed_of(child: np.random.SeedSequence) -> int:
    # 63 bits, so the seed fits a signed 64-bit column (Parquet, pandas) exactly.
    return int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


def build_runs(study: Study) -> list[dict]:
    """Every run of the study, in ``run_id`` order (draw-major, controller-minor)."""
    if study.mode == "grid":
        swept = study.swept
        points = [dict(zip(swept, combo))
                  for combo in itertools.product(*(study.parameters[p] for p in swept))]
    else:
        points = [None] * study.runs
    children = np.random.SeedSequence(study.seed).spawn(len(points))
    robots = study.robots or ("",)
    joints = {r: (robot_joints(r) if r else 2) for r in robots}
    runs = []
    for d, (point, child) in enumerate(zip(points, children)):
        seed = _seed_of(child)
        params = draw_parameters(study, seed, point if point is not None else None)
        fields = json.dumps({p: params.pop(p) for p in field_parameters(study)},
                            sort_keys=True)
        for robot in robots:  # every draw on every robot, the same seed (paired)
            for controller in study.controllers:
                runs.append({"run_id": len(runs), "draw": d, "controller": controller,
                             "seed": seed, "robot": robot, "joints": joints[robot], **params,
                             "fields": fields})
    return runs


def robot_joints(robot: str) -> int:
    """The joint count of a robot of ``robots``."""
    from armctl import robot_sim

    return robot_sim.resolve_robot(robot).n

