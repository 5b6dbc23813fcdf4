"""Where a controller step's instructions go: callgrind counts per source file of the inlined code.

    python bench/step_profile.py --bench build/bench/bench/armctl_bench [--bench OTHER ...]
        [--presets fv backstepping fv_hardened] [--calls 2000] [--md FILE]

Runs ``armctl_bench --probe PRESET hot CALLS`` and ``... 2*CALLS`` under
``valgrind --tool=callgrind`` (the binary should carry line tables: build with ``-g``, e.g.
``-DCMAKE_CXX_FLAGS=-g``), takes the difference of the two runs per source line (so start-up and
the harness cancel), subtracts the empty function's count through the same harness, and groups
the lines by where the inlined code comes from: the exp kernel, the sin/cos kernel, Eigen's
packet operations (the law's vector algebra and the RBF distances), each armctl header. Counts
are exact and repeatable on a loaded machine (unlike times); they are instructions, not cycles.
With several ``--bench`` binaries (e.g. before and after a change) the table has one column each;
``--fast-math FILE`` per binary names the fast_math.hpp it was built from when the tree has moved
on (``git show REV:cpp/include/armctl/fast_math.hpp > FILE``).

    python bench/step_profile.py --probe OLD_PROBE --probe NEW_PROBE [--label before --label after]
        [--presets fv backstepping ...] [--nodes 7 64] [--calls 2000] [--md FILE]

The node-count table instead: total instructions per step of each preset at each node count,
from ``bench/step_probe.cpp`` (compiled by hand against each checkout's headers with the same
flags, see its header; ``--build-probe INCLUDE_DIR OUT`` compiles one), the difference of a
run of CALLS and one of 2*CALLS steps (the loop's own few instructions included), and the
slope per node between the first and the last node count.

    python bench/step_profile.py --probe OLD_PROBE --probe NEW_PROBE --time ROUNDS
        [--steps 1000000] [--presets backstepping] [--nodes 7 64]

An interleaved A/B timing instead (no valgrind): ROUNDS rounds, each running every probe once
per node count (the order of the probes alternating between rounds) for STEPS steps; the time
of a run is its user CPU time (so that waiting for a shared core does not count), per step; the
table has the median per probe, the median of the per-round ratios to the first probe, and the
slope per node. Times move with the machine's load; compare the ratios, not the nanoseconds.
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

_NAME = re.compile(r"^(fl|fi|fe|cfi|cfl)=\((\d+)\)(?: (.*))?$")


def line_costs(path: Path) -> collections.Counter:
    """Instructions per (source file, line) of a callgrind output."""
    names: dict[str, str] = {}
    cur = fn_file = None
    after_calls = False
    line = 0
    cost: collections.Counter = collections.Counter()
    npos = 1  # "positions: line" (the default), or 2 for "instr line"
    for raw in path.read_text().splitlines():
        if raw.startswith("positions:"):
            npos = len(raw.split(":", 1)[1].split())
            continue
        m = _NAME.match(raw)
        if m:
            kind, idx, name = m.groups()
            if name:
                names[idx] = name
            if kind in ("fl", "fi", "fe"):
                cur = names[idx]
                if kind == "fl":
                    fn_file = cur
            continue
        if raw.startswith("fn="):
            cur = fn_file
        elif raw.startswith("calls="):
            after_calls = True  # the next cost line is the call's inclusive cost
        elif raw and (raw[0].isdigit() or raw[0] in "+-*"):
            parts = raw.split()
            if after_calls:
                after_calls = False
                continue
            ln = parts[npos - 1]
            line = (line + int(ln) if ln[0] in "+-" else line if ln == "*" else int(ln))
            cost[(cur, line)] += int(parts[npos]) if len(parts) > npos else 0
    return cost


def group(file: str, line: int, fast_math: str | None = None) -> str:
    """The group of a source line; `fast_math` = the fast_math.hpp the binary was built from
    (default: the file named in its line tables)."""
    name = Path(file or "?").name
    if name == "simd_exp.hpp":
        return "exp kernel (simd_exp.hpp)"
    if name == "fast_math.hpp":  # the sin/cos part precedes the exp table and kernel
        part = _fast_math_part(fast_math or file, line)
        return "sin/cos kernel (fast_math.hpp)" if part == "sincos" \
            else "exp kernel (fast_math.hpp)"
    if "intrin" in name or "/eigen3/" in (file or ""):
        return "Eigen packet operations (law algebra, RBF distances)"
    if name.endswith((".c", ".S")) or file in (None, "???"):
        return "libc / libm"
    return name


def _fast_math_part(file: str, line: int) -> str:
    """'sincos' when `line` of fast_math.hpp lies before the exp table, else 'exp'."""
    try:
        text = Path(file).read_text().splitlines()
    except OSError:
        return "exp"
    table = next((i for i, t in enumerate(text) if "kExp2Table64[64]" in t), len(text))
    return "sincos" if line <= table else "exp"


def profile(bench: str, preset: str, calls: int,
            fast_math: str | None = None) -> collections.Counter:
    """Instructions per call of `preset` (hot) per group, the harness's empty function removed."""
    def per_call(p: str) -> collections.Counter:
        runs = []
        with tempfile.TemporaryDirectory() as tmp:
            for n in (calls, 2 * calls):
                out = Path(tmp) / f"cg.{p}.{n}"
                subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                                bench, "--probe", p, "hot", str(n)],
                               check=True, capture_output=True)
                runs.append(line_costs(out))
        g: collections.Counter = collections.Counter()
        for key in set(runs[0]) | set(runs[1]):
            g[group(*key, fast_math)] += (runs[1][key] - runs[0][key]) / calls
        return g
    step, empty = per_call(preset), per_call("empty")
    return collections.Counter({k: step[k] - empty[k] for k in set(step) | set(empty)})


