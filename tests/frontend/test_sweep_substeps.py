"""A sweep integrates its plant like ``armctl.simulate`` and the core: by default
(``substeps = 0``) the rule of docs/INTEGRATOR.md, the fewest RK4 steps per control period with
h <= 0.25 ms at each run's rate (4 at 1 kHz, 1 at 10 kHz), recorded per row; an explicit
``substeps = K`` takes K at every rate. The rows are compared bit for bit with direct runs."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pytest

try:
    import armctl
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl

import armctl_core  # noqa: E402, F401  (required: never skipped, see conftest.py)
from armctl import metrics  # noqa: E402
from armctl import sweep as S  # noqa: E402

DURATION, T_FROM = 0.3, 0.15


def _sweep(controller: str, rates, **over):
    study = S.Study.from_dict(dict(controllers=[controller], duration=DURATION, t_from=T_FROM,
                                   parameters={"rate_hz": list(rates)}, **over))
    return S.run_sweep(study, None, progress=False).table


def _metrics_of(result) -> list[float]:
    """The per-joint metrics of a sweep row (METRICS' first ten), from a direct run."""
    per_joint = (metrics.max_abs_error(result, T_FROM), metrics.rms_error(result, T_FROM),
                 metrics.max_abs_torque(result, None), metrics.max_abs_torque(result, T_FROM),
                 metrics.torque_variation_rate(result, T_FROM))
    return [float(v) for pair in per_joint for v in pair]


@pytest.mark.parametrize("controller", ["fv", "computed_torque"])
def test_a_default_sweep_row_is_armctl_simulate_bit_for_bit(controller):
    table = _sweep(controller, (1000.0, 10000.0))
    assert S.Study().substeps == 0
    assert table["substeps"].tolist() == [4, 1]  # the rule at 1 kHz and at 10 kHz
    for rate, (_, row) in zip((1000.0, 10000.0), table.iterrows()):
        assert row["rate_hz"] == rate and row["status"] == "ok"
        direct = armctl.simulate(controller, dt=1.0 / rate, duration=DURATION)  # substeps=0
        assert direct.config["substeps"] == row["substeps"]
        assert [row[m] for m in S.METRICS[:10]] == _metrics_of(direct)
        # the comparison can fail: the old fixed 4 substeps differ at 10 kHz (not at 1 kHz)
        fixed = armctl.simulate(controller, dt=1.0 / rate, duration=DURATION, substeps=4)
        assert (_metrics_of(fixed) == _metrics_of(direct)) == (rate == 1000.0)


def test_an_explicit_substep_count_is_kept_at_every_rate():
    table = _sweep("fv", (1000.0, 10000.0), substeps=2)
    assert table["substeps"].tolist() == [2, 2]
    for rate, (_, row) in zip((1000.0, 10000.0), table.iterrows()):
        direct = armctl.simulate("fv", dt=1.0 / rate, duration=DURATION, substeps=2)
        assert [row[m] for m in S.METRICS[:10]] == _metrics_of(direct)


def test_the_substeps_option_and_field():
    parser = argparse.ArgumentParser()
    S.add_arguments(parser)
    assert S.study_from_args(parser.parse_args([])).substeps == 0
    assert S.study_from_args(parser.parse_args(["--substeps", "3"])).substeps == 3
    with pytest.raises(ValueError, match="substeps"):
        S.Study.from_dict({"substeps": -1})
    with pytest.raises(ValueError, match="substeps"):
        S.Study.from_dict({"substeps": 2.5})
