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
from pathlib import Path

from armctl import output, scenario
from armctl.cli_simulate import add_simulate, cmd_simulate, scenario_from_args  # noqa: F401
from armctl.output import CliError
from armctl.paper import (
    PAPER_DATA_RATE,
    PAPER_DTS,
    default_jobs,
    run_paper,
)

#: Modules that add a subcommand; a module is skipped only when it does not exist.
EXTRA_COMMANDS = ("armctl.sweep",)


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (the usage stays available through --help)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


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
