"""The arm model of the C++ core (armctl_core), beyond the Pinocchio comparison and the
identities that tests/reference/test_reference_model.py runs on both implementations:

* model values at known configurations, hand-computed from Table 1 (lc = l/2); the C++ test
  cpp/tests/test_core.cpp checks the very same numbers, so the C++ core, its binding and the
  reference are pinned to one set of values;
* energy conservation of the unforced, undisturbed plant under the core's RK4 simulator over
  10 s (armctl_core.simulate(ZeroController(), ...) with F = 0, fd_amplitude = 0), and its
  h^4 scaling.
"""

from __future__ import annotations

import armctl_core as core
import numpy as np
import pytest
from conftest import IMPLEMENTATIONS, Model, ref

HALF_PI = 1.5707963267948966

# (function, arguments, expected value): hand-computed with m1 = 2, m2 = 0.85, l1 = 0.35,
# lc1 = 0.175, lc2 = 0.155, I1 = 0.06125, I2 = 0.02042, g = 9.8; h = m2 l1 lc2 = 0.0461125.
KNOWN = [
    # M(0, 0): M11 = m1 lc1^2 + m2 (l1 + lc2)^2 + I1 + I2, M12 = m2 (lc2^2 + l1 lc2) + I2
    ("inertia", ((0.0, 0.0),), [[0.35969125, 0.08695375], [0.08695375, 0.04084125]]),
    # q2 = pi/2: the cos q2 coupling vanishes
    ("inertia", ((0.4, HALF_PI),), [[0.26746625, 0.04084125], [0.04084125, 0.04084125]]),
    # C at q2 = pi/2, qd = (1, 2): [[-h qd2, -h (qd1 + qd2)], [h qd1, 0]]
    ("coriolis", ((0.4, HALF_PI), (1.0, 2.0)), [[-0.092225, -0.1383375], [0.0461125, 0.0]]),
    # G(0) = [(m1 lc1 + m2 l1 + m2 lc2) g, m2 lc2 g] (G1 corrected: m1 lc1, DESIGN.md errata)
    ("gravity", ((0.0, 0.0),), [7.63665, 1.29115]),
    # both links vertical: G = 0 up to cos(pi/2) ~ 6e-17
    ("gravity", ((HALF_PI, 0.0),), [0.0, 0.0]),
    ("potential_energy", ((HALF_PI, 0.0),), 7.63665),
    ("kinetic_energy", ((0.0, 0.0), (1.0, 0.0)), 0.5 * 0.35969125),
]


@pytest.mark.parametrize("case", KNOWN, ids=[f"{c[0]}{c[1]}" for c in KNOWN])
@pytest.mark.parametrize("impl", IMPLEMENTATIONS)
def test_known_model_values(impl, case):
    fn, args, expected = case
    mdl = Model(impl)
    value = getattr(mdl, fn)(ref.ArmParams(), *map(np.asarray, args))
    np.testing.assert_allclose(value, expected, rtol=1e-14, atol=1e-15)


def test_known_disturbance_and_nominal_values():
    f = core.disturbance(core.DisturbanceParams(), 0.0, [1.0, 1.0])
    np.testing.assert_allclose(f, [30.0, 11.1], rtol=1e-15)  # F omega(0) + f_d(0)
    n = core.nominal(core.ArmParams(), 0.6)
    assert (n.m1, n.m2, n.I1, n.I2) == (0.6 * 2.0, 0.6 * 0.85, 0.6 * 61.25e-3, 0.6 * 20.42e-3)
    assert (n.l1, n.l2, n.lc1, n.lc2, n.g) == (0.35, 0.31, 0.175, 0.155, 9.8)


# ----------------------------------------------------------------------------------------
# energy of the free plant through the core simulator
# ----------------------------------------------------------------------------------------


def core_free_plant_drift(substeps: int) -> float:
    """Max relative energy drift of the unforced, undisturbed plant over 10 s (core RK4)."""
    arm = core.ArmParams()
    dist = core.DisturbanceParams(F=np.zeros((2, 2)), fd_amplitude=np.zeros(2))
    settings = core.SimSettings(dt=1e-3, substeps=substeps, duration=10.0)
    r = core.simulate(core.ZeroController(), arm, dist, core.SinusoidReference(), settings)
    assert r["status"] == "ok" and r["failed_step"] == -1
    assert r["t"].shape == (10001,)
    np.testing.assert_array_equal(r["tau"], 0.0)
    np.testing.assert_array_equal(r["f"], 0.0)
    energy = np.array([core.kinetic_energy(arm, q, qd) + core.potential_energy(arm, q)
                       for q, qd in zip(r["q"], r["qd"])])
    assert np.max(np.abs(r["qd"])) > 10.0  # the arm really swings (no trivial rest state)
    return float(np.max(np.abs(energy - energy[0])) / abs(energy[0]))


def test_core_free_plant_conserves_energy():
    """Same bound and argument as the reference's test
    (tests/reference/test_reference_model.py): the free arm falls from q0 = (0.3, 0.7),
    E0 = 2.96 J; RK4's drift is O(h^4): measured on the
    reference 4.2e-11 at 4 substeps (h = 0.25 ms) and 6.5e-10 at 2. A wrong RK4 weight or
    stage gives 1e-6 or more."""
    drift4 = core_free_plant_drift(4)
    drift2 = core_free_plant_drift(2)
    print(f"core free plant, 10 s: relative energy drift {drift4:.2e} (4 substeps), "
          f"{drift2:.2e} (2 substeps), ratio {drift2 / drift4:.1f}")
    assert drift4 < 2e-10
    assert 10.0 < drift2 / drift4 < 25.0


def test_core_and_reference_free_plant_agree():
    """The free plant over 2 s: same trajectory in both simulators (the chaotic double
    pendulum amplifies rounding only slowly over this horizon)."""
    dist_kw = dict(F=np.zeros((2, 2)), fd_amplitude=np.zeros(2))
    c = core.simulate(core.ZeroController(), core.ArmParams(), core.DisturbanceParams(**dist_kw),
                      core.SinusoidReference(), core.SimSettings(duration=2.0))
    r = ref.simulate(ref.ZeroController(), disturbance=ref.DisturbanceParams(**dist_kw),
                     duration=2.0)
    np.testing.assert_array_equal(c["t"], r["t"])
    assert np.max(np.abs(c["q"] - r["q"])) <= 1e-9
