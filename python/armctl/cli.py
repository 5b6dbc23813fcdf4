"""The ``armctl`` command line: reproduce the paper's simulation study with one command.

    armctl paper [--out DIR] [--data npz|parquet|csv|none] [--report [--docs DIR]] ...
    armctl simulate [--scenario FILE.toml] [--controller fv] [--rate 10000] ... [--out DIR]
    armctl report SUMMARY.json [--docs DIR]

``paper`` runs sec. 4 (both controllers at 10 kHz, the regime of the continuous-time proofs,
and at 1 kHz, the real-time loop, plus the hardened FV and the baselines at 1 kHz for the
comparison figure) and writes figures, one data file per run (:mod:`armctl.output`),
``summary.json`` and ``manifest.json``, then prints the claims and their verdicts;
``--report`` also regenerates ``docs/REPRODUCTION.md`` and ``docs/figures``. Bad options, bad
TOML and unwritable folders end with a one-line message and a non-zero exit, no traceback.

Further subcommands come from the modules in :data:`EXTRA_COMMANDS`, each providing
``add_subparser(subparsers)`` (registering its handler with ``set_defaults(func=...)``).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from armctl import metrics, output, plots, scenario
from armctl.cli_simulate import add_simulate, cmd_simulate, scenario_from_args  # noqa: F401
from armctl.simulation import DEFAULT_GAINS, SimulationResult, simulate

#: Modules that add a subcommand; a module is skipped only when it does not exist.
EXTRA_COMMANDS = ("armctl.sweep",)

#: The paper's two control periods: 10 kHz (proof regime) and 1 kHz (real-time loop).
PAPER_DTS = (1e-4, 1e-3)
PAPER_CONTROLLERS = ("backstepping", "fv")


class CliError(Exception):
    """A failure to report in one line (bad input, unwritable folder)."""


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (the usage stays available through --help)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


# --------------------------------------------------------------------------------------------
# output helpers


def _writable_dir(path: str | Path) -> Path:
    """Creates ``path`` (and parents) and checks a file can be written there."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".armctl-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise CliError(f"{path}: output folder not writable ({exc.strerror or exc})") from None
    return path


def _run_name(controller: str, dt: float, hardened: bool = False) -> str:
    """File stem of a run: ``fv_1kHz``, ``fv_hardened_1kHz`` (the rate always in the name)."""
    return f"{controller}{'_hardened' if hardened else ''}_{plots.rate_tag(dt)}"


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _rel(path: Path, root: Path) -> str:
    return Path(os.path.relpath(path, root)).as_posix()


def thin(result: SimulationResult, every: int) -> SimulationResult:
    """``result`` with every ``every``-th sample only (the config records ``stored_every``)."""
    if every <= 1:
        return result
    from dataclasses import replace

    from armctl.simulation import SIGNALS

    arrays = {name: np.asarray(getattr(result, name))[::every] for name in SIGNALS}
    internals = {k: np.asarray(v)[::every] for k, v in result.internals.items()}
    return replace(result, config={**result.config, "stored_every": int(every)},
                   internals=internals, **arrays)


def _store_every(dt: float, data_rate: float | None) -> int:
    """Sample stride that stores a run of period ``dt`` at ``data_rate`` Hz (1 = all)."""
    if not data_rate or data_rate * dt >= 1.0:
        return 1
    return max(1, int(round(1.0 / (data_rate * dt))))


def _write_data(result: SimulationResult, out: Path, data_dir: Path, name: str, fmt: str,
                csv_every: int, every: int = 1) -> dict:
    """Writes a run's data file; returns ``{"data": rel path or None, "stored_every": K}``."""
    path = output.write_data(thin(result, every), data_dir, name, fmt, csv_every)
    return {"data": _rel(path, out) if path is not None else None,
            "stored_every": every * (csv_every if fmt == "csv" else 1)}


# figures are drawn in worker processes (fork) that read the runs from this module global
_FIG_RESULTS: list = []


