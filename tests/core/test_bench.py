"""The benchmark harnesses keep working: they run in quick mode and report
well-formed results, and the timed C++ regions allocate nothing. Speed is never asserted here;
it is measured by the benchmarks and recorded in BENCHMARKS.md."""

from __future__ import annotations

import copy
import importlib.util
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
import armctl_core as core  # noqa: E402  (required: never skipped, see conftest.py)

STEP_NODES = (7, 16, 32, 64, 128)


def _finite_pos(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x) and x > 0


# ---------------------------------------------------------------------------------------------
# armctl_core.time_step / bench_inputs
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["backstepping", "fv"])
@pytest.mark.parametrize("n", [7, 64])
def test_time_step_reports_and_leaves_controller_unchanged(kind, n):
    cls = core.BacksteppingController_[n] if kind == "backstepping" else core.FVController_[n]
    c = cls()
    before = copy.copy(c.state)  # c.state is a live view
    r = core.time_step(c, n_steps=2000, repeats=3, dt=1e-3)
    assert r["n_steps"] == 2000
    assert len(r["samples_ns"]) == 3
    assert all(_finite_pos(x) for x in r["samples_ns"])
    assert sorted(r["samples_ns"])[1] == pytest.approx(r["median_ns"])
    assert r["nodes"] == n
    after = c.state
    if kind == "backstepping":
        np.testing.assert_array_equal(after.W_hat, before.W_hat)
        assert after.theta_hat == before.theta_hat
    else:
        assert (after.a_hat, after.theta_hat) == (before.a_hat, before.theta_hat)


def test_time_step_same_work_every_repeat():
    # Each repeat (and the warm-up, n_steps <= 20000) starts from a copy of the controller,
    # so the checksum (sum of tau[0] over all batches) is (repeats + 1) times one batch's.
    c = core.FVController()
    one = core.time_step(c, n_steps=500, repeats=1)["checksum"]  # warm-up + 1 batch
    three = core.time_step(c, n_steps=500, repeats=3)["checksum"]  # warm-up + 3 batches
    assert three == pytest.approx(2.0 * one, rel=1e-12)
    assert one != 0.0


def test_time_step_rejects_bad_arguments():
    c = core.BacksteppingController()
    with pytest.raises(ValueError, match="n_steps"):
        core.time_step(c, n_steps=0)
    with pytest.raises(ValueError, match="repeats"):
        core.time_step(c, repeats=0)
    with pytest.raises(ValueError, match="dt"):
        core.time_step(c, dt=-1.0)
    with pytest.raises(TypeError):
        core.time_step("not a controller")


def test_bench_inputs_follow_the_reference_closely():
    d = core.bench_inputs(2000, 1e-3)
    np.testing.assert_allclose(d["t"], np.arange(2000) * 1e-3)
    np.testing.assert_allclose(d["xd"][:, 0], np.sin(d["t"]), atol=1e-15)
    np.testing.assert_allclose(d["xd"][:, 1], np.cos(d["t"]), atol=1e-15)
    err = np.abs(d["q"] - d["xd"])
    assert err.max() <= 5e-3 + 1e-15 and err.max() > 1e-3  # perturbed, but only slightly
    assert np.abs(d["qd"] - d["xd_dot"]).max() <= 5e-2 + 1e-15
    again = core.bench_inputs(2000, 1e-3)
    for k in d:
        np.testing.assert_array_equal(d[k], again[k])  # deterministic


# ---------------------------------------------------------------------------------------------
# The C++ benchmark (built in a temporary directory)
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def cpp_bench(tmp_path_factory) -> dict:
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("cmake not found")
    build = tmp_path_factory.mktemp("bench_build")
    gen = ["-G", "Ninja"] if shutil.which("ninja") else []
    subprocess.run(
        [cmake, "-S", str(ROOT), "-B", str(build), *gen, "-DCMAKE_BUILD_TYPE=Release",
         "-DARMCTL_BUILD_PYTHON=OFF", "-DARMCTL_BUILD_TESTS=OFF", "-DARMCTL_BUILD_BENCH=ON"],
        check=True, capture_output=True, text=True)
    subprocess.run([cmake, "--build", str(build), "--target", "armctl_bench", "armctl_rt_loop",
                    "-j", "2"], check=True, capture_output=True, text=True)
    exe = build / "bench" / "armctl_bench"
    out = build / "bench.json"
    subprocess.run([str(exe), "--quick", "--json", str(out)], check=True, timeout=300)
    d = json.loads(out.read_text())
    d["_build_dir"] = str(build)
    return d


