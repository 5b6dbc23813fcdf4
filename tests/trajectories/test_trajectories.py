"""The user's trajectories (docs/ROBOTS.md, "Trajectories"): the C++ QuinticTrajectory /
SplineTrajectory (bound for 2, 6 and 7 joints) and the NumPy reference, each judged by
independent truth — the minimum-jerk closed form, scipy's CubicSpline, continuity at the knots,
central differences — and then against each other to 1e-12; bad waypoints refused with the
waypoint named; ``armctl.trajectories.as_trajectory`` checking a user's callable."""

from __future__ import annotations

import math

import armctl_core as core
import numpy as np
import pytest
from armctl import reference as R
from armctl import trajectories as T
from armctl.reference.quintic import QuinticTrajectory as RefQuintic
from armctl.reference.spline import SplineTrajectory as RefSpline
from scipy.interpolate import CubicSpline

JOINTS = (2, 6, 7)
BOUNDARIES = ("clamped", "natural")


def waypoints(n: int, count: int = 9, seed: int = 3):
    rng = np.random.default_rng(seed + n)
    times = np.cumsum(np.r_[-0.4, rng.uniform(0.1, 0.9, count - 1)])
    return times, rng.uniform(-1.5, 1.5, (count, n))


def spline(impl: str, times, pos, boundary):
    if impl == "core":
        return core.SplineTrajectory_[pos.shape[1]](times, pos, boundary)
    return RefSpline(times, pos, boundary)


def quintic(impl: str, q0, q1, t0, t1):
    if impl == "core":
        return core.QuinticTrajectory_[len(q0)](q0, q1, t0, t1)
    return RefQuintic(q0, q1, t0, t1)


def parts(s):
    return [np.asarray(x, dtype=float) for x in s]


def test_bound_classes_mirror_the_cpp_names():
    assert tuple(core.TRAJECTORY_JOINT_COUNTS) == JOINTS
    for n in JOINTS:
        assert core.QuinticTrajectory_[n] is getattr(core, f"QuinticTrajectory{n}")
        assert core.SplineTrajectory_[n] is getattr(core, f"SplineTrajectory{n}")
        assert core.QuinticTrajectory_[n].dof == core.SplineTrajectory_[n].dof == n


# ------------------------------------------------------------------ quintic: closed form


@pytest.mark.parametrize("impl", ["core", "reference"])
@pytest.mark.parametrize("n", JOINTS)
def test_quintic_is_the_minimum_jerk_profile(impl, n):
    rng = np.random.default_rng(n)
    q0, q1 = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
    t0, t1 = 0.25, 1.75
    m, L = quintic(impl, q0, q1, t0, t1), t1 - t0
    for tau in (0.05, 0.3, 0.5, 0.71, 0.99):
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / L
        dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / L**2
        xd, xdd, xddd = parts(m.sample(t0 + tau * L))
        np.testing.assert_allclose(xd, q0 + (q1 - q0) * s, rtol=0, atol=1e-13)
        np.testing.assert_allclose(xdd, (q1 - q0) * ds, rtol=0, atol=1e-12)
        np.testing.assert_allclose(xddd, (q1 - q0) * dds, rtol=0, atol=1e-11)
    for t, q in ((t0 - 3, q0), (t0, q0), (t1, q1), (t1 + 3, q1)):  # holds, at rest
        xd, xdd, xddd = parts(m.sample(t))
        np.testing.assert_allclose(xd, q, rtol=0, atol=1e-14)
        assert not xdd.any() and not xddd.any()
    # velocity and acceleration vanish at both ends from inside, so nothing jumps
    for t in (t0 + 1e-7, t1 - 1e-7):
        xd, xdd, xddd = parts(m.sample(t))
        assert np.abs(xdd).max() < 1e-11 and np.abs(xddd).max() < 1e-4


# ------------------------------------------------------------------ spline: scipy as truth


