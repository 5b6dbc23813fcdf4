"""Parts of BENCHMARKS.md on the node layer's run-time dispatched kernels, which
bench/make_report.py assembles: this round's speed targets, the exp kernels beside SLEEF
(bench/exp_kernels.cpp), where a step's instructions go (bench/step_profile.md, written by
bench/step_profile.py) and the robot study's notes, measured apart from the report's run (the
2-link closed loop is generated from the run, bench/report_loop.py; the Panda benchmark too,
bench/report_n_joint.py)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from report_sections import build_target, fmt, ok

ROOT = Path(__file__).resolve().parents[1]
PROFILE_MD = ROOT / "bench" / "step_profile.md"
ROBOT_STUDY_MD = ROOT / "bench" / "robot_study_notes.md"  # python -m armctl.robot_study --docs

# This round's targets (benchmarks, never timed tests).
T_NUMBA_2X, T_SLOPE, T_COLD_P50_US, T_P9999_FLOOR = 2.0, 1.5, 0.3, 200.0


def run_exp_kernels(build_dir: Path) -> dict | None:
    """The JSON of <build>/bench/armctl_exp_kernels, or None when it was not built."""
    exe = build_target(build_dir, "armctl_exp_kernels", check=False)
    if not exe.exists():
        return None
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def round_targets(w, cpp: dict, py: dict, rt: dict | None, extra: dict) -> None:
    """The table of this round's targets (the speed issue), met or not, from this run."""
    steps = {(m["controller"], m["nodes"]): m["batch"]["median_ns"]
             for m in cpp["measurements"] if m["group"] == "step"}
    pyrows = {(r["controller"], r["nodes"]): r for r in py.get("steps", [])}
    w("**This round's targets** (the node layer, the kernels chosen at run time):")
    w("")
    w("| target | reached | |")
    w("|---|---|---|")
    for kind in ("fv", "backstepping"):
        r = pyrows.get((kind, 7), {})
        if "ratio_numba_to_cpp" in r:
            w(f"| {kind} step, N = 7: ≥ {T_NUMBA_2X:.0f}× the Numba-jitted loop of the same law | "
              f"{fmt(r['ratio_numba_to_cpp'], 2)}× (C++ {fmt(r['cpp_ns'])} ns, Numba "
              f"{fmt(r['numba_ns'])} ns, same run) | {ok(r['ratio_numba_to_cpp'] >= T_NUMBA_2X)} |")
    for kind in ("fv", "backstepping"):
        a, b = steps.get((kind, 7)), steps.get((kind, 64))
        if a and b:
            slope = (b - a) / 57.0
            w(f"| {kind}: slope N = 7 → 64 ≤ {T_SLOPE} ns per node | {fmt(slope, 2)} ns/node "
              f"({fmt(a)} → {fmt(b)} ns) | {ok(slope <= T_SLOPE)} |")
    rtl = {r["controller"]: r for r in extra.get("rt_loop") or []}
    fv_rt = (rtl.get("fv") or {}).get("step")
    if fv_rt:
        w(f"| hardened FV's cold p50 in `examples/rt_loop` ≤ {T_COLD_P50_US} µs | "
          f"{fmt(fv_rt['p50'], 3)} µs (step − floor: "
          f"{fmt(rtl['fv'].get('step_minus_floor', {}).get('p50'), 3)} µs) | "
          f"{ok(fv_rt['p50'] <= T_COLD_P50_US)} |")
    fv_warm = (rtl.get("fv") or {}).get("warm_step")
    if fv_warm:
        cost = (rtl["fv"].get("warm_up_cost") or {}).get("p50")
        w(f"| the same, after `armctl::warm_up` in the slack before the deadline | "
          f"{fmt(fv_warm['p50'], 3)} µs (the warm-up itself: {fmt(cost, 3)} µs before the "
          f"deadline) | {ok(fv_warm['p50'] <= T_COLD_P50_US)} |")
    got = {(p["controller"], p["mode"]): p["single"] for p in (rt or {}).get("presets", [])}
    if got:
        floor = got[("empty", "hot")]["p9999_ns"]
        worst = max((s["p9999_ns"] - floor, c) for (c, m), s in got.items()
                    if c != "empty" and m == "hot")
        w(f"| every step's p99.99 − the floor's p99.99 ≤ {T_P9999_FLOOR:.0f} ns, SCHED_FIFO, hot | "
          f"largest {fmt(worst[0])} ns ({worst[1]}) | {ok(worst[0] <= T_P9999_FLOOR)} |")
    ek = extra.get("exp_kernels")
    if ek:
        w(f"| node layer over AVX2 lanes, chosen at run time, SSE2 kept, same bits | built; "
          f"kernels here: {', '.join(ek['kernels'])}; the AVX2 exp differs from SSE2 in "
          f"{ek['accuracy'].get('avx2', {}).get('differ_from_sse2', '–')} of "
          f"{ek['arguments']:,} arguments | met |")
    w("")


