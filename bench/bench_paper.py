"""Benchmark of ``armctl paper``: wall time, bytes written, and simulate / write / plot per run.

    python bench/bench_paper.py [--repeat 3] [--out DIR] [-- extra armctl paper options]

Runs ``armctl paper`` (20 s study, default options) ``--repeat`` times in fresh folders, each
in its own process, and prints a Markdown table: per repeat the wall time of the command, the
CPU seconds it used (itself and its figure processes), the load average before it, and the
bytes it wrote; then per run of the last repeat the seconds spent simulating, writing its data
file and drawing its figures (CPU time of the figure process, as recorded in
``summary.json``). A benchmark, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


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
            "bytes": _size(out), "summary": summary}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of armctl paper (default: 3)")
    ap.add_argument("--out", help="parent folder of the runs (default: a temporary folder)")
    ap.add_argument("--md", help="also write the Markdown to this file (bench/paper_timing.md "
                    "is what bench/make_report.py puts into BENCHMARKS.md)")
    ap.add_argument("extra", nargs="*", help="options passed on to armctl paper")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(args.out or tmp)
        reps = [run_once(root / f"paper{i}", args.extra) for i in range(args.repeat)]
    lines = []
    p = lines.append
    cmd = " ".join(["armctl paper", *args.extra])
    p(f"`{cmd}` (the 20 s study: 4 paper runs, 3 comparison runs at 1 kHz, 25 figures), "
      f"`python bench/bench_paper.py --repeat {args.repeat}`, {os.cpu_count()} CPUs, "
      f"{time.strftime('%Y-%m-%d %H:%M', time.gmtime())} UTC. Wall time of the whole command "
      "(Python start-up included), CPU seconds of the command and its figure processes, the "
      "1-minute load average before it, and the bytes it wrote:")
    p("")
    p("| repeat | wall time (s) | CPU (s) | load avg before | written (MB) |")
    p("|---|---|---|---|---|")
    for i, r in enumerate(reps, 1):
        p(f"| {i} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | {r['load']:.1f} | "
          f"{r['bytes'] / 1e6:.1f} |")
    walls = sorted(r["wall_s"] for r in reps)
    p("")
    p(f"Minimum {walls[0]:.2f} s, median {walls[len(walls) // 2]:.2f} s. Per run of the last "
      "repeat (plot: CPU seconds of the figure process drawing that run's six figures, "
      "concurrently with the next runs' simulation):")
    last = reps[-1]["summary"]["output_timing_s"]
    p("")
    p("| run | simulate (s) | write (s) | plot (s) |")
    p("|---|---|---|---|")
    for name, t in last["runs"].items():
        p(f"| {name} | {t.get('simulate_s', 0):.3f} | {t.get('write_s', 0):.3f} | "
          f"{t.get('plot_s', 0):.2f} |")
    p("")
    p(f"{last['jobs']} figure processes; after the last run the command waited "
      f"{last['plot_wait_s']:.2f} s for them; {last.get('total_s', float('nan')):.2f} s from "
      "the start of `run_paper` to the summary (without Python start-up).")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.md:
        Path(args.md).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
