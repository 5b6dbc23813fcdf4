"""The paper pipeline behind ``armctl paper``: sec. 4 of the paper in one call.

:func:`run_paper` times one control step of each compiled controller (Remark 2), runs both
controllers at 10 kHz (the regime of the continuous-time proofs) and 1 kHz (the real-time loop)
plus the hardened FV and the two baselines at 1 kHz, writes one data file per run
(:mod:`armctl.output`), draws Figs. 3-14 in forked processes while the next runs simulate
(:class:`FigureDrawer`; the comparison figure by the figure process predicted to end first,
by :data:`FIGURE_CPU_S`), optionally rules every claim again over a long horizon
(:mod:`armctl.longrun`), and writes ``summary.json`` with the claims and their verdicts
(:mod:`armctl.report`) and ``manifest.json``. The command line (``armctl.cli``) only parses
and checks the options.
"""

from __future__ import annotations

import importlib
import json
import os
import sys
import threading
import time
from pathlib import Path

import numpy as np

from armctl import metrics, output
from armctl.output import CliError
from armctl.simulation import default_gains, simulate

#: The paper's two control periods: 10 kHz (proof regime) and 1 kHz (real-time loop).
PAPER_DTS = (1e-4, 1e-3)
PAPER_CONTROLLERS = ("backstepping", "fv")

_json_default = output._json_default  # NumPy scalars/arrays and paths as JSON


def _version() -> str:
    from armctl import __version__

    return __version__


# --------------------------------------------------------------------------------------------
# figures

# figures are drawn in worker processes (fork) that read the runs from this module global
_FIG_RESULTS: list = []
# the thread importing matplotlib in the background, see _preload_plots
_plots_loader: threading.Thread | None = None


def _import_quietly(names) -> None:
    for name in names:
        try:
            importlib.import_module(name)
        except BaseException:  # noqa: BLE001 - the main thread's own import reports it
            return


def _preload_plots() -> None:
    """Starts importing matplotlib (:data:`armctl.plots.MATPLOTLIB_MODULES`) on a thread, so
    the import (a quarter of a second, the largest part of the start-up) overlaps the first
    run's loop, which releases the GIL. :func:`_plots` joins it before anything draws or
    forks."""
    global _plots_loader
    from armctl import plots

    if _plots_loader is None and not all(m in sys.modules for m in plots.MATPLOTLIB_MODULES):
        _plots_loader = threading.Thread(target=_import_quietly,
                                         args=(plots.MATPLOTLIB_MODULES,),
                                         name="armctl-import-matplotlib", daemon=True)
        _plots_loader.start()


def _plots():
    """:mod:`armctl.plots`, once the background import of matplotlib (if any) has ended: no
    thread of this module runs after this returns, so a fork is safe."""
    global _plots_loader
    if _plots_loader is not None:
        _plots_loader.join()
        _plots_loader = None
    from armctl import plots

    return plots


def _draw_task(task) -> tuple[list[str], float]:
    kind, index, stem, fig_dir, formats = task
    plots = _plots()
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


def _draw_tasks(tasks: list, later=None) -> list[tuple[list[str], float]]:
    """Draws ``tasks`` in turn, each figure on a recycled one of its layout
    (:func:`armctl.plots.reusing_figures`: the same pixels, a fifth less CPU time); then,
    given a connection ``later``, the tasks it sends as ``(tasks, runs)`` (``runs`` replacing
    :data:`_FIG_RESULTS`), or nothing when it sends None."""
    with _plots().reusing_figures():
        drawn = [_draw_task(t) for t in tasks]
        try:
            more = later.recv() if later is not None else None
        except EOFError:  # the parent closed the pipe without a word: nothing more
            more = None
        if more is not None:
            _FIG_RESULTS[:] = more[1]
            drawn += [_draw_task(t) for t in more[0]]
        return drawn


def _draw_child(tasks: list, conn, later) -> None:
    """Body of a forked figure process: draws ``tasks`` (and what ``later`` sends, see
    :func:`_draw_tasks`), sends back the results (or the error's text)."""
    try:
        conn.send(("ok", _draw_tasks(tasks, later)))
    except BaseException as exc:  # noqa: BLE001 - reported by the parent, in one line
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


