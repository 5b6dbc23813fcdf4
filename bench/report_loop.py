"""BENCHMARKS.md's closed-loop section, generated from ONE run: the rows of
``bench_python.closed_loop_rows`` (backstepping, FV and the hardened FV; the loop written in
Numba, ``armctl.simulate``, ``armctl_core.simulate`` recording everything and recording q, τ
only; at the default integrator and at one substep) and, when valgrind is present and asked
for (``make_report.py --closed-loop-callgrind``), the instructions a control period of
bench/closed_loop_bench.cpp under callgrind (exact: the machine's load does not move them).

The verdicts on the targets (≤ 0.35 µs a period through ``armctl.simulate`` with the default
integrator, ≥ 3× faster than the Numba loop) and the prose on what reaching them would take
are computed from these numbers; nothing here is typed in by hand."""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from report_sections import fmt, ok

ROOT = Path(__file__).resolve().parents[1]
CLOSED_LOOP_BENCH = ROOT / "bench" / "closed_loop_bench.cpp"

#: The closed loop's targets (benchmarks, never timed tests): a control period of the paper's
#: 20 s run through armctl.simulate with the default integrator, and its speed against Numba.
T_PERIOD_NS, T_NUMBA_X = 350.0, 3.0

#: The columns of the closed-loop table (tests/core/test_report_loop.py checks them).
COLUMNS = ["controller", "substeps", "Numba", "armctl.simulate", "core.simulate",
           "core, q,τ only", "Numba / period", "armctl.simulate / period",
           "core q,τ / period", "Numba ÷ armctl.simulate", "Numba ÷ core q,τ",
           "max abs q_Numba − q_simulate", "agree to 1e-12 rad until", "core = simulate (bits)"]

#: The callgrind cases of bench/closed_loop_bench.cpp: (controller, substeps, records).
CALLGRIND_CASES = [(c, s, r) for s in (4, 1) for c in ("backstepping", "fv", "zero")
                   for r in ("all", "q,tau") if not (c == "zero" and r == "all")]
#: Control periods of one run of bench/closed_loop_bench.cpp (20 s at 1 kHz).
CALLGRIND_PERIODS = 20000


def _ms(x) -> str:
    return "–" if x is None else f"{x:.2f} ms"


def _ns(x) -> str:
    return "–" if x is None else f"{x:,.0f} ns"


def _x(x) -> str:
    return "–" if x is None else f"{x:.2f}×"


# ---------------------------------------------------------------------------------------------
# callgrind on bench/closed_loop_bench.cpp (optional)
# ---------------------------------------------------------------------------------------------


def _build(include: Path, exe: Path) -> None:
    subprocess.run(["g++", "-O3", "-DNDEBUG", "-std=c++17", "-I", str(include),
                    "-I", "/usr/include/eigen3", str(CLOSED_LOOP_BENCH), "-o", str(exe)],
                   check=True)


def _instructions(exe: Path, case: str, rounds: int, work: Path) -> int:
    out = work / f"cg.{rounds}.{re.sub(r'[^a-z0-9]', '_', case)}"
    r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                        str(exe), str(rounds), case], check=True, capture_output=True,
                       text=True)
    m = re.search(r"Collected\s*:\s*([0-9,]+)", r.stderr)
    if not m:
        raise RuntimeError(f"callgrind printed no instruction count for {case}:\n{r.stderr}")
    return int(m.group(1).replace(",", ""))


def run_closed_loop_callgrind(against: Path | None = None, cases=CALLGRIND_CASES) -> dict | None:
    """Instructions a control period of every case of bench/closed_loop_bench.cpp, built with
    ``g++ -O3 -DNDEBUG`` against this checkout's cpp/include (and, with ``against``, another
    checkout's cpp/include, for a before/after column). A case run with 2 rounds minus the same
    with 1 round is exactly one more 20 s run (the warm-up, the set-up and the printing cancel),
    divided by its 20,000 periods. None when valgrind or g++ is missing."""
    if not (shutil.which("valgrind") and shutil.which("g++")):
        return None
    out: dict = {"cases": [], "compiler": "g++ -O3 -DNDEBUG", "against": bool(against)}
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        builds = {"now": work / "clb_now"}
        _build(ROOT / "cpp" / "include", builds["now"])
        if against is not None:
            builds["against"] = work / "clb_against"
            _build(Path(against), builds["against"])
        for ctrl, sub, rec in cases:
            case = f"{ctrl}/{sub}/{rec}"
            row = {"controller": ctrl, "substeps": sub, "records": rec}
            for key, exe in builds.items():
                one = _instructions(exe, case, 1, work)
                two = _instructions(exe, case, 2, work)
                row[key] = (two - one) / CALLGRIND_PERIODS
            out["cases"].append(row)
    vg = subprocess.run(["valgrind", "--version"], capture_output=True, text=True).stdout
    out["valgrind"] = vg.strip()
    return out


