"""The model interface of the reference (armctl.reference.dynamics) and PinModel, against
independent truth: the closed forms of sec. 2.1 (the 2-link arm written as a URDF by hand),
Lemma 2 (Mdot - 2C skew, Mdot by finite differences), the Newton-Euler inverse dynamics and
the definition of the armature (a diagonal term of M)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from armctl import reference as R
from armctl.reference.pin_model import PinModel
from n_joint_models import (
    PANDA_FINGERS,
    panda,
    panda_urdf_path,
    random_state,
    scaled_urdf,
    two_link_urdf,
)


@pytest.fixture(scope="module")
def arm7():
    return panda()


def test_arm_params_is_a_model_with_its_closed_forms_unchanged():
    # the methods are the module's closed forms, bit for bit (n = 2 stays bit-identical)
    from armctl.reference import model as closed

    arm = R.ArmParams()
    assert arm.dof == 2 and R.is_model(arm) and isinstance(arm, R.Model)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        tau, f = rng.normal(size=2), rng.normal(size=2)
        assert np.array_equal(R.inertia(arm, q), closed.inertia(arm, q))
        assert np.array_equal(R.coriolis(arm, q, qd), closed.coriolis(arm, q, qd))
        assert np.array_equal(R.gravity(arm, q), closed.gravity(arm, q))
        assert np.array_equal(R.forward_dynamics(arm, q, qd, tau, f),
                              closed.forward_dynamics(arm, q, qd, tau, f))
        terms = R.dynamics_terms(arm, q, qd)
        assert np.array_equal(terms.M, closed.inertia(arm, q))
        assert np.array_equal(terms.C, closed.coriolis(arm, q, qd))
        assert np.array_equal(terms.G, closed.gravity(arm, q))
    assert R.min_inertia_eigenvalue(arm) == closed.min_inertia_eigenvalue(arm)
    assert not R.is_model(object()) and not R.is_model(R.DisturbanceParams())


def test_pin_model_of_the_2_link_urdf_equals_the_closed_form_of_sec_2_1():
    arm = R.ArmParams(m1=2.3, m2=0.9, l1=0.37, lc1=0.16, lc2=0.14, I1=0.05, I2=0.02)
    urdf = two_link_urdf(arm.m1, arm.m2, arm.l1, arm.lc1, arm.lc2, arm.I1, arm.I2)
    pm = PinModel(urdf, gravity=(0.0, -arm.g, 0.0))
    assert pm.dof == 2 and pm.joint_names == ("joint1", "joint2") and R.is_model(pm)
    rng = np.random.default_rng(2)
    for _ in range(25):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-4, 4, 2)
        tau, f = rng.normal(size=2), rng.normal(size=2)
        np.testing.assert_allclose(pm.inertia(q), R.inertia(arm, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(pm.coriolis(q, qd), R.coriolis(arm, q, qd), rtol=0,
                                   atol=1e-12)
        np.testing.assert_allclose(pm.gravity(q), R.gravity(arm, q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(pm.forward_dynamics(q, qd, tau, f),
                                   R.forward_dynamics(arm, q, qd, tau, f), rtol=1e-11,
                                   atol=1e-11)
    # with an armature a: M + diag(a), and forward dynamics with it
    pma = PinModel(urdf, gravity=(0.0, -arm.g, 0.0), armature=[0.1, 0.2])
    q, qd = np.array([0.4, -1.1]), np.array([0.7, 1.3])
    M = R.inertia(arm, q) + np.diag([0.1, 0.2])
    np.testing.assert_allclose(pma.inertia(q), M, rtol=0, atol=1e-12)
    rhs = np.array([1.0, -2.0]) - R.coriolis(arm, q, qd) @ qd - R.gravity(arm, q)
    np.testing.assert_allclose(pma.forward_dynamics(q, qd, [1.0, -2.0], [0.0, 0.0]),
                               np.linalg.solve(M, rhs), rtol=1e-12, atol=1e-12)


def test_panda_is_7_joints_with_its_urdf_limits(arm7):
    assert arm7.dof == 7 and R.dof(arm7) == 7
    assert arm7.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))
    np.testing.assert_array_equal(arm7.armature, np.full(7, 0.1))
    np.testing.assert_allclose(arm7.effort_limit, [87, 87, 87, 87, 12, 12, 12])
    assert np.all(arm7.q_min < arm7.q_mid) and np.all(arm7.q_mid < arm7.q_max)


def test_panda_lemma_2_mdot_minus_2c_is_skew(arm7):
    # Lemma 2: x^T (Mdot - 2C) x = 0; Mdot along qd by a central difference of M
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(10):
        q, qd = random_state(rng, arm7, 1.5)
        mdot = (arm7.inertia(q + h * qd) - arm7.inertia(q - h * qd)) / (2 * h)
        n_mat = mdot - 2.0 * arm7.coriolis(q, qd)
        scale = np.abs(mdot).max() + np.abs(arm7.coriolis(q, qd)).max()
        assert np.abs(n_mat + n_mat.T).max() < 1e-7 * scale
        # the same statement: C + C^T = Mdot
        c = arm7.coriolis(q, qd)
        assert np.abs(c + c.T - mdot).max() < 1e-7 * scale


def test_panda_terms_against_newton_euler_and_the_armature(arm7):
    bare = panda(armature=0.0)
    rng = np.random.default_rng(4)
    for _ in range(10):
        q, qd = random_state(rng, arm7, 1.0)
        qdd, tau, f = rng.normal(size=7), rng.normal(size=7), rng.normal(size=7)
        M, C, G = arm7.dynamics_terms(q, qd)
        assert np.array_equal(M, M.T) and np.linalg.eigvalsh(M)[0] > 0.1 - 1e-12
        # the armature is a diagonal term of M (rotor inertia on each joint)
        np.testing.assert_allclose(M - bare.inertia(q), 0.1 * np.eye(7), rtol=0, atol=1e-12)
        # RNEA of the bare rigid bodies: M0 qdd + C qd + G
        ref_tau = pin.rnea(bare.model, bare.data, q, qd, qdd)
        np.testing.assert_allclose(bare.inertia(q) @ qdd + C @ qd + G, ref_tau, rtol=0,
                                   atol=1e-10 * (1 + np.abs(ref_tau).max()))
        # G is the torque at rest with no acceleration
        np.testing.assert_allclose(G, pin.rnea(bare.model, bare.data, q, 0 * qd, 0 * qd),
                                   atol=1e-12)
        # (1)/(2): qdd = M^-1 (tau - f - C qd - G), armature included
        np.testing.assert_allclose(arm7.forward_dynamics(q, qd, tau, f),
                                   np.linalg.solve(M, tau - f - C @ qd - G), rtol=1e-9,
                                   atol=1e-9)


def test_scaled_nominal_is_the_fraction_of_every_term(arm7):
    nom = R.nominal(arm7, 0.6)
    assert isinstance(nom, PinModel) and nom.dof == 7
    np.testing.assert_allclose(nom.armature, np.full(7, 0.06))
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd = random_state(rng, arm7)
        np.testing.assert_allclose(nom.inertia(q), 0.6 * arm7.inertia(q), rtol=1e-12,
                                   atol=1e-14)
        np.testing.assert_allclose(nom.coriolis(q, qd), 0.6 * arm7.coriolis(q, qd),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(nom.gravity(q), 0.6 * arm7.gravity(q), rtol=1e-12,
                                   atol=1e-12)
    # the plant is untouched
    np.testing.assert_array_equal(arm7.armature, np.full(7, 0.1))
    # the same as the URDF with 60 % of every mass and inertia tensor (and armature 0.06)
    from_file = PinModel(scaled_urdf(panda_urdf_path(), 0.6), locked_joints=PANDA_FINGERS,
                         armature=0.06)
    q, qd = random_state(rng, arm7)
    np.testing.assert_allclose(from_file.inertia(q), nom.inertia(q), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(from_file.coriolis(q, qd), nom.coriolis(q, qd), rtol=1e-13,
                               atol=1e-14)
    np.testing.assert_allclose(from_file.gravity(q), nom.gravity(q), rtol=1e-13, atol=1e-14)


def test_min_inertia_eigenvalue_and_the_fv_one_period_bound(arm7):
    lam = R.min_inertia_eigenvalue(arm7)
    samples = arm7.sample_configurations()
    assert samples.shape == (512, 7) and np.array_equal(samples[0], arm7.q_mid)
    assert np.all((samples >= arm7.q_min) & (samples <= arm7.q_max))
    # the C++ model's LCG: the first draw of joint 1 from its seed
    state = (0x9E3779B97F4A7C15 * 6364136223846793005 + 1442695040888963407) % 2**64
    u = (state >> 11) / 2.0**53
    assert samples[1, 0] == arm7.q_min[0] + (arm7.q_max[0] - arm7.q_min[0]) * u
    assert lam == min(np.linalg.eigvalsh(arm7.inertia(q))[0] for q in samples)
    # M = M_rigid (PSD) + 0.1 I, so every eigenvalue is >= 0.1
    assert 0.1 <= lam < 1.0
    nom = R.nominal(arm7, 0.6)
    assert R.max_loop_gain(nom, 1e-3) == pytest.approx(0.6 * lam / 1e-3, rel=1e-12)
    fv = R.FVParams.hardened(1e-3, **_fv_kw(nom))
    assert fv.r1 + fv.robust_gain_max == pytest.approx(R.max_loop_gain(nom, 1e-3), rel=1e-12)


def _fv_kw(nom):
    return {"nominal": nom, "network": R.RbfNetwork.default(14, 7),
            "safety": R.SafetyParams.for_joints(7)}


def test_pin_model_errors_name_the_file_and_the_joint(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(ValueError, match="nope.urdf: no such URDF file"):
        PinModel(str(missing))
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'><joint></robot")
    with pytest.raises(ValueError, match="bad.urdf: not a valid URDF"):
        PinModel(str(bad))
    with pytest.raises(ValueError, match="panda.urdf: joint 'panda_joint9': no such joint"):
        PinModel(panda_urdf_path(), locked_joints=PANDA_FINGERS + ("panda_joint9",))
    # a massless last link without armature: M is singular, the joint is named
    urdf = two_link_urdf(2.0, 0.0, 0.35, 0.175, 0.0, 0.06, 0.0)
    with pytest.raises(ValueError, match="joint 'joint2': the inertia matrix is not positive"):
        PinModel(urdf)
    # ... and an armature makes it a model again
    assert PinModel(urdf, armature=0.1).min_inertia_eigenvalue() > 0
    with pytest.raises(ValueError, match="joint 'panda_joint3': armature must be finite"):
        panda(armature=[0.1, 0.1, -1.0, 0.1, 0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match=r"armature must be a scalar or have shape \(7,\)"):
        panda(armature=[0.1, 0.1])
    with pytest.raises(ValueError, match="q must have shape"):
        panda().inertia(np.zeros(9))
    # bias = C qd + G (one RNEA pass)
    q, qd = panda().q_mid, np.linspace(-1, 1, 7)
    m = panda()
    np.testing.assert_allclose(m.bias(q, qd), m.coriolis(q, qd) @ qd + m.gravity(q),
                               rtol=1e-12, atol=1e-12)


def test_chosen_joints_lock_the_others(arm7):
    three = PinModel(panda_urdf_path(), joints=["panda_joint1", "panda_joint2",
                                                "panda_joint4"], armature=0.1)
    assert three.dof == 3 and three.joint_names == ("panda_joint1", "panda_joint2",
                                                    "panda_joint4")
    assert three.min_inertia_eigenvalue() >= 0.1
