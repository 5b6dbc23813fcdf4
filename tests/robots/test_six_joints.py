"""Six-joint robots, node counts at n joints and the quintic/spline references on armctl's own
plant (python/src/bind_arm_6.cpp, bind_model.hpp, bind_simulate.hpp, python/armctl/robot_sim.py).

The independent truths: the NumPy reference on Python ``pin`` models of the same URDF
(``implementation="reference"``: its own laws, RK4 loop and quintic/spline code), and MuJoCo
built from the same URDF (its own rigid-body code) for the 6-joint plant.
"""

from __future__ import annotations

import armctl
import armctl_core as core
import numpy as np
import pytest
from armctl import robot_sim
from armctl.robots import ROBOTS, load_robot
from armctl.simulation import SIGNALS

CONTROLLERS = ("backstepping", "fv", "pd", "computed_torque")
SHORT = 0.2
#: core against the reference on the same robot, a whole loop (q, rad): measured 7e-16 (quintic)
#: and 1e-16 (spline) over 0.2 s; a wrong law, model, payload or trajectory on one side moves
#: them far more than this within 0.1 s.
Q_TOL = 1e-9


@pytest.fixture(scope="module")
def ur5():
    return load_robot("ur5")


def test_six_joint_packaged_robots_are_the_ones_bound():
    sixes = [name for name in ROBOTS if name != "paper2" and load_robot(name).n == 6]
    assert {"ur3", "ur5", "ur10"} <= set(sixes)
    assert robot_sim.bound_joint_counts() == (6, 7)
    for stem in ("FVParams6", "FVController6", "BacksteppingController6", "PDController6",
                 "ComputedTorqueController6", "SimSettings6", "DisturbanceParams6"):
        assert hasattr(core, stem), stem