# ---------------------------------------------------------------------------------------------
# The section
# ---------------------------------------------------------------------------------------------


def _row_cells(r: dict) -> list[str]:
    sub = f"{r['substeps']}" + (" (default)" if r.get("default_substeps") else "")
    until = r.get("agree_1e12_until_s")
    return [r["label"], sub, _ms(r.get("numba_ms")), _ms(r["simulate_ms"]), _ms(r["core_ms"]),
            _ms(r["core_q_tau_ms"]), _ns(r.get("numba_per_period_ns")),
            _ns(r["simulate_per_period_ns"]), _ns(r["core_q_tau_per_period_ns"]),
            _x(r.get("ratio_numba_to_simulate")), _x(r.get("ratio_numba_to_core_q_tau")),
            "–" if r.get("max_abs_diff_q_rad") is None else f"{r['max_abs_diff_q_rad']:.1e} rad",
            "–" if until is None else f"{until:.2f} s",
            "yes" if r["core_equals_simulate"] and r["core_q_tau_equals_simulate"] else "**no**"]


def verdicts(rows: list[dict]) -> list[dict]:
    """The targets per case at the default integrator, from the rows: ``{label, per_period_ns,
    period_met, numba_ratio, numba_met}`` (numba_* None without a Numba loop)."""
    out = []
    for r in rows:
        if not r.get("default_substeps"):
            continue
        ratio = r.get("ratio_numba_to_simulate")
        out.append({"label": r["label"], "per_period_ns": r["simulate_per_period_ns"],
                    "period_met": r["simulate_per_period_ns"] <= T_PERIOD_NS,
                    "numba_ratio": ratio,
                    "numba_met": None if ratio is None else ratio >= T_NUMBA_X})
    return out


def _callgrind_table(w, cg: dict) -> dict:
    """The instructions table; returns {(controller, substeps, records): instructions now}."""
    got = {(c["controller"], c["substeps"], c["records"]): c["now"] for c in cg["cases"]}
    against = cg.get("against")
    w(f"**Instructions a control period** (callgrind, {cg.get('valgrind', 'valgrind')}: "
      f"`bench/closed_loop_bench.cpp` built `{cg.get('compiler')}`, N = 7, the 20 s run at "
      "1 kHz; one more run's instructions divided by its 20,000 periods; the machine's load "
      "does not move these counts):")
    w("")
    head = "| run | records | substeps | instructions a period |"
    if against:
        head += " the other checkout | change |"
    w(head)
    w("|---|---|---|---|" + ("---|---|" if against else ""))
    names = {"zero": "ZeroController (the plant, RK4 and the loop alone)"}
    for c in cg["cases"]:
        rec = "everything" if c["records"] == "all" else "q, τ"
        line = (f"| {names.get(c['controller'], c['controller'])} | {rec} | {c['substeps']} | "
                f"{c['now']:,.0f} |")
        if against:
            line += f" {c['against']:,.0f} | {100 * (c['now'] / c['against'] - 1):+.1f} % |"
        w(line)
    w("")
    return got


