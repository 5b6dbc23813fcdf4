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
import csv
import hashlib
import io
import itertools
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from armctl.simulation import CONTROLLERS, DEFAULT_GAINS, IMPLEMENTATIONS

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
        self.parameters = dict(self.parameters or {})
        self.gains = {k: dict(v) for k, v in (self.gains or {}).items()}
        self.controllers = tuple(self.controllers)
        self.validate()

    def validate(self) -> None:
        """ValueError naming the first bad field."""
        if not self.controllers:
            raise ValueError("controllers: at least one controller is needed")
        for c in self.controllers:
            if c not in CONTROLLERS:
                raise ValueError(f"controllers: unknown controller {c!r} "
                                 f"(known: {', '.join(CONTROLLERS)})")
        if len(set(self.controllers)) != len(self.controllers):
            raise ValueError("controllers: listed twice")
        if self.mode not in ("grid", "random"):
            raise ValueError(f"mode: expected 'grid' or 'random', got {self.mode!r}")
        if isinstance(self.runs, bool) or int(self.runs) != self.runs or self.runs < 1:
            raise ValueError(f"runs: expected an integer >= 1, got {self.runs!r}")
        self.runs = int(self.runs)
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {self.seed!r}")
        self.seed = int(self.seed)
        if self.t_from is None and isinstance(self.duration, (int, float)):
            self.t_from = min(10.0, 0.5 * float(self.duration))
        for name, value in (("duration", self.duration), ("t_from", self.t_from),
                            ("bound", self.bound), ("track_tol", self.track_tol),
                            ("track_tau", self.track_tau)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}: expected a finite number >= 0, got {value!r}")
        if self.duration <= 0:
            raise ValueError("duration: must be > 0")
        if not self.t_from < self.duration:
            raise ValueError(f"t_from: must be < duration ({self.duration:g} s), got "
                             f"{self.t_from:g}: the metrics window t >= t_from would be empty")
        if isinstance(self.substeps, bool) or int(self.substeps) != self.substeps \
                or self.substeps < 1:
            raise ValueError(f"substeps: expected an integer >= 1, got {self.substeps!r}")
        if self.implementation not in IMPLEMENTATIONS:
            raise ValueError(f"implementation: expected one of {', '.join(IMPLEMENTATIONS)}")
        for c, g in self.gains.items():
            if c not in CONTROLLERS:
                raise ValueError(f"gains.{c}: unknown controller")
            for k in g:
                if k not in DEFAULT_GAINS[c]:
                    raise ValueError(f"gains.{c}.{k}: unknown gain "
                                     f"(known: {', '.join(DEFAULT_GAINS[c]) or 'none'})")
        for name, spec in self.parameters.items():
            if name not in PARAMETERS:
                raise ValueError(f"parameters.{name}: unknown parameter "
                                 f"(known: {', '.join(PARAMETERS)})")
            self.parameters[name] = _normalise_spec(name, spec, self.mode)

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
    """The raw study dict of a TOML file (an optional ``[study]`` table merged in)."""
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib  # type: ignore[no-redef]
    with open(path, "rb") as fh:
        d = dict(tomllib.load(fh))
    d.update(d.pop("study", {}))
    return d


def _number(name: str, v):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
            or not math.isfinite(v):
        raise ValueError(f"parameters.{name}: expected finite numbers, got {v!r}")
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
            num = spec["num"]
            if isinstance(num, bool) or int(num) != num or num < 1:
                raise ValueError(f"parameters.{name}.num: expected an integer >= 1")
            # 12 significant digits: 0.2:1.0:5 gives 0.6, not linspace's 0.6000000000000001
            values = [float(f"{v:.12g}") for v in np.linspace(low, high, int(num))]
            return _normalise_spec(name, values, mode)
        if name in INT_PARAMETERS:
            raise ValueError(f"parameters.{name}: an integer parameter takes a list of values")
        return {"low": float(low), "high": float(high)}
    if isinstance(spec, (list, tuple)):
        if not spec:
            raise ValueError(f"parameters.{name}: empty list")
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
    text = path.read_text() if path.exists() else ""
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    lines = text.splitlines()
    if not lines:
        return pd.DataFrame({c: pd.Series(dtype=t) for c, t in _dtypes().items()})[list(COLUMNS)]
    if lines[0].split(",") != list(COLUMNS):
        raise ValueError(f"{path}: not a journal of this armctl version (columns differ)")
    body = [ln for ln in lines[1:] if len(next(csv.reader([ln]))) == len(COLUMNS)]
    # exact float parsing: pandas >= 3 does it by default (and deprecates the option)
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    df = pd.read_csv(io.StringIO("\n".join([lines[0]] + body) + "\n"), dtype=_dtypes(),
                     keep_default_na=False, na_values={c: ["nan"] for c in
                                                       METRICS + ("failed_time",)}, **exact)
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
    runs = build_runs(study)
    sdict = study.as_dict()
    out = Path(out_dir) if out_dir is not None else None
    done_ids: set = set()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        meta = {"fingerprint": study.fingerprint(), "study": sdict, "n_runs": len(runs)}
        sf, jf = out / STUDY_FILE, out / JOURNAL
        if resume and sf.exists():
            old = json.loads(sf.read_text())
            if old.get("fingerprint") != meta["fingerprint"]:
                raise ValueError(f"{out}: holds the journal of a different study; use another "
                                 "output directory or resume=False (--no-resume) to start over")
        if not resume or not sf.exists() or not jf.exists():
            sf.write_text(json.dumps(meta, indent=2) + "\n")
            jf.write_text(",".join(COLUMNS) + "\n")
        else:
            done_ids = set(read_journal(jf)["run_id"].tolist())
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
        for f in futures:
            f.cancel()
    finally:
        if bar is not None:
            bar.close()
        if jfh is not None:
            jfh.close()
        if own:
            ex.shutdown(wait=True, cancel_futures=True)
    elapsed = time.perf_counter() - start
    if out is not None:
        table = table_from_journal(out / JOURNAL)
        write_tables(table, out)
        if plots and not interrupted and len(table):
            plot_summary(table, study, out)
    else:
        table = pd.DataFrame(rows, columns=list(COLUMNS)).astype(_dtypes())
        table = table.sort_values("run_id", kind="stable").reset_index(drop=True)
    return SweepResult(table=table, out_dir=out, reused=len(runs) - len(pending),
                       ran=len(rows), elapsed=elapsed, interrupted=interrupted)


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
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) == 2:
                return {"low": float(parts[0]), "high": float(parts[1])}
            if len(parts) == 3:
                return {"low": float(parts[0]), "high": float(parts[1]), "num": int(parts[2])}
            raise ValueError
        vals = [float(v) for v in text.split(",")]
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
    """The study of the command line: the TOML file (if any), overridden by options."""
    d: dict = {}
    if args.study:
        d = read_toml(args.study)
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


def handler(args) -> int:
    """``armctl sweep``: returns 0 when every run has a row, 130 when interrupted, 2 on bad
    input."""
    try:
        study = study_from_args(args)
    except (ValueError, OSError, argparse.ArgumentTypeError) as exc:
        print(f"armctl sweep: {exc}", file=sys.stderr)
        return 2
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
        print(f"armctl sweep: {exc}", file=sys.stderr)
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
        print("interrupted: rerun the same command to resume", file=sys.stderr)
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
    """``python -m armctl.sweep [options]``: the same as ``armctl sweep``."""
    parser = argparse.ArgumentParser(prog="armctl sweep", description="Grid or Monte Carlo "
                                     "study of the paper's scenario (see armctl sweep --help).")
    add_arguments(parser)
    return handler(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
