"""record= of armctl_core.simulate: only the signals asked for are stored and returned.

Recording is output only: the trajectories of a run that keeps a few signals must be the
same, bit for bit, as those of the run that keeps everything (the default), and signals left
out must not appear in the result nor count against the memory budget.
"""

import armctl_core as core
import numpy as np
import pytest

SIGNALS = ["t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f", "mu"]


def _run(make, record=None, **kw):
    settings = core.SimSettings(dt=1e-3, duration=2.0)
    return core.simulate(make(), settings=settings, record=record, **kw)


CONTROLLERS = {
    "backstepping": core.BacksteppingController_N7,
    "fv": core.FVController_N7,
    "pd": core.PDController,
}


@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_default_records_everything_and_subsets_are_bit_identical(name):
    make = CONTROLLERS[name]
    full = _run(make)
    assert full["status"] == "ok"
    for key in SIGNALS:
        assert key in full
    internal_keys = [k for k in full if k not in SIGNALS and k not in ("status", "failed_step")]
    # record=None is the default; naming every signal gives the same dict
    every = _run(make, record=SIGNALS + ["internals"])
    assert sorted(every) == sorted(full)
    for subset in (["q", "tau"], ["mu"], ["f", "omega"], ["t"], ["internals"], []):
        part = _run(make, record=subset)
        expected = set(subset) - {"internals"}
        if "internals" in subset:
            expected |= set(internal_keys)
        assert set(part) - {"status", "failed_step"} == expected, subset
        assert part["status"] == "ok" and part["failed_step"] == -1
        for key in expected:
            a, b = np.asarray(part[key]), np.asarray(full[key])
            assert a.shape == b.shape, key
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), key


def test_final_state_does_not_depend_on_what_is_recorded():
    # the adaptive state after the run is the same whether mu/f/internals were recorded or not
    c_full, c_min = core.FVController_N7(), core.FVController_N7()
    s = core.SimSettings(dt=1e-3, duration=1.0)
    core.simulate(c_full, settings=s)
    core.simulate(c_min, settings=s, record=["q"])
    assert c_full.state.theta_hat == c_min.state.theta_hat
    assert c_full.state.a_hat == c_min.state.a_hat


def test_diverged_run_keeps_rows_of_recorded_signals():
    # a run that stops early reports the same rows and failed step with any record choice
    s = core.SimSettings(dt=5e-2, duration=20.0, substeps=1)
    p = core.FVParams_N7()
    full = core.simulate(core.FVController_N7(p), settings=s)
    part = core.simulate(core.FVController_N7(p), settings=s, record=["q"])
    assert part["status"] == full["status"]
    assert part["failed_step"] == full["failed_step"]
    assert np.array_equal(part["q"], full["q"], equal_nan=True)


def test_memory_budget_counts_only_recorded_signals():
    s = core.SimSettings(dt=1e-3, duration=1.0)  # 1001 rows: all signals need 19 doubles a row
    with pytest.raises(MemoryError, match="memory budget"):
        core.simulate(core.ZeroController(), settings=s, memory_budget=100_000)
    out = core.simulate(core.ZeroController(), settings=s, memory_budget=100_000,
                        record=["q", "tau"])  # 1001 x 4 doubles = 32 KB
    assert out["status"] == "ok" and out["q"].shape == (1001, 2)
    with pytest.raises(MemoryError, match="memory budget"):  # 1001 x 19 x 8 > 100 kB again
        core.simulate(core.ZeroController(), settings=s, memory_budget=100_000,
                      record=SIGNALS)


@pytest.mark.parametrize("bad, exc", [
    ("q", TypeError),            # a bare string is not a list of names
    (["q", 3], TypeError),
    (["q", "theta"], ValueError),
    (["Q"], ValueError),
    (5, TypeError),
])
def test_bad_record_is_refused_before_anything_runs(bad, exc):
    c = core.FVController_N7()
    before = (c.state.theta_hat, c.state.a_hat)
    with pytest.raises(exc, match="record"):
        core.simulate(c, settings=core.SimSettings(dt=1e-3, duration=0.1), record=bad)
    assert (c.state.theta_hat, c.state.a_hat) == before