def _draw_task(task) -> tuple[list[str], float]:
    kind, index, stem, fig_dir, formats = task
    t0 = time.process_time()  # CPU time: the processes share the machine with the runs
    if kind == "comparison":
        fig = plots.error_comparison([_FIG_RESULTS[i] for i in index])
    else:
        result = _FIG_RESULTS[index]
        draw = dict(plots.figure_specs(result))[stem.rsplit("_", 1)[0] if kind == "rated"
                                                else stem]
        fig = draw(result)
    paths = [str(p) for p in plots.save(fig, Path(fig_dir), stem, formats)]
    return paths, time.process_time() - t0


def _draw_child(tasks: list, conn) -> None:
    """Body of a forked figure process: draws ``tasks``, sends back the results (or the
    error's text)."""
    try:
        conn.send(("ok", [_draw_task(t) for t in tasks]))
    except BaseException as exc:  # noqa: BLE001 - reported by the parent, in one line
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


class FigureDrawer:
    """Draws batches of figure tasks in up to ``jobs`` forked processes while the caller goes
    on (simulating the next run); in this process when ``jobs`` is 1 or the platform has no
    fork. A forked process sees :data:`_FIG_RESULTS` as it was when the batch was submitted.
    """

    def __init__(self, jobs: int):
        import multiprocessing as mp

        self.ctx = mp.get_context("fork") if jobs > 1 and \
            "fork" in mp.get_all_start_methods() else None
        self.jobs = jobs
        self.active: list = []  # (process, connection, batch number)
        self.results: dict[int, list] = {}
        self.n = 0

    def submit(self, tasks: list) -> None:
        number, self.n = self.n, self.n + 1
        if self.ctx is None:
            self.results[number] = [_draw_task(t) for t in tasks]
            return
        while len(self.active) >= self.jobs:
            self._collect(self.active.pop(0))
        recv, send = self.ctx.Pipe(duplex=False)
        proc = self.ctx.Process(target=_draw_child, args=(tasks, send), daemon=True)
        proc.start()
        send.close()
        self.active.append((proc, recv, number))

    def _collect(self, entry) -> None:
        proc, recv, number = entry
        try:
            status, payload = recv.recv()
        except EOFError:
            status, payload = "error", f"figure process exited with code {proc.exitcode}"
        proc.join()
        if status != "ok":
            raise CliError(f"drawing figures failed: {payload}")
        self.results[number] = payload

    def finish(self) -> list:
        """Waits for every batch; returns every task's (paths, seconds) in submission order."""
        try:
            while self.active:
                self._collect(self.active.pop(0))
        finally:
            for proc, _, _ in self.active:
                proc.kill()
        return [r for k in sorted(self.results) for r in self.results[k]]


def _draw_all(tasks: list, jobs: int) -> list[tuple[list[str], float]]:
    """Draws every figure task (see :class:`FigureDrawer`)."""
    drawer = FigureDrawer(jobs)
    drawer.submit(tasks)
    return drawer.finish()


def _figure_tasks(results: list, fig_dir: Path, formats, rated: bool) -> list:
    """One task per figure of each run; stems carry the rate when ``rated``."""
    tasks = []
    for i, r in enumerate(results):
        for stem, _ in plots.figure_specs(r):
            if rated:
                tasks.append(("rated", i, f"{stem}_{plots.rate_tag(r.config['dt'])}",
                              str(fig_dir), formats))
            else:
                tasks.append(("plain", i, stem, str(fig_dir), formats))
    return tasks


def default_jobs() -> int:
    """Figure-drawing processes by default: 2, or 1 on a single-CPU machine."""
    return max(1, min(2, os.cpu_count() or 1))


# --------------------------------------------------------------------------------------------
# timing (Remark 2 / contribution 1)


def _core_controller(controller: str, n_nodes: int = 7):
    import armctl_core as core

    table = core.BacksteppingController_ if controller == "backstepping" \
        else core.FVController_
    return table[n_nodes]()


