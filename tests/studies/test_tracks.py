"""The "tracks" metric: late max |e| within a tolerance and max |τ| within a torque limit,
beside the theorems' "bounded"; its use in sweep tables and their summary."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

try:
    import armctl.sweep as S
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl.sweep as S

from armctl import metrics, simulate


def _fake(error, tau, status="ok"):
    """A result-like object with given e and τ over t in [0, 20]."""
    class R:
        pass

    r = R()
    r.t = np.linspace(0, 20, len(error))
    r.xd = np.zeros((len(error), 2))
    r.q = np.asarray(error, float)
    r.tau = np.asarray(tau, float)
    r.status = status
    r.ok = status == "ok"
    r.error = r.q - r.xd
    return r


def test_tracks_follows_its_definition_at_the_limits():
    n = 201
    e = np.zeros((n, 2))
    tau = np.zeros((n, 2))
    e[:100] = 5.0  # a large transient before t_from = 10 s does not count
    e[150, 1] = 0.2  # exactly at the tolerance: tracks
    tau[10, 0] = -100.0  # exactly at the limit, during the transient: tracks
    assert metrics.tracks(_fake(e, tau))
    e[150, 1] = 0.2001
    rep = metrics.tracks_report(_fake(e, tau))
    assert not rep["tracks"] and "max |e|" in rep["why_not"]
    e[150, 1] = 0.0
    tau[10, 0] = -100.5  # the torque limit counts over the whole run
    rep = metrics.tracks_report(_fake(e, tau))
    assert not rep["tracks"] and "tau" in rep["why_not"]
    assert metrics.tracks(_fake(e, tau), tau_limit=101.0)
    assert not metrics.tracks(_fake(np.zeros((n, 2)), np.zeros((n, 2)), status="diverged"))
    assert metrics.TRACK_E_TOL == 0.2 and metrics.TRACK_TAU_LIMIT == 100.0


def test_bounded_but_not_tracking_pd_at_300_hz():
    """The theorems' "bounded" holds for PD at 300 Hz; "tracks" does not."""
    r = simulate("pd", dt=1 / 300, duration=20.0)
    assert metrics.is_bounded(r)
    rep = metrics.tracks_report(r)
    assert not rep["tracks"]
    assert max(rep["max_abs_e"]) > 1.0 and max(rep["max_abs_tau"]) > 1e3


def test_sweep_with_pd_and_fv_at_300_hz_reports_them_as_not_tracking(tmp_path, capsys):
    study = S.Study(controllers=("pd", "backstepping", "fv"), mode="grid",
                    parameters={"rate_hz": [300.0, 1000.0]}, duration=20.0)
    res = S.run_sweep(study, tmp_path / "sw", progress=False, workers=2)
    t = res.table
    row = {(c, r): rec for c, r, rec in zip(t["controller"], t["rate_hz"],
                                            t.to_dict("records"))}
    assert not row[("pd", 300.0)]["tracks"] and not row[("fv", 300.0)]["tracks"]
    assert row[("pd", 1000.0)]["tracks"] and row[("backstepping", 1000.0)]["tracks"]
    # PD at 300 Hz is bounded in the theorems' sense, yet loses the trajectory
    assert row[("pd", 300.0)]["bounded"] and row[("pd", 300.0)]["max_abs_e2"] > 1.0
    # the tracks column agrees with the metric recomputed from the row
    for rec in t.to_dict("records"):
        assert rec["tracks"] == metrics.tracks_row(
            [rec["max_abs_e1"], rec["max_abs_e2"]], [rec["max_abs_tau1"], rec["max_abs_tau2"]],
            rec["status"] == "ok")
    # a run that stopped carries its message in its row and in the summary
    stopped = t[t["status"] != "ok"]
    assert len(stopped) and all(m.startswith("run stopped:") for m in stopped["message"])
    summary = S.summary_table(t)
    assert summary.loc["pd", "tracks"] == 0.5
    for c in stopped["controller"]:
        assert summary.loc[c, "message"].startswith("run stopped:")
    assert (tmp_path / "sw" / "tracking_region.png").is_file()
    assert (tmp_path / "sw" / "error_vs_rate_hz.png").is_file()


def test_errored_run_row_and_summary_carry_the_message():
    run = {"run_id": 0, "draw": 0, "controller": "fv", "seed": 1, **S.PARAMETERS,
           "n_nodes": 6}  # 6 nodes: the compiled core does not provide it
    study = S.Study(controllers=("fv",)).as_dict()
    row = S.run_one(run, study)
    assert row["status"] == "error" and row["message"] and not row["tracks"]
    import pandas as pd

    t = pd.DataFrame([row])
    assert S.summary_table(t).loc["fv", "message"] == row["message"]
    assert math.isnan(row["max_abs_e1"])


def test_random_mode_needs_runs(tmp_path, capsys):
    code = S.main(["--mode", "random", "--controllers", "pd", "--out", str(tmp_path / "x"),
                   "--no-progress"])
    assert code == 2
    assert "--runs" in capsys.readouterr().err


def test_sweep_plots_label_every_axis_with_a_unit(tmp_path, monkeypatch):
    import re

    from matplotlib.figure import Figure

    drawn = []
    real = Figure.savefig

    def spy(self, *a, **k):
        drawn.append(self)
        return real(self, *a, **k)

    monkeypatch.setattr(Figure, "savefig", spy)
    study = S.Study(controllers=("pd", "computed_torque"), mode="grid",
                    parameters={"rate_hz": [300.0, 1000.0], "known_fraction": [0.4, 0.8]},
                    duration=2.0)
    S.run_sweep(study, tmp_path / "sw", progress=False, workers=2)
    assert len(drawn) == 3  # error_vs_known_fraction, error_vs_rate_hz, tracking_region
    unit = re.compile(r"\([^()]*\)\s*$")
    for fig in drawn:
        assert fig.dpi >= 150
        for ax in fig.axes:
            for label in (ax.get_xlabel(), ax.get_ylabel()):
                if label:
                    assert unit.search(label), label
                    assert label.split(" (")[0] not in S.PARAMETERS, label  # readable names
            assert ax.get_xlabel(), "x axis without a label"
    names = {ax.get_xlabel() for fig in drawn for ax in fig.axes}
    assert "control rate (Hz)" in names and "rate_hz" not in names
