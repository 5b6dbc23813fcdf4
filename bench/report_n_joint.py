"""The seven-joint section of BENCHMARKS.md, generated from one run of armctl_bench_pinocchio.

    python bench/make_report.py ... --n-joint [--n-joint-build-dir build/bench-pin]

builds ``armctl_bench_pinocchio`` (bench/bench_pinocchio.cpp: the Panda of
``example-robot-data`` on ``PinocchioModel<7>``, Pinocchio's algorithms beside armctl's free
functions and the FV and backstepping steps on the one pass and on the matrix path) in a build
dir configured with Pinocchio required, runs it once (``--json``), counts each measurement's
instructions per call under callgrind when valgrind is there (each measurement alone with
``--quick --only NAME``: per call = (its run − a run that matches nothing) / 3,520 calls,
independent of the machine's load), and writes the table and every verdict from those numbers.
``--n-joint-json FILE`` reads a saved ``{"bench": ..., "instructions": ...}`` instead of running.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from report_sections import build_target, fmt, ok

#: Calls of one measurement with --quick ((samples + samples / 10) × 16, bench_pinocchio.cpp).
QUICK_CALLS = 3520
#: The stretch goal for one step on the Panda with the observer off, ns; the goal for a step
#: against the three Pinocchio terms it would need in matrix form (time ratio).
T_STEP_NS, T_VS_TERMS = 1200.0, 1.5

PIN3 = "pinocchio crba + computeCoriolisMatrix + computeGeneralizedGravity"
MCW = "armctl mcw_g (M a + C w + G, one pass)"
STEP = "armctl {law} step (N = 7), {what}"
FV_OBS, BS_OBS = "hardened (observer on), ", "observer on, "

#: (measurement name in bench_pinocchio.cpp, label in the table, bold)
ROWS = [
    ("pinocchio::crba", "`pinocchio::crba`", False),
    ("pinocchio::computeCoriolisMatrix", "`pinocchio::computeCoriolisMatrix`", False),
    ("pinocchio::computeGeneralizedGravity", "`pinocchio::computeGeneralizedGravity`", False),
    (PIN3, "`crba` + `computeCoriolisMatrix` + `computeGeneralizedGravity` (one call each)", True),
    ("pinocchio::rnea", "`pinocchio::rnea`", False),
    ("armctl dynamics_terms (M, C, G)", "armctl `dynamics_terms` (M, C, G)", False),
    (MCW, "armctl `mcw_g` (M a + C w + G, one passivity-based pass)", False),
    ("armctl mcw_g + observer terms (M qd, C^T qd - G, same pass)",
     "armctl `mcw_g` + the observer's M q̇ and Cᵀq̇ − G (same pass)", False),
    (STEP.format(law="FV", what="one pass"), "armctl FV step, one pass", True),
    (STEP.format(law="FV", what="matrix path"), "armctl FV step, matrix path", False),
    (STEP.format(law="backstepping", what="one pass"), "armctl backstepping step, one pass", True),
    (STEP.format(law="backstepping", what="matrix path"), "armctl backstepping step, matrix path",
     False),
    (STEP.format(law="FV", what=FV_OBS + "one pass"),
     "armctl FV step, hardened (observer on), one pass", False),
    (STEP.format(law="FV", what=FV_OBS + "matrix path"),
     "armctl FV step, hardened (observer on), matrix path", False),
    (STEP.format(law="backstepping", what=BS_OBS + "one pass"),
     "armctl backstepping step, observer on, one pass", False),
    (STEP.format(law="backstepping", what=BS_OBS + "matrix path"),
     "armctl backstepping step, observer on, matrix path", False),
]


def run_n_joint(build_dir: Path, callgrind: bool = True) -> dict:
    """One run of armctl_bench_pinocchio (built in `build_dir`, configured with Pinocchio
    required and this interpreter's site-packages searched for the `pin` wheel's CMake files)
    and, with valgrind present and `callgrind`, the instructions per call of every row."""
    exe = build_target(build_dir, "armctl_bench_pinocchio",
                       extra=["-DARMCTL_REQUIRE_PINOCCHIO=ON",
                              f"-DPython_EXECUTABLE={sys.executable}"])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "pin.json"
        print("armctl_bench_pinocchio: one interleaved run ...", file=sys.stderr, flush=True)
        subprocess.run([str(exe), "--json", str(out)], check=True)
        bench = json.loads(out.read_text())
        instructions = {}
        if callgrind and shutil.which("valgrind"):
            def count(only: str) -> int:
                cg = Path(tmp) / "cg.out"
                p = subprocess.run(["valgrind", "--tool=callgrind",
                                    f"--callgrind-out-file={cg}", str(exe), "--quick", "--only",
                                    only], capture_output=True, text=True, check=True)
                return int(re.search(r"refs:\s*([\d,]+)", p.stderr).group(1).replace(",", ""))
            base = count("no such measurement")
            for name, _, _ in ROWS:
                print(f"  callgrind: {name}", file=sys.stderr, flush=True)
                instructions[name] = (count(name) - base) / QUICK_CALLS
    return {"bench": bench, "instructions": instructions}


def n_joint_section(w, data: dict | None) -> None:
    """The section: the table of this run and the verdicts computed from it."""
    w("## Seven joints: the laws on the Panda against Pinocchio's own terms "
      "(`armctl_bench_pinocchio`)")
    w("")
    if data is None:
        w("Not measured in this run (`bench/make_report.py --n-joint` measures it: it needs "
          "Pinocchio, the `pin` wheel of the test extra).")
        w("")
        return
    res, ins = data["bench"]["results"], data.get("instructions") or {}
    w("Measured in this report's run by `armctl_bench_pinocchio` (`bench/bench_pinocchio.cpp`, "
      "built by `bench/make_report.py --n-joint` with Pinocchio found; `--json PATH` writes "
      "the numbers). The Panda from `example-robot-data`, fingers locked, armature 0.1 kg m² "
      "per joint, the default flags; 5 rounds, each running every measurement in turn "
      "(round-robin, so a change of load falls on all rows alike) with batches of 16 calls "
      "over 64 random states within the joint limits. The laws run on the 60 % nominal model "
      "with N = 7 nodes; \"one pass\" is the default for `PinocchioModel` (`one_pass.hpp`), "
      "\"matrix path\" the same law on `MatrixPath<PinocchioModel<7>>` (`matrix_path.hpp`: "
      "M̄, C̄, Ḡ as matrices). Instructions per call: callgrind, each measurement alone "
      f"(`--quick --only NAME`, {QUICK_CALLS:,} calls, a run matching nothing subtracted); "
      "exact, unlike the times.")
    w("")
    w("| operation | median (ns) | p99 (ns) | instructions / call |")
    w("|---|---|---|---|")
    for name, label, bold in ROWS:
        r = res.get(name)
        if r is None:
            continue
        med = f"**{fmt(r['median_ns'], 0)}**" if bold else fmt(r["median_ns"], 0)
        lab = f"**{label}**" if bold else label
        w(f"| {lab} | {med} | {fmt(r['p99_ns'], 0)} | {fmt(ins.get(name), 0)} |")
    w("")

    def t(name):
        return res[name]["median_ns"]

    def i(name):
        return ins.get(name)

    fv1, bs1 = STEP.format(law="FV", what="one pass"), STEP.format(law="backstepping",
                                                                   what="one pass")
    fvm, bsm = STEP.format(law="FV", what="matrix path"), STEP.format(law="backstepping",
                                                                      what="matrix path")
    fvo, bso = (STEP.format(law="FV", what=FV_OBS + "one pass"),
                STEP.format(law="backstepping", what=BS_OBS + "one pass"))
    fvom, bsom = (STEP.format(law="FV", what=FV_OBS + "matrix path"),
                  STEP.format(law="backstepping", what=BS_OBS + "matrix path"))

    def iratio(a, b):
        return f"{i(b) / i(a):.1f}×" if i(a) and i(b) else "–"

    met = t(fv1) <= T_STEP_NS and t(bs1) <= T_STEP_NS
    w(f"- **Stretch goal ≤ {T_STEP_NS / 1000:.1f} µs a step, observer off** (the paper's "
      f"controllers): {ok(met)} — FV {fmt(t(fv1), 0)} ns, backstepping {fmt(t(bs1), 0)} ns. "
      "Both laws need the nominal model only through M̄ a + C̄(q, q̇) w + Ḡ for one pair "
      "(FV (19): a = −L, w = q̇ − s; backstepping (9): a = 0, w = α), which `mcw_g` computes in "
      f"one recursive pass: {t(MCW) / t('pinocchio::rnea'):.2f}× `pinocchio::rnea` in time"
      + (f", {i(MCW) / i('pinocchio::rnea'):.2f}× in instructions"
         if i(MCW) and i("pinocchio::rnea") else "")
      + f". Against the matrix path a step is {t(fvm) / t(fv1):.1f}× (FV) and "
      f"{t(bsm) / t(bs1):.1f}× (backstepping) faster, with {iratio(fv1, fvm)} and "
      f"{iratio(bs1, bsm)} fewer instructions; against the three Pinocchio terms the laws need "
      f"in matrix form it takes {t(fv1) / t(PIN3):.2f}× and {t(bs1) / t(PIN3):.2f}× their time "
      f"(goal ≤ {T_VS_TERMS}×: {ok(max(t(fv1), t(bs1)) <= T_VS_TERMS * t(PIN3))}).")
    w(f"- **With the observer on** (the hardened FV preset, or `observer.enabled`) the observer "
      "needs M̄ q̇ and C̄ᵀ q̇ − Ḡ (the momentum observer, Lemma 2), which the same pass gives: "
      f"FV {fmt(t(fvo), 0)} ns, backstepping {fmt(t(bso), 0)} ns a step "
      f"({'within' if max(t(fvo), t(bso)) <= T_STEP_NS else 'above'} the "
      f"{T_STEP_NS / 1000:.1f} µs of the goal, which is for the observer off), "
      f"{t(fvom) / t(fvo):.1f}× and {t(bsom) / t(bso):.1f}× faster than the matrix path.")
    if i(fv1) and i(bs1):
        pct = (i(fv1) - i(bs1)) / i(bs1) * 100
        ins_txt = (f"; FV executes {abs(pct):.0f} % {'fewer' if pct < 0 else 'more'} "
                   f"instructions ({fmt(i(fv1), 0)} against {fmt(i(bs1), 0)})")
    else:
        ins_txt = ""
    share = (f"; the model pass `mcw_g` is {i(MCW) / i(fv1) * 100:.0f} % of an FV step's "
             "instructions, so the adaptive laws' burden hardly shows"
             if i(MCW) and i(fv1) else "")
    w(f"- **Remark 2 at n = 7** (FV's lighter burden: 2 adaptive parameters against "
      f"N·n + 1 = 50 for backstepping): FV {fmt(t(fv1), 0)} ns against backstepping "
      f"{fmt(t(bs1), 0)} ns ({(t(fv1) - t(bs1)) / t(bs1) * 100:+.1f} % for FV){ins_txt}{share}.")
    w("- The one pass changes the 7-joint results by rounding only (checked by "
      "`cpp/tests/test_mcw_laws.cpp` against the matrix path over random states and by "
      "`tests/parity/test_n_joint_one_pass.py` against the NumPy reference's matrices to "
      "1e-12). The 2-link arm keeps its closed form (matrix path), bit-identical.")
    w("")
