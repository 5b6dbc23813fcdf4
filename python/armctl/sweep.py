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

import concurrent.futures as cf
import contextlib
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

from armctl import _limits
from armctl.metrics import (  # the reproduction's metrics, so the tables agree
    is_bounded,
    max_abs_error,
    max_abs_torque,
    rms_error,
    torque_variation_rate,
)
from armctl.registry import split_preset
from armctl.sweep_journal import (  # noqa: F401  (re-exported: the journal's API)
    _append_row,
    _dtypes,
    read_journal,
    table_from_journal,
    write_tables,
)
from armctl.sweep_plots import (  # noqa: F401  (re-exported)
    CONTROLLER_LABELS,
    PARAMETER_LABELS,
    PARAMETER_TEXT,
    plot_summary,
)
from armctl.sweep_study import (  # noqa: F401  (re-exported: the study's API)
    _ID_COLUMNS,
    COLUMNS,
    DEFAULT_CONTROLLERS,
    INT_PARAMETERS,
    JOURNAL,
    MAX_RUNS,
    MAX_WORKERS,
    METRICS,
    PARAMETERS,
    STUDY_FILE,
    Study,
    _integer,
    build_runs,
    draw_parameters,
    read_toml,
)

# ---------------------------------------------------------------------------------------------
# One run
# ---------------------------------------------------------------------------------------------


def _gains_of(study: dict, name: str):
    """The gains of a run: those of ``[gains."fv:hardened"]``, else of ``[gains.fv]``."""
    gains = study["gains"]
    return gains.get(name, gains.get(split_preset(name)[0]))


def _simulate_kwargs(run: dict, study: dict) -> dict:
    from armctl.simulation import group_fields

    if run.get("robot"):
        return _robot_kwargs(run, study)
    defaults = group_fields("disturbance")
    scale = run["disturbance_scale"]
    dist = {k: (scale * np.asarray(defaults[k].default)).tolist() for k in ("F", "fd_amplitude")}
    dist["omega0"] = [run["omega0_1"], run["omega0_2"]]
    kw = dict(
        implementation=study["implementation"], n_nodes=run["n_nodes"],
        gains=_gains_of(study, run["controller"]), known_fraction=run["known_fraction"],
        hardened=split_preset(run["controller"])[1] == "hardened",
        disturbance=dist, dt=1.0 / run["rate_hz"], substeps=study["substeps"],
        duration=study["duration"], q0=(run["q0_1"], run["q0_2"]),
        qd0=(run["qd0_1"], run["qd0_2"]),
    )
    for name, value in json.loads(run.get("fields", "{}")).items():
        group, _, path = name.partition(".")
        kw[group] = {**(kw.get(group) or {}), path: value}
    return kw


def _robot_kwargs(run: dict, study: dict) -> dict:
    """:func:`armctl.simulate`'s arguments of a robot run: the robot's default disturbance
    (:func:`armctl.robot_sim.default_disturbance`) scaled by ``disturbance_scale``; q(0) the
    trajectory's start."""
    from armctl import robot_sim

    dist = robot_sim.default_disturbance(robot_sim.resolve_robot(run["robot"]))
    scale = run["disturbance_scale"]
    kw = dict(
        robot=run["robot"], payload=run.get("payload", 0.0), n_nodes=run["n_nodes"],
        gains=_gains_of(study, run["controller"]), known_fraction=run["known_fraction"],
        hardened=split_preset(run["controller"])[1] == "hardened",
        disturbance={"F": (scale * np.asarray(dist.F)).tolist(),
                     "fd_amplitude": (scale * np.asarray(dist.fd_amplitude)).tolist()},
        dt=1.0 / run["rate_hz"], substeps=study["substeps"], duration=study["duration"])
    for name, value in json.loads(run.get("fields", "{}")).items():
        group, _, path = name.partition(".")
        kw[group] = {**(kw.get(group) or {}), path: value}
    return kw


def run_one(run: dict, study: dict) -> dict:
    """Runs one closed loop and returns its table row. Never raises for a bad run: a
    divergence, a failed step or an exception becomes the row's ``status``/``message``.
    A module-level function of plain dicts, so any executor (threads, processes, Dask) can
    ship it."""
    from armctl.simulation import simulate

    row = {k: run.get(k, d) for k, d in zip(_ID_COLUMNS, (None,) * 4 + ("", 2))}
    row.update({k: run.get(k, PARAMETERS[k]) for k in PARAMETERS})
    row["fields"] = run.get("fields", "{}")  # a run made by hand may have no field parameters
    row["substeps"] = int(study["substeps"])  # resolved below once the run's dt is known
    row.update(status="ok", failed_step=-1, failed_time=math.nan, message="")
    row.update({m: math.nan for m in METRICS})
    row["bounded"] = False
    row["tracks"] = False
    try:
        kw = _simulate_kwargs(run, study)
        row["substeps"] = _limits.resolve_substeps(kw["dt"], kw["substeps"])  # as simulate's
        with np.errstate(all="ignore"):
            result = simulate(split_preset(run["controller"])[0], **kw)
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
            per_joint = (max_abs_error(result, t_from), rms_error(result, t_from),
                         max_abs_torque(result, None), max_abs_torque(result, t_from),
                         torque_variation_rate(result, t_from))
        for i, values in enumerate(per_joint):  # joints 1 and 2 of any robot
            row.update({METRICS[2 * i]: float(values[0]), METRICS[2 * i + 1]: float(values[1])})
        row["max_abs_e_all"] = float(max(per_joint[0]))
        row["max_abs_tau_all"] = float(max(per_joint[2]))
        row["bounded"] = bool(is_bounded(result, study["bound"]))
        if row["robot"]:  # every joint, each against its own effort limit
            limit = np.asarray(result.config["gains"]["safety.tau_max"], dtype=float)
            row["tracks"] = bool(_tracks_row(per_joint[0], [0.0], True,
                                             study.get("track_tol", 0.2), 1.0) and
                                 np.all(np.asarray(per_joint[2]) <= limit + 1e-9))
        else:
            row["tracks"] = bool(_tracks_row(
                [row["max_abs_e1"], row["max_abs_e2"]],
                [row["max_abs_tau1"], row["max_abs_tau2"]],
                True, study.get("track_tol", 0.2), study.get("track_tau", 100.0)))
    return row


def _tracks_row(e, tau, ok, e_tol, tau_limit) -> bool:
    from armctl.metrics import tracks_row

    return tracks_row(e, tau, ok, e_tol, tau_limit)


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


#: The command line lives in armctl.sweep_cli; its names are reachable here too.
_CLI_NAMES = ("add_arguments", "add_subparser", "check_cli_args", "handler", "main",
              "resume_command", "study_from_args", "summary_table")


def __getattr__(name: str):
    if name in _CLI_NAMES:
        from armctl import sweep_cli

        return getattr(sweep_cli, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    from armctl.sweep_cli import main

    sys.exit(main())
