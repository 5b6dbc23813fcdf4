"""Checks of the NumPy reference (armctl.reference) against independent truth.

* the arm model against Pinocchio (a rigid-body library that knows nothing of the paper's
  closed-form M, C, G) and against mechanics identities (M SPD, Mdot - 2C skew,
  G = dP/dq, energy conservation of the free plant);
* the disturbance, the reference and the RBF network against their closed forms.

(The controllers and the simulator: test_reference_controllers.py.)
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl.reference as ref
except ImportError:  # running from a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl.reference as ref

try:
    import pinocchio as pin
except ImportError:  # the other checks do not need it; the Pinocchio one FAILS (never skips)
    pin = None


def needs_pinocchio(fn):
    """The Pinocchio oracle is a required test dependency (PyPI: pin, in the [test] extra):
    without it the test fails, it is never skipped (conftest.py stops a CI run up front)."""
    import functools

    @functools.wraps(fn)
    def wrapper(*a, **kw):
        assert pin is not None, "pinocchio (PyPI: pin) is a required test dependency"
        return fn(*a, **kw)

    return wrapper


# The model checks below run on both implementations: the reference, and the C++ core through
# the same interface (conftest.Model; a missing armctl_core fails the "core" cases loudly).
from conftest import IMPLEMENTATIONS, Model, random_arm  # noqa: E402

N_STATES = 200


# ----------------------------------------------------------------------------------------
# helpers (random_arm comes from conftest)
# ----------------------------------------------------------------------------------------


def random_states(rng: np.random.Generator, n: int = N_STATES):
    """n random (q, qd) pairs: angles over a full turn, velocities up to 5 rad/s."""
    for _ in range(n):
        yield rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)


def pinocchio_arm(arm: ref.ArmParams):
    """The same planar arm built from rigid bodies in Pinocchio.

    Two revolute joints about z; link i lies along its local x axis, its centre of mass
    at (lc_i, 0, 0) and its rotational inertia about z at the COM equal to I_i (the other
    principal inertias do not enter planar motion; any positive values do). Joint 2 sits
    at (l1, 0, 0) in link 1's frame. Gravity is along -y, so q = 0 is horizontal.
    """
    model = pin.Model()
    j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "joint1")
    model.appendBodyToJoint(
        j1,
        pin.Inertia(arm.m1, np.array([arm.lc1, 0.0, 0.0]), np.diag([1e-3, arm.I1, arm.I1])),
        pin.SE3.Identity(),
    )
    j2 = model.addJoint(
        j1, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([arm.l1, 0.0, 0.0])), "joint2"
    )
    model.appendBodyToJoint(
        j2,
        pin.Inertia(arm.m2, np.array([arm.lc2, 0.0, 0.0]), np.diag([2e-3, arm.I2, arm.I2])),
        pin.SE3.Identity(),
    )
    model.gravity.linear = np.array([0.0, -arm.g, 0.0])
    return model, model.createData()


def no_disturbance() -> ref.DisturbanceParams:
    return ref.DisturbanceParams(F=np.zeros((2, 2)), fd_amplitude=np.zeros(2))


def total_energy(arm, q, qd):
    return ref.kinetic_energy(arm, q, qd) + ref.potential_energy(arm, q)


# ----------------------------------------------------------------------------------------
# arm model against Pinocchio
# ----------------------------------------------------------------------------------------

# Tolerances: both sides evaluate short closed-form / recursive expressions of O(1)
# numbers; observed differences are a few 1e-16 (M, C) and ~1e-15 (G, with g ~ 10).
RTOL, ATOL = 1e-12, 1e-12


@needs_pinocchio
@pytest.mark.parametrize("random_params", [False, True], ids=["table1_arm", "random_arms"])
@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_model_matches_pinocchio(random_params, impl):
    mdl = Model(impl)
    rng = np.random.default_rng(1234)
    arm = ref.ArmParams()
    model, data = pinocchio_arm(arm)
    for q, qd in random_states(rng):
        if random_params:
            arm = random_arm(rng)
            model, data = pinocchio_arm(arm)
        m_pin = pin.crba(model, data, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T  # crba fills the upper triangle
        np.testing.assert_allclose(mdl.inertia(arm, q), m_pin, rtol=RTOL, atol=ATOL)

        g_pin = pin.computeGeneralizedGravity(model, data, q)
        np.testing.assert_allclose(mdl.gravity(arm, q), g_pin, rtol=RTOL, atol=ATOL)

        # C qd from the recursive Newton-Euler algorithm at zero acceleration
        cqd_pin = pin.rnea(model, data, q, qd, np.zeros(2)) - g_pin
        np.testing.assert_allclose(mdl.coriolis(arm, q, qd) @ qd, cqd_pin, rtol=RTOL, atol=ATOL)

        # Pinocchio's C (the one with Mdot - 2C skew) is the paper's Christoffel form here
        c_pin = pin.computeCoriolisMatrix(model, data, q, qd)
        np.testing.assert_allclose(mdl.coriolis(arm, q, qd), c_pin, rtol=RTOL, atol=ATOL)

        # forward dynamics (1) against the articulated-body algorithm
        tau, f = rng.normal(size=2) * 5.0, rng.normal(size=2)
        qdd_pin = pin.aba(model, data, q, qd, tau - f)
        np.testing.assert_allclose(
            mdl.forward_dynamics(arm, q, qd, tau, f), qdd_pin, rtol=1e-10, atol=1e-10
        )


# ----------------------------------------------------------------------------------------
# arm model: mechanics identities
# ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_inertia_symmetric_positive_definite(impl):
    mdl = Model(impl)
    rng = np.random.default_rng(1)
    for q, _ in random_states(rng):
        for arm in (ref.ArmParams(), random_arm(rng)):
            m = mdl.inertia(arm, q)
            assert m[0, 1] == m[1, 0]
            assert np.all(np.linalg.eigvalsh(m) > 0)


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_mdot_minus_2c_is_skew_symmetric(impl):
    """Lemma 2. Mdot = dM/dt along qd by a central difference of step eps:
    truncation ~ eps^2 |qd|^3 |d3M/dq3| / 6 (< 1e-12 here) plus rounding ~ 1e-16 |M| / eps
    (~1e-10 at eps = 1e-6), so the tolerance 1e-8 leaves two orders of margin."""
    mdl = Model(impl)
    rng = np.random.default_rng(2)
    eps = 1e-6
    for q, qd in random_states(rng):
        arm = random_arm(rng)
        m_dot = (mdl.inertia(arm, q + eps * qd) - mdl.inertia(arm, q - eps * qd)) / (2 * eps)
        n = m_dot - 2 * mdl.coriolis(arm, q, qd)
        np.testing.assert_allclose(n + n.T, np.zeros((2, 2)), atol=1e-8)
        x = rng.normal(size=2)
        assert abs(x @ n @ x) < 1e-8 * (x @ x)


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_gravity_is_gradient_of_potential(impl):
    """G = dP/dq by central differences (eps = 1e-6: rounding ~1e-16 |P| / eps ~ 1e-9)."""
    mdl = Model(impl)
    rng = np.random.default_rng(3)
    eps = 1e-6
    for q, _ in random_states(rng):
        arm = random_arm(rng)
        grad = np.array(
            [
                (mdl.potential_energy(arm, q + eps * e) - mdl.potential_energy(arm, q - eps * e))
                / (2 * eps)
                for e in np.eye(2)
            ]
        )
        np.testing.assert_allclose(mdl.gravity(arm, q), grad, atol=1e-7)


@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_kinetic_energy_is_quadratic_form(impl):
    mdl = Model(impl)
    rng = np.random.default_rng(4)
    for q, qd in random_states(rng, 20):
        arm = random_arm(rng)
        assert mdl.kinetic_energy(arm, q, qd) == pytest.approx(
            0.5 * qd @ mdl.inertia(arm, q) @ qd, rel=1e-14
        )


def free_plant_drift(substeps: int) -> float:
    """Max relative energy drift of the unforced, undisturbed plant over 10 s."""
    arm = ref.ArmParams()
    r = ref.simulate(
        ref.ZeroController(),
        arm=arm,
        disturbance=no_disturbance(),
        dt=1e-3,
        substeps=substeps,
        duration=10.0,
    )
    assert r["status"] == "ok"
    energy = np.array([total_energy(arm, q, qd) for q, qd in zip(r["q"], r["qd"])])
    return float(np.max(np.abs(energy - energy[0])) / abs(energy[0]))


def test_free_plant_conserves_energy():
    """The free arm falls from q0 = (0.3, 0.7) and swings chaotically (|qd2| up to ~31 rad/s)
    with E0 = 2.96 J. Classical RK4 has global error O(h^4): measured drift 6.5e-10 at
    h = 0.5 ms (substeps 2) and 4.2e-11 at h = 0.25 ms (substeps 4), a ratio of 15.7 ~ 2^4.
    The bound 2e-10 is 5x the measured drift at the default substeps 4; any error of lower
    order (a wrong RK4 weight, a stage at the wrong state) gives drifts of 1e-6 or more."""
    drift4 = free_plant_drift(4)
    assert drift4 < 2e-10
    # and the drift scales as h^4 (ratio 16 for a halved step)
    drift2 = free_plant_drift(2)
    assert 10.0 < drift2 / drift4 < 25.0


def test_nominal_is_fraction_of_the_model():
    """M, C, G are linear in m1, m2, I1, I2, so nominal(arm, 0.6) gives 0.6 M, 0.6 C, 0.6 G
    (exact up to a few ulps of rounding: the scaling is applied to the parameters, not to
    the result)."""
    arm = ref.ArmParams()
    nom = ref.nominal(arm, 0.6)
    assert (nom.m1, nom.m2, nom.I1, nom.I2) == (
        0.6 * arm.m1,
        0.6 * arm.m2,
        0.6 * arm.I1,
        0.6 * arm.I2,
    )
    assert (nom.l1, nom.l2, nom.lc1, nom.lc2, nom.g) == (arm.l1, arm.l2, arm.lc1, arm.lc2, arm.g)
    rng = np.random.default_rng(5)
    for q, qd in random_states(rng):
        np.testing.assert_allclose(
            ref.inertia(nom, q), 0.6 * ref.inertia(arm, q), rtol=1e-14, atol=1e-16
        )
        np.testing.assert_allclose(
            ref.coriolis(nom, q, qd), 0.6 * ref.coriolis(arm, q, qd), rtol=1e-14, atol=1e-15
        )
        np.testing.assert_allclose(
            ref.gravity(nom, q), 0.6 * ref.gravity(arm, q), rtol=1e-14, atol=1e-14
        )


def test_table1_inertias_are_m_l2_over_4():
    """DESIGN.md defaults: Table 1's inertias are m l^2 / 4 of Ge, Lee & Harris, with lc = l / 2."""
    arm = ref.ArmParams()
    assert arm.I1 == pytest.approx(arm.m1 * arm.l1**2 / 4, rel=1e-12)
    assert arm.I2 == pytest.approx(arm.m2 * arm.l2**2 / 4, rel=1e-3)  # printed rounded: 20.42e-3
    assert (arm.lc1, arm.lc2) == (arm.l1 / 2, arm.l2 / 2)


