"""Monte Carlo and grid studies: ``armctl sweep`` (docs/STUDIES.md).

A study is a set of closed loops of the paper's scenario (sec. 4) with some parameters moved
away from their sec. 4 values, for any subset of the controllers:

=====================  ==============================================  ==================
parameter              what it changes                                 sec. 4 value
=====================  ==============================================  ==================
``known_fraction``     fraction of M, C, G the controller knows        0.6
``disturbance_scale``  multiplies F and fd_amplitude of f = Fω + f_d   1
``omega0_1, omega0_2`` exosystem state ω(0)                            1, 1 (paper silent)
``q0_1, q0_2``         q(0) (rad)                                      0.3, 0.7 (sec. 4.1)
``qd0_1, qd0_2``       q̇(0) (rad/s)                                    0, 0
``rate_hz``            control rate 1/dt (Hz)                          1000 (paper silent)
``n_nodes``            RBF node count N (adaptive controllers only)    7
=====================  ==============================================  ==================

``mode = "grid"`` runs the Cartesian product of the listed values; ``mode = "random"`` draws
``runs`` parameter sets. Every draw d has its own seed, child d of
``numpy.random.SeedSequence(seed).spawn(n_draws)`` — a function of (root seed, d) only, never
of the order in which runs finish — and its parameters are drawn from
``numpy.random.default_rng(row.seed)`` in the fixed order of :data:`PARAMETERS`, so any row can
be re-run from the table alone (:func:`draw_parameters`). Every controller of the study runs on
the same draws (paired comparison).

One row per run (parameters, seed, status, metrics) is appended to ``journal.csv`` as soon as
the run finishes; an interrupted sweep keeps those rows and a rerun with the same study skips
them. At the end (or on interrupt) the journal is sorted by ``run_id`` into ``runs.csv`` and
``runs.parquet``, and summary plots are drawn. A run that diverges or fails is a row with its
status (``diverged``, ``non_finite_output``, ..., or ``error`` with the message), never a
crash of the sweep.

Execution: by default a thread pool on this machine (the core simulation releases the GIL);
``backend="processes"`` for a process pool; ``executor=`` any ``concurrent.futures.Executor``,
e.g. ``distributed.Client(address).get_executor()`` (``--dask ADDRESS`` on the command line).
The rows do not depend on the executor.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import csv
import hashlib
import io
import itertools
import json
import math
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from armctl.simulation import CONTROLLERS, IMPLEMENTATIONS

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
    "tau_tv1", "tau_tv2",
)
_ID_COLUMNS = ("run_id", "draw", "controller", "seed")
_STATUS_COLUMNS = ("status", "failed_step", "failed_time", "message")
COLUMNS = _ID_COLUMNS + tuple(PARAMETERS) + _STATUS_COLUMNS + METRICS + ("bounded", "tracks")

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
    """

    controllers: tuple = DEFAULT_CONTROLLERS
    mode: str = "grid"
    runs: int = 1
    seed: int = 0
    parameters: dict = None  # type: ignore[assignment]
    gains: dict = None  # type: ignore[assignment]
    duration: float = 20.0
    substeps: int = 4
    implementation: str = "core"
    t_from: float | None = None
    bound: float = 1e6
    track_tol: float = 0.2
    track_tau: float = 100.0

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
        self.validate()

    def validate(self) -> None:
        """ValueError naming the first bad field."""
        for c in self.controllers:
            if not isinstance(c, str):
                raise ValueError(f"controllers: expected names, got {c!r}")
        if not self.controllers:
            raise ValueError("controllers: at least one controller is needed")
        for c in self.controllers:
            if c not in CONTROLLERS:
                raise ValueError(f"controllers: unknown controller {c!r} "
                                 f"(known: {', '.join(CONTROLLERS)})")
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

        self.substeps = _integer("substeps", self.substeps, 1, MAX_SUBSTEPS)
        if not isinstance(self.implementation, str) \
                or self.implementation not in IMPLEMENTATIONS:
            raise ValueError(f"implementation: expected one of {', '.join(IMPLEMENTATIONS)}, "
                             f"got {self.implementation!r}")
        for c, g in self.gains.items():
            if c not in CONTROLLERS:
                raise ValueError(f"gains.{c}: unknown controller "
                                 f"(known: {', '.join(CONTROLLERS)})")
            check_gains(c, g, key=f"gains.{c}")  # types and names; values kept as given,
            # so the fingerprint of a study does not change with this check
        for name, spec in self.parameters.items():
            if name not in PARAMETERS:
                raise ValueError(f"parameters.{name}: unknown parameter "
                                 f"(known: {', '.join(PARAMETERS)})")
            self.parameters[name] = _normalise_spec(name, spec, self.mode)
        n_runs = self.n_runs()
        if n_runs > MAX_RUNS:
            raise ValueError(f"{self._size_key()}: the study would have {n_runs:.3g} runs, more "
                             f"than the {MAX_RUNS} a study may have (MAX_RUNS)")
        _check_periods(self)

    def n_draws(self) -> int:
        """Number of parameter sets: the grid's size, or ``runs`` in random mode."""
        if self.mode != "grid":
            return self.runs
        return math.prod(len(self.parameters[p]) for p in self.swept)

    def n_runs(self) -> int:
        """Number of closed loops: draws x controllers (computed without building them)."""
        return self.n_draws() * len(self.controllers)

    def _size_key(self) -> str:
        if self.mode != "grid":
            return "runs"
        return "parameters." + ",".join(self.swept) if self.swept else "controllers"

    @property
    def swept(self) -> list[str]:
        """Names of the parameters that vary, in :data:`PARAMETERS` order."""
        return [p for p in PARAMETERS if p in self.parameters
                and not isinstance(self.parameters[p], (int, float))]

    def as_dict(self) -> dict:
        return {"controllers": list(self.controllers), "mode": self.mode, "runs": self.runs,
                "seed": self.seed, "parameters": self.parameters, "gains": self.gains,
                "duration": float(self.duration), "substeps": int(self.substeps),
                "implementation": self.implementation, "t_from": float(self.t_from),
                "bound": float(self.bound), "track_tol": float(self.track_tol),
                "track_tau": float(self.track_tau)}

    def fingerprint(self) -> str:
        """SHA-256 of the canonical JSON of the study: a resumed sweep must match it."""
        blob = json.dumps(self.as_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    @classmethod
    def from_dict(cls, d: dict) -> Study:
        known = {"controllers", "mode", "runs", "seed", "parameters", "gains", "duration",
                 "substeps", "implementation", "t_from", "bound", "track_tol", "track_tau"}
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
}