def closed_loop_section(w, py: dict, extra: dict | None = None) -> None:
    """BENCHMARKS.md's section on the whole closed loop, from ``py["closed_loops"]`` (this
    run's bench_python.closed_loop_rows) and ``extra["closed_loop_callgrind"]`` (optional)."""
    rows = py.get("closed_loops") or []
    if not rows:
        return
    extra = extra or {}
    cg = extra.get("closed_loop_callgrind")
    default = [r for r in rows if r.get("default_substeps")]
    d0 = default[0] if default else rows[0]
    w("## The whole closed loop: where a period goes, against the same loop in Numba")
    w("")
    w(f"The paper's run (sec. 4: the 2-link arm, the default disturbance, x_d = [sin t, cos t], "
      f"N = 7, paper gains; {d0['duration_s']:g} s at 1 kHz, {d0['periods']:,} control periods) "
      "in one run of `bench/bench_python.py`, four ways in interleaved rounds (median over "
      f"{d0['rounds']} rounds): the loop written in Numba (`bench/numba_kernels.py`, "
      "`_closed_loop`: the closed-form plant, F ω + f_d(t), the exosystem, RK4 with τ held, "
      "the reference, the paper's two laws; logging q and τ), `armctl.simulate` (the front "
      "end: argument checks, the compiled objects, the result), `armctl_core.simulate` "
      "recording every signal (μ, f and the internals included) and "
      "`armctl_core.simulate(record=['q', 'tau'])` (what the Numba loop logs). The hardened FV "
      "(`FVParams.hardened(dt)`) has no Numba loop. Each period the controller runs once and the "
      "plant takes `substeps` classical RK4 steps (the default rule: the fewest with h ≤ "
      "0.25 ms, 4 at 1 kHz; docs/INTEGRATOR.md); the linear exosystem ω̇ = 𝓜 ω is advanced "
      "exactly, ω(t + s) = e^{𝓜 s} ω(t) with e^{𝓜 h/2} and e^{𝓜 h} formed once per run, so "
      "the four stages integrate (q, q̇) alone and f at a substep's three distinct stage times "
      "takes one vectorised sin/cos call. The Numba loop and the NumPy reference use the same "
      "scheme, so the comparison is like with like.")
    w("")
    w("| " + " | ".join(COLUMNS) + " |")
    w("|" + "---|" * len(COLUMNS))
    for r in rows:
        w("| " + " | ".join(_row_cells(r)) + " |")
    w("")
    w("`Numba ÷ x` above 1× means armctl is faster than the Numba loop. `core = simulate "
      "(bits)`: q and τ of `armctl_core.simulate`, recording everything and recording q, τ "
      "only, equal those of `armctl.simulate` bit for bit (recording changes no result).")
    short = [r for r in rows if r.get("agree_1e12_until_s") is not None
             and r["agree_1e12_until_s"] < r["duration_s"]]
    if short:
        w(" " + "; ".join(f"{r['label']} at {r['substeps']} substep"
                          f"{'s' if r['substeps'] != 1 else ''} agrees with the Numba loop "
                          f"to 1e-12 rad until {r['agree_1e12_until_s']:.2f} s "
                          f"(max {r['max_abs_diff_q_rad']:.1e} rad over the run)" for r in short)
        + ": the paper's FV loop at 1 kHz amplifies any rounding difference (about 1.35× a "
          "period from t ≈ 1.13 s, its robust gain past the one-period bound as o(t) decays), "
          "so two implementations one ulp apart in a sin or exp part there; the core and the "
          "NumPy reference part in the same way.")
    w("")

    # where a period goes (wall, this run; instructions, callgrind)
    got = _callgrind_table(w, cg) if cg else {}
    parts = []
    for r in default:
        front = r["simulate_per_period_ns"] - r["core_per_period_ns"]
        rec = r["core_per_period_ns"] - r["core_q_tau_per_period_ns"]
        parts.append(f"{r['label']}: {fmt(r['simulate_per_period_ns'], 0)} ns = the loop "
                     f"recording q, τ {fmt(r['core_q_tau_per_period_ns'], 0)} + recording the "
                     f"other signals, f, μ and the internals {fmt(rec, 0)} + the front end "
                     f"{fmt(front, 0)}")
    if parts:
        w("**Where a period goes** (wall, this run, default integrator; differences of "
          "medians, so a small negative share is noise): " + "; ".join(parts) + ".")
        w("")
    if got:
        plant4, plant1 = got.get(("zero", 4, "q,tau")), got.get(("zero", 1, "q,tau"))
        txt = []
        for ctrl in ("backstepping", "fv"):
            a4 = got.get((ctrl, 4, "q,tau"))
            if a4 and plant4:
                txt.append(f"{ctrl} {a4:,.0f} instructions a period recording q, τ at 4 "
                           f"substeps, of which the plant, its RK4 and the loop "
                           f"(ZeroController) {plant4:,.0f} ({100 * plant4 / a4:.0f} %)")
        if txt:
            w("In instructions: " + "; ".join(txt) + (
                f"; at one substep the plant takes {plant1:,.0f} ({plant4 / plant1:.1f}× "
                "fewer)" if plant1 else "") + ". A period's plant is 4 substeps × 4 stages, "
              "one chain of dependent computations (each stage's sin/cos → M, C, G → 2×2 "
              "solve needs the previous stage's state), so it is latency-bound; the "
              "controller's step is the smaller part.")
            w("")

    # verdicts
    vs = verdicts(rows)
    w("**The closed loop's targets** (the default integrator, from the rows above):")
    w("")
    w("| target | reached | |")
    w("|---|---|---|")
    for v in vs:
        w(f"| {v['label']}: ≤ {T_PERIOD_NS / 1000:.2f} µs a period through `armctl.simulate` | "
          f"{fmt(v['per_period_ns'], 0)} ns | {ok(v['period_met'])} |")
    for v in vs:
        if v["numba_ratio"] is not None:
            w(f"| {v['label']}: ≥ {T_NUMBA_X:.0f}× faster than the Numba loop | "
              f"{v['numba_ratio']:.2f}× | {ok(v['numba_met'])} |")
    w("")
    w(what_it_would_take(rows, got))
    w("")


