"""The default substep rule (docs/INTEGRATOR.md): ``substeps = 0`` takes the fewest RK4 steps per
control period with h = dt/substeps <= 0.25 ms, in the compiled core (simulator.hpp
``substeps_for_rate``), the NumPy reference and the Python rule (``armctl._limits``), each
written apart; an explicit count is always honoured.

A run's count is seen from its numbers: a run with the rule's count is bit for bit the run with
that count given explicitly, and differs from the runs with one step more or fewer (another h
changes the last bits at least). So each implementation's count is checked against the count
the definition gives, which this file computes by brute force."""

from __future__ import annotations

import armctl
import armctl_core as core
import numpy as np
import pytest
from armctl import _limits
from armctl import reference as R

H_MAX = 0.25e-3
#: rate (Hz) -> the count the brief's rule gives (h <= 0.25 ms)
EXPECTED = {1000.0: 4, 10000.0: 1, 3000.0: 2, 300.0: 14, 100.0: 40}


def brute_force_count(dt: float) -> int:
    """The fewest m >= 1 with dt / m <= H_MAX, by trying m = 1, 2, ... (with the rule's
    relative 1e-12 allowance for the last bit of dt / H_MAX)."""
    m = 1
    while dt / m > H_MAX * (1.0 + 1e-12):
        m += 1
    return m


@pytest.mark.parametrize("rate", sorted(EXPECTED))
def test_python_rule_is_the_definition(rate):
    dt = 1.0 / rate
    m = _limits.substeps_for_rate(dt)
    assert m == brute_force_count(dt) == EXPECTED[rate]
    assert dt / m <= H_MAX * (1 + 1e-12) and (m == 1 or dt / (m - 1) > H_MAX)


def test_python_rule_edges():
    assert _limits.MAX_STEP == H_MAX
    assert _limits.substeps_for_rate(H_MAX) == 1
    assert _limits.substeps_for_rate(np.nextafter(H_MAX, 1.0) * (1 + 1e-9)) == 2
    assert _limits.substeps_for_rate(1e-9) == 1
    assert _limits.substeps_for_rate(3600.0) == _limits.MAX_SUBSTEPS  # capped
    assert _limits.resolve_substeps(1e-4, 4) == 4 and _limits.resolve_substeps(1e-4, 0) == 1


def _core_q(dt: float, substeps: int, periods: int = 6) -> np.ndarray:
    s = core.SimSettings(dt=dt, substeps=substeps, duration=periods * dt)
    out = core.simulate(core.ZeroController(), settings=s, record=["q", "qd"])
    assert out["status"] == "ok"
    return np.hstack([out["q"], out["qd"]])


def _reference_q(dt: float, substeps: int, periods: int = 6) -> np.ndarray:
    out = R.simulate(R.ZeroController(), dt=dt, substeps=substeps, duration=periods * dt)
    return np.hstack([out["q"], out["qd"]])


@pytest.mark.parametrize("rate", sorted(EXPECTED))
@pytest.mark.parametrize("impl", ["core", "reference"])
def test_rule_count_in_each_implementation(impl, rate):
    """The implementation's default (substeps = 0) runs exactly the definition's count."""
    run = _core_q if impl == "core" else _reference_q
    dt, m = 1.0 / rate, brute_force_count(1.0 / rate)
    default = run(dt, 0)
    assert np.array_equal(default, run(dt, m)), f"{impl} at {rate:g} Hz: not {m} substeps"
    for other in (m - 1, m + 1):
        if other >= 1:
            assert not np.array_equal(default, run(dt, other)), f"{impl}: also {other}?"


@pytest.mark.parametrize("rate", sorted(EXPECTED))
def test_core_equals_reference_under_the_rule(rate):
    """Both implementations' rule runs agree as closely as their explicit-count runs do (the
    parity of the same scheme, far below the one-step-more difference)."""
    dt = 1.0 / rate
    gap = np.max(np.abs(_core_q(dt, 0) - _reference_q(dt, 0)))
    m = brute_force_count(dt)
    assert gap <= 1e-12 * max(1.0, np.max(np.abs(_core_q(dt, m))))
    step_more = np.max(np.abs(_core_q(dt, 0) - _core_q(dt, m + 1)))
    assert gap < step_more


def test_settings_default_and_explicit():
    assert core.SimSettings().substeps == 0 and R.SimSettings().substeps == 0
    assert core.SimSettings(substeps=7).substeps == 7  # kept as given
    with pytest.raises(ValueError, match="substeps"):
        core.SimSettings(substeps=-1)
    with pytest.raises(ValueError, match="substeps"):
        R.simulate(R.ZeroController(), substeps=-1, duration=0.01)


@pytest.mark.parametrize("rate", sorted(EXPECTED))
def test_simulate_records_the_count_and_honours_an_explicit_one(rate):
    dt = 1.0 / rate
    m = brute_force_count(dt)
    r = armctl.simulate("zero", dt=dt, duration=6 * dt)
    assert r.config["substeps"] == m
    assert np.array_equal(r.q, _core_q(dt, m)[:, :2])
    explicit = 3 if m != 3 else 5
    r3 = armctl.simulate("zero", dt=dt, duration=6 * dt, substeps=explicit)
    assert r3.config["substeps"] == explicit
    assert np.array_equal(r3.q, _core_q(dt, explicit)[:, :2])
    ref = armctl.simulate("zero", dt=dt, duration=6 * dt, implementation="reference")
    assert ref.config["substeps"] == m


def test_one_khz_default_is_the_paper_study_four_substeps():
    """1 kHz keeps 4 substeps, bit for bit (the paper study's runs; tests/test_bit_identity.py
    checks the whole 20 s runs)."""
    a = armctl.simulate("backstepping", duration=0.5)
    b = armctl.simulate("backstepping", duration=0.5, substeps=4)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
