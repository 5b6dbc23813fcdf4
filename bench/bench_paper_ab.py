"""Before/after benchmark of ``armctl paper --long-horizon 0`` (the 20 s study) between two
versions of the Python package, interleaved in one run so the machine's load hits both alike.

    python bench/bench_paper_ab.py BEFORE_DIR [AFTER_DIR] [--repeat 5]

``BEFORE_DIR`` and ``AFTER_DIR`` are folders holding an ``armctl`` package (e.g. the
``python/`` folder of a checkout of the earlier commit: ``git archive <commit> python | tar -x
-C /tmp/before``); ``AFTER_DIR`` defaults to this checkout's ``python/``. Both use the
installed ``armctl_core``. Prints per version the medians of the command's CPU seconds (all
processes), its wall time, the figures' CPU seconds (figure processes and main process), the
main process's CPU seconds and the bytes written. A benchmark, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_paper import ROOT, _median, run_once  # noqa: E402


def _row(name: str, reps: list[dict]) -> str:
    plot = [sum(v.get("plot_s", 0.0) for v in r["timing"]["runs"].values()) for r in reps]
    main = [r["timing"]["main_cpu_s"] for r in reps]
    return (f"| {name} | {_median([r['cpu_s'] for r in reps]):.2f} | {_median(plot):.2f} | "
            f"{_median(main):.2f} | {_median([r['wall_s'] for r in reps]):.2f} | "
            f"{_median([r['bytes'] for r in reps]) / 1e6:.1f} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before", help="folder holding the earlier armctl package")
    ap.add_argument("after", nargs="?", default=str(ROOT / "python"),
                    help="folder holding the later armctl package (default: python/)")
    ap.add_argument("--repeat", type=int, default=5, help="runs of each version (default: 5)")
    args = ap.parse_args(argv)
    versions = (("before", args.before), ("after", args.after))
    reps: dict[str, list[dict]] = {name: [] for name, _ in versions}
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            for name, src in versions:
                env = dict(os.environ, PYTHONPATH=str(Path(src).resolve()))
                reps[name].append(run_once(Path(tmp) / f"{name}{i}", ["--long-horizon", "0"],
                                           env))
    load1 = os.getloadavg()
    print(f"`armctl paper --long-horizon 0`, {args.repeat} runs of each version interleaved, "
          f"{os.cpu_count()} CPUs, load average (1 min) {load0[0]:.1f} before, {load1[0]:.1f} "
          "after; medians:\n")
    print("| version | CPU, all processes (s) | figures CPU (s) | main process CPU (s) | "
          "wall (s) | written (MB) |")
    print("|---|---|---|---|---|---|")
    for name, _ in versions:
        print(_row(name, reps[name]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
