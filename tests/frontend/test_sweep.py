"""``armctl sweep``: reproducible rows whatever the executor and completion order, resume after
an interrupt, failing runs as rows; and a single run's result as a DataFrame and as NPZ.

Kept small: short runs (1-2 s of simulated time) on a few parameter points.
"""

from __future__ import annotations

import concurrent.futures as cf
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

try:
    import armctl
except ImportError:  # a bare checkout: the package lives in python/
    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
    import armctl

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")
import armctl_core  # noqa: E402, F401  (required: never skipped, see conftest.py)
from armctl import sweep as S  # noqa: E402


def small_study(**over):
    d = dict(controllers=["pd", "computed_torque", "backstepping", "fv"], mode="grid",
             duration=1.0, t_from=0.5,
             parameters={"known_fraction": [0.4, 1.0], "disturbance_scale": [0.5, 2.0]})
    d.update(over)
    return S.Study.from_dict(d)


class LifoExecutor(cf.Executor):
    """Collects submissions; a worker thread starts after a short quiet period and runs the
    queue last-in-first-out, so completion order is the reverse of submission order."""

    def __init__(self):
        self._items: list = []
        self._lock = threading.Lock()
        self._thread = None

    def submit(self, fn, /, *args, **kwargs):
        fut: cf.Future = cf.Future()
        with self._lock:
            self._items.append((fut, fn, args, kwargs))
            self._last_submit = time.monotonic()
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, daemon=True)
                self._thread.start()
        return fut

    def _run(self):
        while time.monotonic() - self._last_submit < 0.2:
            time.sleep(0.05)
        while True:
            with self._lock:
                if not self._items:
                    return
                fut, fn, args, kwargs = self._items.pop()
            if fut.set_running_or_notify_cancel():
                try:
                    fut.set_result(fn(*args, **kwargs))
                except BaseException as exc:  # noqa: BLE001
                    fut.set_exception(exc)

    def shutdown(self, wait=True, **kw):
        if wait and self._thread is not None:
            self._thread.join()


@pytest.fixture(scope="module")
def reference_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    res = S.run_sweep(small_study(), out, workers=2, progress=False, plots=False)
    return res


def test_grid_has_one_row_per_run(reference_table):
    t = reference_table.table
    assert list(t.columns) == list(S.COLUMNS)
    assert len(t) == 2 * 2 * 4
    assert t["run_id"].tolist() == list(range(16))
    assert set(t["controller"]) == {"pd", "computed_torque", "backstepping", "fv"}
    # every grid point is there once per controller, with the fixed parameters at sec. 4 values
    pts = t.groupby(["known_fraction", "disturbance_scale"]).size()
    assert (pts == 4).all() and len(pts) == 4
    assert (t["rate_hz"] == 1000.0).all() and (t["q0_2"] == 0.7).all()
    assert (t["status"] == "ok").all() and t["bounded"].all()
    assert np.isfinite(t[list(S.METRICS)].to_numpy()).all()
    # the metrics are those of a direct run with the same parameters
    row = t[(t.controller == "pd") & (t.known_fraction == 0.4) & (t.disturbance_scale == 2.0)]
    direct = armctl.simulate("pd", known_fraction=0.4, duration=1.0,
                             disturbance={"F": [[20.0, 40.0], [10.0, 12.0]],
                                          "fd_amplitude": [0.2, 0.2]})
    e = np.abs(direct.error[direct.t >= 0.5 - 1e-9]).max(axis=0)
    np.testing.assert_array_equal(row[["max_abs_e1", "max_abs_e2"]].to_numpy()[0], e)


def test_same_rows_twice_and_in_reverse_completion_order(reference_table, tmp_path):
    again = S.run_sweep(small_study(), None, workers=1, progress=False)
    pd.testing.assert_frame_equal(again.table, reference_table.table)
    ex = LifoExecutor()
    rev = S.run_sweep(small_study(), tmp_path, executor=ex, progress=False, plots=False)
    ex.shutdown()
    pd.testing.assert_frame_equal(rev.table, reference_table.table)
    # the journal really was written in another order than run_id (completion order)
    journal = S.read_journal(tmp_path / S.JOURNAL)
    assert journal["run_id"].tolist() == list(range(15, -1, -1))


def test_same_rows_on_a_dask_local_cluster(reference_table):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        ex = client.get_executor()
        res = S.run_sweep(small_study(), None, executor=ex, progress=False)
        # the runs did execute as tasks of the cluster's scheduler
        assert "run_one" in cluster.scheduler.task_prefixes
    pd.testing.assert_frame_equal(res.table, reference_table.table)


def test_csv_and_parquet_hold_the_table_exactly(reference_table):
    out = reference_table.out_dir
    t = reference_table.table
    pd.testing.assert_frame_equal(pd.read_parquet(out / "runs.parquet"), t)
    pd.testing.assert_frame_equal(S.read_journal(out / "runs.csv"), t)


