"""The long run: resumable segments, window metrics, trend verdicts, claims at two horizons.

Known answers: segments are bit-identical to one run; window metrics of constructed signals
(linear ramps, square waves) are computed by hand; trend verdicts of constructed runs with a
known trend (exponential growth and decay, a bounded oscillation, a stopped run, a signal past
the bound); the persistent exosystem keeps ‖ω‖ = ‖ω(0)‖ (a rotation) to 1e-9 over 120 s.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import armctl_core as core  # required test dependency: never skipped
import numpy as np
import pytest
from armctl import longrun, metrics, report

SIGNALS = ("t", "q", "qd", "omega", "xd", "xd_dot", "xd_ddot", "tau", "f", "mu")


def _objects(controller="fv", dt=1e-3, duration=3.0, hardened=False, disturbance=None):
    return longrun._core_setup(controller, dt, duration, hardened, disturbance)


def _segments(ctrl, arm, dist, ref, settings, rows):
    cur = core.SimCursor()
    parts = []
    while not cur.done:
        parts.append(core.simulate_segment(ctrl, cur, rows, arm, dist, ref, settings))
        if parts[-1]["status"] != "ok":
            break
    return cur, parts


# --------------------------------------------------------------------------------------------
# segments


@pytest.mark.parametrize("controller, dt, rows", [("fv", 1e-3, 137), ("backstepping", 1e-4, 4096),
                                                  ("fv", 1e-3, 1), ("computed_torque", 1e-3, 999)])
def test_segments_are_bit_identical_to_one_run(controller, dt, rows):
    ctrl, arm, dist, ref, settings, _ = _objects(controller, dt, 1.5 if dt < 1e-3 else 3.0)
    whole = core.simulate(ctrl, arm, dist, ref, settings)
    ctrl.reset()
    cur, parts = _segments(ctrl, arm, dist, ref, settings, rows)
    assert cur.done and cur.status == "ok" and cur.failed_step == -1
    assert cur.k == len(whole["t"])  # every sample k = 0..n computed once
    for key in whole:
        if key in ("status", "failed_step"):
            continue
        joined = np.concatenate([p[key] for p in parts])
        assert np.array_equal(joined, whole[key]), key  # bit for bit, no tolerance


def test_first_part_of_a_long_run_is_the_short_run():
    """The rows up to t = 2 s of a 5 s run continued in segments are those of a 2 s run."""
    ctrl, arm, dist, ref, settings, _ = _objects("fv", 1e-3, 5.0)
    _, parts = _segments(ctrl, arm, dist, ref, settings, 700)
    ctrl2, arm, dist, ref, short, _ = _objects("fv", 1e-3, 2.0)
    two = core.simulate(ctrl2, arm, dist, ref, short)
    n = len(two["t"])
    for key in SIGNALS + ("a_hat", "theta_hat"):
        assert np.array_equal(np.concatenate([p[key] for p in parts])[:n], two[key]), key


def test_diverging_run_stops_at_the_same_step_in_segments():
    # the paper's FV at 1 kHz blows up before 100 s (the long-horizon study measures when)
    ctrl, arm, dist, ref, settings, _ = _objects("fv", 1e-3, 100.0)
    whole = core.simulate(ctrl, arm, dist, ref, settings)
    assert whole["status"] != "ok"
    ctrl.reset()
    cur, parts = _segments(ctrl, arm, dist, ref, settings, 3333)
    assert cur.done and cur.status == whole["status"]
    assert cur.failed_step == whole["failed_step"] == parts[-1]["failed_step"]
    assert np.array_equal(np.concatenate([p["q"] for p in parts]), whole["q"])
    # a stopped cursor writes nothing more and keeps its status
    again = core.simulate_segment(ctrl, cur, 10, arm, dist, ref, settings)
    assert len(again["t"]) == 0 and again["status"] == whole["status"]


def test_segment_bad_input_names_the_argument():
    ctrl, arm, dist, ref, settings, _ = _objects("fv", 1e-3, 1.0)
    cur = core.SimCursor()
    with pytest.raises(ValueError, match="max_rows"):
        core.simulate_segment(ctrl, cur, 0, arm, dist, ref, settings)
    with pytest.raises(TypeError, match="max_rows"):
        core.simulate_segment(ctrl, cur, 2.5, arm, dist, ref, settings)
    assert not cur.started and cur.k == 0  # nothing changed
    core.simulate_segment(ctrl, cur, 2000, arm, dist, ref, settings)  # runs 1 s to the end
    assert cur.done
    _, _, _, _, shorter, _ = _objects("fv", 1e-3, 0.5)
    with pytest.raises(ValueError, match="cursor"):
        core.simulate_segment(ctrl, cur, 10, arm, dist, ref, shorter)


# --------------------------------------------------------------------------------------------
# window metrics: known answers


def _ramp_run(duration=30.0, dt=0.01):
    t = np.arange(0.0, duration + dt / 2, dt)
    e = np.column_stack([t * 1e-3, -2e-3 * t])           # max |e| in a window: at its last sample
    sq = np.where(np.floor(t / 0.5) % 2 == 0, 1.0, -1.0)  # square wave ±1: RMS 1
    tau = np.column_stack([3.0 * sq, 5.0 * np.ones_like(t)])
    phase = 0.3 * t
    omega = np.column_stack([2.0 * np.cos(phase), 2.0 * np.sin(phase)])  # ‖ω‖ = 2
    est = {"a_hat": 1.0 + t, "theta_hat": np.full_like(t, 0.5)}
    return t, e, tau, omega, est


@pytest.mark.parametrize("cuts", [[], [1], [7, 1500, 1501, 2999], list(range(50, 3000, 97))])
def test_window_metrics_known_answers(cuts):
    t, e, tau, omega, est = _ramp_run()
    acc = longrun.WindowAccumulator(30.0, window=10.0, bin=2.5, estimates=("a_hat", "theta_hat"))
    bounds = [0, *cuts, len(t)]
    for a, b in zip(bounds, bounds[1:]):
        acc.add(t[a:b], e[a:b], tau[a:b], omega[a:b], {"e": e[a:b], "tau": tau[a:b]},
                {k: v[a:b] for k, v in est.items()})
    ws = acc.windows()
    assert [(w["from"], w["to"]) for w in ws] == [(0.0, 10.0), (10.0, 20.0), (20.0, 30.0)]
    assert [w["n"] for w in ws] == [1000, 1000, 1001]  # the final sample t = 30 in the last
    for w, last in zip(ws, (9.99, 19.99, 30.0)):
        assert w["max_abs_e"] == pytest.approx([1e-3 * last, 2e-3 * last], rel=1e-12)
        assert w["max_abs_tau"] == [3.0, 5.0]
        assert w["omega_norm"] == pytest.approx([2.0, 2.0], abs=1e-12)
        assert w["estimates"]["a_hat"] == pytest.approx(1.0 + last, rel=1e-12)
        assert w["max_abs_signal"] == pytest.approx(5.0)
    # RMS of e = c t over the samples of [0, 10): c sqrt(mean t^2), by hand
    tw = t[t < 10 - 1e-9]
    assert ws[0]["rms_e"][0] == pytest.approx(1e-3 * math.sqrt(np.mean(tw ** 2)), rel=1e-12)
    assert ws[1]["rms_e"][1] == pytest.approx(2e-3 * math.sqrt(np.mean(
        t[(t >= 10 - 1e-9) & (t < 20 - 1e-9)] ** 2)), rel=1e-12)
    env = acc.envelope()
    assert env["t"] == [0.0, 2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0, 22.5, 25.0, 27.5]
    assert env["max_abs_e"][0] == pytest.approx([1e-3 * 2.49, 2e-3 * 2.49], rel=1e-12)
    sp = longrun.span(ws, 15.0)  # windows starting at or after 15 s: the last
    assert sp["from"] == 20.0 and sp["max_abs_e"] == pytest.approx([0.03, 0.06])
    sp_all = longrun.span(ws, 0.0)
    assert sp_all["rms_e"][0] == pytest.approx(1e-3 * math.sqrt(np.mean(t ** 2)), rel=1e-12)


def test_window_metrics_flag_non_finite_and_reject_out_of_order():
    t = np.arange(0.0, 20.0, 0.5)
    e = np.zeros((len(t), 2))
    e[25, 1] = np.nan
    acc = longrun.WindowAccumulator(20.0, window=10.0)
    acc.add(t, e, np.zeros_like(e))
    ws = acc.windows()
    assert ws[0]["max_abs_signal"] == 0.0 and ws[1]["max_abs_signal"] == math.inf
    with pytest.raises(ValueError, match="time order"):
        acc.add(t[:3], e[:3], e[:3])
    with pytest.raises(ValueError, match="window"):
        longrun.WindowAccumulator(20.0, window=0.0)


def test_window_metrics_of_a_real_run_equal_those_of_its_full_arrays():
    """run_long's windows equal the accumulator fed the whole simulate() result at once."""
    r = longrun.run_long("backstepping", 1e-3, 30.0, segment_rows=1234)
    full = __import__("armctl").simulate("backstepping", dt=1e-3, duration=30.0)
    acc = longrun.WindowAccumulator(30.0, estimates=("theta_hat", "W_norm"))
    acc.add(full.t, full.error, full.tau, full.omega, full.signals(), full.internals, full.mu)
    whole = acc.windows()
    assert len(r["windows"]) == len(whole) == 3
    for a, b in zip(r["windows"], whole):
        sums = ("sum_e2", "rms_e", "sum_mu2", "sum_nn_err2")
        assert {k: v for k, v in a.items() if k not in sums} == \
            {k: v for k, v in b.items() if k not in sums}  # maxima, counts, estimates: exact
        for k in sums:  # sums: the same terms, added in another order
            assert a[k] == pytest.approx(b[k], rel=1e-12), k
    # and the window maxima over t >= 10 s are armctl.metrics' max |e| of the same run
    assert [max(w["max_abs_e"][j] for w in r["windows"][1:]) for j in range(2)] == \
        metrics.max_abs_error(full, 10.0)