class FigureDrawer:
    """Draws batches of figure tasks in up to ``jobs`` forked processes while the caller goes
    on (simulating the next run); in this process when ``jobs`` is 1 or the platform has no
    fork. A forked process sees :data:`_FIG_RESULTS` as it was when the batch was submitted.

    :meth:`submit_last` hands one more batch to the running figure process predicted to
    finish first (its start plus the :data:`FIGURE_CPU_S` of its figures), with the runs it
    needs sent through a pipe: the comparison figure, whose last runs end after every figure
    process has forked, is drawn by a process whose figures and fonts are warm instead of by
    a new process or by this one.
    """

    def __init__(self, jobs: int):
        import multiprocessing as mp

        self.ctx = mp.get_context("fork") if jobs > 1 and \
            "fork" in mp.get_all_start_methods() else None
        self.jobs = jobs
        self.active: list = []  # (process, connection, batch number)
        self.later: dict[int, object] = {}  # batch number -> connection for submit_last
        self.predicted: dict[int, float] = {}  # batch number -> predicted end (s)
        self.tasks: dict[int, list] = {}
        self.results: dict[int, list] = {}
        self.chosen: int | None = None  # the batch submit_last went to
        self.n = 0

    def submit(self, tasks: list) -> None:
        _plots()  # imported before the fork, and no import thread left running
        number, self.n = self.n, self.n + 1
        self.tasks[number] = list(tasks)
        if self.ctx is None:
            self.results[number] = _draw_tasks(tasks)
            return
        while len(self.active) >= self.jobs:
            self._collect(self.active.pop(0))
        recv, send = self.ctx.Pipe(duplex=False)
        later_recv, later_send = self.ctx.Pipe(duplex=False)
        proc = self.ctx.Process(target=_draw_child, args=(tasks, send, later_recv),
                                daemon=True)
        proc.start()
        send.close()
        later_recv.close()
        self.active.append((proc, recv, number))
        self.later[number] = later_send
        self.predicted[number] = time.perf_counter() + sum(figure_cost(t) for t in tasks)

    def submit_last(self, tasks: list, runs: list) -> None:
        """Draws ``tasks`` (whose indices point into ``runs``) in the running figure process
        predicted to end first, or in this process if none runs; every other running figure
        process is told that nothing more comes."""
        self.chosen = min(self.later, key=lambda k: self.predicted[k], default=None)
        for k in list(self.later):
            self._release(k, (tasks, runs) if k == self.chosen else None)
        if self.chosen is not None:
            self.tasks[self.chosen] += tasks
            return
        number, self.n = self.n, self.n + 1
        self.tasks[number] = list(tasks)
        saved, _FIG_RESULTS[:] = list(_FIG_RESULTS), runs
        try:
            self.results[number] = _draw_tasks(tasks)
        finally:
            _FIG_RESULTS[:] = saved

    def _release(self, number: int, message) -> None:
        conn = self.later.pop(number, None)
        if conn is None:
            return
        try:
            conn.send(message)
        except OSError:  # that process has failed: its _collect reports why
            pass
        conn.close()

    def _collect(self, entry) -> None:
        proc, recv, number = entry
        self._release(number, None)  # nothing more for it: it may finish
        try:
            status, payload = recv.recv()
        except EOFError:
            status, payload = "error", f"figure process exited with code {proc.exitcode}"
        proc.join()
        if status != "ok":
            raise CliError(f"drawing figures failed: {payload}")
        self.results[number] = payload

    def finish(self) -> list:
        """Waits for every batch; returns every task with its (paths, seconds), in the order
        of submission."""
        try:
            while self.active:
                self._collect(self.active.pop(0))
        finally:
            for proc, _, _ in self.active:
                proc.kill()
        return [pair for k in sorted(self.results)
                for pair in zip(self.tasks[k], self.results[k])]


#: CPU seconds of drawing and writing one figure (by stem without its rate) on a process that
#: has drawn a figure of its layout before: the weights by which :func:`split_by_cost` shares
#: the figures out. Measured on the 20 s runs (both rates within 0.02 s of each other):
#: states figures with four panels are the dearest, one-panel figures the cheapest.
FIGURE_CPU_S = {
    "fig03_bs_states": 0.09, "fig04_bs_z1": 0.075, "fig05_bs_z2": 0.05, "fig06_bs_mu": 0.06,
    "fig07_bs_adaptive": 0.05, "fig08_bs_tau": 0.045, "fig09_fv_states": 0.1,
    "fig10_fv_e": 0.075, "fig11_fv_edot": 0.06, "fig12_fv_mu_bound": 0.06,
    "fig12b_fv_adaptive": 0.045, "fig13_fv_tau": 0.07, "fig14_error_comparison": 0.25,
}
#: Weight of a figure :data:`FIGURE_CPU_S` does not list (the baselines' two figures).
DEFAULT_FIGURE_CPU_S = 0.06
def figure_cost(task) -> float:
    """The weight (:data:`FIGURE_CPU_S`) of one figure task of :func:`_figure_tasks`."""
    stem = task[2].rsplit("_", 1)[0] if task[0] == "rated" else task[2]
    return FIGURE_CPU_S.get(stem, DEFAULT_FIGURE_CPU_S)


