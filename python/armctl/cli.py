"""The ``armctl`` command line: reproduce the paper's simulation study with one command.

    armctl paper [--out DIR] [--pdf] [--duration S] [--report [--docs DIR]]
    armctl simulate [--scenario FILE.toml] [--controller fv] [--rate 10000] ... [--out DIR]
    armctl report SUMMARY.json [--docs DIR]

``paper`` runs sec. 4 (both controllers at 10 kHz, the regime of the continuous-time proofs,
and at 1 kHz, the real-time loop) and writes figures, data (NPZ + CSV) and ``summary.json``;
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

from armctl import metrics, plots, scenario
from armctl.simulation import CONTROLLERS, DEFAULT_GAINS, SimulationResult, simulate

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


def csv_columns(result: SimulationResult) -> tuple[list[str], np.ndarray]:
    """The CSV layout of a run: t, q1, q2, qd1, qd2, ... then the internals (scalars unsuffixed)."""
    names, cols = [], []
    for key, value in result.signals().items():
        a = np.asarray(value, dtype=float)
        if a.ndim == 1:
            names.append(key)
            cols.append(a)
        else:
            for j in range(a.shape[1]):
                names.append(f"{key}{j + 1}")
                cols.append(a[:, j])
    return names, np.column_stack(cols) if cols else np.empty((0, 0))


def write_csv(result: SimulationResult, path: Path) -> Path:
    names, data = csv_columns(result)
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.10g")
    return path


def _run_name(controller: str, dt: float) -> str:
    return f"{controller}_{plots.rate_tag(dt)}"


def _progress(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _rel(path: Path, root: Path) -> str:
    return Path(os.path.relpath(path, root)).as_posix()


def _write_run(result: SimulationResult, out: Path, data_dir: Path, fig_dir: Path | None,
               formats, suffix: str) -> dict:
    """Writes a run's NPZ, CSV and figures; returns their paths relative to ``out``."""
    name = _run_name(result.controller, result.config["dt"])
    files = {"npz": _rel(result.save_npz(data_dir / f"{name}.npz"), out),
             "csv": _rel(write_csv(result, data_dir / f"{name}.csv"), out), "figures": []}
    if fig_dir is not None:
        for stem, fig in plots.figures_for(result):
            for p in plots.save(fig, fig_dir, f"{stem}{suffix}", formats):
                files["figures"].append(_rel(p, out))
    return files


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


def _start_long_study(long_horizon: float, stop):
    """Starts the long-horizon study (armctl.longrun) on two worker threads beside the
    paper's runs (its loops release the GIL); returns (executor, future) or (None, None).
    Setting ``stop`` ends it after the current segments (on an error or Ctrl-C)."""
    if not long_horizon:
        return None, None
    from concurrent.futures import ThreadPoolExecutor

    from armctl import longrun

    pool = ThreadPoolExecutor(max_workers=1)
    return pool, pool.submit(longrun.run_study, long_horizon, 2, progress=_progress,
                             stop=stop)


def _short_runs(duration: float, implementation: str) -> dict:
    """The paper-horizon runs the long-horizon table compares with, beyond summary["runs"]:
    hardened FV and baselines in the paper's case, every run in the persistent case. Each
    is summarised and dropped at once (only one run's arrays are alive at a time)."""
    from armctl import longrun

    out: dict[str, dict] = {}
    t_from = min(metrics.T_FROM, duration / 2)
    for case, (_, dist) in longrun.CASES.items():
        out[case] = {}
        for name, controller, dt, hardened in longrun.RUNS:
            if case == "paper" and not hardened and controller in PAPER_CONTROLLERS:
                continue  # the paper's own runs, in summary["runs"]
            r = simulate(controller, implementation=implementation, dt=dt, duration=duration,
                         hardened=hardened, disturbance=dist or None)
            out[case][name] = metrics.summarize(r, t_from=t_from)
            del r
    return out


def run_paper(out: Path, duration: float = 20.0, pdf: bool = False,
              implementation: str = "core", report_docs: Path | None = None,
              long_horizon: float = 0.0) -> dict:
    """Runs the paper's scenario; writes everything under ``out``; returns the summary.

    ``long_horizon`` (s, 0 for none): also every claim over that horizon, for both
    disturbance cases of :mod:`armctl.longrun`, summarised per window.
    """
    import threading

    stop = threading.Event()
    try:
        return _run_paper(out, duration, pdf, implementation, report_docs, long_horizon, stop)
    finally:
        stop.set()  # on an error or Ctrl-C, the long-horizon threads end within a segment