@pytest.mark.parametrize("impl", ["core", "reference"])
@pytest.mark.parametrize("boundary", BOUNDARIES)
@pytest.mark.parametrize("n", JOINTS)
def test_spline_equals_scipy_cubic_spline(impl, boundary, n):
    times, pos = waypoints(n)
    s = spline(impl, times, pos, boundary)
    truth = CubicSpline(times, pos, bc_type=boundary)
    for t in np.linspace(times[0], times[-1], 400):
        for d, part in enumerate(parts(s.sample(t))):
            np.testing.assert_allclose(part, truth(t, d), rtol=0, atol=1e-12,
                                       err_msg=f"derivative {d} at t = {t}")


@pytest.mark.parametrize("impl", ["core", "reference"])
@pytest.mark.parametrize("boundary", BOUNDARIES)
def test_spline_is_c2_at_the_knots_and_meets_its_end_conditions(impl, boundary):
    times, pos = waypoints(7)
    s = spline(impl, times, pos, boundary)
    eps = 1e-9
    for k, tk in enumerate(times):
        np.testing.assert_allclose(parts(s.sample(tk))[0], pos[k], rtol=0, atol=1e-14)
        if 0 < k < len(times) - 1:
            left, right = parts(s.sample(tk - eps)), parts(s.sample(tk + eps))
            for d, tol in enumerate((1e-7, 1e-6, 1e-5)):
                np.testing.assert_allclose(left[d], right[d], rtol=0, atol=tol)
    end = 1 if boundary == "clamped" else 2  # zero velocity or zero acceleration
    for tk in (times[0], times[-1]):
        assert np.abs(parts(s.sample(tk))[end]).max() < 1e-12
    for t, row in ((times[0] - 1, pos[0]), (times[-1] + 1, pos[-1])):
        xd, xdd, xddd = parts(s.sample(t))
        np.testing.assert_array_equal(xd, row)
        assert not xdd.any() and not xddd.any()


@pytest.mark.parametrize("impl", ["core", "reference"])
@pytest.mark.parametrize("kind", ["quintic", "spline"])
def test_derivatives_agree_with_central_differences(impl, kind):
    times, pos = waypoints(6)
    tr = spline(impl, times, pos, "clamped") if kind == "spline" else \
        quintic(impl, pos[0], pos[-1], times[0], times[-1])
    h = 1e-5
    for t in np.linspace(times[0] + 0.01, times[-1] - 0.01, 37):
        lo, mid, hi = parts(tr.sample(t - h)), parts(tr.sample(t)), parts(tr.sample(t + h))
        np.testing.assert_allclose((hi[0] - lo[0]) / (2 * h), mid[1], rtol=0, atol=1e-6)
        np.testing.assert_allclose((hi[1] - lo[1]) / (2 * h), mid[2], rtol=0, atol=1e-5)


# ------------------------------------------------------------------ core against reference


@pytest.mark.parametrize("n", JOINTS)
def test_core_equals_reference_to_1e12(n):
    times, pos = waypoints(n, count=12, seed=17)
    ts = np.r_[np.random.default_rng(n).uniform(times[0] - 0.5, times[-1] + 0.5, 300), times]
    for boundary in BOUNDARIES:
        c, r = spline("core", times, pos, boundary), spline("reference", times, pos, boundary)
        many = c.sample_many(ts)
        for i, t in enumerate(ts):
            for d, (a, b) in enumerate(zip(parts(c.sample(t)), parts(r.sample(t)))):
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
                np.testing.assert_array_equal(many[d][i], a)
    c, r = quintic("core", pos[0], pos[1], 0.1, 1.3), quintic("reference", pos[0], pos[1], 0.1, 1.3)
    for t in np.linspace(-0.2, 1.6, 181):
        for a, b in zip(parts(c.sample(t)), parts(r.sample(t))):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


# ------------------------------------------------------------------ bad input