def measure_step_times(controllers=PAPER_CONTROLLERS, n_nodes: int = 7, n_steps: int = 100000,
                       repeats: int = 21) -> dict:
    """Time per control step of each compiled controller (default parameters, sec. 4).

    Uses ``armctl_core.time_step`` (timed inside C++) when the core provides it; otherwise
    times ``ctrl.step`` called from Python, which includes the binding's call overhead, and
    says so in ``method``. The controllers are timed in turn, one repeat each round, so a
    change in the machine's load hits all of them alike. Returns, per controller, the median
    and every repeat's time per step (ns).
    """
    import armctl_core as core

    ctrls = {c: _core_controller(c, n_nodes) for c in controllers}
    samples: dict[str, list[float]] = {c: [] for c in controllers}
    if hasattr(core, "time_step"):
        method = "armctl_core.time_step, timed inside C++"
        for _ in range(repeats):
            for c, ctrl in ctrls.items():
                res = core.time_step(ctrl, n_steps=n_steps, repeats=1)
                samples[c].append(float(res["median_ns"]))
    else:
        method = "Python-call time of ctrl.step, includes the pybind11 call overhead"
        n_steps = min(n_steps, 20000)  # each call costs microseconds of binding overhead
        ref = core.SinusoidReference()
        dt = 1e-3
        refs = [ref.sample(k * dt) for k in range(n_steps)]
        q, qd = np.array([0.3, 0.7]), np.zeros(2)
        for _ in range(repeats):
            for c, ctrl in ctrls.items():
                ctrl.reset()
                start = time.perf_counter_ns()
                for k in range(n_steps):
                    ctrl.step(k * dt, q, qd, refs[k], dt)
                samples[c].append((time.perf_counter_ns() - start) / n_steps)
    return {c: {"median_ns": float(np.median(v)), "samples_ns": v, "method": method,
                "n_steps": n_steps, "repeats": repeats} for c, v in samples.items()}


# --------------------------------------------------------------------------------------------
# armctl paper


def paper_scenario(duration: float, implementation: str = "core") -> dict:
    """The sec. 4 scenario (defaults of armctl.simulate) as recorded in summary.json."""
    return {"duration": duration, "implementation": implementation, "dts": list(PAPER_DTS),
            "controllers": list(PAPER_CONTROLLERS), "n_nodes": 7, "known_fraction": 0.6,
            "q0": [0.3, 0.7], "qd0": [0.0, 0.0], "omega0": [1.0, 1.0],
            "gains": {c: DEFAULT_GAINS[c] for c in PAPER_CONTROLLERS}}


#: Extra 20 s runs at 1 kHz drawn in the comparison figure beside the paper's controllers:
#: the hardened FV (docs/REALTIME.md) and the two baselines (docs/STUDIES.md).
COMPARISON_RUNS = ({"controller": "fv", "hardened": True}, {"controller": "pd"},
                   {"controller": "computed_torque"})
COMPARISON_DT = 1e-3
#: Steps per timing repeat in ``armctl paper`` (21 repeats per controller): 20,000 steps of
#: about 100 ns are 2 ms per repeat, long against the clock's resolution.
PAPER_TIMING_STEPS = 20000
#: Default sample rate (Hz) of the data files of ``armctl paper``: the 10 kHz runs are stored
#: every 10th sample, which keeps the whole output near 35 MB (at full resolution the two
#: 10 kHz runs alone are about 100 MB of float64). ``--data-rate 0`` stores every sample.
PAPER_DATA_RATE = 1000.0


