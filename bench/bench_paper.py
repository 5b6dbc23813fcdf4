"""Benchmark of ``armctl paper``: wall and CPU time, bytes written, CPU seconds per phase and run.

    python bench/bench_paper.py [--repeat 5] [--md FILE] [--update]

``--update`` writes the generated tables between the markers :data:`BEGIN` and :data:`END` of
``bench/paper_timing.md`` and of ``BENCHMARKS.md`` (the "armctl paper" section), leaving the
text around them as it is; rerun it on an idle machine to fill in the idle wall times.

Runs two variants of ``armctl paper`` ``--repeat`` times each, interleaved (20 s study, full
command, 20 s study, ...) so a change in the machine's load hits both alike, each in its own
process writing to a fresh folder: the paper's 20 s study alone (``--long-horizon 0``) and
the default command (the 20 s study and every claim again over 120 s). Prints Markdown: per
repeat the wall time of the command (Python start-up included), the CPU seconds it used
(itself, its threads and its figure processes), the 1-minute load average before it and the
bytes it wrote; the medians and what the long horizon adds; then per run the medians over the
repeats of the CPU seconds spent simulating, computing the metrics, writing its data file
(main thread) and drawing its figures (the figure process), as recorded in ``summary.json``;
and the CPU seconds per phase of the whole command (start-up, the step timing of Remark 2,
simulate, metrics, write, plot, the long horizon). A benchmark, not a test: nothing is
asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

VARIANTS = (("20 s study alone", ["--long-horizon", "0"]),
            ("default: 20 s study and the 120 s horizon", []))
ROOT = Path(__file__).resolve().parents[1]
#: The generated part of the "armctl paper" section lies between these two lines.
BEGIN = "<!-- bench_paper.py: generated from here -->"
END = "<!-- bench_paper.py: generated up to here -->"
#: Load average (1 min) below which a run counts as taken on an idle machine (2 CPUs).
IDLE_LOAD = 1.0


def _size(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(out: Path, extra: list[str], env: dict | None = None) -> dict:
    """One ``armctl paper`` in a fresh process (``env``: its environment, default this
    one's): wall and CPU seconds (with its figure processes), load before, bytes, timings."""
    load = os.getloadavg()[0]
    cpu0 = _cpu_children()
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "armctl.cli", "paper", "--out", str(out), *extra],
                       capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"armctl paper failed:\n{p.stderr}")
    summary = json.loads((out / "summary.json").read_text())
    return {"wall_s": wall, "cpu_s": _cpu_children() - cpu0, "load": load,
            "bytes": _size(out), "timing": summary["output_timing_s"]}


def _median(xs) -> float:
    return statistics.median(xs) if xs else float("nan")


def _phases(rep: dict) -> dict[str, float]:
    """CPU seconds of one command by phase. The per-run phases are those ``summary.json``
    records (main thread: simulate, metrics, write; figure processes: plot); start-up is the
    main process's CPU before ``run_paper`` (imports), estimated as its whole CPU minus
    what its runs, its step timing and its long horizon account for."""
    runs = rep["timing"]["runs"]
    per_run = [v for k, v in runs.items() if k != "long_horizon"]
    ph = {p: sum(v.get(f"{p}_cpu_s", 0.0) for v in per_run)
          for p in ("simulate", "metrics", "write")}
    ph["plot"] = sum(v.get("plot_s", 0.0) for v in per_run)
    ph["long horizon"] = runs.get("long_horizon", {}).get("cpu_s", 0.0)
    main = rep["timing"].get("main_cpu_s", float("nan"))
    ph["start-up, step timing, summary"] = main - ph["simulate"] - ph["metrics"] - \
        ph["write"] - ph["long horizon"]
    ph["total (all processes)"] = rep["cpu_s"]
    return ph