# --------------------------------------------------------------------------------------------
# trend verdicts: constructed runs with known trends


def _windows(fn, horizon=120.0, width=10.0, est=None):
    out = []
    for i in range(int(horizon / width)):
        a, b = i * width, (i + 1) * width
        m = fn(0.5 * (a + b))
        out.append({"from": a, "to": b, "n": 100, "max_abs_e": [m, 0.5 * m],
                    "max_abs_signal": 10.0,
                    "estimates": {"a_hat": est(b)} if est else {}})
    return out


def test_log_linear_rate_known_answer():
    t = np.linspace(60, 120, 7)
    assert metrics.log_linear_rate(t, 3.0 * np.exp(0.05 * t)) == pytest.approx(0.05, rel=1e-12)


@pytest.mark.parametrize("fn, verdict, change", [
    (lambda t: 1e-3 * math.exp(t / 60.0), "growing", math.e),           # ×e over 60 s
    (lambda t: 1e-2 * math.exp(-t / 30.0), "decaying", math.exp(-2.0)),  # ×e⁻² over 60 s
    (lambda t: 5e-3 * (1.0 + 0.05 * math.sin(t)), "settling", None),     # bounded oscillation
    (lambda t: 1e-3 * (1.0 + t / 600.0), "settling", None),               # +9 %: below +25 %
    (lambda t: 1e-3 * math.exp(t / 240.0), "growing", math.exp(0.25)),   # +28 %: above
])
def test_error_trend_of_constructed_runs(fn, verdict, change):
    tr = metrics.error_trend(_windows(fn), 120.0)
    assert tr["verdict"] == verdict and tr["windows"] == 6
    if change is not None:
        assert tr["change"] == pytest.approx([change, change], rel=1e-9)