BAD = [
    ([0.0, 0.4, 0.6, 0.2], None, "waypoint 3: time 0.2 is not after waypoint 2's time 0.6"),
    ([0.0, 0.4, 0.4, 0.9], None, "waypoint 2: time 0.4 is not after waypoint 1's time 0.4"),
    ([0.0, math.nan, 0.6, 0.9], None, "waypoint 1: time is NaN"),
    ([0.0, 0.3, 0.6, math.inf], None, "waypoint 3: time is inf"),
    ([0.0, 0.3, 0.6, 0.9], (1, 4, math.nan), "waypoint 1: q[4] is NaN"),
    ([0.0, 0.3, 0.6, 0.9], (2, 0, -math.inf), "waypoint 2: q[0] is -inf"),
]


@pytest.mark.parametrize("make", ["core", "reference", "front"])
@pytest.mark.parametrize("times,bad,message", BAD)
def test_bad_waypoints_are_refused_naming_the_waypoint(make, times, bad, message):
    pos = np.full((len(times), 7), 0.1)
    if bad is not None:
        pos[bad[0], bad[1]] = bad[2]
    build = {"core": core.SplineTrajectory7, "reference": RefSpline, "front": T.Spline}[make]
    with pytest.raises(ValueError) as err:
        build(times, pos)
    assert str(err.value) == message


@pytest.mark.parametrize("make", ["core", "reference", "front"])
def test_wrong_shapes_and_too_few_waypoints_are_refused(make):
    build = {"core": core.SplineTrajectory7, "reference": RefSpline, "front": T.Spline}[make]
    with pytest.raises(ValueError, match=r"^a spline needs at least 2 waypoints, got 1$"):
        build([0.0], np.zeros((1, 7)))
    with pytest.raises(ValueError, match=r"^positions: expected shape \(3, .*got \(2, 7\)"):
        build([0.0, 1.0, 2.0], np.zeros((2, 7)))
    with pytest.raises(ValueError, match=r"^times: expected a 1-D array"):
        build(np.zeros((3, 1)), np.zeros((3, 7)))
    with pytest.raises(ValueError, match=r"^boundary: expected 'clamped' or 'natural'"):
        build([0.0, 1.0], np.zeros((2, 7)), "periodic")
    if make == "core":  # a 7-joint class given 6 joints
        with pytest.raises(ValueError, match=r"^positions: expected shape \(2, 7\)"):
            build([0.0, 1.0], np.zeros((2, 6)))


@pytest.mark.parametrize("make", ["core", "reference", "front"])
def test_bad_quintic_is_refused_naming_the_field(make):
    build = {"core": core.QuinticTrajectory6, "reference": RefQuintic, "front": T.Quintic}[make]
    q = np.zeros(6)
    bad = q.copy()
    bad[4] = math.nan
    with pytest.raises(ValueError, match=r"^q1\[4\] is NaN$"):
        build(q, bad, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"^t1 = 0.5 is not after t0 = 1$"):
        build(q, q, 1.0, 0.5)
    with pytest.raises(ValueError, match=r"^t0 is inf$"):
        build(q, q, math.inf, 1.0)
    with pytest.raises(ValueError, match=r"q1: expected shape \(6,\)"):
        build(q, np.zeros(5), 0.0, 1.0)


def test_a_nan_time_gives_a_nan_sample_that_the_controller_refuses():
    m = core.QuinticTrajectory2([0.0, 0.0], [1.0, 1.0], 0.0, 1.0)
    sample = m.sample(math.nan)
    assert all(np.isnan(p).all() for p in sample)
    ctrl = core.FVController()
    status, _ = ctrl.try_step(0.0, [0.0, 0.0], [0.0, 0.0], sample, 1e-3)
    assert status == core.Status.non_finite_input


# ------------------------------------------------------------------ Python front end


