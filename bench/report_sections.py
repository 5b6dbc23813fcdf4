"""Parts of BENCHMARKS.md that bench/make_report.py assembles: the formatting helpers, the
runs of the extra tools (cachegrind, examples/rt_loop, the code-generation probe) and the
sections on every preset hot and cold, the closed loop against Numba, rt_loop and the native
build."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def build_target(build_dir: Path, target: str, native: bool = False, check: bool = True,
                 extra: list[str] | None = None) -> Path:
    """``<build_dir>/bench/<target>`` built from the current tree: the build dir is configured
    (Release, the benchmarks only; ``-DARMCTL_NATIVE=ON`` with ``native``) when it has no
    CMakeCache.txt yet, and ``cmake --build`` runs every time, so a binary left from an older
    checkout is rebuilt from today's headers instead of being measured (a no-op when it is up
    to date). With ``check=False`` a failed build is not an error (the caller skips what the
    missing binary would have measured); ``extra`` are further ``-D`` options of the
    configure step."""
    if not (build_dir / "CMakeCache.txt").exists():
        gen = ["-G", "Ninja"] if shutil.which("ninja") else []
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), *gen,
                        "-DCMAKE_BUILD_TYPE=Release", "-DARMCTL_BUILD_BENCH=ON",
                        "-DARMCTL_BUILD_PYTHON=OFF", "-DARMCTL_BUILD_TESTS=OFF",
                        f"-DARMCTL_NATIVE={'ON' if native else 'OFF'}", *(extra or [])],
                       check=True)
    subprocess.run(["cmake", "--build", str(build_dir), "--target", target, "-j", "2"],
                   check=check)
    return build_dir / "bench" / target


def _short_path(p) -> str:
    """A path as the report may print it: relative to the repository, else the file name only
    (no absolute path of the machine that ran the benchmark)."""
    if not p:
        return "?"
    try:
        return str(Path(p).resolve().relative_to(ROOT))
    except ValueError:
        return Path(p).name


def fmt(x, nd=1) -> str:
    """A number of the report: "–" for a missing one, thousands separated, `nd` decimals
    below 1e5 and none from there on."""
    if x is None:
        return "–"
    return f"{x:,.0f}" if abs(x) >= 1e5 else f"{x:,.{nd}f}"


def spread(m: dict) -> str:
    r = m.get("round_medians_ns") or []
    return f"{fmt(min(r))}–{fmt(max(r))}" if len(r) > 1 else "–"


def ok(cond: bool) -> str:
    return "met" if cond else "**not met**"


#: Heading, introduction and table header of the sections written by table_section.
TABLE_SECTIONS = {
    "rt_loop": (
        "`examples/rt_loop` beside the floor",
        "Each run first drives the same loop (sleep to an absolute deadline, reference, timed "
        "step, 4 RK4 substeps of the plant) with the empty function for the same time, then "
        "with the controller; µs. In both runs blocks of 250 periods alternate between the "
        "plain loop and the warm-up mode (`--warm-up-us`, default 100: sleep to the deadline "
        "− 100 µs, `armctl::warm_up` on a scratch copy of the controller with the last sample, "
        "spin on the clock to the deadline, then the timed step), so both modes see the same "
        "machine for the same time; the warm-up mode's wake-up jitter is measured after the "
        "spin. Setup: {setup}.",
        ["controller", "what", "p50", "p99", "p99.9", "max"]),
}


def table_section(w, title: str, intro: str, header: list[str], rows: list[list[str]]) -> None:
    """Writes one section of the page through `w`: its heading, an introduction and a
    Markdown table (header cells, then one list of cells per row)."""
    w(f"## {title}")
    w("")
    w(intro)
    w("")
    w("| " + " | ".join(header) + " |")
    w("|" + "---|" * len(header))
    for r in rows:
        w("| " + " | ".join(r) + " |")
    w("")


def _rt_loop_rows(rtl: list[dict]) -> list[list[str]]:
    """The cells of the rt_loop table: per controller its jitter, step and floor quantiles, in
    the plain mode and (when run) in the warm-up mode, and the warm-up's own cost."""
    what = (("jitter", "wake-up jitter (wake − deadline)"),
            ("floor_jitter", "wake-up jitter, floor run"), ("step", "step time"),
            ("floor_step", "empty step time (floor)"), ("step_minus_floor", "step − floor"))
    rows = []
    for r in rtl:
        name = "FV, hardened preset" if r["controller"] == "fv" else r["controller"]
        for prefix, mode in (("", "plain: "), ("warm_", "warm-up: ")):
            for key, label in what:
                q = r.get(prefix + key)
                if q:
                    nd = 2 if "jitter" in key else 3
                    rows.append([name, mode + label, *(fmt(q.get(k), nd)
                                                       for k in ("p50", "p99", "p99.9", "max"))])
        q = r.get("warm_up_cost")
        if q:
            late = r.get("warm_late")
            rows.append([name, "warm-up: the warm-up's own cost"
                         + (f" (ended after the deadline in {late[0]} of {late[1]} periods)"
                            if late else ""),
                         *(fmt(q.get(k), 3) for k in ("p50", "p99", "p99.9", "max"))])
    return rows


