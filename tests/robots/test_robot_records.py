"""armctl.robots.load_robot: the records of the packaged robots and their compiled models.

Limits are read by robots.py from the URDF's <limit> elements (ElementTree) and by Pinocchio's
URDF parser in the compiled model: two readers that must agree; the Panda's torque limits are
also the values its URDF states (87 N m joints 1-4, 12 N m joints 5-7).
"""

from __future__ import annotations

import armctl_core as core
import numpy as np
import pytest
from armctl.robots import DEFAULT_ARMATURE, ROBOTS, load_robot


@pytest.mark.parametrize("name,n", [("panda", 7), ("ur5", 6), ("ur3", 6), ("ur10", 6),
                                    ("paper2", 2)])
def test_record_agrees_with_the_compiled_model(name, n):
    robot = load_robot(name)
    assert robot.n == n and len(robot.joint_names) == n
    model = robot.core_model()
    assert type(model) is core.PinocchioModel_[n]
    assert tuple(model.joint_names) == robot.joint_names
    np.testing.assert_array_equal(model.effort_limit, robot.torque_limit)
    np.testing.assert_array_equal(model.velocity_limit, robot.velocity_limit)
    np.testing.assert_array_equal(model.lower_position_limit, robot.lower_position_limit)
    np.testing.assert_array_equal(model.upper_position_limit, robot.upper_position_limit)
    np.testing.assert_array_equal(model.armature, robot.armature)
    np.testing.assert_array_equal(model.q_mid, robot.q_mid)
    assert np.all(robot.lower_position_limit < robot.q_mid)
    assert np.all(robot.q_mid < robot.upper_position_limit)


def test_panda_limits_and_armature():
    robot = load_robot("panda")
    np.testing.assert_array_equal(robot.torque_limit, [87, 87, 87, 87, 12, 12, 12])
    assert robot.locked_joints == ("panda_finger_joint1", "panda_finger_joint2")
    assert "panda_finger_joint1" not in robot.joint_names
    np.testing.assert_array_equal(robot.armature, np.full(7, DEFAULT_ARMATURE))
    # without armature the URDF's wrist is light: lambda_min(M) ~ 0.0045 kg m^2; with 0.1 kg m^2
    # per joint lambda_min rises by at least the armature (Weyl), over the same samples
    bare = robot.core_model(armature=0.0).min_inertia_eigenvalue()
    with_armature = robot.core_model().min_inertia_eigenvalue()
    assert 0.003 < bare < 0.012
    assert with_armature >= bare + DEFAULT_ARMATURE - 1e-12


def test_min_inertia_eigenvalue_bounds_the_sampled_configurations():
    robot = load_robot("ur5")
    model = robot.core_model()
    rng = np.random.default_rng(8)
    lam = model.min_inertia_eigenvalue()
    # a sampled estimate: at fresh configurations lambda_min(M) is close above it or (rarely)
    # slightly below; never far below
    lows = [np.linalg.eigvalsh(model.inertia(rng.uniform(robot.lower_position_limit,
                                                          robot.upper_position_limit)))[0]
            for _ in range(200)]
    assert min(lows) > 0.9 * lam
    assert lam > DEFAULT_ARMATURE  # armature included


def test_set_armature_changes_the_diagonal_only():
    robot = load_robot("panda")
    model = robot.core_model(armature=0.0)
    m0 = model.inertia(robot.q_mid)
    arm = np.linspace(0.01, 0.07, 7)
    model.set_armature(arm)
    np.testing.assert_allclose(model.inertia(robot.q_mid) - m0, np.diag(arm), atol=1e-13)
    with pytest.raises(ValueError, match="panda_joint3"):
        model.set_armature([0.1, 0.1, -0.1, 0.1, 0.1, 0.1, 0.1])


def test_unknown_robot_is_refused_with_the_known_names():
    with pytest.raises(ValueError, match="panda"):
        load_robot("no-such-robot")
    assert {"panda", "ur5", "paper2"} <= set(ROBOTS)
