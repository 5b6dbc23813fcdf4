// test_trajectories.cpp — doctest tests of the trajectory types (quintic_trajectory.hpp,
// spline_trajectory.hpp) against closed-form truth written out here: the minimum-jerk profile
// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its derivatives, cubics a spline must reproduce exactly,
// continuity at the knots, derivatives by central differences; allocation-free sampling (a
// counting operator new); the configure-time problems naming the waypoint.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "armctl/quintic_trajectory.hpp"
#include "armctl/spline_trajectory.hpp"
#include "counting_new.hpp"

using armctl::QuinticTrajectory;
using armctl::SplineBoundary;
using armctl::SplineTrajectory;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <int NJ>
QuinticTrajectory<NJ> random_move(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  QuinticTrajectory<NJ> m;
  for (int j = 0; j < NJ; ++j) {
    m.q0(j) = u(rng);
    m.q1(j) = u(rng);
  }
  m.t0 = 0.3;
  m.t1 = 2.1;
  return m;
}

// Central-difference derivatives of a sampled signal: x' ≈ (x(t+h) − x(t−h)) / 2h.
template <class Traj>
void check_derivatives(const Traj& tr, double t, double tol) {
  const double h = 1e-5;
  const auto lo = sample(tr, t - h), mid = sample(tr, t), hi = sample(tr, t + h);
  for (int j = 0; j < Traj::kDof; ++j) {
    CHECK(std::abs((hi.xd(j) - lo.xd(j)) / (2 * h) - mid.xd_dot(j)) < tol);
    CHECK(std::abs((hi.xd_dot(j) - lo.xd_dot(j)) / (2 * h) - mid.xd_ddot(j)) < tol);
  }
}

}  // namespace

TEST_CASE("quintic: endpoints, holds, and the minimum-jerk profile s = 10τ³ − 15τ⁴ + 6τ⁵") {
  std::mt19937 rng(7);
  const auto m = random_move<7>(rng);
  CHECK(m.problem().empty());
  const double T = m.t1 - m.t0;
  for (double t : {m.t0 - 5.0, m.t0}) {
    const auto r = sample(m, t);
    CHECK((r.xd - m.q0).norm() == 0.0);
    CHECK(r.xd_dot.norm() == 0.0);
    CHECK(r.xd_ddot.norm() == 0.0);
  }
  for (double t : {m.t1, m.t1 + 5.0}) {
    const auto r = sample(m, t);
    CHECK((r.xd - m.q1).norm() == 0.0);
    CHECK(r.xd_dot.norm() == 0.0);
    CHECK(r.xd_ddot.norm() == 0.0);
  }
  // The profile written out from its definition at several τ (independent of the Horner form).
  for (double tau : {0.1, 0.25, 0.5, 0.8, 0.97}) {
    const double s = 10 * std::pow(tau, 3) - 15 * std::pow(tau, 4) + 6 * std::pow(tau, 5);
    const double ds = 30 * tau * tau - 60 * std::pow(tau, 3) + 30 * std::pow(tau, 4);
    const double dds = 60 * tau - 180 * tau * tau + 120 * std::pow(tau, 3);
    const auto r = sample(m, m.t0 + tau * T);
    for (int j = 0; j < 7; ++j) {
      const double d = m.q1(j) - m.q0(j);
      CHECK(r.xd(j) == doctest::Approx(m.q0(j) + d * s).epsilon(1e-13));
      CHECK(std::abs(r.xd_dot(j) - d * ds / T) < 1e-12);
      CHECK(std::abs(r.xd_ddot(j) - d * dds / (T * T)) < 1e-12);
    }
  }
  // Midpoint: half way, peak velocity 15/8 (q1 − q0)/T, zero acceleration.
  const auto mid = sample(m, m.t0 + 0.5 * T);
  CHECK(((mid.xd - 0.5 * (m.q0 + m.q1)).cwiseAbs().maxCoeff()) < 1e-14);
  CHECK(((mid.xd_dot - 1.875 * (m.q1 - m.q0) / T).cwiseAbs().maxCoeff()) < 1e-13);
  CHECK(mid.xd_ddot.cwiseAbs().maxCoeff() < 1e-13);
  // Continuity of velocity and acceleration at t0, t1 (they vanish there from inside).
  const auto in0 = sample(m, m.t0 + 1e-9), in1 = sample(m, m.t1 - 1e-9);
  CHECK(in0.xd_dot.cwiseAbs().maxCoeff() < 1e-12);
  CHECK(in1.xd_dot.cwiseAbs().maxCoeff() < 1e-12);
  CHECK(in0.xd_ddot.cwiseAbs().maxCoeff() < 1e-6);
  CHECK(in1.xd_ddot.cwiseAbs().maxCoeff() < 1e-6);
  for (double t : {0.4, 1.0, 1.7, 2.05}) check_derivatives(m, t, 1e-6);
}

