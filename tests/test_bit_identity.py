"""Refactors keep the numbers: the paper's four runs (and the hardened FV at 1 kHz) give bit for
bit the q and tau saved in tests/data/paper_runs_baseline.npz (every 100th sample). A change
meant to alter them regenerates the file with tests/data/make_paper_runs_baseline.py and states
the measured difference in its commit."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "data"))
import make_paper_runs_baseline as base  # noqa: E402

SAVED = np.load(base.PATH)


@pytest.mark.parametrize("run", base.RUNS, ids=[base.tag(*r) for r in base.RUNS])
def test_paper_run_bit_identical(run):
    import armctl

    controller, dt, hardened = run
    r = armctl.simulate(controller, dt=dt, duration=20.0, hardened=hardened)
    name = base.tag(*run)
    for sig in ("t", "q", "tau"):
        got = np.asarray(getattr(r, sig))[::100]
        want = SAVED[f"{name}_{sig}"]
        assert got.shape == want.shape, f"{name}_{sig}: shape {got.shape} != {want.shape}"
        diff = np.max(np.abs(got - want))
        assert np.array_equal(got, want), f"{name}_{sig} differs from the saved run by {diff:.3g}"


def test_baseline_detects_a_change():
    """The comparison is not vacuous: a one-ulp change of one saved sample is seen."""
    q = SAVED["fv_1000_q"].copy()
    q[100, 1] = np.nextafter(q[100, 1], np.inf)
    assert not np.array_equal(q, SAVED["fv_1000_q"])