def _number(name: str, v):
    if name in INT_PARAMETERS:
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
            raise ValueError(f"parameters.{name}: expected integers, got {v!r}")
    elif isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ValueError(f"parameters.{name}: expected finite numbers, got {v!r}")
    if not _finite(v):
        raise ValueError(f"parameters.{name}: expected finite numbers, got {v!r}")
    rule = _PARAMETER_RULES.get(name)
    if rule is not None and not rule[0](v):
        raise ValueError(f"parameters.{name}: must be {rule[1]}, got {v!r}")
    return int(v) if name in INT_PARAMETERS else float(v)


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
            if name in INT_PARAMETERS:
                if not all(v.is_integer() for v in values):
                    raise ValueError(f"parameters.{name}: low:high:num = {low}:{high}:{num} "
                                     "gives values that are not integers")
                values = [int(v) for v in values]
            return _normalise_spec(name, values, mode)
        if name in INT_PARAMETERS:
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
    for name, default in PARAMETERS.items():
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
        out[name] = int(value) if name in INT_PARAMETERS else float(value)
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
    runs = []
    for d, (point, child) in enumerate(zip(points, children)):
        seed = _seed_of(child)
        params = draw_parameters(study, seed, point if point is not None else None)
        for ci, controller in enumerate(study.controllers):
            runs.append({"run_id": d * len(study.controllers) + ci, "draw": d,
                         "controller": controller, "seed": seed, **params})
    return runs


# ---------------------------------------------------------------------------------------------
# One run
# ---------------------------------------------------------------------------------------------

try:  # the reproduction's metrics (python/armctl/metrics.py), so the tables agree
    from armctl.metrics import (
        is_bounded,
        max_abs_error,
        max_abs_torque,
        rms_error,
        torque_variation_rate,
    )
except ImportError:  # pragma: no cover - metrics.py not present: the same formulas
    def _m(result, t_from):
        return result.t >= t_from - 1e-9 if t_from is not None else np.ones_like(result.t, bool)

    def max_abs_error(result, t_from=10.0):
        m = _m(result, t_from)
        return list(np.max(np.abs(result.error[m]), axis=0)) if m.any() else [math.nan] * 2

    def rms_error(result, t_from=10.0):
        m = _m(result, t_from)
        return list(np.sqrt(np.mean(result.error[m] ** 2, axis=0))) if m.any() \
            else [math.nan] * 2

    def max_abs_torque(result, t_from=None):
        m = _m(result, t_from)
        return list(np.max(np.abs(result.tau[m]), axis=0)) if m.any() else [math.nan] * 2

    def torque_variation_rate(result, t_from=10.0):
        m = _m(result, t_from)
        t, tau = result.t[m], result.tau[m]
        if len(t) < 2 or t[-1] <= t[0]:
            return [math.nan] * 2
        return list(np.sum(np.abs(np.diff(tau, axis=0)), axis=0) / (t[-1] - t[0]))

    def is_bounded(result, bound=1e6):
        if not result.ok:
            return False
        return all(np.all(np.isfinite(a)) and (a.size == 0 or np.max(np.abs(a)) < bound)
                   for a in map(np.asarray, result.signals().values()))


def _simulate_kwargs(run: dict, study: dict) -> dict:
    from armctl.simulation import _dist_fields

    dist = _dist_fields()
    scale = run["disturbance_scale"]
    dist["F"] = (scale * np.asarray(dist["F"])).tolist()
    dist["fd_amplitude"] = (scale * np.asarray(dist["fd_amplitude"])).tolist()
    dist["omega0"] = [run["omega0_1"], run["omega0_2"]]
    return dict(
        implementation=study["implementation"], n_nodes=run["n_nodes"],
        gains=study["gains"].get(run["controller"]), known_fraction=run["known_fraction"],
        disturbance=dist, dt=1.0 / run["rate_hz"], substeps=study["substeps"],
        duration=study["duration"], q0=(run["q0_1"], run["q0_2"]),
        qd0=(run["qd0_1"], run["qd0_2"]),
    )