def test_interrupted_sweep_resumes_to_the_same_table(reference_table, tmp_path):
    seen = []

    def stop_after_five(row):
        seen.append(row["run_id"])
        if len(seen) == 5:
            raise KeyboardInterrupt

    part = S.run_sweep(small_study(), tmp_path, workers=2, progress=False, plots=False,
                       on_row=stop_after_five)
    assert part.interrupted
    kept = S.read_journal(tmp_path / S.JOURNAL)
    assert len(kept) >= 5 and len(kept) < 16
    # a kill in the middle of a write leaves a partial last line: it must be dropped, not read
    with open(tmp_path / S.JOURNAL, "a") as fh:
        fh.write("999,3,pd,12")
    resumed = S.run_sweep(small_study(), tmp_path, workers=2, progress=False, plots=False)
    assert not resumed.interrupted
    assert resumed.reused == len(kept) and resumed.ran == 16 - len(kept)
    pd.testing.assert_frame_equal(resumed.table, reference_table.table)
    # nothing was redone: the journal holds each run once
    assert sorted(S.read_journal(tmp_path / S.JOURNAL)["run_id"]) == list(range(16))
    # a different study in the same directory is refused, not mixed in
    with pytest.raises(ValueError, match="different study"):
        S.run_sweep(small_study(duration=2.0), tmp_path, progress=False)


def test_failing_runs_are_rows_not_crashes():
    # PD's default Kd = 20 at 100 Hz gives Kd dt / M22 ≈ 5: unstable once sampled (and
    # stable at 1 kHz, ≈ 0.5); N = 6 is not built into the core
    study = S.Study.from_dict(dict(
        controllers=["pd", "backstepping"], mode="grid", duration=2.0, t_from=1.0,
        parameters={"rate_hz": [100.0, 1000.0], "n_nodes": [6, 7]}))
    t = S.run_sweep(study, None, workers=2, progress=False).table
    assert len(t) == 8
    pd100 = t[(t.controller == "pd") & (t.rate_hz == 100.0)]
    assert (pd100["status"] != "ok").all()
    assert set(pd100["status"]) <= {"diverged", "non_finite_output"}
    assert (pd100["failed_step"] >= 0).all() and not pd100["bounded"].any()
    assert pd100[list(S.METRICS)].isna().all().all()
    bs6 = t[(t.controller == "backstepping") & (t.n_nodes == 6)]
    assert (bs6["status"] == "error").all()
    assert bs6["message"].str.contains("n_nodes").all()
    good = t[(t.rate_hz == 1000.0) & ((t.controller == "pd") | (t.n_nodes == 7))]
    assert (good["status"] == "ok").all() and good["bounded"].all()


def test_random_draws_are_reproducible_from_their_own_seed():
    study = S.Study.from_dict(dict(
        controllers=["pd", "computed_torque"], mode="random", runs=6, seed=2026,
        duration=1.0, t_from=0.5,
        parameters={"known_fraction": {"low": 0.2, "high": 1.0},
                    "omega0_1": {"low": 0.0, "high": 2.0}, "rate_hz": [1000.0, 2000.0]}))
    runs = S.build_runs(study)
    children = np.random.SeedSequence(2026).spawn(6)
    for r in runs:
        assert r["seed"] == int(children[r["draw"]].generate_state(1, np.uint64)[0] >> 1)
        again = S.draw_parameters(study, r["seed"])
        assert {k: r[k] for k in S.PARAMETERS} == again
        assert 0.2 <= r["known_fraction"] <= 1.0 and r["rate_hz"] in (1000.0, 2000.0)
    # paired: both controllers see the same draw
    by_draw = {}
    for r in runs:
        by_draw.setdefault(r["draw"], []).append({k: r[k] for k in S.PARAMETERS})
    assert all(a == b for a, b in by_draw.values())
    # seeds of the first draws do not depend on how many draws the study has
    more = S.build_runs(S.Study.from_dict({**study.as_dict(), "runs": 9}))
    assert [r["seed"] for r in more[:12]] == [r["seed"] for r in runs]
    assert len({r["known_fraction"] for r in runs}) == 6


def test_study_toml_and_command_line(tmp_path):
    toml = tmp_path / "study.toml"
    toml.write_text(
        'controllers = ["pd", "computed_torque"]\nmode = "grid"\nduration = 1.0\n'
        't_from = 0.5\n[parameters]\nknown_fraction = {low = 0.2, high = 1.0, num = 3}\n'
        '[gains.pd]\nkp = 80.0\n')
    st = S.Study.from_toml(toml)
    assert st.parameters["known_fraction"] == [0.2, 0.6, 1.0]
    assert st.gains == {"pd": {"kp": 80.0}}
    out = tmp_path / "out"
    code = S.main(["--study", str(toml), "--q0-1", "0.1,0.5", "--out", str(out),
                   "--no-progress", "--workers", "2"])
    assert code == 0
    t = pd.read_parquet(out / "runs.parquet")
    assert len(t) == 3 * 2 * 2 and set(t["q0_1"]) == {0.1, 0.5}
    assert (out / "error_vs_known_fraction.png").exists()
    assert (out / "tracking_region.png").exists()
    assert S.main(["--controllers", "pd,nope", "--out", str(tmp_path / "x"),
                   "--no-progress"]) == 2
    with pytest.raises(ValueError, match="parameters.rate_hz"):
        S.Study.from_dict({"parameters": {"rate_hz": "fast"}})
    with pytest.raises(ValueError, match="num"):
        S.Study.from_dict({"mode": "grid", "parameters": {"known_fraction": {"low": 0.2,
                                                                             "high": 1.0}}})