def test_front_end_uses_the_core_where_bound_and_the_reference_elsewhere():
    q = T.Quintic([0.0] * 7, [1.0] * 7, 0.0, 1.0)
    assert q.implementation == "core" and q.dof == 7
    q3 = T.Quintic([0.0] * 3, [1.0] * 3, 0.0, 1.0)
    assert q3.implementation == "reference" and q3.dof == 3
    with pytest.raises(ValueError, match="bound for"):
        T.Quintic([0.0] * 3, [1.0] * 3, 0.0, 1.0, implementation="core")
    a, b = q.sample(0.4), T.Quintic([0.0] * 7, [1.0] * 7, 0.0, 1.0,
                                    implementation="reference").sample(0.4)
    assert isinstance(a, R.ReferenceSample)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)
    times, pos = waypoints(3)
    s3 = T.Spline(times, pos, "natural")
    truth = CubicSpline(times, pos, bc_type="natural")
    many = s3.sample_many(np.linspace(times[0], times[-1], 50))
    np.testing.assert_allclose(many.xd, truth(np.linspace(times[0], times[-1], 50)),
                               rtol=0, atol=1e-12)


def test_as_trajectory_checks_a_callable():
    def circle(t):
        return ([math.cos(t), math.sin(t)], [-math.sin(t), math.cos(t)],
                [-math.cos(t), -math.sin(t)])

    tr = T.as_trajectory(circle)
    assert tr.dof == 2
    s = tr.sample(0.5)
    np.testing.assert_allclose(s.xd_ddot, -s.xd, rtol=0, atol=0)
    assert T.as_trajectory(R.SinusoidReference()).dof == 2
    assert T.as_trajectory(core.SinusoidReference(), 2).dof == 2
    assert T.as_trajectory(T.Quintic([0.0] * 6, [1.0] * 6, 0.0, 1.0)).dof == 6
    with pytest.raises(TypeError, match=r"^trajectory: expected a callable"):
        T.as_trajectory(42)
    with pytest.raises(ValueError, match=r"returned 2 values; expected 3"):
        T.as_trajectory(lambda t: ([0.0, 0.0], [0.0, 0.0]))
    with pytest.raises(ValueError, match=r"xd_dot has shape \(3,\), expected \(2,\)"):
        T.as_trajectory(lambda t: ([0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0]))
    with pytest.raises(ValueError, match=r"xd has shape \(2,\), expected \(7,\)"):
        T.as_trajectory(circle, 7)
    with pytest.raises(ValueError, match=r"has 6 joints, the loop expects 2"):
        T.as_trajectory(T.Quintic([0.0] * 6, [1.0] * 6, 0.0, 1.0), 2)
    late_nan = T.as_trajectory(lambda t: ([t, math.nan if t > 1 else 0.0], [0, 0], [0, 0]))
    with pytest.raises(ValueError, match=r"\(t=2.0\): xd contains NaN or Inf"):
        late_nan.sample(2.0)
    with pytest.raises(TypeError, match=r"xd_ddot is not an array of numbers"):
        T.as_trajectory(lambda t: ([0.0, 0.0], [0.0, 0.0], ["a", object()]))


def test_a_quintic_drives_the_reference_simulator_to_its_goal():
    # the Python-level loop takes the user's trajectory: computed torque on the exact model
    # follows the minimum-jerk move from the initial state and settles at the goal
    goal = np.array([0.9, -0.4])
    move = T.Quintic([0.3, 0.7], goal, 0.0, 1.0)
    ctrl = R.ComputedTorqueController(R.ComputedTorqueParams(nominal=R.ArmParams()))
    out = R.simulate(ctrl, disturbance=R.DisturbanceParams(F=np.zeros((2, 2)),
                                                           fd_amplitude=np.zeros(2)),
                     reference=move, dt=1e-3, substeps=2, duration=1.5)
    assert out["status"] == "ok"
    e = out["q"] - out["xd"]
    assert np.abs(e).max() < 1e-3  # started on the trajectory: exact model, no disturbance
    np.testing.assert_allclose(out["q"][-1], goal, rtol=0, atol=1e-4)
    np.testing.assert_allclose(out["xd"][out["t"] >= 1.0], np.tile(goal, (501, 1)), atol=0)