_PROBE_SRC = Path(__file__).resolve().parent / "step_probe.cpp"


def build_probe(include_dir: str, out: str) -> None:
    """Compiles bench/step_probe.cpp against the armctl headers in `include_dir` (-O3 -g, the
    default build's flags otherwise)."""
    subprocess.run(["g++", "-std=c++17", "-O3", "-DNDEBUG", "-g", f"-I{include_dir}",
                    "-I/usr/include/eigen3", str(_PROBE_SRC), "-o", out], check=True)


def probe_total(probe: str, preset: str, nodes: int, calls: int) -> float:
    """Instructions per step of `preset` with `nodes` RBF nodes (step_probe, callgrind)."""
    totals = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in (calls, 2 * calls):
            out = Path(tmp) / f"cg.{n}"
            subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                            probe, preset, str(nodes), str(n)], check=True, capture_output=True)
            totals.append(sum(line_costs(out).values()))
    return (totals[1] - totals[0]) / calls


def node_table(probes: list[str], labels: list[str], presets: list[str], nodes: list[int],
               calls: int) -> list[str]:
    """Markdown rows: instructions per step per preset and node count, one column per probe,
    and the slope per node from the first to the last node count."""
    lines = ["| preset | N | " + " | ".join(labels) + " |", "|---|---|" + "---|" * len(labels)]
    for preset in presets:
        rows = {n: [probe_total(p, preset, n, calls) for p in probes] for n in nodes}
        for n in nodes:
            lines.append(f"| {preset} | {n} | " + " | ".join(f"{v:.0f}" for v in rows[n]) + " |")
        if len(nodes) > 1:
            lo, hi = nodes[0], nodes[-1]
            slopes = [(rows[hi][i] - rows[lo][i]) / (hi - lo) for i in range(len(probes))]
            lines.append(f"| {preset} | per node, {lo} to {hi} | "
                         + " | ".join(f"{v:.1f}" for v in slopes) + " |")
    return lines


