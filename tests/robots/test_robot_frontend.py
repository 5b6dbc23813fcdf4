"""``armctl.simulate(..., robot=...)`` (python/armctl/robot_sim.py): every n-joint controller on
both plants, the payload, the torque limits, the trajectories and the errors (6-joint robots,
node counts and the reference path: test_six_joints.py, test_robot_reference.py).

The independent truths: MuJoCo (its own URDF importer, rigid-body code and RK4) against armctl's
simulator on the Pinocchio model, run from the same URDF — a payload, an armature or a
disturbance reaching one plant and not the other, or a wrong model on one side, separates the
two trajectories by far more than the tolerance; Python ``pin`` for the payload (a point mass
added with ``pin.Inertia`` to the last joint's body).
"""

from __future__ import annotations

import armctl
import numpy as np
import pinocchio as pin
import pytest
from armctl import robot_sim
from armctl.mujoco_plant import MujocoResult
from armctl.robots import load_robot, with_payload
from armctl.simulation import SIGNALS, SimulationResult

RUNS = [("backstepping", False), ("fv", False), ("fv", True), ("pd", False),
        ("computed_torque", False)]
DURATION = 0.5
#: armctl's plant and MuJoCo's from the same URDF, 0.5 s at 1 kHz: measured 4e-6 rad apart
#: (max |e| 0.02-0.2 rad); a 1 kg payload on one side only moves them 1e-2 rad apart.
Q_AGREE = 1e-4


@pytest.fixture(scope="module")
def panda():
    return load_robot("panda")


@pytest.fixture(scope="module")
def runs():
    return {(c, h, p): armctl.simulate(c, robot="panda", plant=p, payload=1.0,
                                       duration=DURATION, hardened=h)
            for c, h in RUNS for p in ("armctl", "mujoco")}


@pytest.mark.parametrize("controller,hardened", RUNS)
def test_each_controller_on_both_plants(runs, panda, controller, hardened):
    own, mj = runs[(controller, hardened, "armctl")], runs[(controller, hardened, "mujoco")]
    rows = round(DURATION / 1e-3) + 1
    for r, plant in ((own, "armctl"), (mj, "mujoco")):
        assert isinstance(r, SimulationResult) and r.ok, (plant, r.status)
        assert r.controller == controller and r.config["robot"] == "panda"
        assert r.config["plant"] == plant and r.config["payload"] == 1.0
        for name in SIGNALS[1:]:
            assert getattr(r, name).shape == (rows, 7), (plant, name)
        assert r.t.shape == (rows,)
        # the URDF's effort limits are the safety layer's default
        assert np.all(np.abs(r.tau) <= panda.torque_limit + 1e-12)
        assert r.internals and set(r.internals) == set(own.internals)
    assert np.all(np.isfinite(own.mu)) and np.all(np.isnan(mj.mu))
    # two independent plants from the same URDF, armature and payload
    assert np.abs(own.q - mj.q).max() < Q_AGREE
    assert np.abs(own.error).max() > 100 * Q_AGREE  # the comparison is not of zeros


def test_payload_changes_the_plant_exactly_as_pin_says(panda):
    loaded = with_payload(panda, 2.5)
    rng = np.random.default_rng(7)
    model = pin.buildModelFromXML(panda.urdf)
    model.armature[:] = panda.armature
    jid = model.getJointId(panda.joint_names[-1])
    model.inertias[jid] = model.inertias[jid] + pin.Inertia(2.5, np.zeros(3), np.zeros((3, 3)))
    data = model.createData()
    core_model = loaded.core_model()
    for _ in range(20):
        q = rng.uniform(panda.lower_position_limit, panda.upper_position_limit)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        np.testing.assert_allclose(core_model.inertia(q), m, rtol=0, atol=1e-12)
        np.testing.assert_allclose(core_model.gravity(q),
                                   pin.computeGeneralizedGravity(model, data, q), rtol=0,
                                   atol=1e-11)
    assert with_payload(panda, 0.0) is panda


def test_payload_reaches_the_plant_not_the_nominal(panda):
    q = panda.q_mid + 0.2
    light = robot_sim.robot_objects("fv", robot="panda", duration=DURATION)
    heavy = robot_sim.robot_objects("fv", robot="panda", payload=3.0, duration=DURATION)
    np.testing.assert_array_equal(heavy["nominal_model"].inertia(q),
                                  light["nominal_model"].inertia(q))
    np.testing.assert_array_equal(heavy["params"].nominal.inertia(q),
                                  light["params"].nominal.inertia(q))
    # the nominal is 60 % of the URDF without payload (PinocchioModel.scaled)
    np.testing.assert_allclose(light["nominal_model"].inertia(q),
                               panda.core_model().scaled(0.6).inertia(q), rtol=0, atol=0)
    diff = np.asarray(heavy["plant_model"].inertia(q)) - np.asarray(light["plant_model"].inertia(q))
    assert np.abs(diff).max() > 0.01
    # and it reaches MuJoCo: a payload on MuJoCo's side only separates the plants
    own = armctl.simulate("pd", robot="panda", duration=DURATION)
    mj = armctl.simulate("pd", robot="panda", plant="mujoco", payload=1.0, duration=DURATION)
    assert np.abs(own.q - mj.q).max() > 10 * Q_AGREE


