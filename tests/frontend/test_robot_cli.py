"""Robots from the command line, TOML scenarios and sweeps: ``armctl simulate --robot``, the
``[robot]`` table (examples/panda_fv.toml), ``armctl sweep --robots``."""

from __future__ import annotations

import json
from pathlib import Path

import armctl
import numpy as np
import pandas as pd
import pytest
from armctl import cli, scenario
from armctl.robots import load_robot
from armctl.simulation import SimulationResult
from conftest import load_test_module

ROOT = Path(__file__).resolve().parents[2]
_helpers = load_test_module("cli/cli_helpers.py", "cli_helpers_for_test_robot_cli")
_run_cli = _helpers.run_cli


def test_simulate_robot_writes_its_outputs(tmp_path):
    out = tmp_path / "run"
    limits = [50.0] * 4 + [10.0] * 3
    assert cli.main(["simulate", "--robot", "panda", "--controller", "fv", "--duration", "0.3",
                     "--payload", "1.5", "--set",
                     "safety.tau_max=" + ",".join(map(str, limits)), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["robot"]["name"] == "panda"
    assert summary["scenario"]["robot"]["payload"] == 1.5
    assert len(summary["metrics"]["max_abs_e"]) == 7
    figures = sorted(summary["files"]["figures"])
    assert figures == [f"figures/robot_{k}_1kHz.png" for k in ("e", "q", "tau")]
    for f in figures:
        assert (out / f).stat().st_size > 10_000
    manifest = json.loads((out / "manifest.json").read_text())
    assert "summary.json" in json.dumps(manifest)
    run = SimulationResult.load_npz(out / summary["files"]["data"])
    assert run.q.shape == (301, 7) and run.config["payload"] == 1.5
    assert np.all(np.abs(run.tau) <= np.array(limits) + 1e-12)
    # the same run from Python: the CLI adds nothing of its own
    direct = armctl.simulate("fv", robot="panda", payload=1.5, duration=0.3,
                             gains={"safety.tau_max": limits})
    np.testing.assert_array_equal(run.q, direct.q)


@pytest.mark.parametrize("args,message", [
    (["--robot", "pandaa"], "--robot: unknown robot 'pandaa'; known: paper2, panda"),
    (["--robot", "nowhere/arm.urdf"], "robot.urdf: no such URDF file"),
    (["--payload", "1"], "--payload: applies to robot runs"),
    (["--robot", "panda", "--payload", "-2"], "robot.payload: must be a finite mass >= 0"),
    (["--robot", "panda", "--set", "safety.tau_max=1,2"], "gains.safety.tau_max"),
    (["--robot", "panda", "--set", "arm.m1=2"], "does not apply to robot runs"),
    (["--robot", "paper2"], "bound for 6, 7 joints, this robot has 2"),
])
def test_bad_robot_gives_one_line_exit_2(args, message, tmp_path):
    p = _run_cli("simulate", *args, "--duration", "0.1", "--out", str(tmp_path / "o"))
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], p.stderr
    assert "Traceback" not in p.stderr


def test_example_robot_scenario_runs(tmp_path):
    path = ROOT / "examples" / "panda_fv.toml"
    sc = scenario.validate(scenario.load(path))
    assert sc["robot"]["name"] == "panda" and sc["robot"]["payload"] == 1.0
    kw = scenario.to_simulate_kwargs(sc)
    kw["duration"] = 0.5
    r = armctl.simulate(**kw)
    assert r.ok and r.config["robot"] == "panda" and r.config["payload"] == 1.0
    assert r.config["hardened"] is True
    assert np.abs(r.error).max() < 0.05  # the hardened FV tracks the loaded Panda


def test_robot_table_by_urdf_relative_to_the_file(tmp_path):
    (tmp_path / "arm.urdf").write_text(load_robot("panda").urdf)
    path = tmp_path / "sc.toml"
    path.write_text('controller = "pd"\nduration = 0.2\n[robot]\nurdf = "arm.urdf"\n'
                    'plant = "mujoco"\n')
    sc = scenario.validate(scenario.load(path))
    r = armctl.simulate(**scenario.to_simulate_kwargs(sc))
    assert r.ok and r.q.shape == (201, 7) and r.config["plant"] == "mujoco"


@pytest.mark.parametrize("table,message", [
    ('name = "panda"\ncolour = 1', "robot.colour: unknown key"),
    ('name = "robby"', "robot.name: unknown robot 'robby'"),
    ('name = "panda"\nurdf = "a.urdf"', "robot: give either name"),
    ('name = "panda"\nplant = "gazebo"', "robot.plant: expected one of armctl, mujoco"),
    ('name = "panda"\npayload = nan', "robot.payload: must be a finite mass"),
    ('name = "panda"\narmature = [0.1, 0.1]', "armature: expected a scalar or 7 values"),
    ('urdf = "missing.urdf"', "robot.urdf: no such URDF file"),
])
def test_bad_robot_table_names_the_field_and_the_file(table, message, tmp_path):
    p, line = _helpers.scenario_refusal(tmp_path, f"[robot]\n{table}\n")
    assert p.returncode == 2, p.stderr
    assert message in line


def test_one_row_sweep_over_two_robots(tmp_path):
    from armctl.sweep import Study, run_sweep

    study = Study(controllers=("fv:hardened",), robots=("panda", "xarm7"), duration=0.4,
                  parameters={"payload": [0.0, 2.0]})
    res = run_sweep(study, tmp_path / "sw", progress=False)
    t = res.table
    assert len(t) == 4 and list(t["robot"]) == ["panda", "xarm7", "panda", "xarm7"]
    assert list(t["joints"]) == [7, 7, 7, 7] and list(t["payload"]) == [0.0, 0.0, 2.0, 2.0]
    assert (t["status"] == "ok").all()
    on_disk = pd.read_csv(tmp_path / "sw" / "runs.csv", keep_default_na=False)
    assert list(on_disk["robot"]) == list(t["robot"])
    # each row is the run armctl.simulate gives for it
    row = t.iloc[2]
    r = armctl.simulate("fv", robot="panda", payload=2.0, hardened=True, duration=0.4)
    from armctl.metrics import max_abs_error

    late = max_abs_error(r, study.t_from)
    assert row["max_abs_e1"] == late[0] and row["max_abs_e_all"] == max(late)
    assert row["tracks"] == bool(max(late) <= study.track_tol)


def test_sweep_robots_are_checked():
    from armctl.sweep import Study

    with pytest.raises(ValueError, match="robots: pandaa: robot: unknown robot"):
        Study(controllers=("pd",), robots=("pandaa",), duration=0.4)
    with pytest.raises(ValueError, match=r"parameters.q0_1: does not apply to robot runs"):
        Study(controllers=("pd",), robots=("panda",), duration=0.4,
              parameters={"q0_1": [0.1, 0.2]})