def _short_runs(duration: float, implementation: str, known: dict) -> dict:
    """The paper-horizon runs the long-horizon table compares with, beyond summary["runs"]:
    hardened FV and baselines in the paper's case (taken from ``known``, the comparison runs
    already simulated, when there), every run in the persistent case. Each is summarised and
    dropped at once (only one run's arrays are alive at a time)."""
    from armctl import longrun

    out: dict[str, dict] = {}
    t_from = min(metrics.T_FROM, duration / 2)
    for case, (_, dist) in longrun.CASES.items():
        out[case] = {}
        for name, controller, dt, hardened in longrun.RUNS:
            if case == "paper" and not hardened and controller in PAPER_CONTROLLERS:
                continue  # the paper's own runs, in summary["runs"]
            if case == "paper" and name in known:
                out[case][name] = known[name]
                continue
            r = simulate(controller, implementation=implementation, dt=dt, duration=duration,
                         hardened=hardened, disturbance=dist or None)
            out[case][name] = metrics.summarize(r, t_from=t_from)
            del r
    return out


def _long_study(long_horizon: float, duration: float, implementation: str, known: dict,
                fig_dir: Path, formats, out: Path, stop) -> tuple[dict, list[str]]:
    """Every claim over ``long_horizon`` (armctl.longrun, two worker threads: its loops release
    the GIL), for both disturbance cases; returns summary["long"] and its figure files.
    Setting ``stop`` ends it after the current segments (on an error or Ctrl-C)."""
    from armctl import longrun

    _progress(f"paper-horizon runs for the long-horizon table ({duration:g} s) ...")
    short = _short_runs(duration, implementation, known)
    study = longrun.run_study(long_horizon, 2, progress=_progress, stop=stop)
    long = {"horizon": float(long_horizon), "window": longrun.WINDOW,
            "envelope_bin": longrun.ENVELOPE_BIN,
            "cases": {case: {"description": longrun.CASES[case][0],
                             "disturbance": longrun.CASES[case][1],
                             "runs": study[case], "short": short.get(case, {})}
                      for case in study}}
    figs = [_rel(p, out) for p in longrun.save_figure(study, long_horizon, fig_dir,
                                                      formats=formats)]
    return long, figs


def run_paper(out: Path, duration: float = 20.0, pdf: bool = False,
              implementation: str = "core", report_docs: Path | None = None,
              data: str = "npz", csv_every: int = 1, data_rate: float | None = PAPER_DATA_RATE,
              jobs: int | None = None, long_horizon: float = 0.0) -> dict:
    """Runs the paper's scenario; writes everything under ``out``; returns the summary.

    Metrics and figures always use every sample; ``data_rate`` (Hz, None or 0 for full
    resolution) only thins what the data files store. ``long_horizon`` (s, 0 for none): also
    every claim over that horizon, for both disturbance cases of :mod:`armctl.longrun`,
    summarised per window.
    """
    import threading

    stop = threading.Event()
    try:
        return _run_paper(out, duration, pdf, implementation, report_docs, data, csv_every,
                          data_rate, jobs, long_horizon, stop)
    finally:
        stop.set()  # on an error or Ctrl-C, the long-horizon threads end within a segment