def step_table(cpp: dict, kind: str) -> dict:
    return {m["nodes"]: m for m in cpp["measurements"]
            if m["group"] == "step" and m["controller"] == kind}


PRESET_LABELS = {
    "empty": "empty function (the floor)",
    "backstepping": "backstepping (paper)",
    "backstepping_observer": "backstepping + observer",
    "fv": "FV (paper)",
    "fv_observer": "FV + observer",
    "fv_hardened": "FV hardened (`FVParams::hardened(dt)`)",
    "fv_hardened_no_observer": "FV hardened, observer off",
    "pd": "PD",
    "computed_torque": "computed torque",
}
MODE_LABELS = {"hot": "hot", "sleep": "cold: 1 ms sleep",
               "sleep_warm": "cold: 1 ms sleep + warm-up",
               "sleep_data": "cold: 1 ms sleep + copy only", "evict": "cold: L1+L2 evicted"}


def run_cachegrind(build_dir: Path, presets=("backstepping", "fv", "fv_hardened", "pd",
                                             "computed_torque"), calls: int = 200) -> dict | None:
    """Per-call instructions, D1 misses and mispredicted branches of each preset minus the empty
    function's, from two cachegrind runs (calls and 2 calls) in evict mode (set-up cancels)."""
    if not shutil.which("valgrind"):
        return None
    exe = build_target(build_dir, "armctl_bench")
    if not exe.exists():
        return None
    out_dir = build_dir / "cachegrind"
    out_dir.mkdir(exist_ok=True)

    def counts(name: str, n: int) -> dict:
        f = out_dir / f"cg.{name}.{n}"
        subprocess.run(["valgrind", "--tool=cachegrind", "--cache-sim=yes", "--branch-sim=yes",
                        f"--cachegrind-out-file={f}", str(exe), "--probe", name, "evict", str(n)],
                       check=True, capture_output=True)
        ev = summ = None
        for line in f.read_text().splitlines():
            if line.startswith("events:"):
                ev = line.split()[1:]
            elif line.startswith("summary:"):
                summ = [int(x) for x in line.split()[1:]]
        return dict(zip(ev or [], summ or []))

    base = {n: counts("empty", n) for n in (calls, 2 * calls)}
    rows = []
    for p in presets:
        c = {n: counts(p, n) for n in (calls, 2 * calls)}

        def per_call(*keys, c=c):
            return sum(((c[2 * calls][k] - c[calls][k]) - (base[2 * calls][k] - base[calls][k]))
                       for k in keys) / calls

        rows.append({"controller": p, "instructions": per_call("Ir"),
                     "data_accesses": per_call("Dr", "Dw"),
                     "d1_misses": per_call("D1mr", "D1mw"),
                     "branch_mispredicts": per_call("Bcm", "Bim"),
                     "code_lines": c[calls]["I1mr"] - base[calls]["I1mr"]})
    return {"calls": calls, "rows": rows}