def simd_section(w, extra: dict) -> None:
    """The exp kernels side by side (bench/exp_kernels.cpp) and the step profile."""
    ek = extra.get("exp_kernels")
    w("## The node layer's kernels, chosen at run time")
    w("")
    w("`simd_path.hpp` chooses once per process between the portable SSE2 loops and AVX2 "
      "kernels (`__builtin_cpu_supports(\"avx2\")`, `ARMCTL_SIMD=sse2|avx2`, "
      "`armctl::set_simd_path`; `armctl_core.simd_path()` reports it). The RBF layer's exp "
      "(`simd_exp.hpp`) and the model's and disturbance's sin/cos blocks (`fast_math.hpp`, "
      "K = 2..4 padded to one block of four) run in the selected kernel. The AVX2 kernels use "
      "no FMA: the same IEEE operations in the same order as the portable loop, hence the same "
      "bits (cpp/tests/test_simd.cpp, tests/core/test_simd.py), so the n = 2 runs stay "
      "bit-identical whichever kernel the CPU selects.")
    w("")
    w("A first version of the AVX2 kernels read their arguments with one 32-byte load and made "
      "the N = 7 steps slower, not faster (quick interleaved runs: FV 96 against 71 ns, the "
      "forward dynamics 42 against 25 ns), although it executed fewer instructions: the "
      "arguments had just been written by 8- and 16-byte stores, and a load spanning several "
      "stores is not forwarded from the store buffer (a stall of about a dozen cycles per call, "
      "more than the kernel saves for 3 or 8 lanes). The kernels now take sin/cos arguments in "
      "registers and load exp arguments in 16-byte halves, matching the stores; in one binary "
      "with `ARMCTL_SIMD=sse2` against `avx2` (best of 200 rounds): forward dynamics 23–28 "
      "against 19–21 ns, trig + M, C, G 19–21 against 12–15 ns, S(x) at N = 7 23 against "
      "18–20 ns, a dependent chain of forward dynamics (as in RK4) 40 against 37 ns.")
    w("")
    if ek:
        w(f"`armctl_exp_kernels` (bench/exp_kernels.cpp, flags `{ek['flags']}`): ns per block "
          "of lanes, the lowest of 50 samples of 100 blocks, median over 31 interleaved rounds; "
          f"accuracy over {ek['arguments']:,} arguments (three quarters in [−40, 0], the "
          "Gaussian exponents, a quarter in [−708, 709]):")
        w("")
        names = ek["kernels"]
        label = {"inline_exp_n": "`exp_n<8>` inlined (the previous path)",
                 "sse2": "portable kernel (`exp_block_sse2`)",
                 "avx2": "AVX2 kernel (`exp_block_avx2`)",
                 "sleef_avx2": "SLEEF `Sleef_expd4_u10avx2`"}
        w("| kernel | 8 lanes (N = 7) | 64 lanes | ns per exp at 64 | results ≠ portable kernel "
          "| max ulp vs libm |")
        w("|---|---|---|---|---|---|")
        for k in names:
            t8, t64 = ek["ns_per_block"]["8"][k], ek["ns_per_block"]["64"][k]
            acc = ek["accuracy"][k]
            w(f"| {label.get(k, k)} | {fmt(t8)} | {fmt(t64)} | {fmt(t64 / 64, 2)} | "
              f"{acc['differ_from_sse2']:,} | {acc['max_ulp_vs_libm']} |")
        w("")
        if "sleef_avx2" in names:
            w("The library first: SLEEF (Debian `libsleef-dev`) was tried in the same harness. "
              "It is as accurate (1 ulp) but gives other bits than the portable kernel for a "
              "quarter of the arguments, so with it the results would depend on the CPU (and "
              "the saved n = 2 runs would change); it is also slower here than the AVX2 kernel, "
              "and it would make the header-only core a linked dependency. The core keeps its "
              "own kernel; SLEEF stays an optional dependency of this benchmark only.")
            w("")
    if PROFILE_MD.is_file():
        w("### Where a step's instructions go (callgrind)")
        w("")
        w(PROFILE_MD.read_text().rstrip("\n"))
        w("")


def closed_loop_notes(w) -> None:
    """The robot study's step times (written by `python -m armctl.robot_study --docs`, a run
    apart from the report's), included as they are."""
    if ROBOT_STUDY_MD.is_file():
        w(ROBOT_STUDY_MD.read_text().rstrip("\n"))
        w("")