def _check_stats(s: dict):
    for k in ("median_ns", "p99_ns", "p9999_ns", "min_ns", "max_ns", "mean_ns"):
        assert _finite_pos(s[k]), (k, s)
    assert s["min_ns"] <= s["median_ns"] <= s["p99_ns"] <= s["p9999_ns"] <= s["max_ns"]
    assert s["samples"] > 0


def test_cpp_bench_reports_every_measurement(cpp_bench):
    d = cpp_bench
    assert d["quick"] is True
    assert _finite_pos(d["clock_overhead_ns"])
    names = {m["name"] for m in d["measurements"]}
    expected = {"model_MCG", "forward_dynamics", "rbf_In8_N7_general", "rbf_In4_N64_general"}
    for n in STEP_NODES:
        expected |= {f"rbf_In8_N{n}", f"rbf_In4_N{n}", f"backstepping_step_N{n}", f"fv_step_N{n}"}
    assert expected <= names
    for m in d["measurements"]:
        _check_stats(m["batch"])
        if m["group"] == "step":
            _check_stats(m["single"])
            assert m["single"]["samples"] == d["single_calls"]
    assert {(lp["controller"], lp["record"]) for lp in d["loops"]} == {
        ("backstepping", "all"), ("fv", "all"), ("backstepping", "q,tau"), ("fv", "q,tau"),
        ("zero", "q,tau")}
    for lp in d["loops"]:
        assert lp["status"] == "ok"
        assert _finite_pos(lp["median_ms"])


def test_cpp_bench_timed_regions_allocate_nothing(cpp_bench):
    for m in cpp_bench["measurements"]:
        assert m["calls"] > 0
        assert m["allocations"] == 0, m["name"]
    for lp in cpp_bench["loops"]:
        assert lp["allocations"] == 0, lp["controller"]