def _run_paper(out, duration, pdf, implementation, report_docs, long_horizon, stop) -> dict:
    from armctl import report

    out = _writable_dir(out)
    data_dir, fig_dir = _writable_dir(out / "data"), _writable_dir(out / "figures")
    formats = ("png", "pdf") if pdf else ("png",)
    runs, files, results = {}, {}, []
    long_pool, long_future = _start_long_study(long_horizon, stop)
    total = len(PAPER_CONTROLLERS) * len(PAPER_DTS)
    t_start = time.perf_counter()
    i = 0
    for controller in PAPER_CONTROLLERS:
        for dt in PAPER_DTS:
            i += 1
            name = _run_name(controller, dt)
            _progress(f"[{i}/{total}] {controller} at {plots.rate_label(dt)}, "
                      f"{duration:g} s simulated ...")
            t0 = time.perf_counter()
            result = simulate(controller, implementation=implementation, dt=dt,
                              duration=duration)
            sim_s = time.perf_counter() - t0
            runs[name] = metrics.summarize(result, t_from=min(metrics.T_FROM, duration / 2))
            files[name] = _write_run(result, out, data_dir, fig_dir, formats,
                                     f"_{plots.rate_tag(dt)}")
            results.append(result)
            _progress(f"      {result.status}; simulated in {sim_s:.2f} s, written in "
                      f"{time.perf_counter() - t0 - sim_s:.2f} s")
    fig = plots.error_comparison(results)
    files["comparison"] = {"figures": [_rel(p, out) for p in plots.save(
        fig, fig_dir, "fig14_error_comparison", formats)]}
    del results, result  # the 20 s arrays are written; keep only one run alive from here
    long = None
    if long_future is not None:
        from armctl import longrun

        _progress(f"paper-horizon runs for the long-horizon table ({duration:g} s) ...")
        short = _short_runs(duration, implementation)
        study = long_future.result()
        long_pool.shutdown()
        long = {"horizon": float(long_horizon), "window": longrun.WINDOW,
                "envelope_bin": longrun.ENVELOPE_BIN,
                "cases": {case: {"description": longrun.CASES[case][0],
                                 "disturbance": longrun.CASES[case][1],
                                 "runs": study[case], "short": short.get(case, {})}
                          for case in study}}
        files["long_horizon"] = {"figures": [_rel(p, out) for p in longrun.save_figure(
            study, long_horizon, fig_dir, formats=formats)]}
    _progress("timing one control step of each controller ...")
    timing = measure_step_times(PAPER_CONTROLLERS)
    summary = {
        "generated_by": "armctl paper",
        "armctl_version": _version(),
        "created_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
        "scenario": paper_scenario(duration, implementation),
        "runs": runs,
        "timing": timing,
        "files": files,
    }
    if long is not None:
        summary["long"] = long
    summary["claims"] = report.evaluate_claims(summary)
    summary_path = out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2, default=_json_default) + "\n")
    _progress(f"done in {time.perf_counter() - t_start:.1f} s")
    print(f"figures:  {fig_dir}/ ({sum(len(f['figures']) for f in files.values())} files)")
    print(f"data:     {data_dir}/ (NPZ and CSV, one of each per run)")
    print(f"summary:  {summary_path}")
    if report_docs is not None:
        doc = report.write_report(summary, out, report_docs)
        print(f"report:   {doc} (figures in {Path(report_docs) / 'figures'}/)")
    return summary


def _version() -> str:
    from armctl import __version__

    return __version__


