"""Joint damping and friction loss the controller does not know, from every front end:
``armctl.simulate(robot=..., plant="mujoco", damping=, frictionloss=)`` (scalars or per joint,
validated by name), the TOML ``[robot]`` table and the CLI flags ``--damping`` and
``--frictionloss``; MuJoCo's plant only (refused on armctl's plant); and that they reach MuJoCo:
the run equals one on a MuJoCo model built here with those dof_damping / dof_frictionloss, and
heavy damping on one joint slows that joint against the same controller."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import armctl
import numpy as np
import pytest
from armctl import cli, robot_sim, scenario
from armctl.mujoco_plant import MujocoPlant, simulate_mujoco
from armctl.robots import mujoco_model_from_urdf

DURATION = 0.3
DAMPING = [0.5, 0.4, 0.3, 0.2, 0.1, 0.05, 0.02]


@pytest.mark.parametrize("kwargs,error,match", [
    ({"damping": -0.1}, ValueError, r"^damping: must be finite and >= 0 N m s/rad, got "
                                    r"\[-0\.1, "),
    ({"damping": float("nan")}, ValueError, r"^damping: must be finite and >= 0"),
    ({"damping": [0.1] * 3}, ValueError, r"^damping: expected a scalar or shape \(7,\) \(the "
                                         r"robot's joints\), got shape \(3,\)"),
    ({"damping": "lots"}, TypeError, r"^damping: expected a real number >= 0 or 7 of them"),
    ({"damping": True}, TypeError, r"^damping: expected a real number"),
    ({"frictionloss": [0.1] * 6 + [float("inf")]}, ValueError,
     r"^frictionloss: must be finite and >= 0 N m, got"),
    ({"frictionloss": [[0.1] * 7]}, ValueError, r"^frictionloss: expected a scalar or shape"),
    ({"damping": 0.1, "plant": "armctl"}, ValueError,
     r"^damping: applies to plant='mujoco' only \(armctl's own plant, the Pinocchio model, "
     r"has no joint damping\)"),
    ({"frictionloss": [0.0] * 6 + [0.2], "plant": "armctl"}, ValueError,
     r"^frictionloss: applies to plant='mujoco' only"),
])
def test_bad_values_are_refused_by_name(kwargs, error, match):
    args = {"robot": "panda", "plant": "mujoco", "duration": 0.01, **kwargs}
    with pytest.raises(error, match=match):
        armctl.simulate("fv", **args)


def test_the_paper_arm_refuses_them():
    for name in ("damping", "frictionloss"):
        with pytest.raises(ValueError, match=rf"^{name}: applies to robot runs only"):
            armctl.simulate("fv", duration=0.01, **{name: 0.1})


def test_zero_is_the_default_and_is_accepted_on_armctls_plant():
    a = armctl.simulate("pd", robot="panda", duration=0.02)
    b = armctl.simulate("pd", robot="panda", duration=0.02, damping=0.0, frictionloss=[0.0] * 7)
    np.testing.assert_array_equal(a.q, b.q)


def test_they_reach_mujoco_and_only_mujoco():
    r = armctl.simulate("pd", robot="panda", plant="mujoco", duration=DURATION,
                        damping=DAMPING, frictionloss=0.3)
    assert r.ok and r.config["damping"] == DAMPING and r.config["frictionloss"] == [0.3] * 7
    # the same run on a MuJoCo model given those joint properties here
    o = robot_sim.robot_objects("pd", robot="panda", plant="mujoco", duration=DURATION)
    assert np.all(o["damping"] == 0) and np.all(o["frictionloss"] == 0)
    loaded = o["loaded"]
    model = mujoco_model_from_urdf(loaded.urdf, armature=loaded.armature,
                                   gravity=loaded.gravity, timestep=1e-3 / 4)
    model.dof_damping[:] = DAMPING
    model.dof_frictionloss[:] = 0.3
    mine = simulate_mujoco(o["controller"], MujocoPlant(model), o["sampler"], dt=1e-3,
                           substeps=4, duration=DURATION, q0=o["q0"], qd0=o["qd0"],
                           disturbance=o["disturbance"])
    np.testing.assert_allclose(r.q, mine.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r.tau, mine.tau, rtol=0, atol=1e-12)
    # and they matter: the undamped plant moves differently under the same controller
    free = armctl.simulate("pd", robot="panda", plant="mujoco", duration=DURATION)
    assert np.abs(free.q - r.q).max() > 1e-4


def test_heavy_damping_on_one_joint_slows_that_joint():
    # 50 N m s/rad on joint 1 (the reference asks 0.2 rad/s: up to 10 N m of drag, unknown to
    # PD + gravity): joint 1 lags its reference more than undamped; the others hardly change
    runs = {b: armctl.simulate("pd", robot="panda", plant="mujoco", duration=2.0,
                               damping=[b] + [0.0] * 6, disturbance="none")
            for b in (0.0, 50.0)}
    e = {b: np.abs(r.error[r.t >= 1.0]).max(axis=0) for b, r in runs.items()}
    assert e[50.0][0] > 2.0 * e[0.0][0]
    np.testing.assert_allclose(e[50.0][1:], e[0.0][1:], rtol=0.5)


def test_the_toml_robot_table_takes_them():
    raw = {"controller": "pd", "duration": 0.05,
           "robot": {"name": "panda", "plant": "mujoco", "damping": 0.2,
                     "frictionloss": [0.1] * 7}}
    sc = scenario.validate(raw)
    assert sc["robot"]["damping"] == [0.2] * 7 and sc["robot"]["frictionloss"] == [0.1] * 7
    kw = scenario.to_simulate_kwargs(sc)
    assert kw["damping"] == [0.2] * 7 and kw["frictionloss"] == [0.1] * 7
    r = armctl.simulate(**kw)
    direct = armctl.simulate("pd", robot="panda", plant="mujoco", duration=0.05, damping=0.2,
                             frictionloss=0.1)
    np.testing.assert_array_equal(r.q, direct.q)
    # without them: no key reaches armctl.simulate (its default, 0)
    plain = scenario.to_simulate_kwargs(scenario.validate(
        {"controller": "pd", "robot": {"name": "panda"}}))
    assert "damping" not in plain and "frictionloss" not in plain
    for table, match in (({"damping": -1}, r"^robot\.damping: must be finite and >= 0"),
                         ({"frictionloss": [0.1, 0.2]}, r"^robot\.frictionloss: expected a "
                                                        r"scalar or shape \(7,\)"),
                         ({"plant": "armctl", "damping": 0.1},
                          r"^robot\.damping: applies to plant='mujoco' only")):
        with pytest.raises(scenario.ScenarioError, match=match):
            scenario.validate({"controller": "pd", "robot": {"name": "panda", **table}})


def test_the_cli_flags_take_them(tmp_path):
    out = tmp_path / "run"
    assert cli.main(["simulate", "--robot", "panda", "--plant", "mujoco", "--controller", "pd",
                     "--duration", "0.05", "--damping", "0.2",
                     "--frictionloss", ",".join(["0.1"] * 7), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"]["robot"]["damping"] == [0.2] * 7
    assert summary["scenario"]["robot"]["frictionloss"] == [0.1] * 7
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    for args, message in (
            (["--robot", "panda", "--damping", "0.1"], "robot.damping: applies to "
                                                       "plant='mujoco' only"),
            (["--damping", "0.1"], "--damping: applies to robot runs"),
            (["--robot", "panda", "--plant", "mujoco", "--frictionloss", "a,b"],
             "--frictionloss: expected a number or numbers separated by commas")):
        p = subprocess.run([sys.executable, "-m", "armctl.cli", "simulate", *args,
                            "--duration", "0.05", "--out", str(tmp_path / "o")],
                           capture_output=True, text=True, env=env, timeout=600)
        assert p.returncode == 2, p.stderr
        assert message in p.stderr and "Traceback" not in p.stderr, p.stderr