@pytest.mark.parametrize("name", [r for r in ROBOTS if r != "paper2"])
def test_every_packaged_robot_runs_on_the_core(name):
    rob = load_robot(name)
    r = armctl.simulate("pd", robot=name, duration=SHORT)
    assert r.ok and r.q.shape == (round(SHORT / 1e-3) + 1, rob.n)
    assert rob.n in robot_sim.bound_joint_counts()


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_ur5_from_python_on_both_plants(ur5, controller):
    own = armctl.simulate(controller, robot="ur5", duration=SHORT, payload=0.5)
    mj = armctl.simulate(controller, robot="ur5", plant="mujoco", duration=SHORT, payload=0.5)
    rows = round(SHORT / 1e-3) + 1
    for r in (own, mj):
        assert r.ok, r.status
        assert r.config["robot"] == "ur5" and len(r.config["joints"]) == 6
        for name in SIGNALS[1:]:
            assert getattr(r, name).shape == (rows, 6), name
        assert np.all(np.abs(r.tau) <= ur5.torque_limit + 1e-12)
    # two independent plants from the same URDF, armature and payload
    assert np.abs(own.q - mj.q).max() < 1e-4
    assert np.abs(own.error).max() > 1e-3  # the comparison is not of zeros


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_ur5_from_the_cli_and_toml_equals_python(controller, tmp_path):
    import json

    from armctl import cli, scenario
    from armctl.simulation import SimulationResult

    nodes = 28 if controller in ("backstepping", "fv") else 7
    out = tmp_path / "run"
    assert cli.main(["simulate", "--robot", "ur5", "--controller", controller,
                     "--duration", "0.2", "--nodes", str(nodes), "--no-figures",
                     "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["metrics"]["max_abs_e"]) == 6
    run = SimulationResult.load_npz(out / summary["files"]["data"])
    direct = armctl.simulate(controller, robot="ur5", duration=0.2, n_nodes=nodes)
    assert run.q.shape == (201, 6) and run.config["n_nodes"] == nodes
    np.testing.assert_array_equal(run.q, direct.q)
    path = tmp_path / "ur5.toml"
    path.write_text(f'controller = "{controller}"\nduration = 0.2\nnodes = {nodes}\n'
                    '[robot]\nname = "ur5"\npayload = 0.5\n')
    sc = scenario.validate(scenario.load(path))
    r = armctl.simulate(**scenario.to_simulate_kwargs(sc))
    again = armctl.simulate(controller, robot="ur5", payload=0.5, duration=0.2, n_nodes=nodes)
    assert r.ok and r.q.shape == (201, 6) and r.config["robot"] == "ur5"
    np.testing.assert_array_equal(r.q, again.q)
    assert np.abs(r.q - direct.q).max() > 0  # the payload reached the TOML run's plant


def test_reference_from_toml(tmp_path):
    from armctl import scenario

    path = tmp_path / "ur5_ref.toml"
    path.write_text('controller = "pd"\nimplementation = "reference"\nduration = 0.1\n'
                    '[robot]\nname = "ur5"\n')
    sc = scenario.validate(scenario.load(path))
    r = armctl.simulate(**scenario.to_simulate_kwargs(sc))
    core_run = armctl.simulate("pd", robot="ur5", duration=0.1)
    assert r.implementation == "reference" and r.ok
    np.testing.assert_allclose(r.q, core_run.q, rtol=0, atol=Q_TOL)


def test_ur5_in_a_sweep(tmp_path):
    from armctl.sweep import Study, run_sweep

    study = Study(controllers=("fv",), robots=("ur5",), duration=0.2)
    t = run_sweep(study, tmp_path / "sw", progress=False).table
    assert list(t["robot"]) == ["ur5"] and list(t["joints"]) == [6]
    assert (t["status"] == "ok").all()


def test_node_count_dicts():
    counts = tuple(core.ARM_NODE_COUNTS)
    assert 7 in counts and len(counts) >= 2
    for n in (6, 7):
        for stem in ("FVController", "BacksteppingController", "FVParams",
                     "BacksteppingParams"):
            table = getattr(core, f"{stem}{n}_")
            assert tuple(sorted(table)) == tuple(sorted(counts)), (stem, n)
            assert getattr(core, f"{stem}{n}") is table[7]
            for nodes in counts:
                if stem.endswith("Params"):
                    assert table[nodes].n_nodes == nodes
    big = max(counts)
    r = armctl.simulate("backstepping", robot="panda", duration=SHORT, n_nodes=big)
    assert r.ok and r.config["n_nodes"] == big
    assert r.n_adaptive_parameters == big * 7 + 1  # W_hat (N, n) and theta_hat


def test_unbound_node_count_names_the_bound_list():
    bound = tuple(core.FVParams6_)
    missing = next(k for k in range(3, 200) if k not in bound)
    with pytest.raises(ValueError, match=rf"^n_nodes: the n-joint core is built for N in "
                                         rf"\({', '.join(map(str, bound))}\)"):
        armctl.simulate("fv", robot="ur5", duration=SHORT, n_nodes=missing)


@pytest.mark.parametrize("kind", ["quintic", "spline"])
def test_quintic_and_spline_on_armctl_plant_equal_the_reference(ur5, kind):
    n = ur5.n
    if kind == "quintic":
        traj = {"kind": "quintic", "goal": (ur5.q_mid + 0.1).tolist(), "t1": 0.15}
    else:
        times = [0.0, 0.08, 0.2]
        pos = [ur5.q_mid, ur5.q_mid + 0.1, ur5.q_mid - 0.05]
        traj = {"kind": "spline", "times": times, "positions": [p.tolist() for p in pos]}
    o = robot_sim.robot_objects("computed_torque", robot="ur5", duration=SHORT,
                                trajectory=traj)
    expected = getattr(core, f"{kind.capitalize()}Trajectory{n}")
    assert isinstance(o["reference"], expected)
    c = armctl.simulate("computed_torque", robot="ur5", duration=SHORT, trajectory=traj)
    r = armctl.simulate("computed_torque", robot="ur5", duration=SHORT, trajectory=traj,
                        implementation="reference")
    assert c.ok and r.ok and c.implementation == "core" and r.implementation == "reference"
    np.testing.assert_allclose(c.xd, r.xd, rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.q, r.q, rtol=0, atol=Q_TOL)
    np.testing.assert_allclose(c.tau, r.tau, rtol=0, atol=1e-9)  # measured 1.6e-12 N m
    assert np.ptp(c.xd, axis=0).max() > 0.05  # the trajectory moves


def test_core_trajectory_objects_run_on_the_core(ur5):
    q = core.QuinticTrajectory6(ur5.q_mid, ur5.q_mid + 0.05, 0.0, 0.1)
    c = armctl.simulate("pd", robot="ur5", duration=SHORT, trajectory=q)
    from armctl import trajectories as tr

    w = armctl.simulate("pd", robot="ur5", duration=SHORT,
                        trajectory=tr.Quintic(ur5.q_mid, ur5.q_mid + 0.05, 0.0, 0.1))
    assert c.ok and w.ok
    np.testing.assert_array_equal(c.q, w.q)
    np.testing.assert_array_equal(c.xd[-1], ur5.q_mid + 0.05)


def test_callable_on_the_core_is_refused_and_runs_on_the_reference(ur5):
    def traj(t):
        return ur5.q_mid + 0.05 * np.sin(t), np.full(6, 0.05 * np.cos(t)), \
            np.full(6, -0.05 * np.sin(t))

    with pytest.raises(ValueError, match=r"^trajectory: the core's simulator \(plant='armctl'\)"
                                         r".*plant='mujoco' or with implementation='reference'"):
        armctl.simulate("pd", robot="ur5", duration=SHORT, trajectory=traj)
    r = armctl.simulate("pd", robot="ur5", duration=0.05, trajectory=traj,
                        implementation="reference")
    assert r.ok and r.implementation == "reference"
    np.testing.assert_allclose(r.xd[-1], ur5.q_mid + 0.05 * np.sin(0.05), rtol=0, atol=1e-15)


def test_reference_refuses_mujoco_and_record():
    with pytest.raises(ValueError, match=r"^plant: implementation='reference' runs on"):
        armctl.simulate("pd", robot="ur5", plant="mujoco", duration=SHORT,
                        implementation="reference")
    with pytest.raises(ValueError, match=r"^record: the reference implementation"):
        armctl.simulate("pd", robot="ur5", duration=SHORT, implementation="reference",
                        record=["q"])


def test_unbound_joint_count_names_the_bound_ones():
    with pytest.raises(ValueError, match=r"^robot: armctl_core's n-joint controllers are bound "
                                         r"for 6, 7 joints, this robot has 2"):
        armctl.simulate("fv", robot="paper2", duration=SHORT)


def test_core_simulate_takes_trajectories_of_its_joint_count_only(ur5):
    o = robot_sim.robot_objects("pd", robot="ur5", duration=SHORT)
    settings = core.SimSettings6(dt=1e-3, duration=SHORT, q0=ur5.q_mid, qd0=np.zeros(6))
    wrong = core.QuinticTrajectory7(np.zeros(7), np.ones(7), 0.0, 1.0)
    with pytest.raises(TypeError, match=r"simulate.reference"):
        core.simulate(o["controller"], o["plant_model"], o["disturbance"], wrong, settings)
    right = core.SplineTrajectory6([0.0, 0.1], [ur5.q_mid, ur5.q_mid + 0.1])
    out = core.simulate(o["controller"], o["plant_model"], o["disturbance"], right, settings)
    assert out["status"] == "ok"
    np.testing.assert_array_equal(out["xd"][-1], ur5.q_mid + 0.1)