def test_add_subparser_registers_sweep():
    import argparse

    parser = argparse.ArgumentParser(prog="armctl")
    sub = parser.add_subparsers(dest="command")
    S.add_subparser(sub)
    args = parser.parse_args(["sweep", "--known-fraction", "0.2:1.0:5", "--dask", "tcp://x:1"])
    assert args.func is S.handler and args.dask == "tcp://x:1"
    assert S.study_from_args(args).parameters["known_fraction"] == [0.2, 0.4, 0.6, 0.8, 1.0]


# ---------------------------------------------------------------------------------------------
# A single run's result as data
# ---------------------------------------------------------------------------------------------


def test_result_to_long_dataframe():
    res = armctl.simulate("fv", duration=0.05)
    df = res.to_pandas_long()
    assert list(df.columns) == ["time", "signal", "value"]
    n = len(res.t)
    sig = list(df["signal"].cat.categories)
    assert sig[:4] == ["q1", "q2", "qd1", "qd2"] and "theta_hat" in sig and "s2" in sig
    assert len(df) == n * len(sig)
    wide = df.pivot(index="time", columns="signal", values="value")
    np.testing.assert_array_equal(wide.index.to_numpy(), res.t)
    np.testing.assert_array_equal(wide["tau2"].to_numpy(), res.tau[:, 1])
    np.testing.assert_array_equal(wide["a_hat"].to_numpy(), res.internals["a_hat"])
    assert df.attrs["controller"] == "fv" and df.attrs["status"] == "ok"
    only = res.to_pandas_long(signals=["q", "theta_hat"], include_internals=True)
    assert list(only["signal"].cat.categories) == ["q1", "q2", "theta_hat"]
    with pytest.raises(ValueError, match="nope"):
        res.to_pandas_long(signals=["nope"])


@pytest.mark.parametrize("controller", ["computed_torque", "backstepping"])
def test_npz_round_trip_is_lossless(tmp_path, controller):
    res = armctl.simulate(controller, duration=0.2)
    path = res.save_npz(tmp_path / "run.npz")
    back = armctl.SimulationResult.load_npz(path)
    for name in ("controller", "implementation", "config", "status", "failed_step",
                 "wall_time", "n_adaptive_parameters"):
        assert getattr(back, name) == getattr(res, name)
    for name, a in res.signals().items():
        b = back.signals()[name]
        assert b.dtype == a.dtype and b.shape == a.shape
        np.testing.assert_array_equal(b, a)
    assert set(back.internals) == set(res.internals)
    pd.testing.assert_frame_equal(back.to_pandas_long(), res.to_pandas_long())


def test_metrics_window_follows_short_durations():
    assert S.Study.from_dict({}).t_from == 10.0
    assert S.Study.from_dict({"duration": 4.0}).t_from == 2.0
    with pytest.raises(ValueError, match="t_from"):
        S.Study.from_dict({"duration": 4.0, "t_from": 4.0})
    t = S.run_sweep({"controllers": ["pd"], "duration": 1.0}, None, progress=False).table
    assert np.isfinite(t[list(S.METRICS)].to_numpy()).all()


def test_a_study_runs_a_preset_beside_its_controller(tmp_path):
    """``fv:hardened`` is the hardened FV (the 1 kHz-safe preset), run on the same draws as
    the FV as designed; its row equals a direct ``simulate("fv", hardened=True)``."""
    from armctl import metrics, simulate

    study = S.Study(controllers=["fv", "fv:hardened"], duration=0.5, t_from=0.25)
    res = S.run_sweep(study, tmp_path / "out", progress=False, plots=True)
    t = res.table
    assert list(t["controller"]) == ["fv", "fv:hardened"]
    direct = simulate("fv", hardened=True, duration=0.5)
    want = metrics.max_abs_error(direct, 0.25)
    row = t[t["controller"] == "fv:hardened"].iloc[0]
    assert [row["max_abs_e1"], row["max_abs_e2"]] == want
    plain = t[t["controller"] == "fv"].iloc[0]
    assert plain["max_abs_e1"] != row["max_abs_e1"]  # a different controller ran
    with pytest.raises(ValueError, match="controllers: unknown controller 'pd:hardened'"):
        S.Study(controllers=["pd:hardened"])
