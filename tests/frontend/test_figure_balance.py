"""How ``armctl paper`` shares its figures out: the split by measured cost
(``paper.split_by_cost``), the cost table covering every figure it draws, and the main
process drawing its share and the comparison figure (every figure still written once)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

try:
    import armctl  # noqa: F401
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

from armctl import paper, plots, simulate


def _tasks(stems):
    return [("rated", 0, f"{s}_1kHz", "d", ("png",)) for s in stems]


def test_split_keeps_the_cheapest_within_the_share_in_order():
    stems = list(paper.FIGURE_CPU_S)[:12]  # the two controllers' figures
    tasks = _tasks(stems)
    total = sum(paper.figure_cost(t) for t in tasks)
    for share in (0.0, 0.1, 0.25, 0.5, 1.0):
        rest, kept = paper.split_by_cost(tasks, share)
        assert sorted(rest + kept) == sorted(tasks)  # every task once
        assert [t for t in tasks if t in rest] == rest  # each part in the given order
        assert [t for t in tasks if t in kept] == kept
        cost_kept = sum(paper.figure_cost(t) for t in kept)
        assert cost_kept <= share * total + 1e-9, share
        if rest:  # the cheapest left out would not have fitted
            cheapest = min(paper.figure_cost(t) for t in rest)
            assert cost_kept + cheapest > share * total or \
                cheapest >= max((paper.figure_cost(t) for t in kept), default=0.0), share
            assert all(paper.figure_cost(k) <= paper.figure_cost(r) for k in kept
                       for r in rest), share
    assert paper.split_by_cost(tasks, 1.0) == ([], tasks)
    assert paper.split_by_cost([], 0.25) == ([], [])


def test_the_cost_table_covers_every_figure_of_the_paper():
    for controller in paper.PAPER_CONTROLLERS:
        r = simulate(controller, dt=1e-3, duration=0.05)
        for stem, _ in plots.figure_specs(r):
            assert stem in paper.FIGURE_CPU_S, stem
    assert "fig14_error_comparison" in paper.FIGURE_CPU_S
    assert all(v > 0 for v in paper.FIGURE_CPU_S.values())


@pytest.mark.parametrize("jobs", [2, 1])
def test_main_process_draws_its_share_and_every_figure_is_written_once(tmp_path, jobs):
    out = tmp_path / "p"
    summary = paper.run_paper(out, duration=1.0, data="none", jobs=jobs)
    timing = summary["output_timing_s"]
    fv = [t for t in paper._figure_tasks([simulate("fv", dt=1e-3, duration=0.05)], "d",
                                         ("png",), rated=True)] * len(paper.PAPER_DTS)
    kept = paper.split_by_cost(fv, paper.MAIN_FIGURE_SHARE)[1]
    assert timing["main_plot_figures"] == len(kept) + 1 >= 2  # its share and fig14
    assert timing["main_plot_cpu_s"] > 0
    figures = [f for v in summary["files"].values() for f in v["figures"]]
    assert len(figures) == len(set(figures)) == 25
    assert all((out / f).is_file() and (out / f).stat().st_size > 10000 for f in figures)
    assert summary["files"]["comparison"]["figures"] == ["figures/fig14_error_comparison.png"]
    assert timing["runs"]["comparison"]["plot_s"] > 0
    for name in summary["runs"]:  # each run's figures were drawn (somewhere) and timed
        assert timing["runs"][name]["plot_s"] > 0, name
    assert json.loads((out / "summary.json").read_text())["output_timing_s"][
        "main_plot_figures"] == timing["main_plot_figures"]
