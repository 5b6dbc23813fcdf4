"""The compiled Pinocchio model (C++, armctl_core.PinocchioModel) against Python ``pin``.

For the Panda (7 joints, fingers locked) and the UR5 (6), with the default armature 0.1:
M, C, G, C qd + G and the forward dynamics to 1e-12 (qdd: 1e-10) at random states; C qd equals
rnea(q, qd, 0) - G; the one-pass mcw_g equals M a + C w + G; Mdot - 2C is skew (Lemma 2), by
central differences of the compiled M. (The compiled model is also checked against MuJoCo,
test_mujoco_agreement.py, and the paper's closed form, test_paper_arm_urdf.py.)
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from armctl.robots import load_robot
from robot_helpers import pin_model, pin_terms, random_states

TOL = 1e-12


def assert_terms_equal(cpp, model, data, q, qd):
    """The compiled model's M, C and G at (q, qd) equal Python pin's (atol TOL); returns pin's
    (M, C, G, C qd + G) for further checks."""
    m, c, g, b = pin_terms(model, data, q, qd)
    np.testing.assert_allclose(cpp.inertia(q), m, rtol=0, atol=TOL)
    np.testing.assert_allclose(cpp.coriolis(q, qd), c, rtol=0, atol=TOL)
    np.testing.assert_allclose(cpp.gravity(q), g, rtol=0, atol=TOL)
    return m, c, g, b


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_compiled_model_equals_python_pin(name):
    robot = load_robot(name)
    cpp = robot.core_model()
    model, data = pin_model(robot.urdf, armature=robot.armature)
    assert cpp.dof == robot.n == model.nv
    rng = np.random.default_rng(17)
    for q, qd in random_states(robot, rng, 300):
        m, c, g, b = assert_terms_equal(cpp, model, data, q, qd)
        np.testing.assert_allclose(cpp.bias(q, qd), b, rtol=0, atol=TOL)
        # C qd from the Coriolis matrix equals RNEA at zero acceleration minus gravity
        np.testing.assert_allclose(cpp.coriolis(q, qd) @ qd, b - g, rtol=0, atol=TOL)
        tau, f = rng.normal(size=robot.n) * 5.0, rng.normal(size=robot.n)
        qdd = pin.aba(model, data, q, qd, tau - f)
        np.testing.assert_allclose(cpp.forward_dynamics(q, qd, tau, f), qdd, rtol=1e-10,
                                   atol=1e-10)
        # and it solves (1): M qdd + C qd + G = tau - f
        np.testing.assert_allclose(m @ qdd + b, tau - f, rtol=0, atol=1e-9)
        # the one-pass passivity-based M a + C(q, qd) w + G against Python pin's matrices
        a, w = rng.normal(size=robot.n), rng.normal(size=robot.n)
        np.testing.assert_allclose(cpp.mcw_g(q, qd, a, w), m @ a + c @ w + g, rtol=0, atol=TOL)


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_mdot_minus_2c_is_skew(name):
    """Lemma 2 for the robot: Mdot = dM/dt along qd by a central difference (eps = 1e-6:
    truncation ~eps^2, rounding ~1e-16/eps ~1e-10), so 1e-7 leaves margin."""
    robot = load_robot(name)
    cpp = robot.core_model()
    rng = np.random.default_rng(23)
    eps = 1e-6
    for q, qd in random_states(robot, rng, 50):
        m_dot = (cpp.inertia(q + eps * qd) - cpp.inertia(q - eps * qd)) / (2 * eps)
        n = m_dot - 2 * cpp.coriolis(q, qd)
        np.testing.assert_allclose(n + n.T, 0.0, atol=1e-7)
        # and the Coriolis matrix is not trivially symmetric-free: N itself is non-zero
        assert np.max(np.abs(n)) > 1e-6


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_scaled_nominal_model(name):
    """PinocchioModel.scaled(f), the nominal model of sec. 4 for any robot: M, C, G are f times
    the robot's (to rounding), lambda_min scales by f, and the model is independent Python
    pin with every inertial scaled by hand; a bad fraction is refused by name."""
    robot = load_robot(name)
    cpp = robot.core_model()
    nom = cpp.scaled(0.6)
    model, data = pin_model(robot.urdf, armature=0.6 * robot.armature)
    for i in range(len(model.inertias)):
        y = model.inertias[i]
        model.inertias[i] = pin.Inertia(0.6 * y.mass, y.lever.copy(), 0.6 * y.inertia.copy())
    data = model.createData()
    rng = np.random.default_rng(29)
    for q, qd in random_states(robot, rng, 100):
        assert_terms_equal(nom, model, data, q, qd)
        np.testing.assert_allclose(nom.inertia(q), 0.6 * cpp.inertia(q), rtol=0, atol=TOL)
        np.testing.assert_allclose(nom.gravity(q), 0.6 * cpp.gravity(q), rtol=0, atol=TOL)
    assert nom.min_inertia_eigenvalue() == pytest.approx(0.6 * cpp.min_inertia_eigenvalue(),
                                                         rel=1e-12)
    np.testing.assert_array_equal(nom.armature, 0.6 * robot.armature)
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="scaled: fraction must be finite and > 0"):
            cpp.scaled(bad)
