"""Shared objects across threads (docs/REALTIME.md, "Threads"): a controller in use by a
GIL-free simulate() cannot be used or changed from another thread (RuntimeError), and the
settings/params objects are copied at the start, so a run is the sequential one or an error,
never a silently different result."""

from __future__ import annotations

import threading

import armctl_core as core  # required test dependency: never skipped
import numpy as np

SETTINGS = dict(dt=1e-3, duration=20.0, substeps=50)  # ~0.1-0.5 s of GIL-free work


def _sequential():
    c = core.FVController()
    return core.simulate(c, settings=core.SimSettings(**SETTINGS)), c.a_hat


def _run_threads(targets):
    threads = [threading.Thread(target=t) for t in targets]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def test_two_threads_sharing_one_controller_error_or_sequential():
    ref_out, ref_a = _sequential()
    c = core.FVController()
    settings = core.SimSettings(**SETTINGS)
    results, errors = [], []

    def worker():
        try:
            results.append(core.simulate(c, settings=settings))
        except RuntimeError as e:
            errors.append(str(e))

    _run_threads([worker, worker])
    assert len(results) + len(errors) == 2
    assert len(results) >= 1
    if errors:  # the second one was refused: the first is exactly the sequential run
        assert "in use by simulate() running in another thread" in errors[0]
        out = results[0]
        np.testing.assert_array_equal(out["tau"], ref_out["tau"])
        np.testing.assert_array_equal(out["q"], ref_out["q"])
        assert c.a_hat == ref_a
    else:  # they did not overlap: the second continued from the first's state, sequentially
        c2 = core.FVController()
        s = core.SimSettings(**SETTINGS)
        first, second = core.simulate(c2, settings=s), core.simulate(c2, settings=s)
        for got, want in zip(results, (first, second)):
            np.testing.assert_array_equal(got["tau"], want["tau"])


def test_controller_use_during_a_run_is_refused():
    c = core.FVController()
    settings = core.SimSettings(dt=1e-3, duration=20.0, substeps=400)
    started, done = threading.Event(), threading.Event()
    refused = []

    def runner():
        started.set()
        core.simulate(c, settings=settings)
        done.set()

    ref = core.SinusoidReference().sample(0.0)
    actions = {
        "step": lambda: c.step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3),
        "try_step": lambda: c.try_step(0.0, [0.3, 0.7], [0.0, 0.0], ref, 1e-3),
        "reset": c.reset,
        "params": lambda: c.params,
        "state": lambda: c.state,
        "a_hat": lambda: c.a_hat,
        "simulate": lambda: core.simulate(c, settings=settings),
    }
    t = threading.Thread(target=runner)
    t.start()
    started.wait()
    # grab live views before?  no: views taken now are refused too
    import time
    time.sleep(0.05)
    for name, act in actions.items():
        if done.is_set():
            break
        try:
            act()
        except RuntimeError as e:
            assert "in use by simulate()" in str(e)
            refused.append(name)
    t.join()
    assert not done.is_set() or refused, "the run ended before any action was tried"
    assert refused == list(actions)[: len(refused)] and refused
    # after the run everything works again
    c.reset()
    assert c.a_hat == 0.5


def test_views_taken_before_a_run_cannot_change_it():
    c = core.FVController()
    params, state = c.params, c.state
    settings = core.SimSettings(dt=1e-3, duration=20.0, substeps=400)
    started, refused = threading.Event(), []
    t = threading.Thread(target=lambda: (started.set(), core.simulate(c, settings=settings)))
    t.start()
    started.wait()
    import time
    time.sleep(0.05)
    for name, act in {"params.r1": lambda: setattr(params, "r1", 99.0),
                      "params.safety.tau_max": lambda: setattr(params.safety, "tau_max", [1, 1]),
                      "params.network.widths": lambda: setattr(params.network, "widths",
                                                               np.ones(7)),
                      "state.a_hat": lambda: setattr(state, "a_hat", 7.0)}.items():
        try:
            act()
        except RuntimeError:
            refused.append(name)
    t.join()
    assert len(refused) == 4, refused
    np.testing.assert_array_equal(c.params.r1, [10.0, 10.0])


def test_settings_and_arm_changed_during_a_run_do_not_change_it():
    ref_out, _ = _sequential()
    c = core.FVController()
    settings = core.SimSettings(**SETTINGS)
    arm = core.ArmParams()
    out = {}
    t = threading.Thread(target=lambda: out.update(core.simulate(c, arm=arm, settings=settings)))
    t.start()
    for _ in range(200):  # change them while the loop runs (copied at its start)
        settings.dt = 2e-3
        settings.duration = 5.0
        arm.m1 = 3.0
        settings.dt = 1e-3
        settings.duration = 20.0
        arm.m1 = 2.0
    settings.dt = 5e-3
    arm.m1 = 3.0
    t.join()
    np.testing.assert_array_equal(out["tau"], ref_out["tau"])
    assert len(out["t"]) == 20001


def test_two_threads_sharing_one_controller_in_segments_error_or_sequential():
    """simulate_segment (the long-horizon loop) follows the same rule as simulate: a second
    thread using the same controller or cursor while a segment runs is refused."""
    settings = core.SimSettings(**SETTINGS)
    arm, dist, ref = core.ArmParams(), core.DisturbanceParams(), core.SinusoidReference()
    n = 20001

    def run(ctrl, cursor):
        return core.simulate_segment(ctrl, cursor, n, arm, dist, ref, settings)

    want = run(core.FVController(), core.SimCursor())
    c, cur = core.FVController(), core.SimCursor()
    results, errors = [], []

    def worker():
        try:
            results.append(run(c, cur))
        except RuntimeError as e:
            errors.append(str(e))

    _run_threads([worker, worker])
    assert len(results) + len(errors) == 2 and len(results) >= 1
    if errors:
        assert "simulate_segment" in errors[0] or "in use" in errors[0]
        np.testing.assert_array_equal(results[0]["tau"], want["tau"])
        assert len(results[0]["t"]) == n
    else:  # no overlap: one ran the whole run, the other found the cursor at its end
        full = [r for r in results if len(r["t"]) == n]
        assert len(full) == 1 and sorted(len(r["t"]) for r in results) == [0, n]
        np.testing.assert_array_equal(full[0]["tau"], want["tau"])
