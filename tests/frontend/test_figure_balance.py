"""How ``armctl paper`` shares its figures out: one figure process per controller, and the
comparison figure (whose last runs end after both have forked) sent to the one predicted to
end first by the cost table ``paper.FIGURE_CPU_S``, with stand-ins of the runs that draw
exactly the figure of the runs themselves; every figure is still written once."""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl  # noqa: F401
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))

from armctl import paper, plots, simulate


def test_the_cost_table_covers_every_figure_of_the_paper():
    for controller in paper.PAPER_CONTROLLERS:
        r = simulate(controller, dt=1e-3, duration=0.05)
        for stem, _ in plots.figure_specs(r):
            assert stem in paper.FIGURE_CPU_S, stem
    assert "fig14_error_comparison" in paper.FIGURE_CPU_S
    assert all(v > 0 for v in paper.FIGURE_CPU_S.values())
    task = ("rated", 0, "fig09_fv_states_10kHz", "d", ("png",))
    assert paper.figure_cost(task) == paper.FIGURE_CPU_S["fig09_fv_states"]
    assert paper.figure_cost(("plain", 0, "pd_states", "d", ("png",))) == \
        paper.DEFAULT_FIGURE_CPU_S


def test_comparison_stand_ins_draw_the_figure_of_the_runs(tmp_path):
    """The stand-ins keep only the samples the figure's envelope keeps, and the comparison
    figure drawn from them is byte for byte the one drawn from the runs."""
    runs = [simulate("backstepping", dt=1e-4, duration=2.0),
            simulate("fv", dt=1e-3, duration=2.0),
            simulate("fv", dt=1e-3, duration=2.0, hardened=True)]
    stand = [plots.comparison_stand_in(r) for r in runs]
    assert len(stand[0].t) < len(runs[0].t) / 5  # 20,001 samples: really thinned
    for s, r in zip(stand, runs):
        assert s.controller == r.controller and s.config == r.config
        assert set(np.asarray(s.t)) <= set(np.asarray(r.t))
        assert s.error.shape == (len(s.t), 2)
        norm = np.linalg.norm(r.error, axis=1)
        assert np.max(np.linalg.norm(s.error, axis=1)) == np.max(norm)  # the peak is kept

    def digest(fig, name):
        path = plots.save(fig, tmp_path, name)[0]
        return hashlib.sha256(path.read_bytes()).hexdigest()

    assert digest(plots.error_comparison(stand), "stand") == \
        digest(plots.error_comparison(runs), "runs")


@pytest.mark.parametrize("jobs", [2, 1])
def test_every_figure_is_written_once_and_the_comparison_by_a_figure_process(tmp_path, jobs):
    out = tmp_path / "p"
    summary = paper.run_paper(out, duration=1.0, data="none", jobs=jobs)
    timing = summary["output_timing_s"]
    # two figure processes: the backstepping one was forked first with the cheaper figures
    # (FIGURE_CPU_S), so it is predicted to end first; without fork, this process draws it
    assert timing["comparison_drawn_by"] == (0 if jobs == 2 else None)
    figures = [f for v in summary["files"].values() for f in v["figures"]]
    assert len(figures) == len(set(figures)) == 25
    assert all((out / f).is_file() and (out / f).stat().st_size > 10000 for f in figures)
    assert summary["files"]["comparison"]["figures"] == ["figures/fig14_error_comparison.png"]
    assert timing["runs"]["comparison"]["plot_s"] > 0
    for name in summary["runs"]:  # each run's figures were drawn and timed
        assert timing["runs"][name]["plot_s"] > 0, name
        assert len(summary["files"][name]["figures"]) == 6, name
    assert json.loads((out / "summary.json").read_text())["output_timing_s"][
        "comparison_drawn_by"] == timing["comparison_drawn_by"]