def run_one(run: dict, study: dict) -> dict:
    """Runs one closed loop and returns its table row. Never raises for a bad run: a
    divergence, a failed step or an exception becomes the row's ``status``/``message``.
    A module-level function of plain dicts, so any executor (threads, processes, Dask) can
    ship it."""
    from armctl.simulation import simulate

    row = {k: run[k] for k in _ID_COLUMNS + tuple(PARAMETERS)}
    row.update(status="ok", failed_step=-1, failed_time=math.nan, message="")
    row.update({m: math.nan for m in METRICS})
    row["bounded"] = False
    row["tracks"] = False
    try:
        kw = _simulate_kwargs(run, study)
        with np.errstate(all="ignore"):
            result = simulate(run["controller"], **kw)
    except Exception as exc:  # noqa: BLE001 - a bad run is a row, not a crash of the sweep
        row.update(status="error", message=f"{type(exc).__name__}: {exc}".replace("\n", " "))
        return row
    row["status"] = result.status
    row["failed_step"] = int(result.failed_step)
    if result.failed_step >= 0:
        row["failed_time"] = float(result.failed_step * kw["dt"])
    if not result.ok:
        row["message"] = f"run stopped: {result.status}" + (
            f" at t = {row['failed_time']:.4g} s" if result.failed_step >= 0 else "")
    if result.ok:
        t_from = study["t_from"]
        with np.errstate(all="ignore"):
            values = (max_abs_error(result, t_from) + rms_error(result, t_from)
                      + max_abs_torque(result, None) + max_abs_torque(result, t_from)
                      + torque_variation_rate(result, t_from))
        row.update({m: float(v) for m, v in zip(METRICS, values)})
        row["bounded"] = bool(is_bounded(result, study["bound"]))
        row["tracks"] = bool(_tracks_row(
            [row["max_abs_e1"], row["max_abs_e2"]], [row["max_abs_tau1"], row["max_abs_tau2"]],
            True, study.get("track_tol", 0.2), study.get("track_tau", 100.0)))
    return row


def _tracks_row(e, tau, ok, e_tol, tau_limit) -> bool:
    from armctl.metrics import tracks_row

    return tracks_row(e, tau, ok, e_tol, tau_limit)


# ---------------------------------------------------------------------------------------------
# Journal (append-as-you-go CSV) and tables
# ---------------------------------------------------------------------------------------------


def _format(v) -> str:
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, float):
        return repr(v)  # shortest round-trip form: the CSV loses nothing
    return str(v)


def _append_row(fh, row: dict) -> None:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_format(row[c]) for c in COLUMNS])
    fh.write(buf.getvalue())  # one write per row: a kill leaves at most one partial line
    fh.flush()


def _dtypes() -> dict:
    d = {c: "float64" for c in PARAMETERS}
    d.update({c: "float64" for c in METRICS})
    d.update(run_id="int64", draw="int64", seed="int64", n_nodes="int64", failed_step="int64",
             failed_time="float64", controller="str", status="str", message="str",
             bounded="bool", tracks="bool")
    return d


def read_journal(path: str | Path):
    """The finished rows of a journal as a DataFrame in completion order. A last line cut
    short by an interrupt is dropped (that run is redone)."""
    import pandas as pd

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8") if path.exists() else ""
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: unreadable journal ({type(exc).__name__}); use another "
                         "output folder or --no-resume to start over") from None
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    lines = text.splitlines()
    if not lines:
        return pd.DataFrame({c: pd.Series(dtype=t) for c, t in _dtypes().items()})[list(COLUMNS)]
    if lines[0].split(",") != list(COLUMNS):
        raise ValueError(f"{path}: not a journal of this armctl version (columns differ)")
    body = [ln for ln in lines[1:]
            if ln.strip() and len(next(csv.reader([ln]), [])) == len(COLUMNS)]
    # exact float parsing: pandas >= 3 does it by default (and deprecates the option)
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    try:
        df = pd.read_csv(io.StringIO("\n".join([lines[0]] + body) + "\n"), dtype=_dtypes(),
                         keep_default_na=False, na_values={c: ["nan"] for c in
                                                           METRICS + ("failed_time",)}, **exact)
    except (ValueError, TypeError, OverflowError, csv.Error) as exc:
        msg = " ".join(str(exc).split())[:200]
        raise ValueError(f"{path}: corrupt journal ({msg}); use another output folder or "
                         "--no-resume to start over") from None
    df["message"] = df["message"].fillna("")
    return df


def table_from_journal(path: str | Path):
    """The sweep table: the journal's rows, one per run_id, sorted by run_id."""
    df = read_journal(path)
    df = df.drop_duplicates("run_id", keep="first").sort_values("run_id", kind="stable")
    return df.reset_index(drop=True)


def write_tables(table, out: Path) -> None:
    """``runs.csv`` and ``runs.parquet`` (written to a temporary name, then renamed)."""
    out = Path(out)
    tmp = out / "runs.csv.tmp"
    with open(tmp, "w", newline="") as fh:
        fh.write(",".join(COLUMNS) + "\n")
        for row in table.to_dict("records"):
            _append_row(fh, row)
    os.replace(tmp, out / "runs.csv")
    tmp = out / "runs.parquet.tmp"
    table.to_parquet(tmp, index=False)
    os.replace(tmp, out / "runs.parquet")


