"""The ``armctl`` command line: ``paper``, ``simulate``, ``report`` and their errors.

The CLI is called through ``armctl.cli.main([...])`` (same process) or ``python -m armctl.cli``
(a subprocess, for what a user sees on stderr), so the tests run against the installed package.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl.cli as cli
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl.cli as cli

import armctl_core as core  # noqa: E402  (required: never skipped, see conftest.py)
from armctl import SimulationResult
from armctl import paper as paper_pipeline
from conftest import load_test_module  # noqa: E402

_helpers = load_test_module("cli/cli_helpers.py", "cli_helpers_for_test_cli")
_run_cli = _helpers.run_cli


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    """One full `armctl paper` run (20 s, both controllers, 10 kHz and 1 kHz)."""
    out = tmp_path_factory.mktemp("paper")
    docs = tmp_path_factory.mktemp("docs")
    assert cli.main(["paper", "--out", str(out), "--report", "--docs", str(docs),
                     "--data-rate", "0"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    return out, docs, summary


RUNS = ("backstepping_10kHz", "backstepping_1kHz", "fv_10kHz", "fv_1kHz")
BS_FIGS = ("fig03_bs_states", "fig04_bs_z1", "fig05_bs_z2", "fig06_bs_mu", "fig07_bs_adaptive",
           "fig08_bs_tau")
FV_FIGS = ("fig09_fv_states", "fig10_fv_e", "fig11_fv_edot", "fig12_fv_mu_bound",
           "fig12b_fv_adaptive", "fig13_fv_tau")


def test_paper_writes_every_promised_file(paper):
    out, docs, summary = paper
    assert set(summary["runs"]) == set(RUNS)
    for name in RUNS:
        tag = name.split("_")[1]
        stems = BS_FIGS if name.startswith("backstepping") else FV_FIGS
        expected = {f"figures/{s}_{tag}.png" for s in stems}
        assert set(summary["files"][name]["figures"]) == expected
        for rel in (*expected, f"data/{name}.npz"):
            path = out / rel
            assert path.is_file() and path.stat().st_size > 0, rel
        assert all((out / rel).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for rel in expected)
    assert (out / "figures/fig14_error_comparison.png").is_file()
    # the data files hold the run at full resolution (--data-rate 0); no CSV unless asked
    r = SimulationResult.load_npz(out / "data/fv_1kHz.npz")
    assert r.controller == "fv" and r.config["dt"] == pytest.approx(1e-3)
    assert len(SimulationResult.load_npz(out / "data/fv_10kHz.npz").t) == 200001
    assert not list(out.glob("data/*.csv"))
    # the report: the document and every PNG it embeds
    doc = (docs / "REPRODUCTION.md").read_text()
    for name in RUNS:
        for rel in summary["files"][name]["figures"]:
            assert f"(figures/{Path(rel).name})" in doc
            assert (docs / "figures" / Path(rel).name).is_file()
    assert "(figures/fig14_error_comparison.png)" in doc


def test_paper_metrics_meet_the_tracking_bounds(paper):
    _, _, summary = paper
    runs = summary["runs"]
    bs1 = runs["backstepping_1kHz"]
    assert bs1["status"] == "ok" and bs1["bounded"]
    assert max(bs1["max_abs_e"]) <= 0.05  # max |z1| over t >= 10 s at 1 kHz
    fv10 = runs["fv_10kHz"]
    assert fv10["status"] == "ok" and fv10["bounded"]
    assert max(fv10["max_abs_e"]) <= 0.005
    # within 1.5x of what the runs measure today, both sides (backstepping 1 kHz 0.0230,
    # 0.0060 rad; FV 10 kHz 0.00228, 0.00170 rad; final theta_hat 1.59 and 7.34, a_hat 9.09)
    assert np.all(np.array(bs1["max_abs_e"]) <= [0.034, 0.009])
    assert np.all(np.array(bs1["max_abs_e"]) >= [0.015, 0.004])
    assert np.all(np.array(fv10["max_abs_e"]) <= [0.0034, 0.0026])
    assert np.all(np.array(fv10["max_abs_e"]) >= [0.0015, 0.0011])
    assert 1.06 <= bs1["final_estimates"]["theta_hat"] <= 2.4
    assert 4.9 <= fv10["final_estimates"]["theta_hat"] <= 11.0
    assert 6.0 <= fv10["final_estimates"]["a_hat"] <= 13.7
    assert bs1["n_adaptive_parameters"] == 2 * 7 + 1 and fv10["n_adaptive_parameters"] == 2
    for run in runs.values():
        assert run["t_from"] == 10.0 and run["duration"] == 20.0


def test_paper_summary_metrics_agree_with_the_saved_data(paper):
    """The JSON numbers are the metrics of the NPZ written beside them (not a stale copy)."""
    from armctl import metrics

    out, _, summary = paper
    for name in ("backstepping_1kHz", "fv_10kHz"):
        r = SimulationResult.load_npz(out / f"data/{name}.npz")
        assert summary["runs"][name]["max_abs_e"] == pytest.approx(metrics.max_abs_error(r))
        assert summary["runs"][name]["tau_variation_per_s"] == pytest.approx(
            metrics.torque_variation_rate(r))


def test_paper_claims_have_a_verdict_at_each_rate(paper):
    _, docs, summary = paper
    ids = [c["id"] for c in summary["claims"]]
    assert ids == ["theorem1", "fig6", "theorem2", "theorem2_estimates", "remark1", "remark2",
                   "fig12"]
    for c in summary["claims"]:
        assert set(c["verdicts"]) == {"10 kHz", "1 kHz"}
        for v in c["verdicts"].values():
            assert v["held"] in (True, False) and v["evidence"]
    # the verdict follows from the metrics: Remark 1 at 10 kHz is FV more precise on both joints
    runs = summary["runs"]
    rem1 = next(c for c in summary["claims"] if c["id"] == "remark1")["verdicts"]["10 kHz"]
    assert rem1["held"] == all(
        f < b for f, b in zip(runs["fv_10kHz"]["max_abs_e"], runs["backstepping_10kHz"]
                              ["max_abs_e"])) and all(
        f < b for f, b in zip(runs["fv_10kHz"]["rms_e"], runs["backstepping_10kHz"]["rms_e"]))
    assert "median_ns" in summary["timing"]["fv"] and summary["timing"]["fv"]["median_ns"] > 0


def test_report_regenerates_from_summary(paper, tmp_path):
    out, docs, _ = paper
    assert cli.main(["report", str(out / "summary.json"), "--docs", str(tmp_path)]) == 0
    assert (tmp_path / "REPRODUCTION.md").read_text() == (docs / "REPRODUCTION.md").read_text()


SCENARIO = """\
controller = "fv"
rate = 2000.0
duration = 2.0
known_fraction = 0.5
omega0 = [0.5, -0.5]
q0 = [0.2, 0.6]
qd0 = [0.1, 0.0]
nodes = 5
width = 1.5