def _variant_lines(name: str, extra: list[str], reps: list[dict]) -> list[str]:
    cmd = " ".join(["armctl paper", *extra])
    lines = [f"### `{cmd}`: {name}", "",
             "| repeat | wall time (s) | CPU (s) | load avg before | written (MB) |",
             "|---|---|---|---|---|"]
    for i, r in enumerate(reps, 1):
        lines.append(f"| {i} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['load']:.1f} | "
                     f"{r['bytes'] / 1e6:.1f} |")
    walls = sorted(r["wall_s"] for r in reps)
    lines += ["", f"Median {_median(walls):.2f} s (minimum {walls[0]:.2f} s), median CPU "
              f"{_median([r['cpu_s'] for r in reps]):.2f} s, "
              f"{_median([r['bytes'] for r in reps]) / 1e6:.1f} MB.", "",
              "CPU seconds by phase (medians over the repeats):", "",
              "| phase | CPU (s) |", "|---|---|"]
    phases = [_phases(r) for r in reps]
    for key in phases[0]:
        lines.append(f"| {key} | {_median([p[key] for p in phases]):.2f} |")
    lines += ["", "Per run, medians over the repeats (simulate, metrics, write: CPU seconds of "
              "the main thread, wall seconds in brackets; plot: CPU seconds of the figure "
              "process drawing its figures, concurrently with the next runs):", "",
              "| run | simulate (s) | metrics (s) | write (s) | plot (s) |",
              "|---|---|---|---|---|"]
    names = [n for n in reps[0]["timing"]["runs"] if n != "long_horizon"]
    for n in names:
        col = [r["timing"]["runs"].get(n, {}) for r in reps]
        cells = [f"{_median([c.get(f'{p}_cpu_s', 0.0) for c in col]):.3f} "
                 f"({_median([c.get(f'{p}_s', 0.0) for c in col]):.3f})"
                 if any(f"{p}_s" in c for c in col) else "–"
                 for p in ("simulate", "metrics", "write")]
        lines.append(f"| {n} | {' | '.join(cells)} | "
                     f"{_median([c.get('plot_s', 0.0) for c in col]):.2f} |")
    long = [r["timing"]["runs"]["long_horizon"]["total_s"] for r in reps
            if "long_horizon" in r["timing"]["runs"]]
    wait = _median([r["timing"]["plot_wait_s"] for r in reps])
    lines += ["", f"{reps[0]['timing']['jobs']} figure processes (the comparison figure drawn "
              "by the one predicted to end first); after the last run (and the long study) "
              f"the command waited a median {wait:.2f} s for them; "
              + (f"the long-horizon study took a median {_median(long):.2f} s (wall, two "
                 "threads, while the figure processes draw); " if long else "")
              + f"{_median([r['timing']['total_s'] for r in reps]):.2f} s from the start of "
              "`run_paper` to the summary (without Python start-up).", ""]
    return lines


def replace_between_markers(text: str, block: str) -> str:
    """``text`` with the lines between :data:`BEGIN` and :data:`END` replaced by ``block``."""
    if BEGIN not in text or END not in text:
        raise SystemExit(f"--update: the markers {BEGIN!r} and {END!r} are missing")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{block.strip()}\n{END}{tail}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5,
                    help="runs of each variant, interleaved (default: 5)")
    ap.add_argument("--out", help="parent folder of the runs (default: a temporary folder)")
    ap.add_argument("--md", help="also write the generated Markdown to this file")
    ap.add_argument("--update", action="store_true",
                    help="write the generated Markdown between the markers of "
                    "bench/paper_timing.md and BENCHMARKS.md")
    args = ap.parse_args(argv)
    start = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    loads = [os.getloadavg()]
    reps: list[list[dict]] = [[] for _ in VARIANTS]
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(args.out or tmp)
        for i in range(args.repeat):
            for j, (_, extra) in enumerate(VARIANTS):
                reps[j].append(run_once(root / f"paper{j}_{i}", extra))
    loads.append(os.getloadavg())
    end = time.strftime("%H:%M", time.gmtime())
    med = [_median([r["wall_s"] for r in rs]) for rs in reps]
    mb = [_median([r["bytes"] for r in rs]) / 1e6 for rs in reps]
    cpu = [_median([r["cpu_s"] for r in rs]) for rs in reps]
    idle = max(r["load"] for rs in reps for r in rs) < IDLE_LOAD
    lines = [f"`python bench/bench_paper.py --repeat {args.repeat}`, {os.cpu_count()} CPUs, "
             f"{start}–{end} UTC; load average (1, 5, 15 min) before "
             f"{', '.join(f'{x:.1f}' for x in loads[0])}, after "
             f"{', '.join(f'{x:.1f}' for x in loads[1])}. Both variants interleaved, "
             f"{args.repeat} repeats each.", "",
             "| `armctl paper` | median wall (s) | median CPU (s) | written (MB) |",
             "|---|---|---|---|",
             f"| `--long-horizon 0` (the 20 s study) | {med[0]:.2f} | {cpu[0]:.2f} | "
             f"{mb[0]:.1f} |",
             f"| default (20 s study + 120 s horizon) | {med[1]:.2f} | {cpu[1]:.2f} | "
             f"{mb[1]:.1f} |",
             f"| what the long horizon adds | {med[1] - med[0]:+.2f} | {cpu[1] - cpu[0]:+.2f} | "
             f"{mb[1] - mb[0]:+.1f} |", "",
             ("**Idle wall time** (load average below "
              f"{IDLE_LOAD:g} before every run): the 20 s study {med[0]:.2f} s, the long "
              f"horizon adds {med[1] - med[0]:.2f} s." if idle else
              "**Idle wall time: not measured here** — the machine was loaded (load average "
              f"up to {max(r['load'] for rs in reps for r in rs):.1f} before a run), so the "
              "wall times above say little about the code; rerun "
              "`python bench/bench_paper.py --repeat 5 --update` on an idle machine to fill "
              "this line in. The CPU seconds are the comparable figure."), ""]
    for (name, extra), rs in zip(VARIANTS, reps):
        lines += _variant_lines(name, extra, rs)
    text = "\n".join(lines)
    print(text)
    if args.md:
        Path(args.md).write_text(text + "\n")
    if args.update:
        for path in (ROOT / "bench" / "paper_timing.md", ROOT / "BENCHMARKS.md"):
            path.write_text(replace_between_markers(path.read_text(), text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