def _figure_tasks(results: list, fig_dir: Path, formats, rated: bool) -> list:
    """One task per figure of each run; stems carry the rate when ``rated``."""
    plots = _plots()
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
    """The sec. 4 scenario (defaults of armctl.simulate) as recorded in summary.json;
    ``substeps``: the RK4 steps per period each rate of ``dts`` takes by the default rule
    (h = dt/substeps <= ``max_step_s``, docs/INTEGRATOR.md)."""
    from armctl import _limits

    return {"duration": duration, "implementation": implementation, "dts": list(PAPER_DTS),
            "substeps": [_limits.substeps_for_rate(dt) for dt in PAPER_DTS],
            "max_step_s": _limits.MAX_STEP,
            "controllers": list(PAPER_CONTROLLERS), "n_nodes": 7, "known_fraction": 0.6,
            "q0": [0.3, 0.7], "qd0": [0.0, 0.0], "omega0": [1.0, 1.0],
            "gains": {c: default_gains(c) for c in PAPER_CONTROLLERS}}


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


def _long_study(long_horizon: float, duration: float, started: dict, known: dict,
                fig_dir: Path, formats, out: Path, stop) -> tuple[dict, list[str]]:
    """Every claim over ``long_horizon`` (armctl.longrun, two worker threads: its loops release
    the GIL), for both disturbance cases; returns summary["long"] and its figure files.

    ``started``: the paper-case runs of the 20 s study as :class:`armctl.longrun.LongRun`
    paused at ``duration``, continued here; every other run's first ``duration`` seconds are
    summarised on the way for the paper-horizon column of the table (the hardened FV and the
    baselines of the paper's case come from ``known``, the comparison runs). Setting ``stop``
    ends it after the current segments (on an error or Ctrl-C)."""
    from armctl import longrun

    output.progress(f"long horizon: every run over {long_horizon:g} s (the {duration:g} s "
                    "runs continued) ...")
    study = longrun.run_study(long_horizon, 2, progress=output.progress, stop=stop,
                              started={("paper", n): lr for n, lr in started.items()},
                              short=duration)
    short: dict[str, dict] = {}
    for case in study:
        short[case] = {}
        for name, controller, _, hardened in longrun.RUNS:
            s = study[case].get(name, {}).pop("short", None)
            if case == "paper" and not hardened and controller in PAPER_CONTROLLERS:
                continue  # the paper's own runs, in summary["runs"]
            if case == "paper" and name in known:
                s = known[name]
            if s is not None:
                short[case][name] = s
    long = {"horizon": float(long_horizon), "window": longrun.WINDOW,
            "envelope_bin": longrun.ENVELOPE_BIN,
            "cases": {case: {"description": longrun.CASES[case][0],
                             "disturbance": longrun.CASES[case][1],
                             "runs": study[case], "short": short.get(case, {})}
                      for case in study}}
    figs = [output.rel(p, out) for p in longrun.save_figure(study, long_horizon, fig_dir,
                                                            formats=formats)]
    return long, figs


