"""The generated closed-loop section of BENCHMARKS.md (bench/report_loop.py): its table has
the stated columns, one row per case and substep count, and its verdicts and its prose on what
the targets would take follow the numbers it is given. Speed is never asserted: the numbers
here are either made up (to drive the verdicts) or from a tiny real run (to show the
generator's closed-loop part runs end to end)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import report_loop  # noqa: E402


def _row(label, substeps, simulate_ns, numba_ns=None, core_ns=None, q_tau_ns=None,
         default=True, periods=1000):
    """A closed_loop_comparison-shaped row with the given per-period figures (ns)."""
    core_ns = simulate_ns * 0.8 if core_ns is None else core_ns
    q_tau_ns = core_ns * 0.8 if q_tau_ns is None else q_tau_ns
    ms = periods * 1e-6
    hardened = label.endswith("(hardened)")
    r = {"controller": "fv" if hardened else label, "hardened": hardened, "label": label,
         "nodes": 7, "duration_s": periods * 1e-3, "periods": periods, "substeps": substeps,
         "default_substeps": default, "rounds": 3, "status": "ok",
         "simulate_ms": simulate_ns * ms, "core_ms": core_ns * ms,
         "core_q_tau_ms": q_tau_ns * ms, "simulate_per_period_ns": simulate_ns,
         "core_per_period_ns": core_ns, "core_q_tau_per_period_ns": q_tau_ns,
         "core_equals_simulate": True, "core_q_tau_equals_simulate": True,
         "numba_ms": None, "numba_per_period_ns": None, "max_abs_diff_q_rad": None,
         "agree_1e12_until_s": None, "ratio_numba_to_simulate": None,
         "ratio_numba_to_core_q_tau": None}
    if numba_ns is not None:
        r.update(numba_ms=numba_ns * ms, numba_per_period_ns=numba_ns,
                 max_abs_diff_q_rad=1e-14, agree_1e12_until_s=r["duration_s"],
                 ratio_numba_to_simulate=numba_ns / simulate_ns,
                 ratio_numba_to_core_q_tau=numba_ns / q_tau_ns)
    return r


def _section(rows, extra=None) -> list[str]:
    lines: list[str] = []
    report_loop.closed_loop_section(lines.append, {"closed_loops": rows}, extra)
    return lines


def _table(lines):
    head = next(i for i, s in enumerate(lines) if s.startswith("| controller | substeps |"))
    body = []
    for s in lines[head + 2:]:
        if not s.startswith("|"):
            break
        body.append([c.strip() for c in s.strip("|").split("|")])
    return [c.strip() for c in lines[head].strip("|").split("|")], body


def _verdict(lines, label, what):
    return next(s for s in lines if s.startswith(f"| {label}: ") and what in s)


def test_table_has_the_columns_and_a_row_per_case():
    rows = [_row("backstepping", 4, 2000, numba_ns=2100), _row("fv", 4, 1500, numba_ns=1400),
            _row("fv (hardened)", 4, 1600), _row("backstepping", 1, 800, numba_ns=900,
                                                 default=False)]
    cols, body = _table(_section(rows))
    assert cols == report_loop.COLUMNS
    assert [b[0] for b in body] == ["backstepping", "fv", "fv (hardened)", "backstepping"]
    assert [b[1] for b in body] == ["4 (default)", "4 (default)", "4 (default)", "1"]
    assert all(len(b) == len(cols) for b in body)
    hardened = body[2]
    assert hardened[cols.index("Numba")] == "–"  # no Numba loop for the hardened preset
    assert body[0][cols.index("armctl.simulate / period")] == "2,000 ns"
    assert body[0][cols.index("Numba ÷ armctl.simulate")] == "1.05×"


@pytest.mark.parametrize("simulate_ns,met", [(340.0, True), (350.0, True), (351.0, False)])
def test_period_verdict_follows_the_numbers(simulate_ns, met):
    lines = _section([_row("backstepping", 4, simulate_ns, numba_ns=10 * simulate_ns)])
    v = _verdict(lines, "backstepping", "a period through")
    assert v.endswith("| met |" if met else "**not met** |"), v
    assert f"{simulate_ns:,.0f} ns" in v


@pytest.mark.parametrize("numba_ns,met", [(2999.0, False), (3000.0, True), (4000.0, True)])
def test_numba_verdict_follows_the_numbers(numba_ns, met):
    lines = _section([_row("fv", 4, 1000.0, numba_ns=numba_ns)])
    v = _verdict(lines, "fv", "faster than the Numba loop")
    assert v.endswith("| met |" if met else "**not met** |"), v
    assert f"{numba_ns / 1000:.2f}×" in v


def test_the_hardened_preset_gets_no_numba_verdict():
    lines = _section([_row("fv (hardened)", 4, 1000.0)])
    assert _verdict(lines, "fv (hardened)", "a period through")
    assert not any(s.startswith("| fv (hardened): ") and "Numba" in s for s in lines)


def test_what_it_would_take_follows_the_numbers():
    rows = [_row("backstepping", 4, 1400.0, numba_ns=1400.0, core_ns=1200.0, q_tau_ns=700.0),
            _row("backstepping", 1, 300.0, numba_ns=400.0, default=False)]
    text = report_loop.what_it_would_take(rows)
    assert "needs 4.0× less time a period" in text  # 1400 / 350
    assert "2.0× too slow" in text  # the q, τ loop alone: 700 / 350
    assert "at one substep armctl.simulate takes 300 ns" in text and "(the target met)" in text
    assert "467 ns a period or less, 3.0× faster than now" in text  # 1400 / 3, 3 / 1.0
    cg = {("backstepping", 4, "q,tau"): 7000.0}
    assert "at most 3,500 instructions a period instead of 7,000" in \
        report_loop.what_it_would_take(rows, cg)  # 0.1 ns an instruction
    done = report_loop.what_it_would_take([_row("fv", 4, 300.0, numba_ns=1000.0)])
    assert done.endswith("every target above is met in this run.")


def test_a_bit_difference_between_core_and_simulate_is_shown():
    r = _row("fv", 4, 1000.0, numba_ns=900.0)
    r["core_q_tau_equals_simulate"] = False
    cols, body = _table(_section([r]))
    assert body[0][cols.index("core = simulate (bits)")] == "**no**"


def test_callgrind_table_and_shares():
    cg = {"valgrind": "valgrind-3.19.0", "compiler": "g++ -O3 -DNDEBUG", "against": True,
          "cases": [{"controller": "backstepping", "substeps": 4, "records": "q,tau",
                     "now": 5000.0, "against": 6000.0},
                    {"controller": "zero", "substeps": 4, "records": "q,tau", "now": 4000.0,
                     "against": 5000.0},
                    {"controller": "zero", "substeps": 1, "records": "q,tau", "now": 1000.0,
                     "against": 1200.0}]}
    lines = _section([_row("backstepping", 4, 2000.0, numba_ns=2000.0)],
                     {"closed_loop_callgrind": cg})
    assert "| backstepping | q, τ | 4 | 5,000 | 6,000 | -16.7 % |" in lines
    text = "\n".join(lines)
    assert "(ZeroController) 4,000 (80 %)" in text
    assert "at one substep the plant takes 1,000 (4.0× fewer)" in text


def test_generator_runs_on_a_tiny_real_run(tmp_path):
    # The closed-loop part end to end: the real rows of bench_python on 20 ms runs, one round,
    # two cases, then the section from them.
    assert importlib.util.find_spec("numba") is not None, "numba (the bench extra) is needed"
    import bench_python

    rows = bench_python.closed_loop_rows(0.02, 1, cases=(("backstepping", False),
                                                         ("fv", True)), substeps=(0, 1))
    assert [(r["label"], r["substeps"]) for r in rows] == [
        ("backstepping", 4), ("fv (hardened)", 4), ("backstepping", 1), ("fv (hardened)", 1)]
    for r in rows:
        assert r["status"] == "ok" and r["periods"] == 20
        assert r["core_equals_simulate"] and r["core_q_tau_equals_simulate"]
        assert r["simulate_per_period_ns"] == pytest.approx(r["simulate_ms"] * 1e6 / 20)
    bs = rows[0]
    assert bs["max_abs_diff_q_rad"] <= 1e-12 and bs["agree_1e12_until_s"] == bs["duration_s"]
    text = report_loop.closed_loop_only(True, None, {}, "test", rows=rows)
    cols, body = _table(text.splitlines())
    assert cols == report_loop.COLUMNS and len(body) == 4
    lines = text.splitlines()
    for r in rows[:2]:
        v = _verdict(lines, r["label"], "a period through")
        assert v.endswith("| met |" if r["simulate_per_period_ns"] <= 350 else
                          "**not met** |")
