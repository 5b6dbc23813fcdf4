"""The core's params and state are live views: a write through them is never silently lost.

The promise: "never a crash or a silent copy that loses writes". ``ctrl.params`` and ``ctrl.state``
return views into the controller; every field write is validated, takes effect at the next step,
and an invalid write is rejected with the controller unchanged.
"""

from __future__ import annotations

import copy

import armctl_core as core  # required: never skipped (conftest.py)
import numpy as np
import pytest

REF = (np.array([0.1, 0.9]), np.array([1.0, 0.0]), np.array([0.0, -1.0]))
Q, QD = np.array([0.3, 0.7]), np.array([0.0, 0.0])


@pytest.mark.parametrize("cls", [core.BacksteppingController, core.FVController])
def test_params_write_takes_effect(cls):
    a, b = cls(), cls()
    b.params.r1 = 20.0
    assert np.all(b.params.r1 == 20.0)  # a per-joint gain: every joint
    assert not np.array_equal(a.step(0.0, Q, QD, REF, 1e-3), b.step(0.0, Q, QD, REF, 1e-3))
    # The same change made through a fresh params object gives the same torque.
    p = cls().params
    c = cls(copy.copy(p))
    c.params = type(p)(r1=20.0)
    np.testing.assert_array_equal(c.step(0.0, Q, QD, REF, 1e-3), b.tau)


@pytest.mark.parametrize("cls", [core.BacksteppingController, core.FVController])
def test_invalid_params_write_rejected_and_nothing_changes(cls):
    c = cls()
    with pytest.raises(ValueError, match="r1"):
        c.params.r1 = -1.0
    assert np.all(c.params.r1 == 10.0)
    with pytest.raises(ValueError, match="m1"):
        c.params.nominal.m1 = 0.0
    assert c.params.nominal.m1 == pytest.approx(1.2)


def test_state_is_live_and_snapshots_are_independent():
    c = core.FVController()
    snap = copy.copy(c.state)
    c.state.a_hat = 3.0
    assert c.a_hat == 3.0 and snap.a_hat == 0.5
    c.step(0.0, Q, QD, REF, 1e-3)
    assert c.state.a_hat > 3.0 and snap.a_hat == 0.5
    c.state = snap
    assert c.a_hat == 0.5


def test_backstepping_state_write_takes_effect():
    c = core.BacksteppingController()
    w = np.full((7, 2), 0.25)
    c.state.W_hat = w
    np.testing.assert_array_equal(c.W_hat, w)
    with pytest.raises(ValueError, match="W_hat"):
        c.state.W_hat = np.full((7, 2), np.nan)
    np.testing.assert_array_equal(c.W_hat, w)


def test_returned_arrays_are_read_only():
    c = core.BacksteppingController()
    with pytest.raises(ValueError):
        c.state.W_hat[0, 0] = 1.0  # a copy: writing to it must fail loudly, not be lost
