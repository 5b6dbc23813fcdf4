"""The paper's arm as URDF (armctl.robots.arm_urdf) through Pinocchio equals the closed form.

Both Pinocchio implementations — the compiled armctl_core.PinocchioModel2 (C++ Pinocchio) and
Python ``pin`` reading the same URDF string — against both closed forms of sec. 2.1 (eq. 1):
armctl_core's model functions and the NumPy reference, M, C, G to 1e-12 at 1,000 random states,
with Table 1's arm and with random arms (lc_i anywhere on the link, g in [1, 10]). A URDF
written with the wrong COM, inertia frame, joint offset or gravity axis fails here, and so does
a closed form that drifts from the rigid-body physics (G1 with m1 lc2, as printed, would).
"""

from __future__ import annotations

import armctl.reference as ref
import armctl_core as core
import numpy as np
import pytest
from armctl.robots import arm_urdf, load_robot
from conftest import core_arm, random_arm
from robot_helpers import pin_model, pin_terms

N_STATES = 1000
TOL = 1e-12  # both sides: short expressions of O(1) numbers; observed ~1e-15


def compiled(arm: ref.ArmParams):
    return core.PinocchioModel2(arm_urdf(arm), gravity=(0.0, -arm.g, 0.0))


@pytest.mark.parametrize("random_params", [False, True], ids=["table1_arm", "random_arms"])
def test_pinocchio_of_the_arm_urdf_equals_the_closed_form(random_params):
    rng = np.random.default_rng(2025)
    arm = ref.ArmParams()
    cpp, (pm, pd) = compiled(arm), pin_model(arm_urdf(arm), gravity=(0.0, -arm.g, 0.0))
    for k in range(N_STATES):
        if random_params and k % 10 == 0:  # 100 arms, 10 states each
            arm = random_arm(rng)
            cpp, (pm, pd) = compiled(arm), pin_model(arm_urdf(arm), gravity=(0.0, -arm.g, 0.0))
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)
        closed = {
            "reference": (ref.inertia(arm, q), ref.coriolis(arm, q, qd), ref.gravity(arm, q)),
            "core": (np.asarray(core.inertia(core_arm(arm), q)),
                     np.asarray(core.coriolis(core_arm(arm), q, qd)),
                     np.asarray(core.gravity(core_arm(arm), q))),
        }
        m_py, c_py, g_py, _ = pin_terms(pm, pd, q, qd)
        pinocchios = {
            "C++ Pinocchio": (cpp.inertia(q), cpp.coriolis(q, qd), cpp.gravity(q)),
            "Python pin": (m_py, c_py, g_py),
        }
        for pname, (m, c, g) in pinocchios.items():
            for cname, (m0, c0, g0) in closed.items():
                for what, a, b in (("M", m, m0), ("C", c, c0), ("G", g, g0)):
                    err = float(np.max(np.abs(a - b)))
                    assert err <= TOL, f"{what}: {pname} vs {cname} closed form, {err:.3g} at {q}"


def test_forward_dynamics_of_the_arm_urdf_solves_eq_1():
    rng = np.random.default_rng(5)
    for _ in range(50):
        arm = random_arm(rng)
        cpp = compiled(arm)
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)
        tau, f = rng.normal(size=2) * 5.0, rng.normal(size=2)
        np.testing.assert_allclose(cpp.forward_dynamics(q, qd, tau, f),
                                   ref.forward_dynamics(arm, q, qd, tau, f),
                                   rtol=1e-10, atol=1e-10)


def test_paper2_robot_record():
    robot = load_robot("paper2")
    assert robot.n == 2 and robot.joint_names == ("joint1", "joint2")
    np.testing.assert_array_equal(robot.gravity, [0.0, -ref.ArmParams().g, 0.0])
    np.testing.assert_array_equal(robot.armature, [0.0, 0.0])  # the paper's arm has none
    model = robot.core_model()
    q = np.array([0.3, -0.7])
    np.testing.assert_allclose(model.inertia(q), ref.inertia(ref.ArmParams(), q), atol=TOL)
    np.testing.assert_allclose(model.gravity(q), ref.gravity(ref.ArmParams(), q), atol=TOL)


def test_a_wrong_urdf_is_caught():
    """The check has teeth: the arm's URDF with link 2's COM at l2 instead of lc2 differs."""
    arm = ref.ArmParams()
    wrong = arm_urdf(arm).replace(f'<origin xyz="{arm.lc2!r} 0 0"/>',
                                  f'<origin xyz="{arm.l2!r} 0 0"/>')
    assert wrong != arm_urdf(arm)
    model = core.PinocchioModel2(wrong, gravity=(0.0, -arm.g, 0.0))
    q = np.array([0.1, 0.2])
    assert np.max(np.abs(model.inertia(q) - ref.inertia(arm, q))) > 1e-3