def test_error_trend_diverged_and_undetermined():
    ws = _windows(lambda t: 1e-3)
    tr = metrics.error_trend(ws[:10], 120.0, status="diverged", failed_time=96.6)
    assert tr["verdict"] == "diverged" and tr["t"] == 96.6
    ws[8]["max_abs_signal"] = 7.2e5
    ws[9]["max_abs_signal"] = 2e6  # past the bound from 90 s on, though the run went on
    tr = metrics.error_trend(ws, 120.0)
    assert tr["verdict"] == "diverged" and tr["t"] == 90.0
    assert metrics.error_trend(_windows(lambda t: 1e-3, horizon=40.0), 40.0)["verdict"] == \
        "undetermined"


def test_estimate_trend_of_constructed_runs():
    grow = metrics.estimate_trend(_windows(lambda t: 1e-3, est=lambda t: math.exp(t / 30)),
                                  120.0)
    assert grow["verdict"] == "growing"
    assert grow["estimates"]["a_hat"]["ratio"] == pytest.approx(math.exp(2.0))
    assert grow["t_half"] == 60.0
    settle = metrics.estimate_trend(
        _windows(lambda t: 1e-3, est=lambda t: 2.26 - math.exp(-t / 10)), 120.0)
    assert settle["verdict"] == "bounded"
    assert metrics.estimate_trend(_windows(lambda t: 1e-3), 120.0)["verdict"] == "none"
    assert metrics.estimate_trend(_windows(lambda t: 1e-3, est=lambda t: t), 120.0,
                                  "diverged", 50.0)["verdict"] == "diverged"