[gains]
r1 = 12.0
beta = 8.0
"""

OPTIONS = ["--controller", "fv", "--rate", "2000", "--duration", "2", "--known-fraction", "0.5",
           "--omega0", "0.5", "-0.5", "--q0", "0.2", "0.6", "--qd0", "0.1", "0", "--nodes", "5",
           "--width", "1.5", "--gain", "r1=12", "--gain", "beta=8"]


def _metrics(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())["metrics"]


def test_simulate_toml_equals_options(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text(SCENARIO)
    a, b = tmp_path / "a", tmp_path / "b"
    assert cli.main(["simulate", "--scenario", str(toml), "--out", str(a), "--no-figures"]) == 0
    assert cli.main(["simulate", *OPTIONS, "--out", str(b), "--no-figures"]) == 0
    ma, mb = _metrics(a), _metrics(b)
    assert ma["t_from"] == 1.0 and all(np.isfinite(ma["max_abs_e"]))
    for key in ("max_abs_e", "rms_e", "max_abs_tau", "tau_variation_per_s", "final_estimates",
                "n_adaptive_parameters", "dt", "n_nodes"):
        assert ma[key] == mb[key], key
    ra = SimulationResult.load_npz(a / "data/fv_2kHz.npz")
    rb = SimulationResult.load_npz(b / "data/fv_2kHz.npz")
    np.testing.assert_array_equal(ra.q, rb.q)
    assert ra.config == rb.config
    # and the scenario really was applied (not the defaults)
    assert ra.config["n_nodes"] == 5 and ra.config["gains"]["r1"] == 12.0
    assert ra.config["disturbance"]["omega0"] == [0.5, -0.5] and ra.q[0].tolist() == [0.2, 0.6]


def test_simulate_options_override_the_file(tmp_path):
    toml = tmp_path / "s.toml"
    toml.write_text(SCENARIO)
    out = tmp_path / "o"
    assert cli.main(["simulate", "--scenario", str(toml), "--dt", "1e-3", "--gain", "r1=9",
                     "--out", str(out), "--no-figures"]) == 0
    r = SimulationResult.load_npz(out / "data/fv_1kHz.npz")
    assert r.config["dt"] == 1e-3 and r.config["gains"]["r1"] == 9.0
    assert r.config["gains"]["beta"] == 8.0  # still from the file


@pytest.mark.parametrize("args, reason", [
    (["simulate", "--controller", "pid"], "invalid choice"),
    (["simulate", "--rate", "fast"], "invalid float value"),
    (["simulate", "--rate", "-5"], "rate: must be > 0"),
    (["simulate", "--gain", "r9=1"], "gains.r9: unknown gain"),
    (["simulate", "--gain", "r1"], "expected NAME=VALUE"),
    (["simulate", "--nodes", "6", "--duration", "0.01"], "nodes: the compiled core is built"),
    (["simulate", "--known-fraction", "1.5"], "known_fraction"),
    (["paper", "--duration", "0"], "--duration"),
    (["report", "/nonexistent/summary.json"], "no such summary file"),
])
def test_bad_options_give_one_line_and_nonzero_exit(args, reason, tmp_path):
    p = _run_cli(*args, "--out" if args[0] != "report" else "--docs", str(tmp_path / "o"))
    assert p.returncode != 0
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and reason in lines[0], p.stderr


@pytest.mark.parametrize("text, reason", [
    ("controller = \n", "not valid TOML"),
    ("controler = \"fv\"\n", "controler: unknown key"),
    ("q0 = [0.3]\n", "q0: expected two numbers"),
    ("duration = \"long\"\n", "duration: expected a number"),
    ("controller = \"fv\"\n[gains]\nkappa = 1.0\n", "gains.kappa: unknown gain for fv"),
    ("rate = 1000.0\ndt = 1e-3\n", "either dt or rate"),
])
def test_bad_toml_gives_one_line_and_nonzero_exit(text, reason, tmp_path):
    _, line = _helpers.scenario_refusal(tmp_path, text)
    assert reason in line


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    for cmd in (["simulate", "--duration", "0.01"], ["paper", "--duration", "0.01"]):
        p = _run_cli(*cmd, "--out", str(blocker / "sub"))
        assert p.returncode != 0
        assert "Traceback" not in p.stderr
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert len(lines) == 1 and "not writable" in lines[0], p.stderr


def test_help_documents_every_option_and_default():
    p = _run_cli("simulate", "--help")
    assert p.returncode == 0
    text = " ".join(p.stdout.split())
    for opt in ("--scenario", "--controller", "--implementation", "--rate", "--dt", "--duration",
                "--known-fraction", "--omega0", "--q0", "--qd0", "--nodes", "--width",
                "--substeps", "--gain", "--adaptive-law", "--out", "--pdf"):
        assert opt in text, opt
    for default in ("(default: backstepping)", "(default: 1000)", "(default: 20)",
                    "(default: 0.6)", "(default: 1 1)", "(default: 0.3 0.7)", "(default: 7)",
                    "r1=10.0", "kappa=0.3", "o_rate=0.2"):
        assert default in text, default


def test_extra_commands_skip_only_missing_modules(monkeypatch, tmp_path):
    import types

    monkeypatch.setattr(cli, "EXTRA_COMMANDS", ("armctl_no_such_command_module",))
    cli.build_parser()  # the module itself is absent: skipped, no error

    mod = types.ModuleType("armctl_fake_cmd")

    def add_subparser(sub):
        p = sub.add_parser("fake")
        p.set_defaults(func=lambda args: 7)

    mod.add_subparser = add_subparser
    monkeypatch.setitem(sys.modules, "armctl_fake_cmd", mod)
    monkeypatch.setattr(cli, "EXTRA_COMMANDS", ("armctl_fake_cmd",))
    assert cli.main(["fake"]) == 7  # registered and dispatched through set_defaults(func=...)

    # a module that exists but whose own import fails is a real error, not skipped
    (tmp_path / "armctl_broken_cmd.py").write_text("import armctl_missing_dependency_xyz\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(cli, "EXTRA_COMMANDS", ("armctl_broken_cmd",))
    with pytest.raises(ModuleNotFoundError, match="armctl_missing_dependency_xyz"):
        cli.build_parser()


def test_step_timing_labels_its_method(monkeypatch):
    """C++ timing when the core has time_step; otherwise Python-call time, labelled as such."""
    if hasattr(core, "time_step"):
        t = paper_pipeline.measure_step_times(n_steps=1000, repeats=3)
        assert all("inside C++" in v["method"] for v in t.values())
        monkeypatch.delattr(core, "time_step")
    t = paper_pipeline.measure_step_times(n_steps=200, repeats=3)
    assert set(t) == {"backstepping", "fv"}
    for v in t.values():
        assert "Python-call time" in v["method"] and len(v["samples_ns"]) == 3
        assert v["median_ns"] > 0 and v["n_steps"] == 200
