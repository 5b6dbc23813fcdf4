"""Generate BENCHMARKS.md and bench/figures/*.png from the two benchmark harnesses.

One command, from the repository root, with armctl_core importable:

    PYTHONPATH=build/<dir>:python python3 bench/make_report.py --build-dir build/<dir>

runs the C++ benchmark (``<build-dir>/bench/armctl_bench``, configured there with cmake +
ninja when the build dir is new, and rebuilt from the current tree on every run, so a binary
of an older checkout is never what gets measured) and bench/bench_python.py, then writes
BENCHMARKS.md. With ``--cpp-json`` / ``--py-json`` it reads results saved earlier instead of
running a harness.
``--quick`` runs both harnesses in quick mode (for trying the script; the report says so).
``--native-build-dir`` adds the opt-in ``-DARMCTL_NATIVE=ON`` build of the C++ benchmark.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIG_DIR = ROOT / "bench" / "figures"
#: The measurement of ``armctl paper`` that bench/bench_paper.py --md writes (included as is).
PAPER_MD = ROOT / "bench" / "paper_timing.md"
NODES = (7, 16, 32, 64, 128)

sys.path.insert(0, str(Path(__file__).resolve().parent))  # report_sections beside this file
from report_loop import (  # noqa: E402
    closed_loop_only_main,
    closed_loop_section,
    run_closed_loop_callgrind,
)
from report_n_joint import n_joint_section, run_n_joint  # noqa: E402
from report_sections import (  # noqa: E402
    _short_path,
    build_target,
    fmt,
    ok,
    parse_rt_loop,  # noqa: F401  (re-exported: tests/core/test_bench.py reads it from here)
    preset_sections,
    run_cachegrind,
    run_codegen_probes,
    run_rt_loop,
    spread,
    step_table,
)
from report_speed import closed_loop_notes, round_targets, run_exp_kernels, simd_section  # noqa: E402

# The speed targets (benchmarks, not tests).
T_FV7, T_BS7, T_PER_NODE = 50.0, 60.0, 3.0
T_NUMPY_RATIO, T_NUMBA_RATIO, T_CALL_OVERHEAD = 500.0, 3.0, 1000.0
T_LOOP_MS, T_P9999 = 3.0, 1000.0


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run_cpp(build_dir: Path, quick: bool, native: bool = False, rt: bool = False,
            presets_only: bool = False) -> dict:
    exe = build_target(build_dir, "armctl_bench", native=native)
    out = build_dir / ("armctl_bench_rt.json" if rt else "armctl_bench.json")
    prefix = ["chrt", "-f", "10"] if rt else []
    subprocess.run([*prefix, str(exe), *(["--quick"] if quick else []),
                    *(["--presets-only"] if presets_only else []), "--json", str(out)],
                   check=True)
    return json.loads(out.read_text())


def run_py(quick: bool, out: Path) -> dict:
    subprocess.run([sys.executable, str(ROOT / "bench" / "bench_python.py"),
                    *(["--quick"] if quick else []), "--json", str(out)], check=True)
    return json.loads(out.read_text())


def make_figures(cpp: dict, py: dict, fig_dir: Path = FIG_DIR) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir.mkdir(parents=True, exist_ok=True)
    names = []
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for kind, colour in (("backstepping", "tab:blue"), ("fv", "tab:orange")):
        st = step_table(cpp, kind)
        ns = sorted(st)
        ax.plot(ns, [st[n]["batch"]["median_ns"] for n in ns], "o-", color=colour,
                label=f"{kind}: C++ step (median)")
        ax.plot(ns, [st[n]["single"]["p99_ns"] for n in ns], ":", color=colour,
                label=f"{kind}: C++ step, p99 (per-call timing)")
    ax.set_xlabel("RBF nodes N")
    ax.set_ylabel("time per step (ns)")
    ax.set_xscale("log", base=2)
    ax.set_xticks(list(NODES), [str(n) for n in NODES])
    ax.set_title("armctl: one control step against the node count")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(fig_dir / "step_vs_nodes.png", dpi=120)
    plt.close(fig)
    names.append(fig_dir / "step_vs_nodes.png")

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    impl = (("cpp_ns", "C++ step (armctl_core.time_step)"),
            ("core_call_ns", "armctl_core, one call per step from Python"),
            ("numba_ns", "Numba (jitted loop)"),
            ("reference_ns", "NumPy reference"))
    for kind, style in (("backstepping", "-"), ("fv", "--")):
        rows = sorted((r for r in py["steps"] if r["controller"] == kind),
                      key=lambda r: r["nodes"])
        for key, label in impl:
            if all(key in r for r in rows):
                ax.plot([r["nodes"] for r in rows], [r[key] for r in rows], style, marker="o",
                        label=f"{kind}: {label}")
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xticks(list(NODES), [str(n) for n in NODES])
    ax.set_xlabel("RBF nodes N")
    ax.set_ylabel("time per step (ns, log)")
    ax.set_title("One step, four implementations, same inputs, one run")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6.5, ncol=2)
    fig.tight_layout()
    fig.savefig(fig_dir / "implementations_vs_nodes.png", dpi=120)
    plt.close(fig)
    names.append(fig_dir / "implementations_vs_nodes.png")
    return names


def adaptive_counts() -> list[tuple[int, int, int]]:
    try:
        import armctl_core as core

        return [(n, core.BacksteppingController_[n].n_adaptive_parameters,
                 core.FVController_[n].n_adaptive_parameters) for n in NODES]
    except ImportError:
        return [(n, 2 * n + 1, 2) for n in NODES]


# ---------------------------------------------------------------------------------------------
# Measurements of the speed work: presets hot and cold against the floor, what the cold step
# waits for, the closed loop against the same loop in Numba, rt_loop's jitter beside the floor,
# and why the native build is slower at N = 7. New sections only (appended to the report).
# ---------------------------------------------------------------------------------------------

def report(cpp: dict, py: dict, load_before, load_after, command: str,
           native: dict | None = None, rt: dict | None = None,
           out: Path = ROOT / "BENCHMARKS.md", fig_dir: Path = FIG_DIR,
           notes: list[str] | None = None, extra: dict | None = None,
           when: _dt.datetime | None = None) -> str:
    figs = make_figures(cpp, py, fig_dir)
    bs, fv = step_table(cpp, "backstepping"), step_table(cpp, "fv")
    rbf = {(m["inputs"], m["nodes"], m.get("centres", "uniform")): m
           for m in cpp["measurements"] if m["group"] == "rbf"}
    model = {m["name"]: m for m in cpp["measurements"] if m["group"] == "model"}
    loops = {lp["controller"]: lp for lp in cpp["loops"] if lp.get("record", "all") == "all"}
    pyrows = {(r["controller"], r["nodes"]): r for r in py["steps"]}
    quick = cpp.get("quick") or py.get("quick")
    L: list[str] = []
    w = L.append
    w("# armctl benchmarks")
    w("")
    w("Generated by `bench/make_report.py` — do not edit by hand. Regenerate with")
    w("")
    w("```")
    w(command)
    w("```")
    w("")
    if quick:
        w("> **Quick mode**: few samples; these numbers only show that the harnesses run.")
        w("")
    w("## Machine")
    w("")
    w(f"- CPU: {cpu_model()} ({os.cpu_count()} logical CPUs visible)")
    w(f"- Compiler: {cpp.get('compiler', '?')}; flags: `{cpp.get('flags', '?')}` "
      f"(no `-march=native`: ARMCTL_NATIVE=OFF); Eigen {cpp.get('eigen')}, "
      f"SIMD in use: {cpp.get('simd')}")
    w(f"- Python {py.get('python')}, NumPy {py.get('numpy')}, Numba {py.get('numba')}; "
      f"armctl_core from `{_short_path(py.get('armctl_core_file'))}`")
    when = when or _dt.datetime.now(_dt.timezone.utc)  # the run's time, not the report's
    w(f"- Date (UTC): {when.strftime('%Y-%m-%d %H:%M')}")
    w(f"- Load average (1, 5, 15 min) before the run: {', '.join(f'{x:.2f}' for x in load_before)}"
      f"; after: {', '.join(f'{x:.2f}' for x in load_after)}. The machine is shared (other "
      "engineers compile on it): every figure is a median over repeats, which resists the "
      "noise, but absolute times on an idle machine would be lower and tails much shorter.")
    if py.get("loadavg"):
        w(f"- Load average at the end of the Python harness: "
          f"{', '.join(f'{x:.2f}' for x in py['loadavg'])}")
    w(f"- steady_clock overhead (median of an empty bracket): {fmt(cpp['clock_overhead_ns'])} ns")
    for note in notes or []:
        w(f"- {note}")
    w("")

    # ---------------------------------------------------------------- targets
    def g(d, n, key="median_ns", est="batch"):
        return d[n][est][key] if n in d else None

    def best(d, n):  # lowest per-round median: the figure with the least interference
        r = d[n].get("round_medians_ns") if n in d else None
        return min(r) if r else g(d, n)

    bs7, fv7, bs64, fv64 = g(bs, 7), g(fv, 7), g(bs, 64), g(fv, 64)
    slope_bs = (bs64 - bs7) / 57.0 if bs64 and bs7 else None
    slope_fv = (fv64 - fv7) / 57.0 if fv64 and fv7 else None
    bbs7, bfv7 = best(bs, 7), best(fv, 7)
    bslope_bs = (best(bs, 64) - bbs7) / 57.0 if 64 in bs and 7 in bs else None
    bslope_fv = (best(fv, 64) - bfv7) / 57.0 if 64 in fv and 7 in fv else None
    r7 = {k: pyrows.get((k, 7), {}) for k in ("backstepping", "fv")}
    w("## Speed targets and what was reached")
    w("")
    w("| target | reached | |")
    w("|---|---|---|")
    w(f"| FV step, N = 7: ≤ {T_FV7:.0f} ns | {fmt(fv7)} ns (best round {fmt(bfv7)}) | "
      f"{ok(fv7 <= T_FV7)} |")
    w(f"| backstepping step, N = 7: ≤ {T_BS7:.0f} ns | {fmt(bs7)} ns (best round {fmt(bbs7)}) | "
      f"{ok(bs7 <= T_BS7)} |")
    if slope_bs is not None and slope_fv is not None:
        w(f"| N = 64 vs 7: ≤ {T_PER_NODE:.0f} ns per extra node | backstepping "
          f"{fmt(slope_bs, 2)}, FV {fmt(slope_fv, 2)} ns/node (best rounds: "
          f"{fmt(bslope_bs, 2)}, {fmt(bslope_fv, 2)}) | "
          f"{ok(max(slope_bs, slope_fv) <= T_PER_NODE)} |")
    for kind in ("backstepping", "fv"):
        r = r7[kind]
        if r:
            w(f"| {kind} N = 7: C++ ≥ {T_NUMPY_RATIO:.0f}× faster than NumPy reference | "
              f"{fmt(r['ratio_reference_to_cpp'], 0)}× | "
              f"{ok(r['ratio_reference_to_cpp'] >= T_NUMPY_RATIO)} |")
            if "ratio_numba_to_cpp" in r:
                w(f"| {kind} N = 7: C++ ≥ {T_NUMBA_RATIO:.0f}× faster than Numba | "
                  f"{fmt(r['ratio_numba_to_cpp'], 2)}× (jitted loop); "
                  f"{fmt(r['ratio_numba_call_to_cpp'], 1)}× (Numba called per step) | "
                  f"{ok(r['ratio_numba_to_cpp'] >= T_NUMBA_RATIO)} |")
            w(f"| {kind} N = 7: Python call overhead ≤ {T_CALL_OVERHEAD:.0f} ns | "
              f"{fmt(r['call_overhead_ns'])} ns | "
              f"{ok(r['call_overhead_ns'] <= T_CALL_OVERHEAD)} |")
    for kind in ("backstepping", "fv"):
        lp = loops.get(kind)
        if lp:
            scale = 20.0 / lp["duration_s"]
            w(f"| {kind}: whole 20 s loop (20,000 steps, 80,000 RK4 substeps) ≤ {T_LOOP_MS:.0f} ms"
              f" | {fmt(lp['median_ms'] * scale, 2)} ms"
              + (" (scaled from the quick run)" if scale != 1 else "")
              + f" | {ok(lp['median_ms'] * scale <= T_LOOP_MS)} |")
    for kind, d in (("backstepping", bs), ("fv", fv)):
        if 7 in d:
            s = d[7]["single"]
            w(f"| {kind} N = 7: p99.99 over {s['samples']:,} individually timed steps ≤ "
              f"{T_P9999:.0f} ns | {fmt(s['p9999_ns'])} ns (max {fmt(s['max_ns'])}) | "
              f"{ok(s['p9999_ns'] <= T_P9999)} |")
    allocs = sum(m["allocations"] for m in cpp["measurements"]) + sum(
        lp["allocations"] for lp in cpp["loops"])
    calls = sum(m["calls"] for m in cpp["measurements"])
    w(f"| zero heap allocations per step | {allocs} allocations in {calls:,} timed calls and "
      f"{sum(lp['repeats'] for lp in cpp['loops'])} whole loops | {ok(allocs == 0)} |")
    w("")
    w("Step figures are the median of all samples pooled over the rounds; \"best round\" is "
      "the lowest per-round median, i.e. the step when nothing else shared the core (the "
      "per-round medians are often bimodal on this VM, consistent with another process sharing "
      "the physical core in some rounds). The verdict uses the pooled median.")
    w("")
    w("The p99.99 figures include one clock overhead per call and every preemption by the "
      "other processes on this shared machine; they bound the step's own tail from above.")
    w("")
    round_targets(w, cpp, py, rt, extra or {})
    closed_loop_section(w, py, extra or {})  # from this run's closed_loops rows (report_loop.py)
    n_joint_section(w, extra.get("n_joint"))  # the Panda run of this report (report_n_joint.py)
    closed_loop_notes(w)
    if rt and rt.get("measurements"):  # (a --rt-presets-only run has presets only)
        rbs, rfv = step_table(rt, "backstepping"), step_table(rt, "fv")
        w("Tails again with the benchmark at real-time priority (`chrt -f 10`, SCHED_FIFO), so "
          "other processes cannot preempt it; what remains is interrupts, the hypervisor "
          "(a virtual machine: generic CPU name, no hardware performance counters) and whatever "
          "shares the physical core:")
        w("")
        w("| step (SCHED_FIFO) | N | median (batch) | p99 | p99.99 | max |")
        w("|---|---|---|---|---|---|")
        for kind, d in (("backstepping", rbs), ("FV", rfv)):
            for n in (7, 64):
                if n in d:
                    b, s1 = d[n]["batch"], d[n]["single"]
                    w(f"| {kind} | {n} | {fmt(b['median_ns'])} | {fmt(s1['p99_ns'])} | "
                      f"{fmt(s1['p9999_ns'])} | {fmt(s1['max_ns'])} |")
        w("")

    # ---------------------------------------------------------------- C++
    w("## C++ benchmark (`armctl_bench`)")
    w("")
    w(f"{cpp.get('rounds', 1)} rounds over the whole set of measurements (round-robin), samples "
      "pooled over the rounds; `rounds` gives the lowest and highest per-round median, a "
      "direct view of how much the machine's load moved the figure during the run. ")
    w(f"Batch estimator: {cpp['batch_samples']:,} samples of {cpp['batch']} consecutive calls "
      "(two clock reads per sample, divided by the batch: the clock's cost per call is "
      f"~{fmt(cpp['clock_overhead_ns'] / cpp['batch'], 1)} ns). Per-call estimator "
      f"(steps only): {cpp['single_calls']:,} calls, each bracketed by its own clock reads. "
      "Warm-up before each measurement. Times in ns.")
    w("")
    w("| measurement | median | rounds | p99 | p99.99 | allocations |")
    w("|---|---|---|---|---|---|")
    for name in ("model_MCG", "forward_dynamics"):
        if name in model:
            b = model[name]["batch"]
            label = {"model_MCG": "model: trig + M, C, G",
                     "forward_dynamics": "model: forward dynamics (1) (one RK4 stage)"}[name]
            w(f"| {label} | {fmt(b['median_ns'])} | {spread(model[name])} | {fmt(b['p99_ns'])} | "
              f"{fmt(b['p9999_ns'])} | {model[name]['allocations']} |")
    for inputs, centres in ((8, "uniform"), (4, "uniform"), (8, "general"), (4, "general")):
        for n in NODES:
            m = rbf.get((inputs, n, centres))
            if m:
                b = m["batch"]
                label = "default centres" if centres == "uniform" else "general centres"
                w(f"| RBF S(x), In = {inputs}, N = {n}, {label} | {fmt(b['median_ns'])} | "
                  f"{spread(m)} | "
                  f"{fmt(b['p99_ns'])} | {fmt(b['p9999_ns'])} | {m['allocations']} |")
    w("")
    w("| step | N | median (batch) | rounds | median (per call) | p99 (per call) "
      "| p99.99 (per call) | max | allocations |")
    w("|---|---|---|---|---|---|---|---|---|")
    for kind, d in (("backstepping", bs), ("FV", fv)):
        for n in sorted(d):
            b, s = d[n]["batch"], d[n]["single"]
            w(f"| {kind} | {n} | {fmt(b['median_ns'])} | {spread(d[n])} | {fmt(s['median_ns'])} | "
              f"{fmt(s['p99_ns'])} | {fmt(s['p9999_ns'])} | {fmt(s['max_ns'])} | "
              f"{d[n]['allocations']} |")
    w("")
    w("| closed loop (N = 7) | records | simulated | periods | runs | median | per period "
      "| min | max | allocations | status |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for lp in cpp["loops"]:
        w(f"| {lp['controller']} | {lp.get('record', 'all')} | {fmt(lp['duration_s'], 0)} s | "
          f"{lp['periods']:,} | {lp['repeats']} | {fmt(lp['median_ms'], 2)} ms | "
          f"{fmt(lp['median_ms'] * 1e6 / lp['periods'])} ns | {fmt(lp['min_ms'], 2)} ms | "
          f"{fmt(lp['max_ms'], 2)} ms | {lp['allocations']} | {lp['status']} |")
    w("")
    w("`all`: everything `simulate_into` does per period when every signal is recorded: the "
      "controller step, the reference sample, recording 10 signals and the internals, the true "
      "disturbance f and lumped uncertainty μ, and 4 RK4 substeps (16 evaluations of the "
      "forward dynamics). `q,tau`: the same loop recording only q and τ (`record=['q', 'tau']` "
      "from Python; f, μ and the internals are then not computed). `zero`: the ZeroController "
      "(τ = 0, no work) recording q and τ, i.e. the plant's RK4 and the loop's bookkeeping "
      "alone.")
    w("")
    parts = {(lp["controller"], lp.get("record", "all")): lp["median_ms"] * 1e6 / lp["periods"]
             for lp in cpp["loops"]}
    if ("zero", "q,tau") in parts:
        z = parts[("zero", "q,tau")]
        txt = []
        for kind in ("backstepping", "fv"):
            d = bs if kind == "backstepping" else fv
            if (kind, "all") in parts and (kind, "q,tau") in parts:
                step = d[7]["batch"]["median_ns"] if 7 in d else float("nan")
                txt.append(f"{kind}: {fmt(parts[(kind, 'all')])} ns a period = plant "
                           f"{fmt(z)} + step {fmt(step)} (batch median above) + the rest "
                           f"{fmt(parts[(kind, 'q,tau')] - z - step)} (reference sample, the "
                           f"step in its loop context) + recording f, μ, the internals and "
                           "the other signals "
                           f"{fmt(parts[(kind, 'all')] - parts[(kind, 'q,tau')])}")
        w("Where a period goes (medians of the rows above): " + "; ".join(txt) + ".")
        w("")
    if native:
        nbs, nfv = step_table(native, "backstepping"), step_table(native, "fv")
        nloops = {lp["controller"]: lp for lp in native["loops"]
                  if lp.get("record", "all") == "all"}
        w("### Opt-in `-DARMCTL_NATIVE=ON` (`-march=native`), same run")
        w("")
        w(f"Flags `{native.get('flags')}`, SIMD in use: {native.get('simd')}. Not the default "
          "(the wheel must run on any x86-64); shown for what this CPU allows. Wider vectors "
          "pay off at large N; at small N the native build can be slower (seen here, not "
          "investigated further): measure before opting in.")
        w("")
        w("| | N | default median (ns) | native median (ns) |")
        w("|---|---|---|---|")
        for kind, d, nd in (("backstepping", bs, nbs), ("FV", fv, nfv)):
            for n in sorted(nd):
                w(f"| {kind} step | {n} | {fmt(g(d, n))} | {fmt(g(nd, n))} |")
        for kind, lp in nloops.items():
            w(f"| {kind} loop, {fmt(lp['duration_s'], 0)} s (ms) | 7 | "
              f"{fmt(loops[kind]['median_ms'], 2) if kind in loops else '–'} | "
              f"{fmt(lp['median_ms'], 2)} |")
        w("")

    # ---------------------------------------------------------------- Python
    w("## One step from Python, four implementations (`bench/bench_python.py`)")
    w("")
    w("All on the same inputs (`armctl_core.bench_inputs`), in one run; ns per step (median of "
      "repeats). `cpp` = `armctl_core.time_step` (C++ loop, GIL released); `core call` = "
      "`controller.step(t, q, qd, ref, dt)` once per step from a Python loop (float64 arrays, "
      "a `ReferenceSample`); `overhead` = core call − Python loop's own cost − cpp; `numba` = "
      "the step as scalar code jitted with Numba, looped inside Numba; `numba call` = the jitted "
      "step called once per step from Python; `reference` = `armctl.reference` (NumPy).")
    w("")
    w("| controller | N | cpp | core call | overhead | numba | numba call | reference "
      "| reference/cpp | numba/cpp |")
    w("|---|---|---|---|---|---|---|---|---|---|")
    for r in py["steps"]:
        w(f"| {r['controller']} | {r['nodes']} | {fmt(r['cpp_ns'])} | {fmt(r['core_call_ns'])} | "
          f"{fmt(r['call_overhead_ns'])} | {fmt(r.get('numba_ns'))} | "
          f"{fmt(r.get('numba_call_ns'))} | {fmt(r['reference_ns'])} | "
          f"{fmt(r['ratio_reference_to_cpp'], 0)}× | {fmt(r.get('ratio_numba_to_cpp'), 2)}× |")
    w("")
    w("The Numba kernel is the reference's algorithm as scalar code (the distance to each "
      "centre summed over the inputs, libm exp/sin/cos through LLVM); the C++ step also uses "
      "the uniform-centre distance and the vectorised exp/sin/cos of `fast_math.hpp`, so the "
      "ratio measures the fast path as a whole. The C++ RBF rows with general centres show "
      "what the distance shortcut alone is worth.")
    w("")
    for c in py.get("numba_check", []):
        w(f"- Numba kernel check ({c['controller']}, N = {c['nodes']}): largest relative "
          f"difference of its torques to the NumPy reference {c['max_rel_diff']:.1e}.")
    w("")
    w("| whole loop inside armctl_core.simulate (N = 7) | simulated | median | per period |")
    w("|---|---|---|---|")
    for lp in py["loops"]:
        w(f"| {lp['controller']} | {fmt(lp['duration_s'], 0)} s | {fmt(lp['median_ms'], 2)} ms | "
          f"{fmt(lp['per_period_ns'])} ns |")
    w("")
    w("`armctl_core.simulate` also allocates and fills the NumPy result arrays; the C++ "
      "`closed loop` row above is the loop alone.")
    w("")

    # ---------------------------------------------------------------- parameters
    w("## Adaptive parameters against N")
    w("")
    w("Backstepping adapts Ŵ (N×2) and θ̂: 2N + 1 scalars; FV adapts â and θ̂: 2, whatever "
      "N (Remark 2's \"reduces computational burden\"). The FV network's output is only used "
      "through φ = ‖S‖ + 1, so its cost is the N Gaussians, with no N×2 weight update.")
    w("")
    w("| N | backstepping | FV | backstepping step (ns) | FV step (ns) |")
    w("|---|---|---|---|---|")
    for n, b, f in adaptive_counts():
        w(f"| {n} | {b} | {f} | {fmt(g(bs, n))} | {fmt(g(fv, n))} |")
    w("")

    # ---------------------------------------------------------------- armctl paper
    if PAPER_MD.is_file():  # written by bench/bench_paper.py --md
        w("## The main job: `armctl paper` (`bench/bench_paper.py`)")
        w("")
        L.extend(PAPER_MD.read_text().rstrip("\n").splitlines())
        w("")

    # ---------------------------------------------------------------- figures
    w("## Figures")
    w("")
    for path in figs:
        rel = os.path.relpath(path, Path(out).resolve().parent)
        w(f"![{path.name}]({rel})")
        w("")

    # ---------------------------------------------------------------- method
    w("## What the fast path does")
    w("")
    w("- `fast_math.hpp`, `simd_exp.hpp`: sin/cos and exp evaluated for several arguments in "
      "one branch-free block, on AVX2 lanes when the CPU has them (chosen at run time, "
      "`simd_path.hpp`) else in the SSE2 loop the compiler vectorises, the same bits either "
      "way: Cody-Waite reduction and fdlibm's "
      "kernels, within ~2 ulp (sin/cos) and 1 ulp (exp) of libm — not a low-precision "
      "approximation; results stay within 1e-12 of the NumPy reference. "
      "`-DARMCTL_LIBM_TRIG` / `-DARMCTL_LIBM_EXP` route them back to libm.")
    w("- `arm_trig`: cos q1, cos(q1+q2), sin q2, cos q2 once per step, in one call; M, C, G "
      "share them.")
    w("- `RbfNetwork::evaluate`: centres stored node-major and padded to whole packets, so "
      "‖x − c_j‖² is accumulated for all nodes at once, then one vectorised exp block. When "
      "every centre has equal coordinates (c_j = v_j·1, the default spread that "
      "the controllers and these benchmarks use), ‖x − c_j‖² = ‖x‖² + v_j(In v_j − 2Σx_i) "
      "costs two operations per node; other centres take the general path (the `general "
      "centres` rows above).")
    w("- `rk4_step`: the time-dependent disturbance f_d is evaluated once per distinct stage "
      "time (stages 2 and 3 share t + h/2), the three times in one sin/cos call.")
    w("- Python call path: float64 contiguous arrays and Python floats are read directly.")
    w("")
    simd_section(w, extra or {})
    preset_sections(w, cpp, py, rt, native, extra or {})
    return "\n".join(L) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default=str(ROOT / "build" / "bench"),
                    help="where armctl_bench is (or is built)")
    ap.add_argument("--cpp-json", help="read the C++ results from this file instead")
    ap.add_argument("--py-json", help="read the Python results from this file instead")
    ap.add_argument("--native-build-dir",
                    help="also run armctl_bench built with -DARMCTL_NATIVE=ON here (opt-in)")
    ap.add_argument("--native-json", help="read the ARMCTL_NATIVE=ON C++ results from here")
    ap.add_argument("--rt", action="store_true",
                    help="also run armctl_bench under SCHED_FIFO (chrt -f 10) for the tails")
    ap.add_argument("--rt-json", help="read the SCHED_FIFO C++ results from here")
    ap.add_argument("--rt-presets-only", action="store_true",
                    help="with --rt: run only the preset group under SCHED_FIFO (shorter)")
    ap.add_argument("--cachegrind", action="store_true",
                    help="count each preset's instructions, D1 misses and mispredictions "
                         "with valgrind --tool=cachegrind (what the cold step waits for)")
    ap.add_argument("--rt-loop", action="store_true",
                    help="also run examples/rt_loop (hardened FV, backstepping) beside its floor")
    ap.add_argument("--codegen-probe", action="store_true",
                    help="run bench/codegen_probe.cpp in the default and native builds")
    ap.add_argument("--exp-kernels", action="store_true",
                    help="run bench/exp_kernels.cpp (the exp kernels beside SLEEF)")
    ap.add_argument("--closed-loop-callgrind", action="store_true",
                    help="count the instructions a control period of bench/closed_loop_bench.cpp"
                         " with valgrind --tool=callgrind (skipped when valgrind is missing)")
    ap.add_argument("--closed-loop-callgrind-against", metavar="INCLUDE_DIR",
                    help="with --closed-loop-callgrind: also count them against another "
                         "checkout's cpp/include (a before/after column)")
    ap.add_argument("--n-joint", action="store_true",
                    help="also build and run armctl_bench_pinocchio (the Panda, needs Pinocchio)"
                         " and count its instructions (bench/report_n_joint.py)")
    ap.add_argument("--n-joint-build-dir", default="build/bench-pin",
                    help="with --n-joint: its build dir, configured with Pinocchio required")
    ap.add_argument("--closed-loop-only", action="store_true",
                    help="only the closed-loop section (bench_python.closed_loop_rows and, "
                         "with --closed-loop-callgrind, callgrind), written to --out")
    ap.add_argument("--closed-loop-rounds", type=int, default=None,
                    help="rounds of --closed-loop-only (default 3 with --quick, else 15)")
    ap.add_argument("--extra-json", help="read the cachegrind / rt_loop / probe results here")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "BENCHMARKS.md"))
    ap.add_argument("--fig-dir", default=str(FIG_DIR), help="where the PNGs go")
    ap.add_argument("--note", action="append", default=[],
                    help="a line added under Machine (repeatable), e.g. what other runs showed")
    args = ap.parse_args(argv)
    if args.closed_loop_only:  # the closed-loop section alone (bench/report_loop.py)
        return closed_loop_only_main(args)
    load_before = os.getloadavg()
    build = Path(args.build_dir)
    cpp = json.loads(Path(args.cpp_json).read_text()) if args.cpp_json else run_cpp(
        build, args.quick)
    py = json.loads(Path(args.py_json).read_text()) if args.py_json else run_py(
        args.quick, build / "bench_python.json" if build.exists() else Path("bench_python.json"))
    native = None
    if args.native_json:
        native = json.loads(Path(args.native_json).read_text())
    elif args.native_build_dir:
        native = run_cpp(Path(args.native_build_dir), args.quick, native=True)
    rt = None
    if args.rt_json:
        rt = json.loads(Path(args.rt_json).read_text())
    elif args.rt:
        rt = run_cpp(build, args.quick, rt=True, presets_only=args.rt_presets_only)
    extra: dict = {}
    if args.extra_json:
        extra = json.loads(Path(args.extra_json).read_text())
    else:
        if args.cachegrind:
            extra["cachegrind"] = run_cachegrind(build)
        if args.rt_loop:
            extra["rt_loop"] = run_rt_loop(build)
        if args.codegen_probe:
            nd = Path(args.native_build_dir) if args.native_build_dir else None
            extra["codegen"] = run_codegen_probes(build, nd)
        if args.exp_kernels:
            extra["exp_kernels"] = run_exp_kernels(build)
        if args.n_joint:
            extra["n_joint"] = run_n_joint(Path(args.n_joint_build_dir))
        if args.closed_loop_callgrind:
            against = args.closed_loop_callgrind_against
            extra["closed_loop_callgrind"] = run_closed_loop_callgrind(
                Path(against) if against else None)
        if extra and build.exists():
            (build / "bench_extra.json").write_text(json.dumps(extra, indent=2) + "\n")
    load_after = os.getloadavg()
    if args.cpp_json and cpp.get("loadavg_start"):  # report the loads of the run, not of now
        load_before = cpp["loadavg_start"]
        load_after = py.get("loadavg") or cpp.get("loadavg_end") or load_after
    cmd = "PYTHONPATH=build/<dir>:python python3 bench/make_report.py --build-dir build/<dir>"
    if args.native_build_dir or args.native_json:
        cmd += " --native-build-dir build/<dir>-native"
    if args.rt or args.rt_json:  # presets only also when read back from --rt-json
        cmd += " --rt" + (" --rt-presets-only" if args.rt_presets_only or not (rt or {}).get(
            "measurements") else "")
    for flag, key in (("--cachegrind", "cachegrind"), ("--rt-loop", "rt_loop"),
                      ("--codegen-probe", "codegen"), ("--exp-kernels", "exp_kernels"),
                      ("--closed-loop-callgrind", "closed_loop_callgrind"),
                      ("--n-joint", "n_joint")):
        if extra.get(key):
            cmd += " " + flag
    text = report(cpp, py, load_before, load_after, cmd, native, rt, Path(args.out),
                  Path(args.fig_dir).resolve(), args.note, extra,
                  _dt.datetime.fromtimestamp(Path(args.cpp_json).stat().st_mtime,
                                             _dt.timezone.utc) if args.cpp_json else None)
    Path(args.out).write_text(text)
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