# --------------------------------------------------------------------------------------------
# what the long runs measure (the scenario's behaviour beyond 20 s)


@pytest.fixture(scope="module")
def fv_long():
    return {name: longrun.run_long("fv", dt, 120.0, hardened=h)
            for name, dt, h in (("fv_10kHz", 1e-4, False), ("fv_1kHz", 1e-3, False),
                                ("fv_hardened_1kHz", 1e-3, True))}


def test_fv_over_120_s(fv_long):
    fv10, fv1, hard = fv_long["fv_10kHz"], fv_long["fv_1kHz"], fv_long["fv_hardened_1kHz"]
    assert fv10["status"] == "ok" and fv10["error_trend"]["verdict"] == "growing"
    assert fv10["estimate_trend"]["verdict"] == "growing"
    assert fv1["error_trend"]["verdict"] == "diverged" and 60.0 < fv1["failed_time"] < 120.0
    assert hard["status"] == "ok" and hard["error_trend"]["verdict"] in ("settling", "decaying")
    assert hard["estimate_trend"]["verdict"] == "bounded"
    assert max(longrun.span(hard["windows"], 60.0)["max_abs_e"]) < 1e-3


def test_persistent_exosystem_is_undamped_over_120_s():
    dist = longrun.CASES["persistent"][1]
    r = longrun.run_long("pd", 1e-3, 120.0, disturbance=dist)
    r10 = longrun.run_long("pd", 1e-4, 120.0, disturbance=dist)
    for run in (r, r10):
        assert run["status"] == "ok" and len(run["windows"]) == 12
        for w in run["windows"]:
            lo, hi = w["omega_norm"]
            assert abs(lo - math.sqrt(2)) < 1e-9 and abs(hi - math.sqrt(2)) < 1e-9
    # and the paper's exosystem is not: ‖ω‖ decays (eigenvalues −0.5, −0.1)
    p = longrun.run_long("pd", 1e-3, 120.0)
    assert p["windows"][-1]["omega_norm"][1] < 1e-4


# --------------------------------------------------------------------------------------------
# the verdict table at two horizons, through the CLI