def _run_paper(out, duration, pdf, implementation, report_docs, data, csv_every, data_rate,
               jobs, long_horizon, stop) -> dict:
    from armctl import report

    out = _writable_dir(out)
    output.clear_previous(out)
    data_dir = _writable_dir(out / "data") if data != "none" else None
    fig_dir = _writable_dir(out / "figures")
    formats = ("png", "pdf") if pdf else ("png",)
    jobs = default_jobs() if jobs is None else jobs
    runs, files, results, times = {}, {}, [], {}
    t_start = time.perf_counter()
    # timed first, alone: the figure processes below would disturb it
    _progress("timing one control step of each controller ...")
    timing = measure_step_times(PAPER_CONTROLLERS, n_steps=PAPER_TIMING_STEPS)
    plan = [({"controller": c}, dt) for c in PAPER_CONTROLLERS for dt in PAPER_DTS]
    n_paper = len(plan)
    plan += [(dict(kw), COMPARISON_DT) for kw in COMPARISON_RUNS]
    comparison_runs = {}
    drawer = FigureDrawer(jobs)
    tasks: list = []
    try:
        for i, (kw, dt) in enumerate(plan, 1):
            name = _run_name(kw["controller"], dt, kw.get("hardened", False))
            _progress(f"[{i}/{len(plan)}] {name}: {duration:g} s simulated ...")
            t0 = time.perf_counter()
            result = simulate(implementation=implementation, dt=dt, duration=duration, **kw)
            sim_s = time.perf_counter() - t0
            m = metrics.summarize(result, t_from=min(metrics.T_FROM, duration / 2))
            (runs if i <= n_paper else comparison_runs)[name] = m
            t1 = time.perf_counter()
            files[name] = {"figures": []}
            if data_dir is not None:
                files[name].update(_write_data(result, out, data_dir, name, data, csv_every,
                                               _store_every(dt, data_rate)))
            times[name] = {"simulate_s": sim_s, "write_s": time.perf_counter() - t1,
                           "plot_s": 0.0}
            results.append(result)
            _FIG_RESULTS[:] = results
            batch = []
            if i <= n_paper:  # the paper's figures of this run, drawn while the next runs
                batch = _figure_tasks([result], fig_dir, formats, rated=True)
                batch = [(k, i - 1, *rest) for k, _, *rest in batch]
            if i == len(plan):
                batch.append(("comparison", tuple(range(len(results))),
                              "fig14_error_comparison", str(fig_dir), formats))
            if batch:
                drawer.submit(batch)
                tasks += batch
        _progress(f"drawing {len(tasks)} figures ({jobs} process{'es' if jobs > 1 else ''}) "
                  "...")
        t_plot = time.perf_counter()
        drawn = drawer.finish()
    finally:
        _FIG_RESULTS.clear()
    plot_wait = time.perf_counter() - t_plot
    names = list(times)
    files["comparison"] = {"figures": []}
    for task, (paths, secs) in zip(tasks, drawn):
        key = "comparison" if task[0] == "comparison" else names[task[1]]
        files[key]["figures"] += [_rel(Path(p), out) for p in paths]
        if key != "comparison":
            times[key]["plot_s"] += secs
        else:
            times.setdefault("comparison", {"plot_s": 0.0})["plot_s"] += secs
    long = None
    if long_horizon:
        t_long = time.perf_counter()
        long, long_figs = _long_study(long_horizon, duration, implementation, comparison_runs,
                                      fig_dir, formats, out, stop)
        files["long_horizon"] = {"figures": long_figs}
        times["long_horizon"] = {"total_s": time.perf_counter() - t_long}
    summary = {
        "generated_by": "armctl paper",
        "armctl_version": _version(),
        "created_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
        "scenario": paper_scenario(duration, implementation),
        "runs": runs,
        "comparison_runs": comparison_runs,
        "timing": timing,
        "files": files,
        "output_timing_s": {"runs": times, "plot_wait_s": plot_wait, "jobs": jobs,
                            "data": data, "data_rate_hz": data_rate or None},
    }
    if long is not None:
        summary["long"] = long
    if long is not None:
        summary["long"] = long
    summary["claims"] = report.evaluate_claims(summary)
    summary["output_timing_s"]["total_s"] = time.perf_counter() - t_start
    summary_path = out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2, default=_json_default) + "\n")
    written = ["summary.json"] + [f for v in files.values() for f in v.get("figures", [])]
    written += [v["data"] for v in files.values() if v.get("data")]
    output.write_manifest(out, "armctl paper", written)
    _progress(f"done in {summary['output_timing_s']['total_s']:.1f} s")
    print(f"figures:  {fig_dir}/ ({sum(len(f['figures']) for f in files.values())} files)")
    if data_dir is not None:
        print(f"data:     {data_dir}/ ({data}, one per run)")
    print(f"summary:  {summary_path}")
    if report_docs is not None:
        doc = report.write_report(summary, out, report_docs)
        print(f"report:   {doc} (figures in {Path(report_docs) / 'figures'}/)")
    print()
    print(claims_table(summary["claims"]))
    return summary


