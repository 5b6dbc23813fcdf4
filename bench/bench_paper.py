"""Benchmark of ``armctl paper``: wall and CPU time, bytes written, simulate / write / plot per run.

    python bench/bench_paper.py [--repeat 5] [--md FILE]

Runs two variants of ``armctl paper`` ``--repeat`` times each, interleaved (20 s study, full
command, 20 s study, ...) so a change in the machine's load hits both alike, each in its own
process writing to a fresh folder: the paper's 20 s study alone (``--long-horizon 0``) and
the default command (the 20 s study and every claim again over 120 s). Prints Markdown: per
repeat the wall time of the command (Python start-up included), the CPU seconds it used
(itself, its threads and its figure processes), the 1-minute load average before it and the
bytes it wrote; the medians and what the long horizon adds; then per run the medians over the
repeats of the seconds spent simulating, writing its data file and drawing its figures (CPU
time of the figure process, as recorded in ``summary.json``). A benchmark, not a test:
nothing is asserted.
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


def _size(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run_once(out: Path, extra: list[str]) -> dict:
    load = os.getloadavg()[0]
    cpu0 = _cpu_children()
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "armctl.cli", "paper", "--out", str(out), *extra],
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"armctl paper failed:\n{p.stderr}")
    summary = json.loads((out / "summary.json").read_text())
    return {"wall_s": wall, "cpu_s": _cpu_children() - cpu0, "load": load,
            "bytes": _size(out), "timing": summary["output_timing_s"]}


def _median(xs) -> float:
    return statistics.median(xs) if xs else float("nan")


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
              f"{_median([r['bytes'] for r in reps]) / 1e6:.1f} MB. Per run, medians over the "
              "repeats (simulate: wall seconds of the run in the main process; plot: CPU "
              "seconds of the figure process drawing its figures, concurrently with the next "
              "runs):", "",
              "| run | simulate (s) | write (s) | plot (s) |", "|---|---|---|---|"]
    names = [n for n in reps[0]["timing"]["runs"] if n != "long_horizon"]
    for n in names:
        col = [r["timing"]["runs"].get(n, {}) for r in reps]
        lines.append(f"| {n} | {_median([c.get('simulate_s', 0.0) for c in col]):.3f} | "
                     f"{_median([c.get('write_s', 0.0) for c in col]):.3f} | "
                     f"{_median([c.get('plot_s', 0.0) for c in col]):.2f} |")
    long = [r["timing"]["runs"]["long_horizon"]["total_s"] for r in reps
            if "long_horizon" in r["timing"]["runs"]]
    wait = _median([r["timing"]["plot_wait_s"] for r in reps])
    lines += ["", f"{reps[0]['timing']['jobs']} figure processes; after the last run (and the "
              f"long study) the command waited a median {wait:.2f} s for them; "
              + (f"the long-horizon study took a median {_median(long):.2f} s (wall, two "
                 "threads, while the figure processes draw); " if long else "")
              + f"{_median([r['timing']['total_s'] for r in reps]):.2f} s from the start of "
              "`run_paper` to the summary (without Python start-up).", ""]
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5,
                    help="runs of each variant, interleaved (default: 5)")
    ap.add_argument("--out", help="parent folder of the runs (default: a temporary folder)")
    ap.add_argument("--md", help="also write the Markdown to this file (bench/paper_timing.md "
                    "is what bench/make_report.py puts into BENCHMARKS.md)")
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
    lines = [f"`python bench/bench_paper.py --repeat {args.repeat}`, {os.cpu_count()} CPUs, "
             f"{start}–{end} UTC; load average (1, 5, 15 min) before "
             f"{', '.join(f'{x:.1f}' for x in loads[0])}, after "
             f"{', '.join(f'{x:.1f}' for x in loads[1])}. Both variants interleaved, "
             f"{args.repeat} repeats each. Medians: the 20 s study {med[0]:.2f} s, "
             f"{cpu[0]:.2f} CPU-s, {mb[0]:.1f} MB; the default command {med[1]:.2f} s, "
             f"{cpu[1]:.2f} CPU-s, {mb[1]:.1f} MB: the long horizon adds {med[1] - med[0]:.2f} s "
             f"({cpu[1] - cpu[0]:.2f} CPU-s) and {mb[1] - mb[0]:.1f} MB.", ""]
    for (name, extra), rs in zip(VARIANTS, reps):
        lines += _variant_lines(name, extra, rs)
    text = "\n".join(lines)
    print(text)
    if args.md:
        Path(args.md).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
