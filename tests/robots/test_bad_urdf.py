"""Bad robot input: one ValueError naming the file and the joint (or link), nothing built.

Missing file, unparsable URDF, a joint count the class does not take, unknown locked joints,
a link inertia that is not positive definite (written into a broken URDF here), a negative
mass; and arrays of the wrong shape or with non-finite values for the model functions.
"""

from __future__ import annotations

import armctl.reference as ref
import armctl_core as core
import numpy as np
import pytest
from armctl.robots import arm_urdf, load_robot, robot_from_urdf


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere.urdf"
    with pytest.raises(ValueError, match="nowhere.urdf.*not found"):
        core.PinocchioModel7(str(path))
    with pytest.raises(ValueError, match="nowhere.urdf.*not found"):
        core.PinocchioModel(str(path))
    with pytest.raises(ValueError, match="nowhere.urdf.*not found"):
        robot_from_urdf("x", path)


def test_unparsable_urdf(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="broken"><link name="a"></robot>')
    with pytest.raises(ValueError, match="broken.urdf.*does not parse"):
        core.PinocchioModel2(str(path))
    with pytest.raises(ValueError, match="URDF string 'broken'.*does not parse"):
        core.PinocchioModel2(path.read_text())


def test_wrong_joint_count_names_the_file_and_the_joints():
    panda = load_robot("panda")
    assert panda.urdf_path is not None
    with pytest.raises(ValueError, match=r"panda\.urdf.*nq = 9.*panda_finger_joint1"):
        core.PinocchioModel7(str(panda.urdf_path))  # the fingers not locked
    with pytest.raises(ValueError, match=r"expected 6 .*panda_joint7"):
        core.PinocchioModel6(panda.urdf)
    # the fingers locked: 7 joints, and the factory returns the 7-joint class
    m = core.PinocchioModel(str(panda.urdf_path),
                            locked_joints=["panda_finger_joint1", "panda_finger_joint2"])
    assert isinstance(m, core.PinocchioModel7)
    # a joint count without a bound class: named in the error
    with pytest.raises(ValueError, match=r"9 joints.*\{2, 6, 7\}"):
        core.PinocchioModel(str(panda.urdf_path))


def test_unknown_locked_joint_is_named():
    panda = load_robot("panda")
    with pytest.raises(ValueError, match="'elbow'"):
        core.PinocchioModel7(str(panda.urdf_path), locked_joints=["elbow"])
    with pytest.raises(ValueError, match="'elbow'"):
        robot_from_urdf("panda", panda.urdf_path, locked_joints=["elbow"])


def _broken_arm(tmp_path, ixx=None, mass=None):
    text = arm_urdf(ref.ArmParams())
    link2 = text.index('<link name="link2">')
    head, tail = text[:link2], text[link2:]
    if ixx is not None:
        tail = tail.replace('ixx="', f'ixx="{ixx!r}" old="', 1)
    if mass is not None:
        tail = tail.replace('<mass value="', f'<mass value="{mass!r}" old="', 1)
    path = tmp_path / "bad_arm.urdf"
    path.write_text(head + tail)
    return path


def test_inertia_not_positive_definite_names_the_link_and_joint(tmp_path):
    # ixx = -0.01 kg m^2 on link 2: not positive definite
    path = _broken_arm(tmp_path, ixx=-0.01)
    with pytest.raises(ValueError) as err:
        core.PinocchioModel2(str(path), gravity=(0.0, -9.8, 0.0))
    msg = str(err.value)
    assert "bad_arm.urdf" in msg and "link 'link2'" in msg and "joint 'joint2'" in msg
    assert "positive definite" in msg
    with pytest.raises(ValueError, match="link 'link2'.*joint 'joint2'"):
        core.PinocchioModel(str(path))


def test_negative_mass_names_the_link(tmp_path):
    path = _broken_arm(tmp_path, mass=-1.0)
    with pytest.raises(ValueError, match="link 'link2'.*joint 'joint2'.*mass"):
        core.PinocchioModel2(str(path))


def test_arguments_of_the_model_functions_are_checked():
    model = load_robot("paper2").core_model()
    with pytest.raises(ValueError, match=r"q: expected shape \(2,\), got \(3,\)"):
        model.inertia(np.zeros(3))
    with pytest.raises(ValueError, match=r"qd\[1\] is not finite"):
        model.coriolis(np.zeros(2), np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match=r"tau"):
        model.forward_dynamics(np.zeros(2), np.zeros(2), np.zeros((2, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="armature"):
        core.PinocchioModel2(arm_urdf(ref.ArmParams()), armature=[0.1, -0.1])
    with pytest.raises(ValueError, match="gravity"):
        core.PinocchioModel2(arm_urdf(ref.ArmParams()), gravity=[0.0, np.inf, 0.0])
