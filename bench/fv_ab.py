"""Interleaved A/B time of a controller step: two builds of the core, alternated round by round.

    python bench/fv_ab.py --include A_INCLUDE_DIR --include B_INCLUDE_DIR [--label a --label b]
        [--preset fv] [--nodes 7] [--count 200000] [--rounds 21]

Compiles ``bench/fv_probe.cpp`` against each include directory (the armctl headers of two
checkouts, e.g. ``git archive main cpp/include | tar -x -C OLD``) with the same flags, then runs
the two binaries alternately, ``--rounds`` times each, every run timing ``--count`` steps
(after a warm-up) on the fixed inputs of bench_inputs.hpp. Prints the median and the lowest ns
per step of each and the median of the per-round ratios B/A: on a loaded machine the ratio of
interleaved runs is what holds, not the absolute times. Also checks that both builds print the
same τ checksum.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
from pathlib import Path

_SRC = Path(__file__).resolve().parent / "fv_probe.cpp"


def build(include_dir: str, out: str) -> None:
    """bench/fv_probe.cpp against the armctl headers in `include_dir` (-O3, the default flags)."""
    subprocess.run(["g++", "-std=c++17", "-O3", "-DNDEBUG", f"-I{include_dir}",
                    "-I/usr/include/eigen3", str(_SRC), "-o", out], check=True)


def run(binary: str, preset: str, nodes: int, count: int) -> tuple[float, str]:
    """(ns per step, τ checksum) of one run."""
    out = subprocess.run([binary, preset, str(nodes), str(count)], check=True,
                         capture_output=True, text=True).stdout.split()
    return float(out[0]), out[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--include", action="append", required=True,
                    help="armctl include directory (twice: A, then B)")
    ap.add_argument("--label", action="append", help="a label per --include")
    ap.add_argument("--preset", default="fv")
    ap.add_argument("--nodes", type=int, default=7)
    ap.add_argument("--count", type=int, default=200000)
    ap.add_argument("--rounds", type=int, default=21)
    a = ap.parse_args(argv)
    if len(a.include) != 2:
        ap.error("--include is needed exactly twice (A and B)")
    labels = a.label or ["A", "B"]
    with tempfile.TemporaryDirectory() as tmp:
        bins = [str(Path(tmp) / f"fv_probe_{i}") for i in range(2)]
        for inc, b in zip(a.include, bins):
            build(inc, b)
        times: list[list[float]] = [[], []]
        sums = [set(), set()]
        for _ in range(a.rounds):
            for i, b in enumerate(bins):
                ns, checksum = run(b, a.preset, a.nodes, a.count)
                times[i].append(ns)
                sums[i].add(checksum)
    ratios = [tb / ta for ta, tb in zip(*times)]
    for lab, t in zip(labels, times):
        print(f"{lab}: median {statistics.median(t):.1f}, min {min(t):.1f} ns/step "
              f"({a.preset}, N = {a.nodes}, {a.rounds} rounds of {a.count} steps)")
    print(f"{labels[1]}/{labels[0]}: median ratio {statistics.median(ratios):.3f} "
          f"(min {min(ratios):.3f}, max {max(ratios):.3f})")
    same = sums[0] == sums[1] and len(sums[0]) == 1
    print("tau checksums " + ("equal" if same else f"DIFFER: {sums}"))
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
