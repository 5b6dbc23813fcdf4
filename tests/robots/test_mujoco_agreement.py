"""Pinocchio (the compiled armctl_core.PinocchioModel) against MuJoCo on the same URDF.

MuJoCo compiles the URDF itself (armctl.robots.mujoco_model_from_urdf: inertias from the URDF,
meshes stripped, fixed links fused) with the same armature (0.1 kg m^2 per joint) and no
damping; at random states within the joint limits the joint-space inertia (mj_fullM after
mj_forward, armature included) and the bias forces C(q, qd) qd + G(q) (qfrc_bias) agree to 1e-9
with Pinocchio's M (crba + armature) and C qd + G (computeCoriolisMatrix, computeGeneralized-
Gravity). Two rigid-body engines written independently: a wrong joint frame, a lost fixed
link, a misread inertia tensor or armature shows up here.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from armctl.robots import load_robot, mjcf_from_urdf, mujoco_model_from_urdf
from robot_helpers import random_states

TOL = 1e-9  # observed: M ~5e-15, bias ~4e-14 (N m)
N_STATES = 300


def full_inertia(model, data) -> np.ndarray:
    m = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, m)  # MuJoCo >= 4
    except TypeError:
        mujoco.mj_fullM(model, m, data.qM)  # MuJoCo 3
    return m


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_inertia_and_bias_forces_agree_with_mujoco(name):
    robot = load_robot(name)
    cpp = robot.core_model()  # armature 0.1 on every joint
    mj = mujoco_model_from_urdf(robot.urdf, armature=robot.armature)
    data = mujoco.MjData(mj)
    names = [mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(mj.njnt)]
    assert tuple(names) == robot.joint_names == tuple(cpp.joint_names)
    np.testing.assert_array_equal(mj.dof_armature, robot.armature)
    np.testing.assert_array_equal(mj.dof_damping, np.zeros(robot.n))
    rng = np.random.default_rng(3)
    for q, qd in random_states(robot, rng, N_STATES):
        data.qpos[:], data.qvel[:] = q, qd
        mujoco.mj_forward(mj, data)
        m_mj = full_inertia(mj, data)
        m_pin = cpp.inertia(q)
        assert np.max(np.abs(m_mj - m_pin)) <= TOL, (q, m_mj - m_pin)
        bias = cpp.coriolis(q, qd) @ qd + cpp.gravity(q)
        assert np.max(np.abs(data.qfrc_bias - bias)) <= TOL, (q, qd, data.qfrc_bias - bias)
        assert np.max(np.abs(data.qfrc_bias - cpp.bias(q, qd))) <= TOL


def test_the_armature_matters():
    """The agreement is not vacuous: without MuJoCo's armature M differs by exactly 0.1 I."""
    robot = load_robot("panda")
    cpp = robot.core_model()
    mj = mujoco_model_from_urdf(robot.urdf, armature=0.0)
    data = mujoco.MjData(mj)
    data.qpos[:] = robot.q_mid
    mujoco.mj_forward(mj, data)
    diff = cpp.inertia(robot.q_mid) - full_inertia(mj, data)
    np.testing.assert_allclose(diff, 0.1 * np.eye(robot.n), atol=TOL)


def test_mjcf_text_compiles_with_the_requested_options():
    robot = load_robot("panda")
    text = mjcf_from_urdf(robot.urdf, armature=[0.1] * 7, damping=0.5, frictionloss=0.2,
                          gravity=(0.0, 0.0, -9.0), timestep=2e-3, integrator="RK4")
    assert "<mesh" not in text and "package://" not in text  # meshes stripped
    mj = mujoco.MjModel.from_xml_string(text)
    assert mj.nv == 7 and mj.ngeom == 0
    np.testing.assert_array_equal(mj.dof_armature, np.full(7, 0.1))
    np.testing.assert_array_equal(mj.dof_damping, np.full(7, 0.5))
    np.testing.assert_array_equal(mj.dof_frictionloss, np.full(7, 0.2))
    np.testing.assert_array_equal(mj.opt.gravity, [0.0, 0.0, -9.0])
    assert mj.opt.timestep == 2e-3 and mj.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    # the printed model keeps MuJoCo's 6 significant digits: M agrees with Pinocchio to ~1e-6
    cpp = robot.core_model()
    data = mujoco.MjData(mj)
    data.qpos[:] = robot.q_mid
    mujoco.mj_forward(mj, data)
    m = full_inertia(mj, data)
    assert np.max(np.abs(m - cpp.inertia(robot.q_mid))) < 1e-4


def test_per_joint_values_are_checked():
    robot = load_robot("panda")
    with pytest.raises(ValueError, match="armature"):
        mujoco_model_from_urdf(robot.urdf, armature=[0.1, 0.2])
    with pytest.raises(ValueError, match="damping"):
        mujoco_model_from_urdf(robot.urdf, damping=-1.0)