def _json_default(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON-serialisable: {type(x).__name__}")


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
    run_paper(Path(args.out), duration=args.duration, pdf=args.pdf,
              implementation=args.implementation,
              report_docs=Path(args.docs) if args.report else None, long_horizon=lh)
    return 0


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


# --------------------------------------------------------------------------------------------
# armctl simulate


def _parse_gain(text: str) -> tuple[str, object]:
    if "=" not in text:
        raise CliError(f"--gain: expected NAME=VALUE, got {text!r}")
    name, value = (s.strip() for s in text.split("=", 1))
    if value.lower() in ("true", "false"):
        return name, value.lower() == "true"
    try:
        return name, float(value)
    except ValueError:
        return name, value


def scenario_from_args(args) -> dict:
    """The validated scenario: the TOML file (if any), then the options on top of it."""
    raw = scenario.load(args.scenario) if args.scenario else {}
    raw = dict(raw)
    for key in ("controller", "implementation", "duration", "known_fraction", "omega0", "q0",
                "qd0", "nodes", "width", "substeps", "hardened"):
        value = getattr(args, key)
        if value is not None:
            raw[key] = value
    if args.dt is not None:
        raw.pop("rate", None)
        raw["dt"] = args.dt
    if args.rate is not None:
        raw.pop("dt", None)
        raw["rate"] = args.rate
    gains = raw.get("gains", {})
    gains = dict(gains) if isinstance(gains, dict) else gains  # a non-table fails validate()
    for text in args.gain or ():
        if not isinstance(gains, dict):
            break
        name, value = _parse_gain(text)
        gains[name] = value
    if args.adaptive_law is not None and isinstance(gains, dict):
        gains["adaptive_law"] = args.adaptive_law
    if gains:
        raw["gains"] = gains
    try:
        return scenario.validate(raw)
    except scenario.ScenarioError as exc:
        where = f"{args.scenario}: " if args.scenario else ""
        raise scenario.ScenarioError(f"{where}{exc}") from None


def cmd_simulate(args) -> int:
    if str(args.out).strip() == "":
        raise CliError("--out: an empty path")
    sc = scenario_from_args(args)
    if sc["implementation"] == "core" and sc["controller"] in ("backstepping", "fv"):
        import armctl_core

        if sc["nodes"] not in armctl_core.NODE_COUNTS:
            raise scenario.ScenarioError(
                f"nodes: the compiled core is built for N in {armctl_core.NODE_COUNTS}, got "
                f"{sc['nodes']} (implementation = \"reference\" takes any N)")
    where = f"{args.scenario}: " if args.scenario and args.duration is None else ""
    try:
        scenario.check_memory(sc["duration"], sc["dt"])
    except scenario.ScenarioError as exc:
        raise scenario.ScenarioError(f"{where}{exc}") from None
    out = _writable_dir(args.out)
    data_dir = _writable_dir(out / "data")
    fig_dir = None if args.no_figures else _writable_dir(out / "figures")
    _progress(f"{sc['controller']} at {plots.rate_label(sc['dt'])} "
              f"({sc['implementation']}), {sc['duration']:g} s simulated ...")
    t0 = time.perf_counter()
    result = simulate(**scenario.to_simulate_kwargs(sc))
    _progress(f"      {result.status}; simulated in {time.perf_counter() - t0:.2f} s")
    formats = ("png", "pdf") if args.pdf else ("png",)
    files = _write_run(result, out, data_dir, fig_dir, formats, "")
    # steady window t >= 10 s as in the paper run; for runs of 20 s or less, the second half
    t_from = min(metrics.T_FROM, sc["duration"] / 2)
    summary = {"generated_by": "armctl simulate", "armctl_version": _version(),
               "scenario": sc, "metrics": metrics.summarize(result, t_from=t_from),
               "files": files}
    summary_path = out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2, default=_json_default) + "\n")
    m = summary["metrics"]
    print(f"status:   {result.status}; max|e| over t >= {m['t_from']:g} s = "
          f"{m['max_abs_e'][0]:.3g}, {m['max_abs_e'][1]:.3g} rad")
    if fig_dir is not None:
        print(f"figures:  {fig_dir}/ ({len(files['figures'])} files)")
    print(f"data:     {out / files['npz']}, {out / files['csv']}")
    print(f"summary:  {summary_path}")
    return 0 if result.ok else 1


def _gain_help() -> str:
    parts = []
    for c, gains in DEFAULT_GAINS.items():
        if gains:
            parts.append(f"{c}: " + ", ".join(f"{k}={v}" for k, v in gains.items()))
    return "; ".join(parts)