def claims_table(claims) -> str:
    """The paper's claims and their verdicts as a plain-text table: one column per control
    rate at the paper's horizon or, when the claims were also ruled over a long horizon
    (``horizons``), one row per claim and disturbance case and one column per rate (or
    variant) and horizon."""
    if not isinstance(claims, list) or not claims:
        return "claims: none evaluated"
    claims = [c for c in claims if isinstance(c, dict)]

    def word(v) -> str:
        held = v.get("held") if isinstance(v, dict) else v
        return {True: "held", False: "NOT held", None: "no data"}.get(held, str(held))

    keys: list[str] = []
    cells: list[tuple[str, dict]] = []
    for c in claims:
        label = str(c.get("id", c.get("claim", "?")))
        horizons = c.get("horizons")
        if isinstance(horizons, dict) and horizons:
            for case, by_rate in horizons.items():
                row = {}
                for rate, by_h in (by_rate or {}).items():
                    for h, v in (by_h or {}).items():
                        row[f"{str(rate).replace('1 kHz, hardened FV', 'hardened')} {h}"] = v
                cells.append((f"{label} ({case})", row))
        else:
            cells.append((label, c.get("verdicts") or {}))
    for _, row in cells:
        for k in row:
            if k not in keys:
                keys.append(k)
    rows = [["claim"] + keys]
    rows += [[label] + [word(row[k]) if k in row else "-" for k in keys] for label, row in cells]
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(cell.ljust(w) for cell, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "the paper's claims (details in summary.json):\n" + "\n".join(lines)


def _version() -> str:
    from armctl import __version__

    return __version__


_json_default = output._json_default  # NumPy scalars/arrays and paths as JSON


def _check_docs_dir(path: str) -> Path:
    """--docs of --report, checked before anything runs: a folder (or one that can be made)."""
    if str(path).strip() == "":
        raise CliError("--docs: an empty path")
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise CliError(f"--docs: {p} exists and is not a folder")
    parent = next((q for q in (p, *p.parents) if q.exists()), Path("."))
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise CliError(f"--docs: {p} cannot be written ({parent} is not a writable folder)")
    return p


def cmd_paper(args) -> int:
    if not (math.isfinite(args.duration) and args.duration > 0):
        raise CliError(f"--duration: must be a positive number of seconds, got {args.duration}")
    if str(args.out).strip() == "":
        raise CliError("--out: an empty path")
    if args.duration / min(PAPER_DTS) > scenario.MAX_PERIODS:
        raise CliError(f"--duration: {args.duration:g} s at {1 / min(PAPER_DTS):g} Hz is more "
                       f"than the {scenario.MAX_PERIODS:.0e} control periods a run may have")
    scenario.check_memory(args.duration, min(PAPER_DTS), key="--duration")
    if args.report:
        _check_docs_dir(args.docs)
    from armctl import longrun

    lh = args.long_horizon
    if lh is None:  # the default: a long horizon beyond the paper's, on the compiled core
        lh = longrun.LONG_HORIZON if (args.duration < longrun.LONG_HORIZON
                                      and args.implementation == "core") else 0.0
    if not (math.isfinite(lh) and (lh == 0 or lh >= longrun.MIN_LONG_HORIZON)):
        raise CliError(f"--long-horizon: must be 0 (none) or at least "
                       f"{longrun.MIN_LONG_HORIZON:g} s, got {lh:g}")
    if lh and lh <= args.duration:
        raise CliError(f"--long-horizon: must be longer than --duration ({args.duration:g} s), "
                       f"got {lh:g}")
    if lh and args.implementation != "core":
        raise CliError("--long-horizon: runs on the compiled core only; use "
                       "--long-horizon 0 with --implementation reference")
    _check_data_options(args)
    if args.data_rate is not None and not (math.isfinite(args.data_rate)
                                           and args.data_rate >= 0):
        raise CliError(f"--data-rate: must be 0 (every sample) or a positive rate in Hz, got "
                       f"{args.data_rate}")
    if args.jobs is not None and args.jobs < 1:
        raise CliError(f"--jobs: must be at least 1, got {args.jobs}")
    run_paper(Path(args.out), duration=args.duration, pdf=args.pdf,
              implementation=args.implementation,
              report_docs=Path(args.docs) if args.report else None, data=args.data,
              csv_every=args.csv_every, data_rate=args.data_rate, jobs=args.jobs,
              long_horizon=lh)
    return 0


def _check_data_options(args) -> None:
    if args.csv_every < 1:
        raise CliError(f"--csv-every: must be at least 1, got {args.csv_every}")
    if args.csv_every > 1 and args.data != "csv":
        raise CliError("--csv-every: only applies with --data csv")


def cmd_report(args) -> int:
    from armctl import report

    path = Path(args.summary)
    try:
        summary = json.loads(path.read_text())
    except FileNotFoundError:
        raise CliError(f"{path}: no such summary file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CliError(f"{path}: cannot read ({exc})") from None
    except json.JSONDecodeError as exc:
        raise CliError(f"{path}: not valid JSON ({exc})") from None
    except RecursionError:
        raise CliError(f"{path}: JSON nested too deeply") from None
    if not isinstance(summary, dict):
        raise CliError(f"{path}: not an armctl paper summary (not a JSON object)")
    for key in ("runs", "files"):
        if not isinstance(summary.get(key), dict):
            raise CliError(f"{path}: not an armctl paper summary (no '{key}' table)")
    docs = _check_docs_dir(args.docs)
    try:
        doc = report.write_report(summary, path.parent, docs)
    except (KeyError, TypeError, AttributeError, IndexError) as exc:
        raise CliError(f"{path}: not a complete armctl paper summary ({type(exc).__name__}: "
                       f"{_one_line(exc)})") from None
    print(f"report:   {doc}")
    return 0


def _add_data_options(p, default_note: str = "") -> None:
    p.add_argument("--data", choices=output.DATA_FORMATS, default="npz",
                   help="data file per run: npz (uncompressed, float64, reads back with "
                   "SimulationResult.load_npz), parquet or csv (a wide table: t, q1, q2, ... "
                   f"one column per signal), or none{default_note} (default: npz)")
    p.add_argument("--csv-every", type=int, default=1, metavar="K",
                   help="with --data csv, write every K-th sample only (default: 1, every "
                   "sample)")


def _add_paper(sub) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the paper's simulation study (sec. 4)",
        description="Run sec. 4 for both controllers at 10 kHz (dt = 1e-4 s, the regime of the "
        "continuous-time proofs) and 1 kHz (dt = 1e-3 s, the real-time loop), plus the "
        "hardened FV and the two baselines at 1 kHz for the comparison figure; write the "
        "figures (Figs. 3-13 per rate and the comparison), one data file per run, "
        "summary.json with the metrics and the paper's claims checked, and manifest.json; "
        "print the claims and their verdicts.")
    p.add_argument("--out", default="armctl-paper", metavar="DIR",
                   help="output folder, created if needed (default: armctl-paper)")
    p.add_argument("--pdf", action="store_true",
                   help="also write every figure as PDF (default: PNG only)")
    p.add_argument("--duration", type=float, default=20.0, metavar="S",
                   help="simulated time per run in s; the claims use t >= 10 s (default: 20)")
    p.add_argument("--implementation", choices=("core", "reference"), default="core",
                   help="core (compiled C++) or reference (NumPy, much slower) "
                   "(default: core)")
    _add_data_options(p)
    p.add_argument("--data-rate", type=float, default=PAPER_DATA_RATE, metavar="HZ",
                   help="sample rate of the stored data: faster runs keep every k-th sample "
                   "(metrics and figures always use every sample); 0 stores every sample, "
                   "about 120 MB (default: 1000)")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help=f"processes drawing the figures (default: {default_jobs()}, "
                   "up to 2 CPUs)")
    p.add_argument("--long-horizon", type=float, default=None, metavar="S",
                   help="also rule every claim over this horizon in s (both controllers at "
                   "both rates, the hardened FV and the baselines, with the paper's and a "
                   "persistent disturbance; compiled core, summaries per window only); 0 for "
                   "none (default: 120 when --duration is shorter and --implementation "
                   "is core, else none)")
    p.add_argument("--report", action="store_true",
                   help="also regenerate REPRODUCTION.md and figures/ in --docs "
                   "(default: off)")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where --report writes REPRODUCTION.md and figures/ (default: docs)")
    p.set_defaults(func=cmd_paper)