def test_torque_limit_override_saturates(panda):
    limit = np.array([20.0] * 4 + [2.0] * 3)
    r = armctl.simulate("computed_torque", robot="panda", duration=DURATION,
                        gains={"safety.tau_max": limit.tolist()})
    assert r.ok
    peak = np.abs(r.tau).max(axis=0)
    assert np.all(peak <= limit + 1e-12)
    assert np.any(np.isclose(peak, limit, rtol=0, atol=1e-12))  # the limit was active


def test_default_trajectory_and_disturbance(panda):
    o = robot_sim.robot_objects("pd", robot="panda", duration=1.0)
    ref = o["reference"]
    np.testing.assert_array_equal(ref.offset, panda.q_mid)
    np.testing.assert_array_equal(ref.amplitude, np.full(7, robot_sim.DEFAULT_AMPLITUDE))
    np.testing.assert_array_equal(o["q0"], ref.sample(0.0).xd)
    dist = o["disturbance"]
    bound = np.abs(np.asarray(dist.F)) @ np.abs(np.asarray(dist.omega0)) + np.abs(
        np.asarray(dist.fd_amplitude))
    assert np.all(bound <= robot_sim.DISTURBANCE_FRACTION * panda.torque_limit * (1 + 1e-12))
    assert np.all(bound > 0)


def test_quintic_on_mujoco_reaches_its_goal(panda):
    goal = panda.q_mid + 0.1
    r = armctl.simulate("fv", robot="panda", plant="mujoco", duration=1.0, hardened=True,
                        trajectory={"kind": "quintic", "goal": goal.tolist(), "t1": 0.5})
    assert r.ok
    np.testing.assert_array_equal(r.xd[-1], goal)
    np.testing.assert_allclose(r.q[0], panda.q_mid)
    assert np.abs(r.q[-1] - goal).max() < 0.01  # measured 4e-4 rad


def test_mujoco_result_is_a_simulation_result():
    assert issubclass(MujocoResult, SimulationResult)


@pytest.mark.parametrize("kwargs,match", [
    ({"robot": "pandaa"}, r"^robot: unknown robot 'pandaa'; known: paper2, panda, ur3"),
    ({"robot": "missing/arm.urdf"}, r"^robot.urdf: no such URDF file 'missing/arm.urdf'"),
    ({"robot": {"urdf": "x.urdf", "colour": 1}}, r"^robot.colour: unknown key"),
    ({"robot": "panda", "payload": -1.0}, r"^payload: must be a finite mass >= 0 kg"),
    ({"robot": "panda", "payload": float("nan")}, r"^payload: must be a finite mass"),
    ({"robot": "panda", "plant": "bullet"}, r"^plant: expected one of armctl, mujoco"),
    ({"robot": "panda", "gains": {"safety.tau_max": [1.0, 2.0, 3.0]}},
     r"^gains.safety.tau_max: .*7"),
    ({"robot": "panda", "gains": {"r9": 1.0}}, r"^gains.r9: unknown field"),
    ({"robot": "panda", "q0": [0.0] * 6}, r"^q0: expected shape \(7,\)"),
    ({"robot": "panda", "armature": [0.1] * 3}, r"^armature: expected a scalar or 7 values"),
    ({"robot": "panda", "trajectory": lambda t: (np.zeros(7), np.zeros(7), np.zeros(7))},
     r"^trajectory: the core's simulator \(plant='armctl'\)"),
    ({"robot": "panda", "trajectory": {"kind": "circle"}}, r"^trajectory.kind: expected"),
    ({"robot": "panda", "disturbance": {"F": 1.0}}, r"^disturbance.F"),
    ({"robot": "panda", "arm": {"m1": 1.0}}, r"^arm: does not apply to robot runs"),
    ({"robot": "paper2"}, r"^robot: armctl_core's n-joint controllers are bound for 6, 7 "
                          r"joints, this robot has 2"),
    ({"robot": "ur5", "n_nodes": 16}, r"^n_nodes: the n-joint core is built for N in \(7, 28\)"),
    ({"robot": "ur5", "implementation": "reference", "plant": "mujoco"},
     r"^plant: implementation='reference' runs on armctl's own simulator"),
    ({"payload": 1.0}, r"^payload: applies to robot runs only"),
])
def test_bad_input_is_one_error_naming_it(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        armctl.simulate("fv", duration=DURATION, **kwargs)


def test_robot_by_urdf_table_with_joints(panda, tmp_path):
    path = tmp_path / "panda.urdf"
    path.write_text(panda.urdf)
    r = armctl.simulate("pd", robot={"urdf": str(path), "joints": list(panda.joint_names)},
                        duration=0.1)
    ref = armctl.simulate("pd", robot="panda", duration=0.1)
    assert r.ok and r.config["robot"] == "panda"
    np.testing.assert_array_equal(r.q, ref.q)  # the same model, bit for bit
