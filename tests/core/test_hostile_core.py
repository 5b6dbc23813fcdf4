"""Hostile input to the core bindings, the reference and armctl.simulate: resource limits,
Ctrl-C, whole-object validation with true messages, no silent coercion, no uninitialised
objects, and the same verdict from both implementations."""

from __future__ import annotations

import copy
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time

import armctl
import armctl_core as core  # required test dependency: never skipped
import numpy as np
import pytest
from armctl import reference as R

INF = float("inf")


# --- 1. resource limits -------------------------------------------------------------------

def test_huge_run_refused_before_allocating_and_fast():
    settings = core.SimSettings(dt=1e-3, duration=1e6)
    start = time.perf_counter()
    with pytest.raises(MemoryError, match=r"SimSettings.duration: 1000000001 samples .* GiB"):
        core.simulate(core.ZeroController(), settings=settings)
    assert time.perf_counter() - start < 0.1


def test_reference_has_the_same_caps():
    with pytest.raises(MemoryError, match="memory budget"):
        R.simulate(R.ZeroController(), dt=1e-3, duration=1e6)
    with pytest.raises(ValueError, match=r"SimSettings.duration: .*1e9 control periods"):
        R.simulate(R.ZeroController(), dt=1e-3, duration=1e7)
    with pytest.raises(ValueError, match="SimSettings.duration"):
        R.simulate(R.ZeroController(), dt=1e-300, duration=1.0)


def test_memory_budget_argument_and_environment(monkeypatch):
    s = core.SimSettings(dt=1e-3, duration=1.0)  # 1001 rows x 19 doubles = 152 KiB
    with pytest.raises(MemoryError, match=r"above the memory budget of 97.7 KiB"):
        core.simulate(core.ZeroController(), settings=s, memory_budget=100_000)
    assert core.simulate(core.ZeroController(), settings=s, memory_budget="1MiB")["status"] == "ok"
    monkeypatch.setenv("ARMCTL_MEMORY_BUDGET", "100kB")
    with pytest.raises(MemoryError):
        core.simulate(core.ZeroController(), settings=s)
    with pytest.raises(MemoryError):
        R.simulate(R.ZeroController(), dt=1e-3, duration=1.0)
    with pytest.raises(MemoryError):
        armctl.simulate("zero", duration=1.0)
    monkeypatch.setenv("ARMCTL_MEMORY_BUDGET", "lots")
    with pytest.raises(ValueError, match="ARMCTL_MEMORY_BUDGET"):
        core.simulate(core.ZeroController(), settings=s)
    with pytest.raises(ValueError, match="ARMCTL_MEMORY_BUDGET"):
        R.simulate(R.ZeroController(), dt=1e-3, duration=1.0)
    monkeypatch.delenv("ARMCTL_MEMORY_BUDGET")
    for bad in (0, -1, "2 parsecs", float("nan"), True):
        with pytest.raises((ValueError, TypeError), match="memory_budget"):
            core.simulate(core.ZeroController(), settings=s, memory_budget=bad)