# ---------------------------------------------------------------------------------------------
# Running a sweep
# ---------------------------------------------------------------------------------------------


@dataclass
class SweepResult:
    """What :func:`run_sweep` did: the table (one row per run, sorted by run_id), where it
    was written, how many rows were reused from the journal and how many were run now."""

    table: object
    out_dir: Path | None
    reused: int
    ran: int
    elapsed: float
    interrupted: bool = False


def _default_executor(backend: str, workers: int):
    if backend == "threads":
        return cf.ThreadPoolExecutor(max_workers=workers)
    if backend == "processes":
        import multiprocessing as mp

        return cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))
    raise ValueError(f"backend: expected 'threads' or 'processes', got {backend!r}")


def run_sweep(study: Study | dict, out_dir: str | Path | None = None, *, executor=None,
              backend: str = "threads", workers: int | None = None, resume: bool = True,
              progress: bool = True, plots: bool = True, on_row=None) -> SweepResult:
    """Runs every run of ``study`` that the journal in ``out_dir`` does not hold yet.

    Args:
        study: a :class:`Study` or its dict form.
        out_dir: where ``study.json``, ``journal.csv``, ``runs.csv``, ``runs.parquet`` and
            the plots go; ``None`` keeps everything in memory (no resume).
        executor: any ``concurrent.futures.Executor`` (left open: the caller owns it); by
            default a pool of ``workers`` (default: CPU count) threads or processes.
        resume: reuse the rows of an existing journal of the same study (a journal of a
            different study is an error); ``False`` starts over.
        progress: show a tqdm progress bar.
        plots: draw the summary plots into ``out_dir``.
        on_row: called with each new row as it is journaled (e.g. to stop early).
    """
    import pandas as pd

    study = study if isinstance(study, Study) else Study.from_dict(study)
    if executor is None:
        if backend not in ("threads", "processes"):
            raise ValueError(f"backend: expected 'threads' or 'processes', got {backend!r}")
        if workers is not None:
            _integer("workers", workers, 1, MAX_WORKERS)
    out = None
    if out_dir is not None:
        if str(out_dir).strip() == "":
            raise ValueError("out_dir: an empty path (give a folder, e.g. sweep_out)")
        out = Path(out_dir)
        if out.exists() and not out.is_dir():
            raise ValueError(f"{out}: exists and is not a folder")
    runs = build_runs(study)
    sdict = study.as_dict()
    done_ids: set = set()
    if out is not None:
        meta = {"fingerprint": study.fingerprint(), "study": sdict, "n_runs": len(runs)}
        sf, jf = out / STUDY_FILE, out / JOURNAL
        fresh = not resume or not (sf.exists() or jf.exists())
        if not fresh:
            done_ids = _check_resume(out, meta, runs)
        out.mkdir(parents=True, exist_ok=True)
        if fresh:
            sf.write_text(json.dumps(meta, indent=2) + "\n")
            jf.write_text(",".join(COLUMNS) + "\n")
        elif not jf.exists():
            jf.write_text(",".join(COLUMNS) + "\n")
        else:
            text = jf.read_text()
            if text and not text.endswith("\n"):  # drop a line cut short by an interrupt
                jf.write_text(text[: text.rfind("\n") + 1])
    pending = [r for r in runs if r["run_id"] not in done_ids]
    rows: list[dict] = []
    own = executor is None
    ex = _default_executor(backend, workers or os.cpu_count() or 1) if own else executor
    interrupted = False
    start = time.perf_counter()
    bar = None
    jfh = open(out / JOURNAL, "a", newline="") if out is not None else None
    futures = []
    failure = None
    with _sigint_once() as sigint:
        # Ctrl-C interrupts the loop (KeyboardInterrupt). From then on, and during the
        # clean-up, a further SIGINT (a second one, even 50 ms after the first) only counts:
        # the finished rows are always journaled and the tables written.
        sigint.armed = True
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=len(runs), initial=len(runs) - len(pending), unit="run",
                       disable=not progress, desc="sweep")
            futures = [ex.submit(run_one, r, sdict) for r in pending]
            for fut in cf.as_completed(futures):
                row = fut.result()
                rows.append(row)
                if jfh is not None:
                    _append_row(jfh, row)
                bar.update(1)
                if on_row is not None:
                    on_row(row)
        except KeyboardInterrupt:
            interrupted = True
        except BaseException as exc:  # noqa: BLE001 - re-raised once the rows are safe
            failure = exc
        finally:
            sigint.armed = False
        try:
            for f in futures:
                f.cancel()
            if bar is not None:
                bar.close()
        finally:
            if jfh is not None:
                jfh.close()
            if own:
                ex.shutdown(wait=True, cancel_futures=True)
        elapsed = time.perf_counter() - start
        interrupted = interrupted or sigint.count > 0
        if out is not None:
            table = table_from_journal(out / JOURNAL)
            write_tables(table, out)
            if failure is not None:  # e.g. a broken process pool or an on_row callback
                raise failure
            if plots and not interrupted and len(table):
                plot_summary(table, study, out)
        else:
            if failure is not None:
                raise failure
            table = pd.DataFrame(rows, columns=list(COLUMNS)).astype(_dtypes())
            table = table.sort_values("run_id", kind="stable").reset_index(drop=True)
    return SweepResult(table=table, out_dir=out, reused=len(runs) - len(pending),
                       ran=len(rows), elapsed=elapsed, interrupted=interrupted)