def _add_report(sub) -> None:
    p = sub.add_parser(
        "report", help="regenerate REPRODUCTION.md from a summary.json of 'armctl paper'",
        description="Regenerate REPRODUCTION.md and its figures from the summary.json (and "
        "the figures/ beside it) of an earlier 'armctl paper' run, without simulating.")
    p.add_argument("summary", metavar="SUMMARY.json",
                   help="summary.json written by 'armctl paper' (its figures/ beside it)")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where to write REPRODUCTION.md and figures/ (default: docs)")
    p.set_defaults(func=cmd_report)


def _add_extra_commands(sub) -> None:
    for name in EXTRA_COMMANDS:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # the module itself is absent: no such command here
                continue
            raise  # the module exists but something it imports does not: a real error
        module.add_subparser(sub)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="armctl", description="Adaptive neural control of an uncertain "
                     "2-link manipulator (Zhao, Song & Ai 2025): reproduce the paper, run "
                     "closed loops.")
    from armctl import __version__

    parser.add_argument("--version", action="version", version=f"armctl {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    _add_paper(sub)
    add_simulate(sub)
    _add_report(sub)
    _add_extra_commands(sub)
    return parser


#: Environment variable that makes :func:`main` show the traceback of an unexpected error
#: (``ARMCTL_DEBUG=1 armctl ...``) instead of its one-line summary.
DEBUG_ENV = "ARMCTL_DEBUG"


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``armctl`` console script; returns the exit status.

    Run as the console script (``argv=None``), an interrupted command ignores any further
    Ctrl-C while the process exits, so a repeated Ctrl-C cannot turn the clean exit (status
    130, one line) into a traceback.

    Every failure ends in one line on stderr and a non-zero status, never a traceback: 2 for
    bad input (options, files), 1 for an unwritable output, a failed run, out of memory or an
    unexpected error, 130 for Ctrl-C. Set ``ARMCTL_DEBUG=1`` to see the traceback of an
    unexpected error instead."""
    status = _main(argv)
    if status == 130 and argv is None:
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the process is ending
    return status


def _main(argv: list[str] | None) -> int:
    command = "armctl"
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version, or a usage error (already printed)
            return int(exc.code or 0) if not isinstance(exc.code, str) else 2
        if not getattr(args, "func", None):
            parser.print_help(sys.stderr)
            return 2
        command = f"armctl {args.command}"
        args.argv = list(sys.argv[1:] if argv is None else argv)
        status = args.func(args)
    except KeyboardInterrupt:
        print(f"{command}: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print(f"{command}: error: out of memory (try a shorter --duration or a lower rate)",
              file=sys.stderr)
        return 1
    except RecursionError:
        print(f"{command}: error: input nested too deeply", file=sys.stderr)
        return 2
    except (CliError, scenario.ScenarioError, ValueError, TypeError) as exc:
        print(f"{command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"{command}: error: {where}{exc.strerror or _one_line(exc)}", file=sys.stderr)
        return 1
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback (unless asked)
        if os.environ.get(DEBUG_ENV):
            raise
        print(f"{command}: error: unexpected {type(exc).__name__}: {_one_line(exc)} "
              f"(set {DEBUG_ENV}=1 for the traceback)", file=sys.stderr)
        return 1
    return int(status or 0)


if __name__ == "__main__":  # run the imported module, whose classes the commands raise
    from armctl.cli import main as _main_of_module

    sys.exit(_main_of_module())