def _add_simulate(sub) -> None:
    d = scenario.DEFAULTS
    p = sub.add_parser(
        "simulate", help="run one closed loop and write its figures, data and metrics",
        description="Run one closed loop of the sec. 4 scenario (or a variation of it). "
        "Options override the values of --scenario FILE.toml, whose keys are the option names "
        "with '_' for '-' (and a [gains] table).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--scenario", metavar="FILE.toml", help="TOML scenario file (same keys as "
                   "the options; options given here override it)")
    p.add_argument("--controller", choices=CONTROLLERS,
                   help=f"{scenario.DESCRIPTIONS['controller']} [default: {d['controller']}]")
    p.add_argument("--implementation", choices=("core", "reference"),
                   help=f"{scenario.DESCRIPTIONS['implementation']} "
                   f"[default: {d['implementation']}]")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--rate", type=float, metavar="HZ",
                   help=f"{scenario.DESCRIPTIONS['rate']} [default: {d['rate']:g}]")
    g.add_argument("--dt", type=float, metavar="S",
                   help=f"{scenario.DESCRIPTIONS['dt']} [default: 1/rate = {1 / d['rate']:g}]")
    p.add_argument("--duration", type=float, metavar="S",
                   help=f"{scenario.DESCRIPTIONS['duration']} [default: {d['duration']:g}]")
    p.add_argument("--known-fraction", type=float, metavar="F",
                   help=f"{scenario.DESCRIPTIONS['known_fraction']} "
                   f"[default: {d['known_fraction']}]")
    for key in ("omega0", "q0", "qd0"):
        p.add_argument(f"--{key}", type=float, nargs=2, metavar=("X1", "X2"),
                       help=f"{scenario.DESCRIPTIONS[key]} [default: {d[key][0]:g} "
                       f"{d[key][1]:g}]")
    p.add_argument("--nodes", type=int, metavar="N",
                   help=f"{scenario.DESCRIPTIONS['nodes']} [default: {d['nodes']}]")
    p.add_argument("--width", type=float, metavar="B",
                   help=f"{scenario.DESCRIPTIONS['width']} [default: {d['width']:g}]")
    p.add_argument("--substeps", type=int, metavar="K",
                   help=f"{scenario.DESCRIPTIONS['substeps']} [default: {d['substeps']}]")
    p.add_argument("--gain", action="append", metavar="NAME=VALUE",
                   help="override one controller gain (repeatable); defaults (sec. 4.1, 4.2): "
                   + _gain_help())
    p.add_argument("--adaptive-law", choices=("consistent", "printed"),
                   help="FV adaptive laws: consistent with the proof (NOTES sec. 1) or as "
                   "printed in (19) [default: consistent]")
    p.add_argument("--hardened", action="store_true", default=None,
                   help=f"{scenario.DESCRIPTIONS['hardened']} [default: off, the paper's FV]")
    p.add_argument("--out", default="armctl-simulate", metavar="DIR",
                   help="output folder (created): figures/, data/ (NPZ, CSV), summary.json")
    p.add_argument("--pdf", action="store_true", help="also write every figure as PDF")
    p.add_argument("--no-figures", action="store_true", help="write data and metrics only")
    p.set_defaults(func=cmd_simulate)


def _add_paper(sub) -> None:
    p = sub.add_parser(
        "paper", help="reproduce the paper's simulation study (sec. 4)",
        description="Run sec. 4 for both controllers at 10 kHz (dt = 1e-4 s, the regime of the "
        "continuous-time proofs) and 1 kHz (dt = 1e-3 s, the real-time loop); write the "
        "figures (Figs. 3-13 per rate, plus a log-scale error comparison), the data (NPZ and "
        "CSV per run) and summary.json with the metrics and the paper's claims checked.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--out", default="armctl-paper", metavar="DIR", help="output folder")
    p.add_argument("--pdf", action="store_true", help="also write every figure as PDF")
    p.add_argument("--duration", type=float, default=20.0, metavar="S",
                   help="simulated time per run in s (the claims use t >= 10 s)")
    p.add_argument("--implementation", choices=("core", "reference"), default="core",
                   help="core (compiled C++) or reference (NumPy, much slower)")
    p.add_argument("--long-horizon", type=float, default=None, metavar="S",
                   help="also rule every claim over this horizon in s (both controllers at "
                   "both rates, the hardened FV and the baselines, with the paper's and a "
                   "persistent disturbance; compiled core, summaries per window only); 0 for "
                   "none [default: 120 when --duration is shorter and --implementation is "
                   "core, else none]")
    p.add_argument("--report", action="store_true",
                   help="also regenerate REPRODUCTION.md and figures/ in --docs")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where --report writes REPRODUCTION.md and figures/")
    p.set_defaults(func=cmd_paper)


def _add_report(sub) -> None:
    p = sub.add_parser(
        "report", help="regenerate REPRODUCTION.md from a summary.json of 'armctl paper'",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("summary", metavar="SUMMARY.json",
                   help="summary.json written by 'armctl paper' (its figures/ beside it)")
    p.add_argument("--docs", default="docs", metavar="DIR",
                   help="where to write REPRODUCTION.md and figures/")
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
    _add_simulate(sub)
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


if __name__ == "__main__":
    sys.exit(main())