TEST_CASE("quintic: problems name the field; a NaN time gives a NaN sample") {
  QuinticTrajectory<6> m;
  m.q1(4) = kNaN;
  CHECK(m.problem() == "q1[4] is NaN");
  m.q1(4) = 0.0;
  m.q0(2) = -kInf;
  CHECK(m.problem() == "q0[2] is -inf");
  m.q0(2) = 0.0;
  m.t0 = 1.0;
  m.t1 = 0.5;
  CHECK(m.problem() == "t1 = 0.5 is not after t0 = 1");
  m.t1 = 1.0;
  CHECK(m.problem() == "t1 = 1 is not after t0 = 1");
  m.t1 = 2.0;
  CHECK(m.problem().empty());
  CHECK(!armctl::all_finite(sample(m, kNaN).xd));
}

TEST_CASE("spline: a clamped spline reproduces a cubic with zero end slopes exactly") {
  // y(t) = c (3u² − 2u³), u = (t − a)/(b − a): y'(a) = y'(b) = 0, a cubic — the clamped spline
  // through any samples of it is y itself (uniqueness of the interpolating spline).
  const double a = 0.5, b = 3.0;
  const std::vector<double> times = {0.5, 0.7, 1.3, 1.4, 2.2, 3.0};  // uneven knots
  const double c[2] = {1.3, -0.4};
  std::vector<double> pos;
  auto y = [&](double t, int j, int d) {
    const double L = b - a, u = (t - a) / L;
    if (d == 0) return c[j] * (3 * u * u - 2 * u * u * u);
    if (d == 1) return c[j] * (6 * u - 6 * u * u) / L;
    return c[j] * (6 - 12 * u) / (L * L);
  };
  for (double t : times) {
    pos.push_back(y(t, 0, 0));
    pos.push_back(y(t, 1, 0));
  }
  std::string why;
  const auto s = SplineTrajectory<2>::build(times, pos, SplineBoundary::clamped, &why);
  REQUIRE(s.has_value());
  CHECK(why.empty());
  for (double t = a; t <= b; t += 0.01) {
    const auto r = sample(*s, t);
    for (int j = 0; j < 2; ++j) {
      CHECK(std::abs(r.xd(j) - y(t, j, 0)) < 1e-13);
      CHECK(std::abs(r.xd_dot(j) - y(t, j, 1)) < 1e-12);
      CHECK(std::abs(r.xd_ddot(j) - y(t, j, 2)) < 1e-11);
    }
  }
}

TEST_CASE("spline: a natural spline through points on a line is the line") {
  const std::vector<double> times = {0.0, 0.4, 1.0, 2.5};
  std::vector<double> pos;
  for (double t : times) pos.push_back(0.2 - 0.7 * t);
  const auto s = SplineTrajectory<1>::build(times, pos, SplineBoundary::natural);
  REQUIRE(s.has_value());
  for (double t : {0.0, 0.1, 0.4, 0.77, 1.9, 2.5}) {
    const auto r = sample(*s, t);
    CHECK(std::abs(r.xd(0) - (0.2 - 0.7 * t)) < 1e-14);
    CHECK(std::abs(r.xd_dot(0) + 0.7) < 1e-13);
    CHECK(std::abs(r.xd_ddot(0)) < 1e-13);
  }
}