def what_it_would_take(rows: list[dict], got: dict | None = None) -> str:
    """Generated prose: for each target not met, what reaching it would take, from the rows
    (and the instruction counts when present)."""
    by = {(r["label"], bool(r.get("default_substeps"))): r for r in rows}
    one = {r["label"]: r for r in rows if r["substeps"] == 1 and not r.get("default_substeps")}
    out = []
    for v in verdicts(rows):
        r = by[(v["label"], True)]
        s = []
        if not v["period_met"]:
            need = r["simulate_per_period_ns"] / T_PERIOD_NS
            loop = r["core_q_tau_per_period_ns"]
            s.append(f"the 0.35 µs target needs {need:.1f}× less time a period than "
                     f"armctl.simulate takes ({fmt(r['simulate_per_period_ns'], 0)} ns); the loop "
                     f"alone, recording q, τ, takes {fmt(loop, 0)} ns, "
                     + ("so even with nothing recorded and no front end it is "
                        f"{loop / T_PERIOD_NS:.1f}× too slow" if loop > T_PERIOD_NS else
                        "within the target: the recording and the front end are what is over"))
            o = one.get(v["label"])
            if o is not None:
                s.append(f"at one substep armctl.simulate takes "
                         f"{fmt(o['simulate_per_period_ns'], 0)} ns and the loop recording q, τ "
                         f"{fmt(o['core_q_tau_per_period_ns'], 0)} ns"
                         + (" (the target met)" if o["simulate_per_period_ns"] <= T_PERIOD_NS
                            else " (still over)"))
            if got and loop:
                ctrl = r["controller"] if not r.get("hardened") else None
                ins = got.get((ctrl, 4, "q,tau")) if ctrl else None
                if ins:
                    per_ins = loop / ins
                    s.append(f"at this run's {per_ins:.2f} ns an instruction the loop would "
                             f"have to execute at most {T_PERIOD_NS / per_ins:,.0f} instructions "
                             f"a period instead of {ins:,.0f}")
        if v["numba_met"] is False:
            need = T_NUMBA_X / v["numba_ratio"]
            s.append(f"≥ {T_NUMBA_X:.0f}× the Numba loop needs armctl.simulate at "
                     f"{fmt(r['numba_per_period_ns'] / T_NUMBA_X, 0)} ns a period or less, "
                     f"{need:.1f}× faster than now: both compute the same RK4 stages a period "
                     "(agreeing to rounding, the columns above), so each period's work would "
                     f"have to take 1/{T_NUMBA_X:.0f} of the Numba loop's time for the same "
                     "computation")
        if s:
            out.append(f"{v['label']}: " + "; ".join(s) + ".")
    if not out:
        return "**What the targets take**: every target above is met in this run."
    return ("**What reaching the targets would take** (from this run's numbers): "
            + " ".join(out))


# ---------------------------------------------------------------------------------------------
# make_report.py --closed-loop-only
# ---------------------------------------------------------------------------------------------


def closed_loop_only(quick: bool, rounds: int | None, extra: dict, command: str,
                     rows: list[dict] | None = None) -> str:
    """The closed-loop section alone: bench_python.closed_loop_rows run here (2 s runs and 3
    rounds with ``quick``, else 20 s and 15), or the given ``rows``; no other harness."""
    import os

    if rows is None:
        import bench_python

        rows = bench_python.closed_loop_rows(2.0 if quick else 20.0,
                                             rounds or (3 if quick else 15))
    L: list[str] = [f"<!-- generated by `{command}`; load average at the end: "
                    f"{', '.join(f'{x:.2f}' for x in os.getloadavg())} -->", ""]
    if quick:
        L += ["> **Quick mode**: 2 s runs, few rounds; these numbers only show that the "
              "generator runs.", ""]
    closed_loop_section(L.append, {"closed_loops": rows}, extra)
    return "\n".join(L) + "\n"


def closed_loop_only_main(args) -> int:
    """``make_report.py --closed-loop-only [--quick] [--closed-loop-callgrind] --out PATH``."""
    import sys

    extra: dict = {}
    if args.closed_loop_callgrind:
        against = args.closed_loop_callgrind_against
        extra["closed_loop_callgrind"] = run_closed_loop_callgrind(
            Path(against) if against else None)
    cmd = "PYTHONPATH=python python3 bench/make_report.py --closed-loop-only" + (
        " --quick" if args.quick else "") + (
        " --closed-loop-callgrind" if extra.get("closed_loop_callgrind") else "")
    Path(args.out).write_text(closed_loop_only(args.quick, args.closed_loop_rounds, extra, cmd))
    print(f"wrote {args.out}", file=sys.stderr)
    return 0