class _SigintOnce:
    """SIGINT handler: raises KeyboardInterrupt while ``armed`` (and only for the first
    signal), otherwise only counts the signal."""

    def __init__(self) -> None:
        self.count = 0
        self.armed = False

    def __call__(self, signum, frame) -> None:
        self.count += 1
        if self.armed and self.count == 1:
            raise KeyboardInterrupt


@contextlib.contextmanager
def _sigint_once():
    """Installs a :class:`_SigintOnce` for the block (or reuses the one installed by an
    enclosing block). Only in the main thread and only over Python's default handler; a
    handler of the caller's (or SIG_IGN) is left alone."""
    if threading.current_thread() is not threading.main_thread():
        yield _SigintOnce()
        return
    current = signal.getsignal(signal.SIGINT)
    if isinstance(current, _SigintOnce):
        yield current
        return
    if current is not signal.default_int_handler:
        yield _SigintOnce()
        return
    handler = _SigintOnce()
    signal.signal(signal.SIGINT, handler)
    try:
        yield handler
    finally:
        signal.signal(signal.SIGINT, current)


def _check_resume(out: Path, meta: dict, runs: list[dict]) -> set:
    """The run ids an existing journal in ``out`` holds for this study; ValueError naming
    the file when ``study.json`` is missing or corrupt, belongs to another study, or the
    journal is corrupt or holds a row the study does not have (foreign run id, or a row
    whose controller or seed differs from that run's)."""
    sf, jf = out / STUDY_FILE, out / JOURNAL
    if not sf.exists():
        # Rebuilding study.json from the study given now could silently attach the rows of
        # another study (other duration, gains, ...) to it: refuse instead.
        raise ValueError(f"{sf}: missing, but {jf.name} is there: cannot tell which study "
                         "its rows belong to; restore the file, use another output folder, "
                         "or --no-resume (resume=False) to start over")
    try:
        old = json.loads(sf.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise ValueError(f"{sf}: corrupt ({type(exc).__name__}); use another output folder "
                         "or --no-resume (resume=False) to start over") from None
    if not isinstance(old, dict) or "fingerprint" not in old:
        raise ValueError(f"{sf}: not a study file of armctl sweep (no fingerprint)")
    if old.get("fingerprint") != meta["fingerprint"]:
        raise ValueError(f"{out}: holds the journal of a different study; use another "
                         "output directory or resume=False (--no-resume) to start over")
    if not jf.exists():
        return set()
    journal = read_journal(jf)
    by_id = {r["run_id"]: r for r in runs}
    for rec in journal[["run_id", "controller", "seed"]].itertuples(index=False):
        run = by_id.get(int(rec.run_id))
        if run is None:
            raise ValueError(f"{jf}: run_id {rec.run_id} is not a run of this study "
                             f"(it has run ids 0..{len(runs) - 1}); the journal is not this "
                             "study's: use another output folder or --no-resume")
        if run["controller"] != rec.controller or run["seed"] != rec.seed:
            raise ValueError(f"{jf}: the row of run_id {rec.run_id} ({rec.controller}, seed "
                             f"{rec.seed}) is not that run of this study ({run['controller']}, "
                             f"seed {run['seed']}); use another output folder or --no-resume")
    return set(int(i) for i in journal["run_id"].tolist())


# ---------------------------------------------------------------------------------------------
# Plots
# ---------------------------------------------------------------------------------------------


#: Axis labels (with units) of the parameters in plots.
PARAMETER_LABELS = {
    "known_fraction": "known fraction of M, C, G (1)",
    "disturbance_scale": "disturbance scale (1)",
    "omega0_1": "exosystem state $\\omega_1(0)$ (1)",
    "omega0_2": "exosystem state $\\omega_2(0)$ (1)",
    "q0_1": "initial angle $q_1(0)$ (rad)",
    "q0_2": "initial angle $q_2(0)$ (rad)",
    "qd0_1": "initial velocity $\\dot q_1(0)$ (rad/s)",
    "qd0_2": "initial velocity $\\dot q_2(0)$ (rad/s)",
    "rate_hz": "control rate (Hz)",
    "n_nodes": "RBF node count N (1)",
}
#: The same in plain text, for --help.
PARAMETER_TEXT = {
    "known_fraction": "fraction of M, C, G the controller knows",
    "disturbance_scale": "factor on F and the amplitude of f_d",
    "omega0_1": "exosystem state omega_1(0)",
    "omega0_2": "exosystem state omega_2(0)",
    "q0_1": "initial angle q_1(0) in rad",
    "q0_2": "initial angle q_2(0) in rad",
    "qd0_1": "initial velocity of joint 1 in rad/s",
    "qd0_2": "initial velocity of joint 2 in rad/s",
    "rate_hz": "control rate in Hz (dt = 1/rate)",
    "n_nodes": "RBF node count N (adaptive controllers only)",
}
CONTROLLER_LABELS = {"pd": "PD + gravity", "computed_torque": "computed torque",
                     "backstepping": "backstepping", "fv": "FV", "zero": "zero torque"}


def _param_axis(ax, which: str, p: str, values) -> None:
    """Label, scale and ticks of a parameter axis: the swept values as ticks when few."""
    set_label = ax.set_xlabel if which == "x" else ax.set_ylabel
    set_label(PARAMETER_LABELS.get(p, p))
    axis = ax.xaxis if which == "x" else ax.yaxis
    vals = np.unique(np.asarray(values, dtype=float))
    if p == "rate_hz":
        (ax.set_xscale if which == "x" else ax.set_yscale)("log")
    if 1 < len(vals) <= 8:
        from matplotlib.ticker import FixedLocator, NullLocator

        axis.set_major_locator(FixedLocator(vals))
        axis.set_minor_locator(NullLocator())
        axis.set_major_formatter(lambda v, _pos: f"{v:g}")


def plot_summary(table, study: Study, out: str | Path) -> list[Path]:
    """Error against each swept parameter per controller (``error_vs_<p>.png``), and where
    each controller tracks (``tracking_region.png``: green where
    :func:`armctl.metrics.tracks` holds, red where it does not, with the reason in the
    legend). Returns the files written."""
    from matplotlib.figure import Figure

    dpi = 150
    out = Path(out)
    files = []
    swept = [p for p in study.swept if table[p].nunique() > 1]
    err = table[["max_abs_e1", "max_abs_e2"]].max(axis=1)
    palette = ("tab:gray", "tab:brown", "tab:blue", "tab:red", "k")
    colours = dict(zip(study.controllers, palette))
    markers = dict(zip(study.controllers, "osD^v"))
    tol = f"{study.track_tol:g} rad, {study.track_tau:g} N·m"
    for p in swept:
        fig = Figure(figsize=(8.0, 4.8), dpi=dpi)
        fig.subplots_adjust(left=0.11, right=0.7, bottom=0.12, top=0.9)
        ax = fig.subplots()
        ax.grid(True, lw=0.4, alpha=0.5)
        for c in study.controllers:
            name = CONTROLLER_LABELS.get(c, c)
            sel = (table["controller"] == c) & table["tracks"]
            if sel.any():
                ax.scatter(table.loc[sel, p], err[sel], s=16, label=f"{name}: tracks",
                           color=colours[c], marker=markers[c], alpha=0.8)
            lost = (table["controller"] == c) & ~table["tracks"] & np.isfinite(err)
            if lost.any():
                ax.scatter(table.loc[lost, p], err[lost], s=22, marker="x", color=colours[c],
                           label=f"{name}: does not track ({int(lost.sum())})")
            failed = (table["controller"] == c) & ~np.isfinite(err)
            if failed.any():
                ax.plot([], [], " ", label=f"{name}: {int(failed.sum())} run(s) stopped")
        if np.any(np.isfinite(err) & (err > 0)):
            ax.set_yscale("log")
        ax.axhline(study.track_tol, color="k", lw=0.8, ls=":", label="tracking tolerance")
        _param_axis(ax, "x", p, table[p])
        ax.set_ylabel(f"max |e| over t ≥ {study.t_from:g} s, worse joint (rad)")
        ax.set_title(f"tracking error against {PARAMETER_LABELS.get(p, p).split(' (')[0]}",
                     fontsize=10)
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=7, frameon=False)
        path = out / f"error_vs_{p}.png"
        fig.savefig(path, dpi=dpi)
        files.append(path)

    n = len(study.controllers)
    fig = Figure(figsize=(max(3.0 * n, 6.0), 3.8), dpi=dpi)
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.2, top=0.8, wspace=0.35)
    axes = fig.subplots(1, n, squeeze=False, sharex=True, sharey=True)
    for ax, c in zip(axes[0], study.controllers):
        ax.grid(True, lw=0.4, alpha=0.5)
        sub = table[table["controller"] == c]
        ok = sub["tracks"].to_numpy(bool)
        if len(swept) >= 2:
            x, y = sub[swept[0]].to_numpy(), sub[swept[1]].to_numpy()
            ax.scatter(x[ok], y[ok], s=18, color="tab:green", label="tracks")
            ax.scatter(x[~ok], y[~ok], s=22, marker="x", color="tab:red",
                       label="does not track")
            _param_axis(ax, "x", swept[0], table[swept[0]])
            _param_axis(ax, "y", swept[1], table[swept[1]])
        elif len(swept) == 1:
            g = sub.groupby(swept[0])["tracks"].mean()
            ax.plot(g.index, g.to_numpy(), "o-", color="tab:green")
            _param_axis(ax, "x", swept[0], table[swept[0]])
            ax.set_ylabel("fraction of runs that track (1)")
            ax.set_ylim(-0.05, 1.05)
        else:
            ax.bar(["tracks", "does not"], [ok.sum(), (~ok).sum()],
                   color=["tab:green", "tab:red"])
            ax.set_ylabel("runs (1)")
        ax.set_title(CONTROLLER_LABELS.get(c, c), fontsize=9)
    if len(swept) >= 2:
        axes[0][0].legend(fontsize=7, loc="lower left", bbox_to_anchor=(0.0, 1.12),
                          ncols=2, frameon=False)
    fig.suptitle(f"where each controller tracks (late max |e| and max |τ| within {tol})",
                 fontsize=10)
    path = out / "tracking_region.png"
    fig.savefig(path, dpi=dpi)
    files.append(path)
    return files