@pytest.fixture(scope="module")
def paper_long(tmp_path_factory):
    from armctl import cli

    out = tmp_path_factory.mktemp("paper_long")
    docs = tmp_path_factory.mktemp("docs_long")
    assert cli.main(["paper", "--out", str(out), "--long-horizon", "60", "--report", "--docs",
                     str(docs)]) == 0
    return out, docs, json.loads((out / "summary.json").read_text())


def test_verdict_table_has_a_column_per_horizon(paper_long):
    out, docs, summary = paper_long
    assert summary["long"]["horizon"] == 60.0
    assert set(summary["long"]["cases"]) == {"paper", "persistent"}
    for case in ("paper", "persistent"):
        assert set(summary["long"]["cases"][case]["runs"]) == {n for n, *_ in longrun.RUNS}
    for c in summary["claims"]:
        assert set(c["verdicts"]) == {"10 kHz", "1 kHz"}  # the paper's horizon, as before
        for case in ("paper", "persistent"):
            per = c["horizons"][case]
            want = {"10 kHz", "1 kHz"} | ({report.HARDENED} if c["id"] in report._FV_CLAIMS
                                           else set())
            assert set(per) == want, c["id"]
            for v in per.values():
                assert set(v) == {"20 s", "60 s"}
                assert all(x["held"] in (True, False) and x["evidence"] for x in v.values())
        # the paper case at 20 s is the very verdict of the paper's runs
        for rate in ("10 kHz", "1 kHz"):
            assert c["horizons"]["paper"][rate]["20 s"] == c["verdicts"][rate]
    doc = (docs / "REPRODUCTION.md").read_text()
    assert "| claim | variant | 20 s | 60 s |" in doc
    assert "(figures/fig15_long_horizon.png)" in doc
    png = docs / "figures" / "fig15_long_horizon.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_long_verdicts_follow_from_the_measured_trends(paper_long):
    _, _, summary = paper_long
    claims = {c["id"]: c for c in summary["claims"]}
    for case, data in summary["long"]["cases"].items():
        runs = data["runs"]
        for label, name in (("10 kHz", "fv_10kHz"), ("1 kHz", "fv_1kHz"),
                            (report.HARDENED, "fv_hardened_1kHz")):
            r = runs[name]
            held = claims["theorem2"]["horizons"][case][label]["60 s"]["held"]
            assert held == (report._long_bounded(r) and r["error_trend"]["verdict"] == "decaying")
            est = claims["theorem2_estimates"]["horizons"][case][label]["60 s"]["held"]
            assert est == (report._long_bounded(r)
                           and r["estimate_trend"]["verdict"] == "bounded")
        bs = runs["backstepping_1kHz"]
        assert claims["theorem1"]["horizons"][case]["1 kHz"]["60 s"]["held"] == \
            report._long_bounded(bs)
    # the rendered document regenerates identically from the summary
    assert report.render(summary) == report.render(json.loads(json.dumps(summary)))


def test_summary_stays_small(paper_long):
    out, _, _ = paper_long
    assert (out / "summary.json").stat().st_size < 1_000_000


@pytest.mark.parametrize("value, reason", [("30", "at least 60"), ("-5", "at least 60"),
                                           ("nan", "at least 60"), ("10", "at least 60")])
