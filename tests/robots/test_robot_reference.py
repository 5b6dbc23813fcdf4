"""``armctl.simulate(controller, robot=..., implementation="reference")`` against the core's
run of the same configuration (python/armctl/robot_reference.py against robot_sim's core path).

The reference is independent of the core in everything it computes: Python ``pin`` models of
the same URDF (payload in the plant, armature in both, nominal = the scaled robot), its own
laws (sec. 3.1 eqs. 7 and 9, sec. 3.2 eq. 19), sinusoid and RK4 loop. A bug in the core's
robot path (a payload or armature reaching one model only, a wrong scaling of the nominal, a
wrong disturbance, a law's term) separates the two runs by far more than the tolerances;
tests/parity/test_n_joint_parity.py runs backstepping 5 s on the lower-level objects.
"""

from __future__ import annotations

import armctl
import numpy as np
import pytest
from armctl.simulation import SIGNALS

#: A whole closed loop, q [rad]: the issue asks 1e-9 over 5 s at 1 kHz; measured 8e-15
#: (Panda, backstepping, 1 kg payload).
Q_TOL = 1e-9
#: tau, mu [N m] and the estimates over the same loop: measured 1.4e-12.
TAU_TOL = 1e-8
#: The Panda loop: 5 s at 1 kHz (the issue's), about 2 s of CPU for the reference.
PANDA_DURATION = 5.0


def _pair(controller, robot, duration, **kw):
    c = armctl.simulate(controller, robot=robot, duration=duration, **kw)
    r = armctl.simulate(controller, robot=robot, duration=duration, implementation="reference",
                        **kw)
    return c, r


def _compare(c, r, n):
    assert c.ok and r.ok, (c.status, r.status)
    assert c.implementation == "core" and r.implementation == "reference"
    assert r.q.shape == c.q.shape and r.q.shape[1] == n
    assert r.n_adaptive_parameters == c.n_adaptive_parameters
    assert r.config == c.config  # one configuration, two implementations
    np.testing.assert_allclose(r.q, c.q, rtol=0, atol=Q_TOL)
    np.testing.assert_allclose(r.qd, c.qd, rtol=0, atol=Q_TOL)
    np.testing.assert_allclose(r.tau, c.tau, rtol=0, atol=TAU_TOL)
    np.testing.assert_allclose(r.f, c.f, rtol=0, atol=TAU_TOL)
    np.testing.assert_allclose(r.mu, c.mu, rtol=0, atol=TAU_TOL)
    for name in SIGNALS:
        assert np.all(np.isfinite(getattr(r, name))), name
    # the run is not trivial: it tracks, with a visible error the two agree on
    assert np.abs(c.error).max() > 1e3 * Q_TOL


@pytest.mark.parametrize("controller", ["backstepping", "fv"])
def test_panda_core_equals_reference_whole_loop(controller):
    c, r = _pair(controller, "panda", PANDA_DURATION, payload=1.0)
    assert c.q.shape == (round(PANDA_DURATION / 1e-3) + 1, 7) and c.config["dt"] == 1e-3
    _compare(c, r, 7)
    shared = set(c.internals) & set(r.internals)
    assert {"theta_hat"} <= shared
    np.testing.assert_allclose(r.internals["theta_hat"], c.internals["theta_hat"], rtol=0,
                               atol=TAU_TOL)


def test_ur5_core_equals_reference():
    c, r = _pair("fv", "ur5", 1.0, payload=0.5, hardened=True)
    _compare(c, r, 6)