# ---------------------------------------------------------------------------------------------
# The Python benchmark
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def py_bench(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("py_bench") / "py.json"
    env = dict(os.environ)
    paths = [str(Path(core.__file__).resolve().parent), str(ROOT / "python")]
    env["PYTHONPATH"] = os.pathsep.join(paths + [env.get("PYTHONPATH", "")])
    subprocess.run([sys.executable, str(ROOT / "bench" / "bench_python.py"), "--quick",
                    "--json", str(out)], check=True, env=env, timeout=600,
                   capture_output=True, text=True)
    return json.loads(out.read_text())


def test_report_generates_from_both_harnesses(cpp_bench, py_bench, tmp_path):
    pytest.importorskip("matplotlib")
    (tmp_path / "cpp.json").write_text(json.dumps({k: v for k, v in cpp_bench.items()
                                                   if not k.startswith("_")}))
    (tmp_path / "py.json").write_text(json.dumps(py_bench))
    out, figs = tmp_path / "BENCHMARKS.md", tmp_path / "figures"
    subprocess.run([sys.executable, str(ROOT / "bench" / "make_report.py"),
                    "--cpp-json", str(tmp_path / "cpp.json"),
                    "--py-json", str(tmp_path / "py.json"),
                    "--out", str(out), "--fig-dir", str(figs)], check=True, timeout=300,
                   capture_output=True, text=True)
    text = out.read_text()
    assert "Quick mode" in text
    for section in ("## Machine", "## Speed targets", "## C++ benchmark", "## Adaptive parameters",
                    "## Figures"):
        assert section in text
    assert "| 64 | 129 | 2 |" in text  # 2N + 1 against 2 adaptive parameters
    for section in ("## Every controller and preset, hot and cold, against the floor",
                    "## The whole closed loop: where a period goes, against the same loop in "
                    "Numba"):
        assert section in text
    # the closed loop comes from this run only (bench/report_loop.py): one generated section,
    # no hand-kept notes beside it
    assert text.count("closed loop: where a period goes") == 1
    assert "measured apart from the run above" not in text
    assert "≤ 0.35 µs a period through `armctl.simulate`" in text
    assert "| FV hardened (`FVParams::hardened(dt)`) | " in text
    for png in ("step_vs_nodes.png", "implementations_vs_nodes.png"):
        assert (figs / png).stat().st_size > 1000
        assert f"(figures/{png})" in text


def test_python_bench_quick(py_bench):
    d = py_bench
    have_numba = importlib.util.find_spec("numba") is not None
    assert {(r["controller"], r["nodes"]) for r in d["steps"]} >= {
        ("backstepping", 7), ("fv", 7), ("backstepping", 64), ("fv", 64)}
    for r in d["steps"]:
        for k in ("cpp_ns", "core_call_ns", "reference_ns", "ratio_reference_to_cpp"):
            assert _finite_pos(r[k]), (k, r)
        assert r["ratio_reference_to_cpp"] == pytest.approx(r["reference_ns"] / r["cpp_ns"])
        if have_numba:
            assert _finite_pos(r["numba_ns"]) and _finite_pos(r["numba_call_ns"])
    if have_numba:
        # The Numba kernel computes the same step as the NumPy reference.
        assert len(d["numba_check"]) == 2
        for c in d["numba_check"]:
            assert c["max_rel_diff"] < 1e-10, c
    for lp in d["loops"]:
        assert lp["status"] == "ok"
        assert _finite_pos(lp["median_ms"]) and lp["periods"] == round(lp["duration_s"] / 1e-3)
    if have_numba:  # the closed loop four ways, timed in the same run (bench/report_loop.py)
        # every case at the default integrator (4 substeps at 1 kHz) and at one substep
        assert sorted((r["label"], r["substeps"]) for r in d["closed_loops"]) == sorted(
            (label, s) for label in ("backstepping", "fv", "fv (hardened)") for s in (4, 1))
        for r in d["closed_loops"]:
            for k in ("simulate_ms", "core_ms", "core_q_tau_ms", "simulate_per_period_ns"):
                assert _finite_pos(r[k]), (k, r)
            assert r["core_equals_simulate"] and r["core_q_tau_equals_simulate"], r
            assert r["default_substeps"] == (r["substeps"] == 4)
            if r["hardened"]:  # no Numba loop of the hardened preset
                assert r["numba_ms"] is None and r["ratio_numba_to_simulate"] is None
                continue
            for k in ("numba_ms", "numba_per_period_ns"):
                assert _finite_pos(r[k]), (k, r)
            assert r["ratio_numba_to_core"] == pytest.approx(r["numba_ms"] / r["core_ms"])
            assert len(r["samples_ms"]["numba_ms"]) == r["rounds"]
        for bs in (r for r in d["closed_loops"] if r["controller"] == "backstepping"):
            assert bs["max_abs_diff_q_rad"] <= 1e-12, bs
            assert bs["agree_1e12_until_s"] == bs["duration_s"], bs


# ---------------------------------------------------------------------------------------------
# The fast path (fast_math.hpp, RBF layout, RK4 disturbance sharing) keeps the 1e-12 agreement
# ---------------------------------------------------------------------------------------------

import armctl.reference as ref  # noqa: E402


def _angles():
    rng = np.random.default_rng(4)
    special = [0.0, math.pi / 2, -math.pi / 2, math.pi, 3 * math.pi / 2, 1e-300, -0.785398163,
               0.785398164, 1e4 + 0.3, -9.99e4, 2e5, 1e7, 123456.789]  # beyond 1e5: libm path
    return special + list(rng.uniform(-20, 20, 200))


def test_model_trig_matches_libm_to_1e_15():
    arm_c, arm_r = core.ArmParams(), ref.ArmParams()
    qs = _angles()
    for a, b in zip(qs, reversed(qs)):
        q = np.array([a, b])
        qd = np.array([0.7, -1.3])
        scale_m = np.abs(ref.inertia(arm_r, q)).max()
        np.testing.assert_allclose(core.inertia(arm_c, q), ref.inertia(arm_r, q),
                                   rtol=0, atol=4e-16 * scale_m * 4)
        g_r = ref.gravity(arm_r, q)
        np.testing.assert_allclose(core.gravity(arm_c, q), g_r, rtol=0,
                                   atol=1e-15 * np.abs(g_r).max() + 1e-15)
        c_r = ref.coriolis(arm_r, q, qd)
        np.testing.assert_allclose(core.coriolis(arm_c, q, qd), c_r, rtol=0,
                                   atol=1e-15 * np.abs(c_r).max() + 1e-17)


@pytest.mark.parametrize("general", [False, True])
@pytest.mark.parametrize("n,inputs", [(7, 8), (7, 4), (16, 8), (128, 4)])
def test_rbf_fast_exp_matches_reference(n, inputs, general):
    # Default centres (every coordinate of c_j equal: the uniform-centre distance path) and
    # centres with distinct coordinates (the general path).
    centres = ref.default_centres(inputs, n)
    if general:
        centres = centres + 0.01 * np.arange(1, inputs + 1)[:, None]
    net_c = core.RbfNetwork_[(n, inputs)](centres=centres)
    net_r = ref.RbfNetwork(centres, np.full(n, 2.0))
    rng = np.random.default_rng(n)
    # Ordinary inputs, and inputs far enough out that some exponents leave [-708, 709]
    # (the libm fallback) or underflow to zero.
    xs = list(rng.uniform(-3, 3, (100, inputs))) + [np.full(inputs, 60.0), np.full(inputs, 1e3)]
    for x in xs:
        s_c, s_r = net_c.evaluate(x), net_r.evaluate(x)
        # exp(a) inherits the rounding of its argument a = -|x - c|^2/(2b^2) as a relative
        # error |a| * 2^-53 (|a| up to ~30 here), on top of exp's own 1 ulp.
        np.testing.assert_allclose(s_c, s_r, rtol=1e-13, atol=0)


@pytest.mark.parametrize("kind", ["backstepping", "fv"])
def test_fast_path_step_and_loop_agree_with_reference(kind):
    # The core step over the benchmark inputs agrees with the reference to 1e-12 per step.
    d = core.bench_inputs(300)
    if kind == "backstepping":
        c, r = core.BacksteppingController(), ref.BacksteppingController()
    else:
        c, r = core.FVController(), ref.FVController()
    for k in range(300):
        rs = ref.ReferenceSample(d["xd"][k], d["xd_dot"][k], d["xd_ddot"][k])
        tr = r.step(float(d["t"][k]), d["q"][k], d["qd"][k], rs, 1e-3)
        tc = c.step(float(d["t"][k]), d["q"][k], d["qd"][k], (d["xd"][k], d["xd_dot"][k],
                                                              d["xd_ddot"][k]), 1e-3)
        np.testing.assert_allclose(tc, tr, rtol=1e-12, atol=1e-12 * np.abs(tr).max())


# ---------------------------------------------------------------------------------------------
# The closed loop written in Numba (bench/bench_python.py) is the same loop as armctl.simulate
# ---------------------------------------------------------------------------------------------


def _bench_python_module():
    pytest.importorskip("numba")
    spec = importlib.util.spec_from_file_location("bench_python",
                                                  ROOT / "bench" / "bench_python.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_numba_closed_loop_matches_simulate_backstepping_20s():
    import armctl

    bp = _bench_python_module()
    q, tau = bp.NumbaClosedLoop("backstepping").run(20.0)
    res = armctl.simulate("backstepping", duration=20.0)
    assert q.shape == res.q.shape == (20001, 2)
    np.testing.assert_allclose(q, res.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tau, res.tau, rtol=0, atol=1e-10 * np.abs(res.tau).max())
    assert np.abs(q - res.xd).max() > 1e-3  # a real trajectory (q(0) is off the reference)


def test_numba_closed_loop_matches_simulate_fv_until_the_sampled_loop_amplifies_rounding():
    # The paper's FV loop at 1 kHz amplifies rounding by ~1.35x per period from t ~ 1.13 s
    # (its robust gain grows past the one-period bound as o(t) decays; the core and the NumPy
    # reference part there in the same way), so 1e-12 rad is checked over the first 1.1 s.
    import armctl

    bp = _bench_python_module()
    q, tau = bp.NumbaClosedLoop("fv").run(1.1)
    res = armctl.simulate("fv", duration=1.1)
    np.testing.assert_allclose(q, res.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tau, res.tau, rtol=0, atol=1e-10 * np.abs(res.tau).max())


def test_numba_closed_loop_sees_a_changed_gain():
    # The check above could not pass with a loop that ignores the law: a different r1 moves q.
    import armctl

    bp = _bench_python_module()
    loop = bp.NumbaClosedLoop("backstepping")
    loop.case.gains[0] = 5.0
    q, _ = loop.run(2.0)
    res = armctl.simulate("backstepping", duration=2.0)
    assert np.abs(q - res.q).max() > 1e-4


PRESETS = ("empty", "backstepping", "fv", "fv_observer", "fv_hardened", "fv_hardened_no_observer",
           "backstepping_observer", "pd", "computed_torque")


def test_cpp_bench_times_every_preset_hot_and_cold_beside_the_floor(cpp_bench):
    got = {(p["controller"], p["mode"]): p for p in cpp_bench["presets"]}
    modes = ("hot", "sleep", "sleep_warm", "sleep_data", "evict")
    assert set(got) == {(c, m) for c in PRESETS for m in modes}
    for p in got.values():
        s = p["single"]
        assert 0 < s["min_ns"] <= s["median_ns"] <= s["p99_ns"] <= s["p9999_ns"] <= s["max_ns"]
        assert s["samples"] == p["calls"] > 0
        assert p["allocations"] == 0, p
        assert p["object_bytes"] > 0
        # the matched floor exists for the hot rows only, the warm-up's cost for the warm-up modes
        assert ("matched_floor" in p) == (p["mode"] == "hot"), p
        assert ("warm_up" in p) == (p["mode"] in ("sleep_warm", "sleep_data")), p
    for c in PRESETS:
        h = got[(c, "hot")]
        _check_stats(h["matched_floor"])
        assert h["matched_floor"]["samples"] == h["calls"]  # one busy-loop call per step (A B)
        assert len(h["matched_floor_iterations"]) == cpp_bench["rounds"]
        # a step does work, so its matched busy loop has iterations; the empty step needs none
        assert all(k > 0 for k in h["matched_floor_iterations"]) or c == "empty", h
        for sw in (got[(c, "sleep_warm")], got[(c, "sleep_data")]):
            _check_stats(sw["warm_up"])
            assert sw["warm_up"]["samples"] == sw["calls"]
            assert sw["warm_up_lead_ns"] > 0
    assert cpp_bench["evict_bytes"] > 0
    assert got[("fv", "hot")]["nodes"] == 7 and got[("pd", "hot")]["nodes"] == 0


def test_rt_loop_prints_the_floor_beside_the_step(cpp_bench):
    spec = importlib.util.spec_from_file_location("make_report",
                                                  ROOT / "bench" / "make_report.py")
    mr = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mr)
    exe = Path(cpp_bench["_build_dir"]) / "bench" / "armctl_rt_loop"
    # 600 periods: plain blocks 0-249 and 500-599, warm-up block 250-499
    p = subprocess.run([str(exe), "--seconds", "0.6", "--no-rt", "--controller", "fv"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stdout + p.stderr
    row = mr.parse_rt_loop(p.stdout, "fv", p.returncode)
    assert row["result"] == "ok"
    for key in ("jitter", "step", "floor_jitter", "floor_step", "step_minus_floor"):
        for k in (key, "warm_" + key):
            q = row[k]
            assert set(q) == {"p50", "p99", "p99.9", "max"}, (k, q)
    assert set(row["warm_up_cost"]) == {"p50", "p99", "p99.9", "max"}
    assert row["warm_late"][1] == 250 and 0 <= row["warm_late"][0] <= 250
    assert "(350 plain, 250 warm-up periods)" in p.stdout
    # the warm-up only reads the live controller: the tracking error is the same without it
    q = subprocess.run([str(exe), "--seconds", "0.6", "--no-rt", "--controller", "fv",
                        "--warm-up-us", "0", "--no-floor"], capture_output=True, text=True,
                       timeout=60)
    assert q.returncode == 0 and "warm-up: off" in q.stdout, q.stdout
    assert "warm-up mode" not in q.stdout
    err = [ln for ln in p.stdout.splitlines() if ln.startswith("max |e|")]
    assert err and err == [ln for ln in q.stdout.splitlines() if ln.startswith("max |e|")]
    assert row["step"]["p50"] - row["floor_step"]["p50"] == pytest.approx(
        row["step_minus_floor"]["p50"], abs=2e-3)
    assert 0 < row["floor_step"]["p50"] <= row["floor_step"]["max"]


def test_report_rebuilds_a_binary_left_from_an_older_checkout(tmp_path, monkeypatch):
    """bench/make_report.py measures today's tree: `build_target` runs `cmake --build` even when
    the binary is already there (a stale one is rebuilt; an up-to-date one is a no-op), and
    configures only a build dir that has no CMakeCache.txt."""
    sys.path.insert(0, str(ROOT / "bench"))
    try:
        import report_sections
    finally:
        sys.path.remove(str(ROOT / "bench"))
    calls: list[list[str]] = []
    monkeypatch.setattr(report_sections.subprocess, "run",
                        lambda cmd, **kw: calls.append([str(c) for c in cmd]))
    old = tmp_path / "old"
    (old / "bench").mkdir(parents=True)
    (old / "CMakeCache.txt").write_text("")
    (old / "bench" / "armctl_bench").write_text("")  # the binary of an older checkout
    assert report_sections.build_target(old, "armctl_bench") == old / "bench" / "armctl_bench"
    assert calls == [["cmake", "--build", str(old), "--target", "armctl_bench", "-j", "2"]]
    calls.clear()
    new = tmp_path / "new"
    report_sections.build_target(new, "armctl_rt_loop", native=True)
    assert [c[:2] for c in calls] == [["cmake", "-S"], ["cmake", "--build"]]
    assert "-DARMCTL_NATIVE=ON" in calls[0] and "armctl_rt_loop" in calls[1]
