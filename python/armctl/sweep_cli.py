"""The command line of a sweep: ``armctl sweep`` (registered by :mod:`armctl.cli`) and
``python -m armctl.sweep``; see :mod:`armctl.sweep`."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from armctl import scenario
from armctl.registry import run_names
from armctl.simulation import IMPLEMENTATIONS
from armctl.sweep import _sigint_once, run_sweep
from armctl.sweep_plots import PARAMETER_TEXT
from armctl.sweep_study import (
    DEFAULT_CONTROLLERS,
    MAX_WORKERS,
    PARAMETERS,
    Study,
    _is_int,
    read_toml,
)

_CLI_PARAMS = {p: "--" + p.replace("_", "-") for p in PARAMETERS}


def _parse_values(name: str, text: str):
    """``v`` fixed; ``a,b,c`` values; ``lo:hi`` uniform range (random); ``lo:hi:num`` grid."""
    # an integer parameter (n_nodes) takes integers only: "7.9" is refused, never truncated
    num = int if _is_int(name) else float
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
            f"{_CLI_PARAMS.get(name, '--field ' + name)}: expected v, a,b,c, lo:hi or "
            f"lo:hi:num, got {text!r}"
        ) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``armctl sweep``; each help gives the real default once."""
    parser.add_argument("--study", metavar="FILE.toml",
                        help="TOML study file with the same keys as these options and a "
                        "[parameters] table; options given here override it (default: "
                        "none)")
    parser.add_argument("--controllers", metavar="A,B",
                        help=f"comma-separated subset of {', '.join(run_names())} "
                        "(a preset after the colon: fv:hardened is the 1 kHz-safe FV) "
                        f"(default: {','.join(DEFAULT_CONTROLLERS)})")
    parser.add_argument("--robots", metavar="A,B",
                        help="comma-separated robots (panda, xarm7, ... or URDF files): every "
                        "draw runs on each, the table's robot column says which "
                        "(docs/ROBOTS.md) (default: none, the paper's 2-link arm)")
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
                        help=f"{scenario.DESCRIPTIONS['substeps']} (default: 0)")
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
    parser.add_argument("--field", action="append", metavar="GROUP.FIELD=SPEC",
                        help="set or sweep any numeric field (repeatable): gains.<field> of "
                        "every controller of the study (e.g. gains.r1=5:20:4), arm.<field> "
                        "(the plant), nominal.<field>, disturbance.<field>, "
                        "reference.<field>; fields: docs/PARAMETERS.md (default: none)")
    parser.add_argument("--out", default="sweep_out", metavar="DIR",
                        help="output folder: study.json, journal.csv, runs.csv, "
                        "runs.parquet and the plots (default: sweep_out)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="parallel workers (default: the CPU count)")
    parser.add_argument("--dask", metavar="ADDRESS",
                        help="run on the Dask distributed scheduler at ADDRESS "
                        "(default: on this machine)")
    for flag, text in _SWITCHES:
        parser.add_argument(flag, action="store_true", help=text)


#: The on/off options of ``armctl sweep`` and their help.
_SWITCHES = (
    ("--processes", "run in a process pool (default: a thread pool)"),
    ("--no-resume", "start over instead of resuming the journal in --out (default: resume)"),
    ("--no-progress", "do not show the progress bar (default: shown)"),
    ("--no-plots", "do not draw the summary plots (default: drawn)"),
)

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
    if getattr(args, "robots", None):
        d["robots"] = [r.strip() for r in args.robots.split(",") if r.strip()]
    params = dict(d.get("parameters", {}))
    for name in PARAMETERS:
        text = getattr(args, f"p_{name}")
        if text is not None:
            params[name] = _parse_values(name, text)
    for text in getattr(args, "field", None) or ():
        name, eq, spec = text.partition("=")
        if not eq or not name.strip():
            raise ValueError(f"--field: expected GROUP.FIELD=SPEC, got {text!r}")
        params[name.strip()] = _parse_values(name.strip(), spec)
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