TEST_CASE("spline (7 joints): interpolation, C² at the knots, end conditions, derivatives") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.5, 1.5), dt(0.1, 0.9);
  const int count = 9;
  std::vector<double> times(count), pos(count * 7);
  double t = -0.3;
  for (int k = 0; k < count; ++k) {
    times[k] = t;
    t += dt(rng);
    for (int j = 0; j < 7; ++j) pos[k * 7 + j] = u(rng);
  }
  for (SplineBoundary bc : {SplineBoundary::clamped, SplineBoundary::natural}) {
    const auto s = SplineTrajectory<7>::build(times, pos, bc);
    REQUIRE(s.has_value());
    CHECK(s->waypoint_count() == count);
    for (int k = 0; k < count; ++k) {
      const auto r = sample(*s, times[k]);
      for (int j = 0; j < 7; ++j) CHECK(std::abs(r.xd(j) - pos[k * 7 + j]) < 1e-14);
    }
    const double eps = 1e-9;
    for (int k = 1; k + 1 < count; ++k) {  // interior knots: both sides agree
      const auto l = sample(*s, times[k] - eps), r = sample(*s, times[k] + eps);
      CHECK((l.xd - r.xd).cwiseAbs().maxCoeff() < 1e-7);
      CHECK((l.xd_dot - r.xd_dot).cwiseAbs().maxCoeff() < 1e-6);
      CHECK((l.xd_ddot - r.xd_ddot).cwiseAbs().maxCoeff() < 1e-5);
    }
    const auto first = sample(*s, times.front()), last = sample(*s, times.back());
    if (bc == SplineBoundary::clamped) {
      CHECK(first.xd_dot.cwiseAbs().maxCoeff() < 1e-12);
      CHECK(last.xd_dot.cwiseAbs().maxCoeff() < 1e-12);
    } else {
      CHECK(first.xd_ddot.cwiseAbs().maxCoeff() < 1e-12);
      CHECK(last.xd_ddot.cwiseAbs().maxCoeff() < 1e-12);
    }
    // Outside [t_0, t_K]: the end positions, at rest.
    const auto before = sample(*s, times.front() - 1.0), after = sample(*s, times.back() + 1.0);
    for (int j = 0; j < 7; ++j) {
      CHECK(before.xd(j) == pos[j]);
      CHECK(after.xd(j) == pos[(count - 1) * 7 + j]);
    }
    CHECK(before.xd_dot.norm() + before.xd_ddot.norm() + after.xd_dot.norm() +
              after.xd_ddot.norm() == 0.0);
    for (int k = 0; k + 1 < count; ++k) {
      check_derivatives(*s, 0.5 * (times[k] + times[k + 1]), 1e-5);
    }
  }
}

TEST_CASE("spline and quintic: sampling allocates nothing") {
  std::vector<double> times = {0.0, 0.5, 1.25, 2.0}, pos(4 * 6, 0.0);
  for (std::size_t i = 0; i < pos.size(); ++i) pos[i] = std::sin(0.3 * static_cast<double>(i));
  const auto s = SplineTrajectory<6>::build(times, pos);
  REQUIRE(s.has_value());
  QuinticTrajectory<6> m;
  m.q1.setConstant(1.0);
  double acc = 0.0;
  const long before = g_allocations.load();
  for (int i = 0; i < 100000; ++i) {
    const double t = -0.5 + 3.0 * i / 100000.0;
    acc += sample(*s, t).xd_ddot.sum() + sample(m, t).xd_dot.sum();
  }
  CHECK(g_allocations.load() == before);
  CHECK(std::isfinite(acc));
}

TEST_CASE("spline: bad waypoints are refused with a problem naming the waypoint") {
  std::string why;
  auto problem = [&](std::vector<double> times, std::vector<double> pos) {
    const auto s = SplineTrajectory<5>::build(times, pos, SplineBoundary::clamped, &why);
    CHECK(!s.has_value());
    return why;
  };
  std::vector<double> ok_pos(4 * 5, 0.1);
  CHECK(problem({0.0, 0.4, 0.6, 0.2}, ok_pos) ==
        "waypoint 3: time 0.2 is not after waypoint 2's time 0.6");
  CHECK(problem({0.0, 0.4, 0.4, 0.9}, ok_pos) ==
        "waypoint 2: time 0.4 is not after waypoint 1's time 0.4");
  CHECK(problem({0.0, kNaN, 0.6, 0.9}, ok_pos) == "waypoint 1: time is NaN");
  CHECK(problem({0.0, 0.3, 0.6, kInf}, ok_pos) == "waypoint 3: time is inf");
  auto bad = ok_pos;
  bad[1 * 5 + 4] = kNaN;
  CHECK(problem({0.0, 0.3, 0.6, 0.9}, bad) == "waypoint 1: q[4] is NaN");
  bad[1 * 5 + 4] = 0.0;
  bad[2 * 5 + 0] = -kInf;
  CHECK(problem({0.0, 0.3, 0.6, 0.9}, bad) == "waypoint 2: q[0] is -inf");
  CHECK(problem({0.0}, std::vector<double>(5, 0.0)) ==
        "a spline needs at least 2 waypoints, got 1");
  CHECK(problem({0.0, 0.3, 0.6, 0.9}, std::vector<double>(3 * 5, 0.0)) ==
        "positions: expected 4 x 5 values (one row per waypoint), got 15");
  // Two waypoints suffice: a clamped spline between two points is the smooth step.
  const auto two = SplineTrajectory<1>::build({0.0, 1.0}, {0.0, 1.0});
  REQUIRE(two.has_value());
  CHECK(std::abs(sample(*two, 0.25).xd(0) - (3 * 0.0625 - 2 * 0.015625)) < 1e-15);
}