def probe_user_ns(probe: str, preset: str, nodes: int, steps: int) -> float:
    """User CPU time per step (ns) of one run of `probe` for `steps` steps."""
    proc = subprocess.Popen([probe, preset, str(nodes), str(steps)], stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    if status != 0:
        raise RuntimeError(f"{probe} {preset} {nodes} {steps} failed (status {status})")
    return usage.ru_utime * 1e9 / steps


def time_table(probes: list[str], labels: list[str], presets: list[str], nodes: list[int],
               rounds: int, steps: int) -> list[str]:
    """Markdown rows: median ns per step per probe (interleaved rounds, user CPU time), the
    median per-round ratio of each probe to the first, and the slope per node."""
    lines = ["| preset | N | " + " | ".join(labels) + " | " +
             " | ".join(f"{lb} / {labels[0]}" for lb in labels[1:]) + " |",
             "|---|---|" + "---|" * (2 * len(labels) - 1)]
    for preset in presets:
        runs = {(p, n): [] for p in probes for n in nodes}
        for r in range(rounds):
            for n in nodes:
                for p in (probes if r % 2 == 0 else probes[::-1]):
                    runs[(p, n)].append(probe_user_ns(p, preset, n, steps))
        med = {k: statistics.median(v) for k, v in runs.items()}
        for n in nodes:
            ratios = [statistics.median(b / a for a, b in zip(runs[(probes[0], n)], runs[(p, n)]))
                      for p in probes[1:]]
            lines.append(f"| {preset} | {n} | " + " | ".join(f"{med[(p, n)]:.1f}" for p in probes)
                         + " | " + " | ".join(f"{x:.3f}" for x in ratios) + " |")
        if len(nodes) > 1:
            lo, hi = nodes[0], nodes[-1]
            lines.append(f"| {preset} | ns per node, {lo} to {hi} | " + " | ".join(
                f"{(med[(p, hi)] - med[(p, lo)]) / (hi - lo):.2f}" for p in probes) + " |"
                + " |" * (len(probes) - 1))
    return lines


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", action="append", help="armctl_bench binary (-g)")
    ap.add_argument("--probe", action="append", help="step_probe binary (-g), one per column")
    ap.add_argument("--build-probe", nargs=2, metavar=("INCLUDE_DIR", "OUT"),
                    help="compile bench/step_probe.cpp against INCLUDE_DIR into OUT and exit")
    ap.add_argument("--nodes", nargs="+", type=int, default=[7, 64],
                    help="node counts of the --probe table (step_probe: 7, 16, 64)")
    ap.add_argument("--label", action="append", help="column label per --bench")
    ap.add_argument("--fast-math", action="append",
                    help="per --bench: the fast_math.hpp it was built from ('-': the one in its "
                         "line tables), to tell its sin/cos lines from its exp lines")
    ap.add_argument("--presets", nargs="+", default=["fv", "backstepping", "fv_hardened"])
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--time", type=int, metavar="ROUNDS",
                    help="with --probe: interleaved user-CPU timing over ROUNDS rounds instead")
    ap.add_argument("--steps", type=int, default=1_000_000, help="steps per timed run (--time)")
    ap.add_argument("--md", help="also write the table to this file")
    a = ap.parse_args(argv)
    if a.build_probe:
        build_probe(*a.build_probe)
        return 0
    if a.probe:
        labels = a.label or [Path(b).name for b in a.probe]
        rows = (time_table(a.probe, labels, a.presets, a.nodes, a.time, a.steps) if a.time
                else node_table(a.probe, labels, a.presets, a.nodes, a.calls))
        text = "\n".join(rows)
        print(text)
        if a.md:
            Path(a.md).write_text(text + "\n")
        return 0
    if not a.bench:
        ap.error("--bench or --probe is required")
    labels = a.label or [Path(b).parent.parent.name for b in a.bench]
    lines = []
    for preset in a.presets:
        fm = a.fast_math or ["-"] * len(a.bench)
        cols = [profile(b, preset, a.calls, None if f == "-" else f) for b, f in zip(a.bench, fm)]
        keys = sorted({k for c in cols for k in c if abs(c[k]) >= 1.0},
                      key=lambda k: -max(c[k] for c in cols))
        lines += [f"**{preset}** (instructions per step, hot, harness removed)", "",
                  "| where | " + " | ".join(labels) + " |",
                  "|---|" + "---|" * len(labels)]
        lines += [f"| {k} | " + " | ".join(f"{c[k]:.0f}" for c in cols) + " |" for k in keys]
        lines += ["| **total** | " + " | ".join(f"**{sum(c.values()):.0f}**" for c in cols)
                  + " |", ""]
    text = "\n".join(lines)
    print(text)
    if a.md:
        Path(a.md).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