def _short_run(kw: dict, dt: float, duration: float, implementation: str,
               long_horizon: float, stop):
    """One run of the paper-horizon study: ``(result, long_run)``.

    On the compiled core it is always the first ``duration`` s of a
    :class:`armctl.longrun.LongRun` over ``long_horizon`` (or over ``duration`` alone when
    there is no long horizon): bit for bit the result of ``armctl.simulate`` over ``duration``
    (``tests/studies/test_paper_pipeline.py``); ``long_run`` is that run, to be continued by
    the long study, or None. The NumPy reference has no resumable loop and runs
    ``armctl.simulate`` (there is no long horizon on it)."""
    if implementation != "core":
        return simulate(implementation=implementation, dt=dt, duration=duration, **kw), None
    from armctl import longrun

    lr = longrun.LongRun(kw["controller"], dt, max(long_horizon, duration),
                         hardened=kw.get("hardened", False), stop=stop)
    return lr.prefix(duration), (lr if long_horizon else None)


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

    out = output.writable_dir(out)
    output.clear_previous(out)
    data_dir = output.writable_dir(out / "data") if data != "none" else None
    fig_dir = output.writable_dir(out / "figures")
    formats = ("png", "pdf") if pdf else ("png",)
    jobs = default_jobs() if jobs is None else jobs
    runs, files, results, times = {}, {}, [], {}
    t_start = time.perf_counter()
    # timed first, alone: the figure processes below would disturb it
    output.progress("timing one control step of each controller ...")
    timing = measure_step_times(PAPER_CONTROLLERS, n_steps=PAPER_TIMING_STEPS)
    _preload_plots()  # after the timing, which runs alone
    plan = [({"controller": c}, dt) for c in PAPER_CONTROLLERS for dt in PAPER_DTS]
    n_paper = len(plan)
    plan += [(dict(kw), COMPARISON_DT) for kw in COMPARISON_RUNS]
    comparison_runs = {}
    started: dict = {}  # name -> longrun.LongRun paused at `duration` (with a long horizon)
    drawer = FigureDrawer(jobs)
    tasks: list = []
    batch: list = []  # figure tasks not submitted yet
    long = None
    try:
        for i, (kw, dt) in enumerate(plan, 1):
            name = output.run_name(kw["controller"], dt, kw.get("hardened", False))
            output.progress(f"[{i}/{len(plan)}] {name}: {duration:g} s simulated ...")
            # wall seconds (perf_counter) and CPU seconds of this thread (thread_time: the
            # loop runs on it, the matplotlib import thread does not count) per phase
            clocks = [(time.perf_counter(), time.thread_time())]
            result, lr = _short_run(kw, dt, duration, implementation, long_horizon, stop)
            if lr is not None:
                started[name] = lr
            clocks.append((time.perf_counter(), time.thread_time()))
            m = metrics.summarize(result, t_from=min(metrics.T_FROM, duration / 2))
            (runs if i <= n_paper else comparison_runs)[name] = m
            clocks.append((time.perf_counter(), time.thread_time()))
            files[name] = {"figures": []}
            if data_dir is not None:
                files[name].update(output.write_run_data(
                    result, out, data_dir, name, data, csv_every,
                    output.store_every(dt, data_rate)))
            clocks.append((time.perf_counter(), time.thread_time()))
            times[name] = {"plot_s": 0.0}
            for phase, (a, b) in zip(("simulate", "metrics", "write"), zip(clocks, clocks[1:])):
                times[name][f"{phase}_s"] = b[0] - a[0]
                times[name][f"{phase}_cpu_s"] = b[1] - a[1]
            results.append(result)
            _FIG_RESULTS[:] = results
            if i <= n_paper:  # the paper's figures of this run
                batch += [(k, i - 1, *rest) for k, _, *rest in
                          _figure_tasks([result], fig_dir, formats, rated=True)]
            # one figure process per controller (its figures at every rate share layouts,
            # which a process reuses), drawing while the next runs simulate; after the last
            # run, the comparison figure goes to the one predicted to end first, with what
            # it draws of every run (plots.comparison_stand_in) sent through a pipe
            if i < n_paper and plan[i][0] != kw or i == n_paper:
                drawer.submit(batch)
                batch = []
            if i == len(plan):
                drawer.submit_last([("comparison", tuple(range(len(results))),
                                     "fig14_error_comparison", str(fig_dir), formats)],
                                   [_plots().comparison_stand_in(r) for r in results])
            del result
        # every figure process is forked (they hold their copies of the runs): the worker
        # threads of the long study may start, and the 20 s arrays are no longer needed here
        results.clear()
        _FIG_RESULTS.clear()
        tasks = [t for k in sorted(drawer.tasks) for t in drawer.tasks[k]]
        output.progress(f"drawing {len(tasks)} figures ({jobs} "
                        f"process{'es' if jobs > 1 else ''}) ...")
        if long_horizon:
            t_long, cpu_long = time.perf_counter(), time.process_time()
            long, long_figs = _long_study(long_horizon, duration, started, comparison_runs,
                                          fig_dir, formats, out, stop)
            started.clear()
            long_s = time.perf_counter() - t_long
            long_cpu = time.process_time() - cpu_long  # its two threads and this one
        t_plot = time.perf_counter()
        drawn = drawer.finish()
    finally:
        _FIG_RESULTS.clear()
    plot_wait = time.perf_counter() - t_plot
    names = list(times)
    files["comparison"] = {"figures": []}
    for task, (paths, secs) in drawn:
        key = "comparison" if task[0] == "comparison" else names[task[1]]
        files[key]["figures"] += [output.rel(Path(p), out) for p in paths]
        if key != "comparison":
            times[key]["plot_s"] += secs
        else:
            times.setdefault("comparison", {"plot_s": 0.0})["plot_s"] += secs
    if long is not None:
        files["long_horizon"] = {"figures": long_figs}
        times["long_horizon"] = {"total_s": long_s, "cpu_s": long_cpu}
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
                            "comparison_drawn_by": drawer.chosen,
                            "data": data, "data_rate_hz": data_rate or None},
    }
    if long is not None:
        summary["long"] = long
    summary["claims"] = report.evaluate_claims(summary)
    summary["output_timing_s"]["total_s"] = time.perf_counter() - t_start
    # CPU seconds of this process since it started (imports included; not the figure
    # processes, whose seconds are the runs' plot_s)
    summary["output_timing_s"]["main_cpu_s"] = time.process_time()
    summary_path = out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2, default=_json_default) + "\n")
    written = ["summary.json"] + [f for v in files.values() for f in v.get("figures", [])]
    written += [v["data"] for v in files.values() if v.get("data")]
    output.write_manifest(out, "armctl paper", written)
    output.progress(f"done in {summary['output_timing_s']['total_s']:.1f} s")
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