def test_bad_long_horizon_gives_one_line(value, reason, tmp_path):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    p = subprocess.run([sys.executable, "-m", "armctl.cli", "paper", "--long-horizon", value,
                        "--out", str(tmp_path / "o")], capture_output=True, text=True, env=env,
                       timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "--long-horizon" in lines[0] and reason in lines[0], p.stderr
    assert not (tmp_path / "o").exists()


def test_a_set_stop_event_ends_a_long_run_within_a_segment():
    import threading

    stop = threading.Event()
    stop.set()
    r = longrun.run_long("fv", 1e-4, 120.0, stop=stop)
    assert r["status"] == "interrupted" and r["windows"] == []
    assert r["error_trend"]["verdict"] == r["estimate_trend"]["verdict"] == "interrupted"


def _window(t0: float, n: int, n_ok: int) -> dict:
    return {"from": t0, "to": t0 + 10.0, "n": n, "max_abs_e": [0.01, 0.01],
            "sum_e2": [1e-4 * n, 1e-4 * n], "max_abs_tau": [1.0, 1.0], "max_abs_signal": 5.0,
            "n_bound_ok": n_ok}


@pytest.mark.parametrize("misses, held", [(0, True), (1, False), (50, False)])
def test_long_fig12_verdict_needs_every_sample_of_the_last_half(misses, held):
    """Known answer: over a 120 s horizon Fig. 12 is ruled on the windows from 60 s; one
    sample in the last half where ‖μ̄‖ > âφ is enough to make it not held, while misses in
    the first half do not count."""
    from armctl import report

    windows = [_window(10.0 * i, 1000, 900) for i in range(6)]  # first half: 10 % misses
    windows += [_window(60.0 + 10.0 * i, 1000, 1000) for i in range(6)]
    windows[-1]["n_bound_ok"] = 1000 - misses
    run = {"status": "ok", "windows": windows}
    v = report._long_claim("fig12", {"fv_10kHz": run, "backstepping_10kHz": run}, "10kHz",
                           False, 120.0)
    assert v["held"] is held
    assert f"{100 * (6000 - misses) / 6000:.4g} %" in v["evidence"]


# --------------------------------------------------------------------------------------------
# the study on two threads, and what a long run records


def test_concurrent_long_runs_give_the_arrays_of_sequential_ones():
    """run_study on two threads (the core's loop releases the GIL) against one thread: every
    window, envelope and verdict the same, bit for bit, in both cases."""
    runs = [r for r in longrun.RUNS if r[2] >= 1e-3] + [("fv_10kHz", "fv", 1e-4, False)]
    kw = dict(runs=runs, short=2.0)
    two = longrun.run_study(8.0, 2, **kw)
    one = longrun.run_study(8.0, 1, **kw)
    for study in (one, two):
        for case in study.values():
            for r in case.values():
                r.pop("wall_time_s")
                r["short"].pop("wall_time_s")
    assert set(two) == set(longrun.CASES) and all(len(two[c]) == len(runs) for c in two)
    assert two == one
    # and the runs differ from each other (a shared object between threads would not)
    assert two["paper"]["pd_1kHz"]["windows"] != two["persistent"]["pd_1kHz"]["windows"]


def test_segments_recording_less_keep_the_trajectory_bit_for_bit():
    """record= of simulate_segment: the kept signals are those of a full recording, the
    others are absent; a run may switch recordings between segments."""
    ctrl, arm, dist, ref, settings, _ = _objects("backstepping", 1e-3, 2.0)
    whole = core.simulate(ctrl, arm, dist, ref, settings)
    ctrl.reset()
    cur = core.SimCursor()
    first = core.simulate_segment(ctrl, cur, 700, arm, dist, ref, settings)
    rest = core.simulate_segment(ctrl, cur, 5000, arm, dist, ref, settings,
                                 record=list(longrun.RECORD))
    assert cur.done and rest["status"] == "ok"
    assert {"qd", "xd_dot", "xd_ddot", "f"}.isdisjoint(rest)
    assert {"t", "q", "omega", "xd", "tau", "mu", "z2", "theta_hat"} <= set(rest)
    for key in rest:
        if key not in ("status", "failed_step"):
            assert np.array_equal(np.concatenate([first[key], rest[key]]), whole[key]), key
    with pytest.raises(ValueError, match="record"):
        core.simulate_segment(ctrl, core.SimCursor(), 10, arm, dist, ref, settings,
                              record=["speed"])


def test_a_prefix_over_the_whole_horizon_is_the_whole_run():
    lr = longrun.LongRun("pd", 1e-3, 2.0)
    r = lr.prefix(2.0)
    assert len(r.t) == 2001 and r.ok
    with pytest.raises(ValueError, match="whole run"):
        lr.finish()