def test_ctrl_c_stops_a_long_gil_free_run():
    # dt = 1 s with 10^6 RK4 substeps per period: ~60 s of GIL-free work, few output rows.
    script = textwrap.dedent("""
        import sys, time, armctl_core as core
        s = core.SimSettings(dt=1.0, substeps=1000000, duration=600.0)
        print("start", flush=True)
        try:
            core.simulate(core.ZeroController(), settings=s)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        print("finished", flush=True)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "start"
        time.sleep(0.5)  # inside the loop
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(timeout=10)
        elapsed = time.perf_counter() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert rc == 3
    assert proc.stdout.read().strip() == "interrupted"
    assert elapsed < 0.5, elapsed


# --- 3. whole-object validation, true messages ---------------------------------------------

def test_keyword_order_does_not_matter():
    a = core.SimSettings(dt=100, duration=1000)
    b = core.SimSettings(duration=1000, dt=100)
    assert (a.dt, a.duration) == (b.dt, b.duration) == (100, 1000)
    r = armctl.simulate("pd", dt=1e-6, duration=1e-4, implementation="core")
    assert r.ok and len(r.t) == 101


def test_stated_limits_are_the_enforced_ones():
    s = core.SimSettings()
    with pytest.raises(ValueError, match=r"SimSettings.substeps: must be an int in \[0, 1000000\]"):
        s.substeps = 2_000_000
    s.substeps = 1_000_000  # the cap itself is accepted
    with pytest.raises(ValueError, match=r"SimSettings.substeps"):
        core.SimSettings(substeps=2**70)
    with pytest.raises(ValueError, match=r"SimSettings.duration: .*1e9 control periods"):
        core.SimSettings(duration=1e308)
    with pytest.raises(ValueError, match=r"SimSettings.dt: must be finite, > 0 and <= 3600"):
        core.SimSettings(dt=1e300, duration=1e300)


@pytest.mark.parametrize("field", ["a_min", "theta_min"])
def test_fv_bounds_that_fail_every_step_are_refused(field):
    p = core.FVParams()
    with pytest.raises(ValueError, match=rf"FVParams_N7.{field}: must not be NaN or \+inf"):
        setattr(p, field, INF)
    assert getattr(p, field) == -INF  # unchanged
    with pytest.raises(ValueError, match=field):
        R.FVParams(**{field: INF})


def test_safety_messages_name_the_nested_field():
    c = core.FVController()
    with pytest.raises(ValueError, match=r"SafetyParams.t_min: must not be NaN or \+inf"):
        c.params.safety.t_min = INF
    with pytest.raises(ValueError, match=r"SafetyParams.tau_max: every entry must be > 0"):
        c.params.safety.tau_max = [0.0, 0.0]
    with pytest.raises(ValueError, match=r"SafetyParams.q_max: every entry must be >= q_min"):
        core.SafetyParams(q_min=[1.0, 1.0], q_max=[0.0, 0.0])
    with pytest.raises(ValueError, match=r"SafetyParams.qd_max: every entry must be >= 0"):
        core.SafetyParams(qd_max=[-1.0, -1.0])
    assert np.all(c.params.safety.tau_max == INF)  # refused writes changed nothing


def test_step_dt_cap_and_overflow():
    c = core.FVController()
    ref = core.SinusoidReference().sample(0.0)
    with pytest.raises(ValueError, match=r"dt: must be finite, > 0 and <= 3600"):
        c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e300)
    assert c.a_hat == 0.5
    st, tau = c.try_step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e300)
    assert st == core.Status.invalid_dt
    with pytest.raises(ValueError, match="t: integer too large for a float"):
        c.step(10**400, [0.3, 0.7], [0.0, 0.0], ref, 1e-3)
    with pytest.raises(ValueError, match=r"dt: must be finite, > 0 and <= 3600"):
        R.FVController(R.FVParams()).step(0.0, [0.3, 0.7], [0.0, 0.0],
                                          R.SinusoidReference().sample(0.0), 1e300)


def test_tiny_widths_refused_in_both():
    net = core.RbfNetwork_[(7, 4)]
    with pytest.raises(ValueError, match=r"RbfNetwork.widths: every width .* >= 1e-150"):
        net(widths=np.full(7, 1e-300))
    n = net(widths=np.full(7, 1e-150))
    assert np.all(np.isfinite(n.evaluate(n.centres[:, 0])))
    with pytest.raises(ValueError, match="widths"):
        R.RbfNetwork(R.default_centres(4, 7), np.full(7, 1e-300))


def test_enum_nested_and_wrong_type_messages_name_the_field():
    p = core.FVParams()
    with pytest.raises(TypeError, match=r"FVParams_N7.adaptive_law: expected an AdaptiveLaw"):
        p.adaptive_law = 5
    with pytest.raises(TypeError, match=r"SafetyParams.fault_torque: expected an FaultTorque|"
                                        r"SafetyParams.fault_torque: expected a"):
        p.safety.fault_torque = 1
    with pytest.raises(TypeError, match=r"BacksteppingParams_N7.W_projection"):
        core.BacksteppingParams().W_projection = 2
    with pytest.raises(TypeError, match=r"FVParams_N7.network: expected RbfNetwork_N7_In4, "
                                        r"got RbfNetwork_N9_In4"):
        p.network = core.RbfNetwork_[(9, 4)]()
    with pytest.raises(TypeError, match=r"base: expected FVParams_N7, got BacksteppingParams_N7"):
        core.FVParams.hardened(1e-3, core.BacksteppingParams())
    with pytest.raises(TypeError, match=r"FVParams_N7.safety: expected SafetyParams"):
        p.safety = 1
    with pytest.raises(TypeError, match=r"FVController_N7.params: expected FVParams_N7"):
        core.FVController(core.BacksteppingParams())
    with pytest.raises(TypeError, match=r"arm: expected ArmParams, got str"):
        core.inertia("arm", [0.0, 0.0])
    with pytest.raises(TypeError, match=r"simulate.settings: expected SimSettings"):
        core.simulate(core.ZeroController(), settings={"dt": 1e-3})
    with pytest.raises(TypeError, match=r"simulate.controller"):
        core.simulate(42)
    with pytest.raises(TypeError, match=r"SimSettings: takes keyword arguments only"):
        core.SimSettings(1e-3)


def test_status_values_only():
    assert core.Status(3) == core.Status.non_finite_output
    with pytest.raises(ValueError, match=r"Status: 42 is not a valid value"):
        core.Status(42)
    with pytest.raises(TypeError):
        core.Status("ok")
    with pytest.raises(ValueError):
        core.AdaptiveLaw(7)


@pytest.mark.parametrize("cls", ["FVController", "FVParams", "SimSettings", "ArmParams",
                                 "SafetyParams", "BacksteppingController", "PDParams"])
def test_new_without_init_cannot_be_used(cls):
    C = getattr(core, cls)
    obj = C.__new__(C)
    with pytest.raises(TypeError, match="__new__ without __init__"):
        repr(obj)
    first = next(f for f in ("params", "dt", "m1", "tau_max", "kp", "r1") if hasattr(C, f))
    with pytest.raises(TypeError, match="__new__ without __init__"):
        getattr(obj, first)


# --- 7. no silent coercion -------------------------------------------------------------------

@pytest.mark.parametrize("kw", [{"n_nodes": 7.9}, {"n_nodes": "7"}, {"n_nodes": True},
                                {"substeps": 2.5}, {"substeps": "4"}, {"hardened": "no"},
                                {"hardened": 1}, {"dt": "1e-3"}, {"known_fraction": 0.0},
                                {"q0": "ab"}, {"q0": [1.0, 2.0, 3.0]}])
@pytest.mark.parametrize("impl", ["core", "reference"])
def test_frontend_refuses_coercion(kw, impl):
    name = next(iter(kw))
    with pytest.raises((TypeError, ValueError), match=name):
        armctl.simulate("fv", implementation=impl, duration=0.01, **kw)


def test_bindings_refuse_coercion():
    s = core.SimSettings()
    for bad in (2.5, "2", True, np.float64(2.0)):
        with pytest.raises(TypeError, match="SimSettings.substeps: expected an int"):
            s.substeps = bad
    s.substeps = np.int64(3)
    assert s.substeps == 3
    o = core.DisturbanceObserverParams()
    with pytest.raises(TypeError, match="DisturbanceObserverParams.enabled: expected a bool"):
        o.enabled = 1
    with pytest.raises(TypeError, match="SafetyParams.freeze_on_saturation: expected a bool"):
        core.SafetyParams(freeze_on_saturation="no")
    with pytest.raises(TypeError, match="ArmParams.m1"):
        core.ArmParams(m1="2")


# --- 8. same verdict from both implementations -----------------------------------------------

BAD = [
    ({"duration": 0.0}, ValueError, "SimSettings.duration"),
    ({"duration": 5e-4}, ValueError, "SimSettings.duration"),
    ({"duration": 1e7}, ValueError, "SimSettings.duration"),
    ({"dt": 1e-300, "duration": 1.0}, ValueError, "SimSettings.duration"),
    ({"duration": 1e6}, MemoryError, "memory budget"),
    ({"dt": 1e4, "duration": 1e5}, ValueError, "SimSettings.dt"),
    ({"substeps": -1}, ValueError, "substeps"),
    ({"centres": np.zeros((4, 5))}, ValueError, "centres"),
    ({"widths": np.zeros(7)}, ValueError, "widths"),
    ({"q0": "ab"}, TypeError, "q0"),
    ({"qd0": [np.nan, 0.0]}, ValueError, "qd0"),
]


@pytest.mark.parametrize("kw, exc, name", BAD, ids=[str(b[0])[:40] for b in BAD])
@pytest.mark.parametrize("impl", ["core", "reference"])
def test_same_verdict_both_implementations(kw, exc, name, impl):
    with pytest.raises(exc, match=name):
        armctl.simulate("fv", implementation=impl, **kw)


@pytest.mark.parametrize("kw, exc, name", BAD[:5], ids=[str(b[0])[:40] for b in BAD[:5]])
def test_same_verdict_low_level(kw, exc, name):
    s = dict(dt=1e-3, duration=1.0)
    s.update(kw)
    with pytest.raises(exc, match=name):
        core.simulate(core.ZeroController(), settings=core.SimSettings(**s))
    with pytest.raises(exc, match=name):
        R.simulate(R.ZeroController(), **s)


# --- Python objects: printable, picklable, documented -------------------------------------

OBJECTS = ["ArmParams", "DisturbanceParams", "SinusoidReference", "SimSettings", "SafetyParams",
           "DisturbanceObserverParams", "FVParams", "BacksteppingParams", "PDParams",
           "ComputedTorqueParams"]


@pytest.mark.parametrize("name", OBJECTS)
def test_repr_and_pickle_round_trip(name):
    obj = getattr(core, name)()
    text = repr(obj)
    assert text.startswith(getattr(core, name).__name__ + "(") and "object at 0x" not in text
    back = pickle.loads(pickle.dumps(obj))
    assert repr(back) == text
    assert repr(copy.deepcopy(obj)) == text


def test_pickle_keeps_changed_values():
    p = core.FVParams.hardened(1e-3)
    p.safety.tau_max = [50.0, 20.0]
    p.network.widths = np.linspace(1.0, 2.0, 7)
    back = pickle.loads(pickle.dumps(p))
    assert back.robust_gain_max == p.robust_gain_max and back.hardened_dt == 1e-3
    np.testing.assert_array_equal(back.safety.tau_max, [50.0, 20.0])
    np.testing.assert_array_equal(back.network.widths, p.network.widths)
    s = pickle.loads(pickle.dumps(core.SimSettings(dt=100, duration=1000, substeps=7)))
    assert (s.dt, s.duration, s.substeps) == (100, 1000, 7)


@pytest.mark.parametrize("name", ["FVState", "BacksteppingState", "PDState", "FVController",
                                  "ReferenceSample"])
def test_state_and_controller_repr(name):
    obj = (core.SinusoidReference().sample(0.0) if name == "ReferenceSample"
           else getattr(core, name)())
    assert "object at 0x" not in repr(obj)


def test_missing_node_count_names_the_available():
    with pytest.raises(KeyError, match=r"FVController_\[8\]: not built.*available: 3, 5, 7"):
        core.FVController_[8]
    assert 7 in core.FVController_ and core.FVController_[7] is core.FVController


def test_every_status_documented():
    for name, value in core.Status.__members__.items():
        assert core.status_name(value) == name
    doc = core.Status.__doc__
    assert all(name in doc for name in core.Status.__members__), doc
    text = open(os.path.join(os.path.dirname(__file__), "..", "..", "docs", "REALTIME.md")).read()
    for name in core.Status.__members__:
        assert f"`{name}`" in text, name


def test_simulate_has_one_signature():
    doc = core.simulate.__doc__
    assert "Overloaded" not in doc and doc.count("simulate(") == 1
    assert "memory_budget" in doc


def test_hardened_cap_follows_the_nominal_model():
    p = core.FVParams.hardened(1e-3)
    cap0 = p.robust_gain_max
    heavier = core.nominal(core.ArmParams(m1=4.0, m2=2.0), 0.6)
    p.nominal = heavier  # assignment recomputes the cap
    assert p.robust_gain_max == pytest.approx(
        max(core.max_loop_gain(heavier, 1e-3) - max(p.r1), 0.1))  # r1: per joint
    assert p.robust_gain_max > cap0
    q = core.FVParams.hardened(1e-3)
    q.nominal.m1 = 0.5  # in place: lighter arm, the old cap is now too high -> refused
    with pytest.raises(ValueError, match=r"FVParams_N7.robust_gain_max: .*hardened"):
        core.FVController(q)
    q.hardened_dt = 0.0  # explicitly not the preset any more: accepted
    core.FVController(q)


def test_dtype_policy():
    """README: other real dtypes are converted exactly; bool/complex/str raise TypeError."""
    c = core.FVController()
    ref = core.SinusoidReference().sample(0.0)
    tau64 = c.step(0.0, np.array([0.25, 0.75]), np.zeros(2), ref, 1e-3)
    c.reset()
    tau32 = c.step(0.0, np.array([0.25, 0.75], np.float32), np.zeros(2, dtype=np.int64), ref,
                   1e-3)
    np.testing.assert_array_equal(tau64, tau32)
    for bad in (np.array(["a", "b"]), np.array([1 + 1j, 0]), np.array([True, False])):
        with pytest.raises(TypeError, match="q"):
            c.step(0.0, bad, np.zeros(2), ref, 1e-3)