# ----------------------------------------------------------------------------------------
# disturbance, reference, RBF network
# ----------------------------------------------------------------------------------------


def test_disturbance_and_exo_rate():
    d = ref.DisturbanceParams()
    t, w = 0.7, np.array([0.3, -1.2])
    expected = np.array(
        [10 * 0.3 + 20 * -1.2 + 0.1 * np.sin(t), 5 * 0.3 + 6 * -1.2 + 0.1 * np.cos(t)]
    )
    np.testing.assert_allclose(ref.disturbance(d, t, w), expected, rtol=1e-15)
    np.testing.assert_array_equal(ref.exo_rate(d, w), [-0.5 * 0.3, -0.1 * -1.2])
    np.testing.assert_array_equal(d.omega0, [1.0, 1.0])
    with pytest.raises(ValueError, match="F"):
        ref.DisturbanceParams(F=np.zeros(3))


def test_reference_defaults_and_derivatives():
    r = ref.SinusoidReference()
    h = 1e-5
    for t in np.linspace(0.0, 20.0, 41):
        s = r.sample(t)
        np.testing.assert_allclose(s.xd, [np.sin(t), np.cos(t)], atol=1e-15)
        np.testing.assert_allclose(s.xd_dot, [np.cos(t), -np.sin(t)], atol=1e-15)
        np.testing.assert_allclose(s.xd_ddot, [-np.sin(t), -np.cos(t)], atol=1e-15)
    # a general sinusoid: derivatives against central differences
    r = ref.SinusoidReference(
        amplitude=[0.5, 2.0], frequency=[3.0, 0.7], phase=[0.1, -1.0], offset=[0.2, -0.3]
    )
    for t in (0.0, 1.3, 7.9):
        fd1 = (r.sample(t + h).xd - r.sample(t - h).xd) / (2 * h)
        fd2 = (r.sample(t + h).xd_dot - r.sample(t - h).xd_dot) / (2 * h)
        np.testing.assert_allclose(r.sample(t).xd_dot, fd1, atol=1e-8)
        np.testing.assert_allclose(r.sample(t).xd_ddot, fd2, atol=1e-8)


def test_rbf_network():
    c = ref.default_centres(8, 7)
    assert c.shape == (8, 7)
    np.testing.assert_allclose(c[3], np.linspace(-1.5, 1.5, 7), atol=1e-15)
    assert np.all(c == c[0])  # every coordinate of a centre is the same
    net = ref.RbfNetwork.default(4, 7)
    np.testing.assert_array_equal(net.widths, np.full(7, 2.0))
    s = net.evaluate(np.zeros(4))
    np.testing.assert_allclose(
        s, np.exp(-4 * np.linspace(-1.5, 1.5, 7) ** 2 / (2 * 2.0**2)), rtol=1e-15
    )
    assert net.evaluate(net.centres[:, 2])[2] == 1.0
    # explicit centres and widths
    net = ref.RbfNetwork(np.array([[0.0, 1.0], [2.0, -1.0]]), np.array([0.5, 3.0]))
    x = np.array([0.3, 0.4])
    expected = [np.exp(-(0.3**2 + 1.6**2) / (2 * 0.25)), np.exp(-(0.7**2 + 1.4**2) / (2 * 9.0))]
    np.testing.assert_allclose(net.evaluate(x), expected, rtol=1e-15)