def run_rt_loop(build_dir: Path, seconds: float = 3.0) -> list[dict]:
    """examples/rt_loop (hardened FV, backstepping), each after its floor run; parsed output."""
    exe = build_target(build_dir, "armctl_rt_loop")
    rows = []
    for ctrl in ("fv", "backstepping"):
        p = subprocess.run([str(exe), "--seconds", str(seconds), "--controller", ctrl],
                           capture_output=True, text=True)
        rows.append(parse_rt_loop(p.stdout, ctrl, p.returncode))
    return rows


def parse_rt_loop(text: str, ctrl: str, returncode: int = 0) -> dict:
    """rt_loop's output as a dict: per quantile line a dict p50/p99/p99.9/max (µs) under its
    key; the warm-up mode's lines under the same keys prefixed `warm_`, the warm-up's cost
    under `warm_up_cost`, and how often it ended after the deadline as `warm_late` = [late,
    periods]."""
    row: dict = {"controller": ctrl, "returncode": returncode, "setup": []}
    keys = {"period jitter (wake-up - deadline)": "jitter", "step time": "step",
            "floor: period jitter with the empty step": "floor_jitter",
            "floor: empty step time": "floor_step", "step time minus floor": "step_minus_floor"}
    keys.update({"warm-up mode: " + k: "warm_" + v for k, v in list(keys.items())})
    keys["warm-up mode: warm-up cost"] = "warm_up_cost"
    late = re.compile(r"warm-up mode: warm-up ended after the deadline in (\d+) of (\d+)")
    for line in text.splitlines():
        if line.startswith(("mlockall", "SCHED_FIFO", "real-time", "vector kernels")):
            row["setup"].append(line.strip())
        for prefix, key in keys.items():
            if line.startswith(prefix + " us:"):
                parts = line.split("us:", 1)[1].split()
                row[key] = {parts[i]: float(parts[i + 1]) for i in range(0, len(parts) - 1, 2)}
        m = late.match(line)
        if m:
            row["warm_late"] = [int(m.group(1)), int(m.group(2))]
        if line.startswith("result:"):
            row["result"] = line.split(":", 1)[1].strip()
    return row


def run_codegen_probes(build_dir: Path, native_dir: Path | None) -> list[dict]:
    rows = []
    for d, name in ((build_dir, "armctl_codegen_probe"), (native_dir, "armctl_codegen_probe"),
                    (native_dir, "armctl_codegen_probe_noavx512")):
        if d is None:
            continue
        exe = build_target(d, name, native=d is native_dir)
        rows.append(json.loads(subprocess.run([str(exe)], capture_output=True, text=True,
                                              check=True).stdout))
    return rows


