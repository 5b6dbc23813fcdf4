"""The paper pipeline takes its 20 s runs from the first 20 s of the long-horizon runs.

``armctl paper`` with a long horizon does not simulate the paper's runs twice: each is a
:class:`armctl.longrun.LongRun` whose first ``duration`` seconds (:meth:`LongRun.prefix`) are
the 20 s run (figures, data, metrics), then continued to the long horizon. These tests check,
bit for bit, that this changes nothing: the prefix is the result of a separate
``armctl.simulate`` over the short horizon (every signal, internal, the config, the status),
the continued run's window summaries are those of a run that never stopped, and the
pipeline's summaries are those it gives without a long horizon.
"""

from __future__ import annotations

import math

import armctl_core  # noqa: F401  (required: never skipped, see conftest.py)
import numpy as np
import pytest
from armctl import longrun, metrics, paper, simulate
from armctl.simulation import SIGNALS

PERSISTENT = longrun.CASES["persistent"][1]

CASES = [  # (controller, dt, hardened, disturbance): every run of the study, both cases
    ("backstepping", 1e-4, False, None),
    ("backstepping", 1e-3, False, PERSISTENT),
    ("fv", 1e-4, False, PERSISTENT),
    ("fv", 1e-3, False, None),
    ("fv", 1e-3, True, None),
    ("pd", 1e-3, False, PERSISTENT),
    ("computed_torque", 1e-3, False, None),
]


def _assert_same_result(a, b):
    for name in SIGNALS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.array_equal(x, y), name  # bit for bit (no NaN in these runs)
    assert list(a.internals) == list(b.internals)
    for k in a.internals:
        assert np.array_equal(a.internals[k], b.internals[k]), k
    assert a.config == b.config
    assert (a.controller, a.implementation, a.status, a.failed_step,
            a.n_adaptive_parameters) == (b.controller, b.implementation, b.status,
                                         b.failed_step, b.n_adaptive_parameters)


@pytest.mark.parametrize("controller,dt,hardened,dist", CASES)
def test_prefix_of_a_long_run_is_the_short_run_bit_for_bit(controller, dt, hardened, dist):
    short = 0.6 if dt < 1e-3 else 3.0
    lr = longrun.LongRun(controller, dt, 4 * short, hardened=hardened, disturbance=dist)
    prefix = lr.prefix(short)
    alone = simulate(controller, dt=dt, duration=short, hardened=hardened, disturbance=dist)
    _assert_same_result(prefix, alone)
    assert len(prefix.t) == round(short / dt) + 1 and prefix.t[-1] == pytest.approx(short)
    # and the metrics the paper's table reads from it are the same (but the wall time)
    a, b = (metrics.summarize(r, t_from=short / 2) for r in (prefix, alone))
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


@pytest.mark.parametrize("rows", [7, 1000, 2048])
def test_a_run_continued_after_its_prefix_folds_the_same_windows(rows):
    """Window sums are folded in the chunks of an uncut run, so they agree to the last bit
    (a different cut changes the rounding of the sums of e²)."""
    kw = dict(disturbance=PERSISTENT, segment_rows=rows)
    lr = longrun.LongRun("backstepping", 1e-3, 25.0, **kw)
    lr.prefix(3.3)  # 3301 samples: not a multiple of any segment size here
    cut = lr.finish()
    whole = longrun.run_long("backstepping", 1e-3, 25.0, **kw)
    cut.pop("wall_time_s"), whole.pop("wall_time_s")
    assert cut == whole


def test_prefix_of_a_diverging_run_stops_where_the_short_run_stops():
    """The paper's FV at 1 kHz diverges near 97 s (the long-horizon study)."""
    alone = simulate("fv", dt=1e-3, duration=99.0)
    assert alone.status == "diverged" and 90_000 < alone.failed_step < 99_000
    lr = longrun.LongRun("fv", 1e-3, 110.0)
    _assert_same_result(lr.prefix(99.0), alone)
    r = lr.finish()
    assert r["status"] == "diverged" and r["failed_step"] == alone.failed_step
    assert r["failed_time"] == pytest.approx(alone.failed_step * 1e-3)


def test_prefix_refuses_a_second_call_and_a_bad_horizon():
    lr = longrun.LongRun("pd", 1e-3, 2.0)
    with pytest.raises(ValueError, match="seconds"):
        lr.prefix(3.0)
    with pytest.raises(ValueError, match="seconds"):
        lr.prefix(math.nan)
    lr.prefix(1.0)
    with pytest.raises(ValueError, match="first segment"):
        lr.prefix(1.0)


def _without_wall_times(x):
    if isinstance(x, dict):
        return {k: _without_wall_times(v) for k, v in x.items() if k != "wall_time_s"}
    if isinstance(x, list):
        return [_without_wall_times(v) for v in x]
    return x


def test_pipeline_with_a_long_horizon_gives_the_summaries_of_separate_runs(tmp_path):
    """run_paper with a long horizon (20 s runs taken from the long runs) against run_paper
    without one (separate simulate() calls): the same paper-horizon metrics; and the
    persistent case's paper-horizon column is that of separate runs."""
    kw = dict(duration=2.0, data="none", jobs=1)
    long = paper.run_paper(tmp_path / "long", long_horizon=longrun.MIN_LONG_HORIZON, **kw)
    short = paper.run_paper(tmp_path / "short", long_horizon=0.0, **kw)
    for key in ("runs", "comparison_runs"):
        assert _without_wall_times(long[key]) == _without_wall_times(short[key])
    # every verdict but Remark 2's, which rules a time measured anew by each run
    ruled = [[c["verdicts"] for c in r["claims"] if c["id"] != "remark2"] for r in (long, short)]
    assert ruled[0] == ruled[1] and len(ruled[0]) == len(long["claims"]) - 1
    persistent = long["long"]["cases"]["persistent"]["short"]
    assert set(persistent) == {name for name, *_ in longrun.RUNS}
    for name, controller, dt, hardened in longrun.RUNS:
        if dt < 1e-3:
            continue  # the 1 kHz runs suffice here: the 10 kHz ones are checked above
        r = simulate(controller, dt=dt, duration=2.0, hardened=hardened,
                     disturbance=PERSISTENT)
        assert _without_wall_times(persistent[name]) == \
            _without_wall_times(metrics.summarize(r, t_from=1.0)), name
    paper_case = long["long"]["cases"]["paper"]["short"]
    assert set(paper_case) == {"fv_hardened_1kHz", "pd_1kHz", "computed_torque_1kHz"}
    assert paper_case == long["comparison_runs"]
    # both take their runs from LongRun prefixes (one path): check the paper case against
    # separate simulate() calls too
    for name, controller, dt, hardened in longrun.RUNS:
        if dt < 1e-3:
            continue
        r = simulate(controller, dt=dt, duration=2.0, hardened=hardened)
        got = (short["runs"] if name in short["runs"] else short["comparison_runs"])[name]
        assert _without_wall_times(got) == \
            _without_wall_times(metrics.summarize(r, t_from=1.0)), name
