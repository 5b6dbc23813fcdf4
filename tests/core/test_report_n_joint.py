"""The generated seven-joint section of BENCHMARKS.md (bench/report_n_joint.py): one table row
per measurement it is given, and verdicts and ratios that follow the numbers. Speed is never
asserted: the numbers here are made up to drive the verdicts."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import report_n_joint as rn  # noqa: E402


def _data(fv_ns: float, bs_ns: float, with_instructions: bool = True) -> dict:
    """A run where every measurement takes 1,000 ns and 10,000 instructions but the one-pass
    steps, which take fv_ns / bs_ns (and 1 instruction a 0.1 ns)."""
    res = {name: {"median_ns": 1000.0, "p99_ns": 1100.0} for name, _, _ in rn.ROWS}
    ins = {name: 10000.0 for name, _, _ in rn.ROWS}
    for law, ns in (("FV", fv_ns), ("backstepping", bs_ns)):
        name = rn.STEP.format(law=law, what="one pass")
        res[name] = {"median_ns": ns, "p99_ns": ns * 1.2}
        ins[name] = ns * 10
    return {"bench": {"results": res}, "instructions": ins if with_instructions else {}}


def _text(data) -> str:
    lines: list[str] = []
    rn.n_joint_section(lines.append, data)
    return "\n".join(lines)


@pytest.mark.parametrize("fv_ns,bs_ns,met", [(900.0, 1100.0, True), (1200.0, 1000.0, True),
                                              (1201.0, 900.0, False), (800.0, 1500.0, False)])
def test_step_goal_verdict_follows_the_numbers(fv_ns, bs_ns, met):
    text = _text(_data(fv_ns, bs_ns))
    goal = next(line for line in text.splitlines() if "Stretch goal" in line)
    assert (": met —" in goal) is met and (": **not met** —" in goal) is (not met), goal
    assert f"FV {fv_ns:,.0f} ns, backstepping {bs_ns:,.0f} ns" in goal
    # every step against the 1,000 ns matrix path and the 1,000 ns three Pinocchio terms
    assert f"{1000 / fv_ns:.1f}× (FV)" in goal and f"{fv_ns / 1000:.2f}×" in goal


def test_one_row_per_measurement_and_instructions_only_when_counted():
    text = _text(_data(900.0, 950.0))
    rows = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(rows) == 1 + len(rn.ROWS)  # the header, then one row each
    assert "| **armctl FV step, one pass** | **900** | 1,080 | 9,000 |" in text
    remark = next(line for line in text.splitlines() if "Remark 2 at n = 7" in line)
    assert "FV executes 5 % fewer instructions (9,000 against 9,500)" in remark
    assert "-5.3 % for FV" in remark
    bare = _text(_data(900.0, 950.0, with_instructions=False))
    assert "| **armctl FV step, one pass** | **900** | 1,080 | – |" in bare
    assert "instructions (" not in bare.split("Remark 2")[1]


def test_section_says_when_it_was_not_measured():
    text = _text(None)
    assert text.startswith("## Seven joints") and "Not measured in this run" in text
    assert "--n-joint" in text and "|" not in text