def preset_sections(w, cpp: dict, py: dict, rt: dict | None, native: dict | None,
                    extra: dict) -> None:
    def table(d: dict, title: str) -> None:
        got = {(p["controller"], p["mode"]): p for p in d.get("presets", [])}
        if not got:
            return
        w(f"#### {title}")
        w("")
        w("| controller | bytes | mode | calls | p50 | p99 | p99.99 | max | p50 − floor "
          "| p99 − floor | p99.99 − floor | matched floor p50 | p99 − matched | "
          "p99.99 − matched | allocations |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for ctrl in PRESET_LABELS:
            for mode in MODE_LABELS:
                p = got.get((ctrl, mode))
                if p is None:
                    continue
                s, f = p["single"], got[("empty", mode)]["single"]
                diff = ("–", "–", "–") if ctrl == "empty" else tuple(
                    fmt(s[k] - f[k]) for k in ("median_ns", "p99_ns", "p9999_ns"))
                mf = p.get("matched_floor")
                md = ("–", "–", "–") if not mf or ctrl == "empty" else (
                    fmt(mf["median_ns"]), fmt(s["p99_ns"] - mf["p99_ns"]),
                    fmt(s["p9999_ns"] - mf["p9999_ns"]))
                w(f"| {PRESET_LABELS[ctrl]} | {p['object_bytes']} | {MODE_LABELS[mode]} | "
                  f"{p['calls']:,} | {fmt(s['median_ns'])} | {fmt(s['p99_ns'])} | "
                  f"{fmt(s['p9999_ns'])} | {fmt(s['max_ns'])} | {diff[0]} | {diff[1]} | "
                  f"{diff[2]} | {md[0]} | {md[1]} | {md[2]} | {p['allocations']} |")
        w("")
        warm = [(c, got[(c, "sleep_warm")]) for c in PRESET_LABELS
                if c != "empty" and "warm_up" in got.get((c, "sleep_warm"), {})]
        if warm:
            w(f"The warm-up's own cost in the `{MODE_LABELS['sleep_warm']}` rows (timed apart, "
              "in the slack, ns; it replaces the step's cold misses there): "
              + "; ".join(f"{PRESET_LABELS[c]} p50 {fmt(p['warm_up']['median_ns'])}, p99 "
                          f"{fmt(p['warm_up']['p99_ns'])}" for c, p in warm) + ".")
            w("")

    if not cpp.get("presets"):
        return
    w("## Every controller and preset, hot and cold, against the floor")
    w("")
    w("N = 7, paper gains unless named; each call bracketed by its own two `steady_clock` reads "
      "(per-call times in ns, pooled over the rounds; the clock reads are inside every figure, "
      "the floor's included). Modes: **hot** = calls back to back; **cold: 1 ms sleep** = "
      "before each call the thread sleeps to the next absolute 1 ms deadline "
      "(`clock_nanosleep`, as `examples/rt_loop` lives); **cold: L1+L2 evicted** = before each "
      f"call a {cpp.get('evict_bytes', 0) / 2**20:.0f} MiB buffer (twice L2) is written line "
      "by line (the L3 this VM reports, 480 MiB, is too large to evict per call). The **floor** "
      "is an empty function (same signature, not inlined) through the same harness, mode and "
      "scheduling in the same run; `− floor` columns subtract the floor's quantile from the "
      "step's. **cold: 1 ms sleep + warm-up** = the same 1 ms deadlines, but the thread "
      "sleeps to the deadline − 100 µs, runs `armctl::warm_up` (`armctl/warm_up.hpp`: a "
      "scratch copy of the controller stepped on the last sample, result discarded; the live "
      "controller is only read), spins on the clock to the deadline and only then times the "
      "step — what `examples/rt_loop --warm-up-us` does. The warm-up does not make the step "
      "cheaper: it moves the cold misses out of the measurement → torque latency into the "
      "slack before the deadline, at the cost stated under each table. **cold: 1 ms sleep + "
      "copy only** = the same, but the warm-up only copies the live controller into the "
      "scratch (the object's data lines come back; its code, the iTLB and the predictors stay "
      "cold), which splits the cold loss into data and the rest. **Matched floor** "
      "(hot rows): a busy loop of dependent integer multiply-adds (no memory traffic, not "
      "inlined), calibrated in the same run to the step's median, called right after every "
      "step (A B A B) so both see the same interruptions. The empty floor (~20 ns) answers "
      "\"what does the harness cost\"; an interrupt lands inside a call with a probability "
      "that grows with the call's duration, so a 100 ns step collects interruptions a 20 ns "
      "call mostly escapes, and its `− floor` tail counts them as the step's. The matched "
      "floor collects the same share, so `− matched` is what the step adds beyond any call of "
      "its length (cache or TLB misses, branch mispredictions, its own data); a negative value "
      "means the busy loop's tail was the larger. `bytes` = `sizeof` the controller object "
      "(parameters, state, last output). With a few thousand cold samples the p99.99 is close "
      "to the maximum: read it as an upper figure.")
    w("")
    table(cpp, "Default scheduler (CFS), shared machine")
    if rt:
        table(rt, "SCHED_FIFO (`chrt -f 10`), same binary, run right after")
        got = {(p["controller"], p["mode"]): p for p in rt.get("presets", [])}
        if got:
            worst = max(((p["single"]["p9999_ns"] - got[("empty", m)]["single"]["p9999_ns"], c, m)
                         for (c, m), p in got.items() if c != "empty" and m == "hot"),
                        default=None)
            worst_m = max(((p["single"]["p9999_ns"] - p["matched_floor"]["p9999_ns"], c)
                           for (c, m), p in got.items()
                           if c != "empty" and m == "hot" and p.get("matched_floor")),
                          default=None)
            fv_cold = got.get(("fv_hardened", "sleep"))
            fv_warm = got.get(("fv_hardened", "sleep_warm"))
            if worst:
                w(f"Under SCHED_FIFO, hot, the largest p99.99 − floor is {fmt(worst[0])} ns "
                  f"({PRESET_LABELS[worst[1]]}; the issue's bound: ≤ 200 ns "
                  f"{'— met' if worst[0] <= 200 else '— **not met**'}). "
                  + (f"Against each step's matched floor the largest p99.99 difference is "
                     f"{fmt(worst_m[0])} ns ({PRESET_LABELS[worst_m[1]]}; "
                     f"{'≤' if worst_m[0] <= 200 else '>'} 200 ns). " if worst_m else "")
                  + (f"The hardened FV's cold (sleep) p50 here is "
                     f"{fmt(fv_cold['single']['median_ns'])} ns (bound for rt_loop: ≤ 300 ns)"
                     if fv_cold else "")
                  + (f"; after a warm-up in the slack it is "
                     f"{fmt(fv_warm['single']['median_ns'])} ns "
                     f"({'met' if fv_warm['single']['median_ns'] <= 300 else 'not met'}), the "
                     f"warm-up itself costing {fmt(fv_warm['warm_up']['median_ns'])} ns before "
                     "the deadline." if fv_warm and fv_warm.get("warm_up") else "."))
                w("")

    cg = extra.get("cachegrind")
    w("### What the cold step waits for")
    w("")
    if cg:
        w(f"This VM exposes no hardware performance counters (`perf stat -e instructions true` "
          "reports them as not supported), so the step's footprint was counted with "
          "`valgrind --tool=cachegrind --cache-sim=yes --branch-sim=yes` on "
          f"`armctl_bench --probe PRESET evict {cg['calls']}` and `... {2 * cg['calls']}` "
          "(eviction between calls; per call = difference of the two runs, minus the same "
          "difference for the empty function). Cachegrind simulates the caches and a simple "
          "branch predictor; its counts are exact for the instructions and the lines touched.")
        w("")
        w("| controller | instructions / call | data accesses / call | D1 misses / cold call "
          "(lines, 64 B) | mispredicted branches / call | code lines (I1 misses of the whole "
          "run) |")
        w("|---|---|---|---|---|---|")
        for r in cg["rows"]:
            w(f"| {PRESET_LABELS.get(r['controller'], r['controller'])} | "
              f"{fmt(r['instructions'], 0)} | {fmt(r['data_accesses'], 0)} | "
              f"{fmt(r['d1_misses'], 1)} | {fmt(r['branch_mispredicts'], 1)} | "
              f"{r['code_lines']} |")
        w("")
    got = {(p["controller"], p["mode"]): p["single"]["median_ns"] for p in cpp["presets"]}

    def dd(c, m):
        return got.get((c, m), float("nan")) - got.get(("empty", m), float("nan"))

    w(f"Reading: a step touches about {cg['rows'][0]['d1_misses']:.0f}–"
      f"{max(r['d1_misses'] for r in cg['rows']):.0f} data lines (3–4 KiB: parameters, state, "
      "the RBF centres and widths, the stack) and runs from "
      f"{min(r['code_lines'] for r in cg['rows'])}–{max(r['code_lines'] for r in cg['rows'])} "
      "lines of code (the adaptive laws with their checks are larger than the baselines'), with "
      "about one mispredicted branch. " if cg else "")
    w(f"Evicting L1 and L2 (data only) adds {fmt(dd('fv', 'evict') - dd('fv', 'hot'))} ns to "
      f"the FV step's p50 and {fmt(dd('backstepping', 'evict') - dd('backstepping', 'hot'))} ns "
      "to backstepping's: the ~50–60 data lines come back from L3 a few at a time. A 1 ms sleep "
      f"costs much more: {fmt(dd('fv', 'sleep') - dd('fv', 'hot'))} ns (FV) and "
      f"{fmt(dd('backstepping', 'sleep') - dd('backstepping', 'hot'))} ns (backstepping) above "
      "hot, after the floor is subtracted. So the cold step in `rt_loop` does not wait mainly "
      "for its data. After the sleep the vCPU has most likely been idle (halted by the "
      "hypervisor), so the code lines, the instruction TLB and the branch predictors are cold "
      "as well. Sleep-mode p50 minus hot p50 (floor subtracted in both), ns: "
      + ", ".join(f"{PRESET_LABELS[c]} {fmt(dd(c, 'sleep') - dd(c, 'hot'))}"
                  for c in PRESET_LABELS if c != "empty" and (c, "sleep") in got)
      + (". After the same sleep with a warm-up in the slack (`cold: 1 ms sleep + warm-up`), "
         "p50 minus hot p50 (floor subtracted in both), ns: "
         + ", ".join(f"{PRESET_LABELS[c]} {fmt(dd(c, 'sleep_warm') - dd(c, 'hot'))}"
                     for c in PRESET_LABELS if c != "empty" and (c, "sleep_warm") in got)
         + " — a step on a copy 100 µs earlier brings back most of the cold loss (code, "
         "iTLB, predictors and the object's data). What remains was not traced: part of it is "
         "the new sample's input lines, read inside the timed region here (a quick run that "
         "copied the input before the timed region removed about 50 ns of it); the rest may "
         "be the spin's own code and whatever the hypervisor does right after a wake-up."
         + (" With the copy alone (`cold: 1 ms sleep + copy only`: the object's data lines "
            "back, the code cold) the p50 minus hot p50 is, ns: "
            + ", ".join(f"{PRESET_LABELS[c]} {fmt(dd(c, 'sleep_data') - dd(c, 'hot'))}"
                        for c in PRESET_LABELS if c != "empty" and (c, "sleep_data") in got)
            + ": bringing the data back alone recovers little or nothing of the sleep's loss, "
            "running the step's code recovers most of it — the cold step after a sleep waits "
            "for its code, the instruction TLB and the predictors, not for its data."
            if any(m == "sleep_data" for _, m in got) else "")
         if any(m == "sleep_warm" for _, m in got) else ".")
      + " The baselines, with about a third of the adaptive laws' code, lose a fraction of "
      "what the adaptive laws lose; among the adaptive presets the loss does not follow the "
      "footprint closely and moves between runs. Shrinking the cold step therefore means less "
      "code on the step's path (fewer separate checks, the observer fused into the step) more "
      "than smaller data. Not measured here: how the loss splits between code fetch, the "
      "instruction TLB and the predictors, which needs hardware counters. A negative "
      "`− floor` tail means the floor's own tail was the larger (a preemption landed in it).")
    w("")

    # ------------------------------------------------ rt_loop
    rtl = extra.get("rt_loop") or []
    if rtl:
        title, intro, header = TABLE_SECTIONS["rt_loop"]
        setup = "; ".join(rtl[0].get("setup", []))
        table_section(w, title, intro.format(setup=setup), header, _rt_loop_rows(rtl))
        fv = next((r for r in rtl if r["controller"] == "fv"), {})
        if fv.get("step") and fv.get("warm_step"):
            p50, warm = fv["step"]["p50"], fv["warm_step"]["p50"]
            w(f"The hardened FV's cold step p50 in `rt_loop` (target ≤ 0.3 µs): {fmt(p50, 3)} µs "
              f"plain ({ok(p50 <= 0.3)}), {fmt(warm, 3)} µs after the warm-up in the slack "
              f"({ok(warm <= 0.3)}); the warm-up itself costs "
              f"{fmt(fv['warm_up_cost']['p50'], 3)} µs (p50) before the deadline. The warm-up "
              "does not make the step cheaper: it moves the cold misses out of the measurement "
              "→ torque latency into the slack. The warm-up mode's wake-up jitter is measured "
              "after the spin to the deadline, which absorbs the sleep's lateness (a gain of "
              "waking early, separate from the warm step).")
            w("")

    # ------------------------------------------------ native
    probes = extra.get("codegen") or []
    if native is not None or probes:
        w("## Why the native build is slower at N = 7")
        w("")
    if native is not None:
        nb = {m["name"]: m["batch"]["median_ns"] for m in native["measurements"]}
        db = {m["name"]: m["batch"]["median_ns"] for m in cpp["measurements"]}
        w("Both builds in this run (batch medians, ns):")
        w("")
        w("| measurement | default (SSE2) | `-DARMCTL_NATIVE=ON` |")
        w("|---|---|---|")
        for name in ("rbf_In4_N7", "rbf_In8_N7", "model_MCG", "forward_dynamics",
                     "backstepping_step_N7", "fv_step_N7", "rbf_In4_N64", "fv_step_N64",
                     "backstepping_step_N64"):
            if name in nb and name in db:
                w(f"| {name} | {fmt(db[name])} | {fmt(nb[name])} |")
        w("")
    if probes:
        w("`armctl_codegen_probe` (bench/codegen_probe.cpp): the FV network's S(x) (In = 4, "
          "N = 7) in three code contexts, each build's flags, ns per call:")
        w("")
        w("| flags | evaluate() inlined, result stored | inlined, result consumed | "
          "exp_n<8> in its own function |")
        w("|---|---|---|---|")
        for p in probes:
            w(f"| `{p['flags']}` | {fmt(p['inlined_stored_ns'])} | "
              f"{fmt(p['inlined_consumed_ns'])} | {fmt(p['exp8_call_ns'])} |")
        w("")
    if native is not None or probes:
        w("Finding (GCC 12.2 on this AVX-512 CPU; read from `objdump -d` of the two "
          "`armctl_bench` binaries): with `-march=native` the RBF layer's exponential loop "
          "(`detail::exp_n<8>`, the 7 nodes padded to 8) is no longer vectorised where it is "
          "inlined into the step. With 512-bit vectors the table lookup `kExp2Table64[k & 63]` "
          "needs a gather, which GCC's cost model for this CPU rejects; what is left is scalar "
          "code (in the native binary's N = 7 RBF benchmark: 33 `vfmadd132sd` against 13 packed "
          "FMAs), and the range test that picks the libm fallback becomes eight scalar compares "
          "and branches, each after extracting a lane of the argument vector from a zmm "
          "register (`vextractf64x2`, `valignq`). The SSE2 build vectorises the same loop two "
          "lanes wide (packed `mulpd`/`addpd`). Not an AVX–SSE transition penalty "
          "(`vzeroupper` is emitted before every "
          "call into libm or the clock), and not libm's exp (called only on the out-of-range "
          "fallback path). The probe shows it in isolation: the same `evaluate()` costs about "
          "twice as much natively when its result is stored (as the benchmark and the step do) "
          "but not when it is consumed at once, or when `exp_n` is a function of its own; "
          "`-mno-avx512f` (AVX2 + FMA) restores it. Without AVX-512 the backstepping and FV "
          "steps come back most of the way (an `armctl_bench` built with `-march=native "
          "-mno-avx512f`, run beside the two builds on this machine: backstepping 92 ns, FV "
          "83–103 ns, against 78 and 75 ns default and 132 and 114 ns native), so AVX-512 code "
          "generation explains most but not all of the gap; the rest was not traced. At N = 64 "
          "the native build is faster. Hence the run-time dispatched kernels of this round "
          "target AVX2, with the table lookup as four scalar loads per vector (no AVX-512 "
          "gathers) and no FMA (bit identity).")
        w("")
    if native is not None:
        w("Since those kernels are functions of their own, compiled for AVX2 whatever the "
          "build's flags, the RBF layer's exp and the model's sin/cos now run the same code in "
          "both builds on this CPU (the finding above was made on the inlined loops of the "
          f"previous core): S(x) at N = 7 costs {fmt(db.get('rbf_In4_N7'))} ns (default) and "
          f"{fmt(nb.get('rbf_In4_N7'))} ns (native) here, the FV step "
          f"{fmt(db.get('fv_step_N7'))} and {fmt(nb.get('fv_step_N7'))} ns, backstepping "
          f"{fmt(db.get('backstepping_step_N7'))} and {fmt(nb.get('backstepping_step_N7'))} ns; "
          "so with S(x) at parity the native steps' remaining excess lies outside the node "
          "layer, in the code the flags generate around the kernels (the law's Eigen algebra "
          "with AVX-512, the checks). Not split further: valgrind 3.19 cannot execute AVX-512 "
          "code, so the native binary's instructions could not be counted as the default's "
          "were, and this VM has no hardware counters.")
        w("")