# ---------------------------------------------------------------------------------------------
# Command line: `armctl sweep` (registered by armctl.cli) and `python -m armctl.sweep`
# ---------------------------------------------------------------------------------------------

_CLI_PARAMS = {p: "--" + p.replace("_", "-") for p in PARAMETERS}


def _parse_values(name: str, text: str):
    """``v`` fixed; ``a,b,c`` values; ``lo:hi`` uniform range (random); ``lo:hi:num`` grid."""
    # an integer parameter (n_nodes) takes integers only: "7.9" is refused, never truncated
    num = int if name in INT_PARAMETERS else float
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) == 2:
                return {"low": num(parts[0]), "high": num(parts[1])}
            if len(parts) == 3:
                return {"low": num(parts[0]), "high": num(parts[1]), "num": int(parts[2])}
            raise ValueError
        vals = [num(v) for v in text.split(",")]
        return vals[0] if len(vals) == 1 else vals
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{_CLI_PARAMS[name]}: expected v, a,b,c, lo:hi or lo:hi:num, got {text!r}"
        ) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``armctl sweep``; each help gives the real default once."""
    parser.add_argument("--study", metavar="FILE.toml",
                        help="TOML study file with the same keys as these options and a "
                        "[parameters] table; options given here override it (default: "
                        "none)")
    parser.add_argument("--controllers", metavar="A,B",
                        help=f"comma-separated subset of {', '.join(CONTROLLERS)} "
                        f"(default: {','.join(DEFAULT_CONTROLLERS)})")
    parser.add_argument("--mode", choices=("grid", "random"),
                        help="grid: every combination of the listed values; random: --runs "
                        "independent draws (default: grid)")
    parser.add_argument("--runs", type=int, metavar="N",
                        help="random mode: number of draws, required there; grid mode: "
                        "not used")
    parser.add_argument("--seed", type=int,
                        help="root seed of numpy's SeedSequence (default: 0)")
    parser.add_argument("--duration", type=float, metavar="S",
                        help="simulated time per run in s (default: 20)")
    parser.add_argument("--substeps", type=int, metavar="K",
                        help="RK4 steps of the plant per control period (default: 4)")
    parser.add_argument("--implementation", choices=IMPLEMENTATIONS,
                        help="core (compiled C++) or reference (NumPy) (default: core)")
    parser.add_argument("--t-from", type=float, dest="t_from", metavar="S",
                        help="start of the metrics window in s (default: 10, or half the "
                        "duration when shorter than 20 s)")
    parser.add_argument("--track-tol", type=float, dest="track_tol", metavar="RAD",
                        help="a run tracks only if its max |e| over t >= t-from is at most "
                        "this many rad on both joints (default: 0.2)")
    parser.add_argument("--track-tau", type=float, dest="track_tau", metavar="NM",
                        help="... and its max |tau| over the whole run at most this many N·m "
                        "on both joints (default: 100)")
    for name, flag in _CLI_PARAMS.items():
        parser.add_argument(flag, dest=f"p_{name}", metavar="SPEC",
                            help=f"{PARAMETER_TEXT.get(name, name)}: v, a,b,c, lo:hi "
                            f"(random) or lo:hi:num (grid) (default: {PARAMETERS[name]:g}, "
                            "the paper's value)")
    parser.add_argument("--out", default="sweep_out", metavar="DIR",
                        help="output folder: study.json, journal.csv, runs.csv, "
                        "runs.parquet and the plots (default: sweep_out)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="parallel workers (default: the CPU count)")
    parser.add_argument("--processes", action="store_true",
                        help="run in a process pool (default: a thread pool)")
    parser.add_argument("--dask", metavar="ADDRESS",
                        help="run on the Dask distributed scheduler at ADDRESS "
                        "(default: on this machine)")
    parser.add_argument("--no-resume", action="store_true",
                        help="start over instead of resuming the journal in --out "
                        "(default: resume)")
    parser.add_argument("--no-progress", action="store_true",
                        help="do not show the progress bar (default: shown)")
    parser.add_argument("--no-plots", action="store_true",
                        help="do not draw the summary plots (default: drawn)")


def study_from_args(args) -> Study:
    """The study of the command line: the TOML file (if any), overridden by options.
    ValueError names the study file when the file alone is already invalid."""
    d: dict = {}
    if args.study:
        d = read_toml(args.study)
        try:
            Study.from_dict(dict(d))
        except ValueError as exc:
            if not _overridden(args, str(exc)):
                raise ValueError(f"{args.study}: {exc}") from None
    for k in ("mode", "runs", "seed", "duration", "substeps", "implementation", "t_from",
              "track_tol", "track_tau"):
        if getattr(args, k) is not None:
            d[k] = getattr(args, k)
    if d.get("mode") == "random" and "runs" not in d:
        raise ValueError("--runs: random mode needs the number of draws (--runs N, or "
                         "runs = N in the study file)")
    if args.controllers:
        d["controllers"] = [c.strip() for c in args.controllers.split(",") if c.strip()]
    params = dict(d.get("parameters", {}))
    for name in PARAMETERS:
        text = getattr(args, f"p_{name}")
        if text is not None:
            params[name] = _parse_values(name, text)
    d["parameters"] = params
    return Study.from_dict(d)


def _overridden(args, message: str) -> bool:
    """Whether an option given on the command line replaces the field an error names (then
    the error is not the file's)."""
    field = message.split(":", 1)[0].strip()
    top = field.split(".")[0]
    if top == "parameters":
        name = field.split(".")[1] if "." in field else ""
        return getattr(args, f"p_{name}", None) is not None
    if top not in ("mode", "runs", "seed", "duration", "substeps", "implementation", "t_from",
                   "controllers"):
        return False
    return getattr(args, top, None) is not None


def check_cli_args(args) -> None:
    """The options that need no study: ValueError before anything is created."""
    if args.out is None or str(args.out).strip() == "":
        raise ValueError("--out: an empty path (give a folder, e.g. sweep_out)")
    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS:
        raise ValueError(f"--workers: expected an integer in [1, {MAX_WORKERS}], got "
                         f"{args.workers}")
    if args.dask is not None and args.dask.strip() == "":
        raise ValueError("--dask: an empty scheduler address")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out: {out} exists and is not a folder")


def resume_command(argv) -> str:
    """The command that resumes an interrupted sweep: the same options without
    ``--no-resume`` (which would start over)."""
    import shlex

    return "armctl " + shlex.join([a for a in argv if a != "--no-resume"])


def handler(args) -> int:
    """``armctl sweep``: returns 0 when every run has a row, 130 when interrupted, 2 on bad
    input."""
    try:
        check_cli_args(args)
        study = study_from_args(args)
    except (ValueError, OSError, argparse.ArgumentTypeError) as exc:
        print(f"armctl sweep: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    with _sigint_once() as sigint:  # kept until the resume command is printed
        sigint.armed = True
        return _run_and_report(args, study)


def _run_and_report(args, study) -> int:
    client = executor = None
    try:
        if args.dask:
            from distributed import Client

            client = Client(args.dask)
            executor = client.get_executor()
        res = run_sweep(study, args.out, executor=executor,
                        backend="processes" if args.processes else "threads",
                        workers=args.workers, resume=not args.no_resume,
                        progress=not args.no_progress, plots=not args.no_plots)
    except ValueError as exc:
        print(f"armctl sweep: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
    t = res.table
    print(f"{len(t)} rows ({res.reused} reused, {res.ran} run in {res.elapsed:.1f} s) -> "
          f"{res.out_dir / 'runs.csv'}, runs.parquet")
    if len(t):
        print(summary_table(t).to_string())
        failed = t[t["status"] != "ok"]
        for _, row in failed.head(10).iterrows():
            print(f"run {row['run_id']} ({row['controller']}): "
                  f"{row['message'] or row['status']}")
        if len(failed) > 10:
            print(f"... and {len(failed) - 10} more stopped runs (see runs.csv)")
    if res.interrupted:
        argv = getattr(args, "argv", None)
        if argv is None:
            argv = ["sweep", *sys.argv[1:]]
        print(f"interrupted: {len(t)} finished rows written; to resume: "
              f"{resume_command(argv)}", file=sys.stderr)
        return 130
    return 0


def summary_table(t):
    """Per controller: runs, fraction that track and that stay bounded, stopped runs,
    median late max |e| per joint, and the first stopped run's message."""
    def first_message(rows):
        msgs = [m for m, st in zip(rows["message"], rows["status"]) if st != "ok" and m]
        return msgs[0] if msgs else ""

    g = t.groupby("controller", sort=False)
    out = g.agg(runs=("run_id", "size"), tracks=("tracks", "mean"),
                bounded=("bounded", "mean"),
                median_max_abs_e1=("max_abs_e1", "median"),
                median_max_abs_e2=("max_abs_e2", "median"))
    out["stopped"] = g["status"].agg(lambda s: int((s != "ok").sum()))
    out["message"] = [first_message(t[t["controller"] == c]) for c in out.index]
    return out


def add_subparser(subparsers) -> argparse.ArgumentParser:
    """Registers ``sweep`` on an argparse subparsers object (armctl.cli)."""
    p = subparsers.add_parser(
        "sweep", help="grid or Monte Carlo study over the four controllers",
        description="Grid or Monte Carlo study of the paper's scenario over the controllers: "
        "one row per run in runs.csv/runs.parquet (parameters, seed, status, message, "
        "metrics, bounded, tracks), resumable from journal.csv, and summary plots. A SPEC is "
        "v (fixed), a,b,c (values), lo:hi (random: uniform) or lo:hi:num (grid: linspace).")
    add_arguments(p)
    p.set_defaults(func=handler)
    return p


def main(argv=None) -> int:
    """``python -m armctl.sweep [options]``: the same as ``armctl sweep`` (through
    :func:`armctl.cli.main`, so every failure is one line and an exit status there too)."""
    from armctl import cli

    return cli.main(["sweep", *(sys.argv[1:] if argv is None else argv)])


if __name__ == "__main__":
    sys.exit(main())
