// test_safety.cpp — doctest tests of the real-time layer (docs/REALTIME.md): measurement checks
// before anything is updated, the fault torque, torque limits with frozen adaptation, the
// defaults-off guarantee, no heap allocation in the step path, the million-step fault-injection
// run, and (test suite "scenario") the must-hold numbers of the paper's scenario at 1 and 10 kHz.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>

#include "armctl/armctl.hpp"

// Allocation counter (g_allocations): every global operator new of this program goes through it.
#include "counting_new.hpp"
#include "paper_loop.hpp"

namespace {

using armctl::BacksteppingController;
using armctl::BacksteppingParams;
using armctl::FVController;
using armctl::FVParams;
using armctl::ReferenceSample;
using armctl::Status;
using armctl::Vec2;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Bitwise equality of two doubles (also for NaN payloads and signed zeros).
bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same(const Vec2& a, const Vec2& b) { return same(a(0), b(0)) && same(a(1), b(1)); }
bool same(const armctl::DisturbanceObserverState& a, const armctl::DisturbanceObserverState& b) {
  return same(a.d_hat, b.d_hat) && same(a.p_prev, b.p_prev) && same(a.g_prev, b.g_prev) &&
         same(a.tau_prev, b.tau_prev) && a.primed == b.primed;
}
bool same(const armctl::FVState& a, const armctl::FVState& b) {
  return same(a.a_hat, b.a_hat) && same(a.theta_hat, b.theta_hat) && same(a.last_tau, b.last_tau) &&
         same(a.observer, b.observer);
}
template <int N>
bool same(const armctl::BacksteppingState<N>& a, const armctl::BacksteppingState<N>& b) {
  for (int i = 0; i < a.W_hat.size(); ++i)
    if (!same(a.W_hat.data()[i], b.W_hat.data()[i])) return false;
  return same(a.theta_hat, b.theta_hat) && same(a.last_tau, b.last_tau) &&
         same(a.observer, b.observer);
}

// Safety ranges generous for the paper's scenario.
armctl::SafetyParams scenario_safety(double tau_max) {
  armctl::SafetyParams s;
  s.tau_max = Vec2::Constant(tau_max);
  s.q_min = Vec2::Constant(-4.0);
  s.q_max = Vec2::Constant(4.0);
  s.qd_max = Vec2::Constant(50.0);
  s.t_min = 0.0;
  s.t_max = 1e6;
  s.xd_max = Vec2::Constant(2.0);
  s.xd_dot_max = Vec2::Constant(2.0);
  s.xd_ddot_max = Vec2::Constant(2.0);
  return s;
}

// Every kind of bad sample: a field made NaN, +Inf, −Inf or out of range.
void corrupt(int kind, double& t, Vec2& q, Vec2& qd, ReferenceSample& r, std::mt19937_64& rng) {
  const double bad[3] = {kNaN, kInf, -kInf};
  const int j = int(rng() % 2);
  const double v = bad[rng() % 3];
  switch (kind) {
    case 0: t = v; break;
    case 1: q(j) = v; break;
    case 2: qd(j) = v; break;
    case 3: r.xd(j) = v; break;
    case 4: r.xd_dot(j) = v; break;
    case 5: r.xd_ddot(j) = v; break;
    case 6: q(j) = (rng() % 2 ? 1.0 : -1.0) * 1e3; break;  // out of range
    case 7: qd(j) = 1e4; break;
    case 8: t = -1.0; break;
    case 9: r.xd(j) = 7.0; break;
    default: r.xd_ddot(j) = -1e9; break;
  }
}

// Closed loop of DESIGN.md ("Closed-loop simulator") with metrics kept on the fly (no storage).
struct Metrics {
  Status status = Status::ok;
  double e_max[2] = {0.0, 0.0};  // max |q − x_d| over t ≥ 10 s
  double tau_max = 0.0;          // max |τ| over t ≥ 1 s
  double est_max = 0.0;          // max over the run of the adaptive estimates (FV: â, θ̂)
  bool finite = true;
};

template <class Ctrl>
Metrics run_scenario(Ctrl& c, double dt, double duration) {
  Metrics m;
  m.status = paper_loop::run(c, dt, duration, [&](double t, const Vec2& q,
                                                  const ReferenceSample& r, const Vec2& tau) {
    if (t >= 10.0) {
      for (int i = 0; i < 2; ++i) m.e_max[i] = std::max(m.e_max[i], std::abs(q(i) - r.xd(i)));
    }
    if (t >= 1.0) m.tau_max = std::max(m.tau_max, tau.cwiseAbs().maxCoeff());
    if constexpr (std::is_same_v<typename Ctrl::State, armctl::FVState>) {
      m.est_max = std::max({m.est_max, c.state().a_hat, c.state().theta_hat});
      m.finite = m.finite && std::isfinite(c.state().a_hat) && std::isfinite(c.state().theta_hat);
    }
    m.finite = m.finite && armctl::all_finite(tau);
  });
  return m;
}

void print(const char* name, double dt, const Metrics& m) {
  std::printf("[scenario] %-34s dt=%-6g max|e| t>=10s = %.5f, %.5f rad; max|tau| t>=1s = %.2f N m;"
              " max estimate = %.3f; status %s\n",
              name, dt, m.e_max[0], m.e_max[1], m.tau_max, m.est_max, armctl::status_name(m.status));
}

// The paper's scenario for 120 s with controller `c`, printed under `name`.
template <class Ctrl>
Metrics scenario(const char* name, Ctrl c, double dt) {
  const Metrics m = run_scenario(c, dt, 120.0);
  print(name, dt, m);
  return m;
}

// Bounds [lo, hi] on both sides of what a scenario run measures (within 1.5x of today's value).
struct Band {
  double e0[2], e1[2], tau[2], est[2];  // max|e_1|, max|e_2|, max|τ|, largest estimate
};
void check_band(const Metrics& m, const Band& b) {
  CHECK(m.e_max[0] >= b.e0[0]);
  CHECK(m.e_max[0] <= b.e0[1]);
  CHECK(m.e_max[1] >= b.e1[0]);
  CHECK(m.e_max[1] <= b.e1[1]);
  CHECK(m.tau_max >= b.tau[0]);
  CHECK(m.tau_max <= b.tau[1]);
  CHECK(m.est_max >= b.est[0]);
  CHECK(m.est_max <= b.est[1]);
}

const ReferenceSample kRef = armctl::SinusoidReference{}.sample(0.25);
const Vec2 kQ(0.3, 0.7), kQd(0.1, -0.2);

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST_CASE("defaults off: wide ranges and huge limits change nothing, bit for bit") {
  FVController<7> plain;
  FVParams<7> p;
  p.safety = scenario_safety(1e9);
  FVController<7> guarded(p);
  BacksteppingController<7> bplain;
  BacksteppingParams<7> bp;
  bp.safety = scenario_safety(1e9);
  BacksteppingController<7> bguarded(bp);
  const armctl::SinusoidReference ref;
  Vec2 q(0.3, 0.7), qd(0.0, 0.0), t1, t2;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    const ReferenceSample r = ref.sample(t);
    REQUIRE(plain.step(t, q, qd, r, 1e-3, t1) == Status::ok);
    REQUIRE(guarded.step(t, q, qd, r, 1e-3, t2) == Status::ok);
    CHECK(same(t1, t2));
    REQUIRE(bplain.step(t, q, qd, r, 1e-3, t1) == Status::ok);
    REQUIRE(bguarded.step(t, q, qd, r, 1e-3, t2) == Status::ok);
    CHECK(same(t1, t2));
    q += 1e-3 * qd + Vec2(1e-4, -2e-4);  // any measurement sequence will do
    qd = Vec2(std::cos(t), -std::sin(t));
  }
  CHECK(same(plain.state(), guarded.state()));
  CHECK(same(bplain.state(), bguarded.state()));
}

TEST_CASE("non-finite and out-of-range measurements: status, fault torque, state untouched") {
  FVParams<7> p = FVParams<7>::hardened(1e-3);
  p.safety = scenario_safety(50.0);
  BacksteppingParams<7> bp;
  bp.observer.enabled = true;
  bp.safety = scenario_safety(50.0);
  for (armctl::FaultTorque ft : {armctl::FaultTorque::zero, armctl::FaultTorque::last_good}) {
    p.safety.fault_torque = ft;
    bp.safety.fault_torque = ft;
    FVController<7> fv(p);
    BacksteppingController<7> bs(bp);
    Vec2 tau, good_fv, good_bs;
    REQUIRE(fv.step(0.25, kQ, kQd, kRef, 1e-3, good_fv) == Status::ok);
    REQUIRE(fv.step(0.251, kQ, kQd, kRef, 1e-3, good_fv) == Status::ok);
    REQUIRE(bs.step(0.25, kQ, kQd, kRef, 1e-3, good_bs) == Status::ok);
    REQUIRE(bs.step(0.251, kQ, kQd, kRef, 1e-3, good_bs) == Status::ok);
    const armctl::FVState fv0 = fv.state();
    const armctl::BacksteppingState<7> bs0 = bs.state();
    std::mt19937_64 rng(7);
    for (int kind = 0; kind <= 10; ++kind) {
      for (int rep = 0; rep < 6; ++rep) {
        double t = 0.252;
        Vec2 q = kQ, qd = kQd;
        ReferenceSample r = kRef;
        corrupt(kind, t, q, qd, r, rng);
        const Status want = kind <= 5 ? Status::non_finite_input : Status::out_of_range_input;
        Status why;
        CHECK(armctl::measurement_fault(p.safety, t, q, qd, r, why) != nullptr);
        CHECK(why == want);
        tau = Vec2(123.0, 456.0);
        CHECK(fv.step(t, q, qd, r, 1e-3, tau) == want);
        CHECK(same(tau, ft == armctl::FaultTorque::zero ? Vec2::Zero().eval() : good_fv));
        CHECK(same(fv.state(), fv0));
        tau = Vec2(123.0, 456.0);
        CHECK(bs.step(t, q, qd, r, 1e-3, tau) == want);
        CHECK(same(tau, ft == armctl::FaultTorque::zero ? Vec2::Zero().eval() : good_bs));
        CHECK(same(bs.state(), bs0));
      }
    }
    for (double dt : {0.0, -1e-3, kNaN, kInf}) {
      CHECK(fv.step(0.252, kQ, kQd, kRef, dt, tau) == Status::invalid_dt);
      CHECK(same(fv.state(), fv0));
      CHECK(bs.step(0.252, kQ, kQd, kRef, dt, tau) == Status::invalid_dt);
      CHECK(same(bs.state(), bs0));
    }
  }
}

TEST_CASE("measurement_fault names the first bad field") {
  armctl::SafetyParams s = scenario_safety(50.0);
  Status st;
  Vec2 q = kQ;
  CHECK(armctl::measurement_fault(s, 0.1, q, kQd, kRef, st) == nullptr);
  CHECK(st == Status::ok);
  q(1) = 4.5;
  CHECK(std::string(armctl::measurement_fault(s, 0.1, q, kQd, kRef, st)) == "q");
  CHECK(st == Status::out_of_range_input);
  // NaN anywhere wins over an earlier out-of-range field.
  ReferenceSample r = kRef;
  r.xd_dot(0) = kNaN;
  CHECK(std::string(armctl::measurement_fault(s, 0.1, q, kQd, r, st)) == "reference.xd_dot");
  CHECK(st == Status::non_finite_input);
  CHECK(std::string(armctl::measurement_fault(s, -0.1, kQ, kQd, kRef, st)) == "t");
  s.q_max(0) = -5.0;
  CHECK(std::string(armctl::invalid_field(s)) == "q_max");
  FVParams<7> p;
  p.safety.tau_max(1) = 0.0;
  CHECK(std::string(armctl::invalid_field(p)) == "safety");
  p = FVParams<7>{};
  p.a_min = 1.0;
  p.a_max = 0.0;
  CHECK(std::string(armctl::invalid_field(p)) == "a_max");
  p = FVParams<7>{};
  p.observer.bandwidth = 0.0;
  CHECK(std::string(armctl::invalid_field(p)) == "observer");
  CHECK(armctl::invalid_field(FVParams<7>::hardened(1e-3)) == nullptr);
}

TEST_CASE("torque limits: clamped per joint, adaptation frozen while saturated") {
  for (bool freeze : {true, false}) {
    FVParams<7> p;
    p.safety.tau_max = Vec2(1.0, 1e9);  // joint 1 saturates at the initial error, joint 2 not
    p.safety.freeze_on_saturation = freeze;
    FVController<7> fv(p);
    FVController<7> free_fv;  // same law without limits
    BacksteppingParams<7> bp;
    bp.safety = p.safety;
    BacksteppingController<7> bs(bp);
    BacksteppingController<7> free_bs;
    Vec2 tau, tau_free;
    const armctl::FVState fv0 = fv.state();
    const armctl::BacksteppingState<7> bs0 = bs.state();
    REQUIRE(fv.step(0.25, kQ, kQd, kRef, 1e-3, tau) == Status::ok);
    REQUIRE(free_fv.step(0.25, kQ, kQd, kRef, 1e-3, tau_free) == Status::ok);
    REQUIRE(std::abs(tau_free(0)) > 1.0);
    CHECK(std::abs(tau(0)) == 1.0);
    CHECK(tau(0) == (tau_free(0) > 0 ? 1.0 : -1.0));
    CHECK(same(tau(1), tau_free(1)));
    CHECK(fv.output().saturated);
    CHECK(same(fv.state().last_tau, tau));
    if (freeze) {
      CHECK(same(fv.state().a_hat, fv0.a_hat));
      CHECK(same(fv.state().theta_hat, fv0.theta_hat));
    } else {
      CHECK(same(fv.state().a_hat, free_fv.state().a_hat));
      CHECK(same(fv.state().theta_hat, free_fv.state().theta_hat));
      CHECK(fv.state().a_hat != fv0.a_hat);
    }
    REQUIRE(bs.step(0.25, kQ, kQd, kRef, 1e-3, tau) == Status::ok);
    REQUIRE(free_bs.step(0.25, kQ, kQd, kRef, 1e-3, tau_free) == Status::ok);
    CHECK(std::abs(tau(0)) <= 1.0);
    CHECK(bs.output().saturated);
    if (freeze) {
      CHECK(same(bs.state().theta_hat, bs0.theta_hat));
      CHECK((bs.state().W_hat.array() == bs0.W_hat.array()).all());
    } else {
      CHECK(same(bs.state().theta_hat, free_bs.state().theta_hat));
      CHECK((bs.state().W_hat.array() == free_bs.state().W_hat.array()).all());
    }
  }
}

TEST_CASE("bounded adaptation: projection, leakage, o floor and gain cap do what they say") {
  FVParams<7> p;
  p.a_max = 0.6;
  p.theta_max = 0.55;
  p.o_min = 0.3;
  FVController<7> fv(p);
  const armctl::SinusoidReference ref;
  Vec2 tau;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 1e-3;
    REQUIRE(fv.step(t, Vec2(0.5, -0.5), Vec2(0.0, 0.0), ref.sample(t), 1e-3, tau) == Status::ok);
    CHECK(fv.state().a_hat <= 0.6);
    CHECK(fv.state().theta_hat <= 0.55);
    CHECK(fv.output().o >= 0.3);
  }
  CHECK(fv.state().a_hat == 0.6);  // the constant error keeps pushing: the bound binds
  // Leakage with zero error: θ̂ decays by (1 − dt σ) per step.
  FVParams<7> l;
  l.sigma_a = 2.0;
  l.sigma_theta = 3.0;
  FVController<7> leak(l);
  const ReferenceSample r = ref.sample(0.0);
  REQUIRE(leak.step(0.0, r.xd, r.xd_dot, r, 1e-2, tau) == Status::ok);
  CHECK(leak.state().a_hat == doctest::Approx(0.5 * (1.0 - 2e-2)).epsilon(1e-14));
  CHECK(leak.state().theta_hat == doctest::Approx(0.5 * (1.0 - 3e-2)).epsilon(1e-14));
  // Gain cap: (2θ̂² + â²φ²)/o ≤ robust_gain_max at every step.
  FVParams<7> g;
  g.robust_gain_max = 2.0;
  FVController<7> cap(g);
  for (int k = 0; k < 5000; ++k) {
    const double t = k * 1e-3;
    const double a = cap.state().a_hat, th = cap.state().theta_hat;
    REQUIRE(cap.step(t, Vec2(0.5, -0.5), Vec2(0.0, 0.0), ref.sample(t), 1e-3, tau) == Status::ok);
    const auto& o = cap.output();
    CHECK((2.0 * th * th + a * a * o.phi * o.phi) / o.o <= 2.0 * (1.0 + 1e-12));
  }
  // Backstepping: box and ball projections of Ŵ.
  for (auto proj : {armctl::WeightProjection::box, armctl::WeightProjection::ball}) {
    BacksteppingParams<7> bp;
    bp.W_projection = proj;
    bp.W_bound = 0.05;
    bp.theta_max = 0.01;
    BacksteppingController<7> bs(bp);
    for (int k = 0; k < 5000; ++k) {
      const double t = k * 1e-3;
      REQUIRE(bs.step(t, Vec2(0.5, -0.5), Vec2(0.0, 0.0), ref.sample(t), 1e-3, tau) == Status::ok);
      if (proj == armctl::WeightProjection::box)
        CHECK(bs.state().W_hat.cwiseAbs().maxCoeff() <= 0.05);
      else
        CHECK(bs.state().W_hat.norm() <= 0.05 * (1.0 + 1e-12));
      CHECK(bs.state().theta_hat <= 0.01);
    }
  }
}

TEST_CASE("disturbance observer: recovers a constant disturbance on the nominal plant") {
  // Plant = the nominal model plus a constant torque disturbance d: the observer must find d.
  FVParams<7> p;
  p.nominal = armctl::ArmParams{};  // exact model, so d is the only mismatch
  p.observer.enabled = true;
  p.observer.bandwidth = 30.0;
  FVController<7> fv(p);
  armctl::DisturbanceParams dist;
  dist.F.setZero();
  dist.fd_amplitude.setZero();
  const Vec2 d(1.5, -0.7);
  const armctl::SinusoidReference ref;
  Vec2 q(0.3, 0.7), qd(0.0, 0.0), om = dist.omega0, tau;
  const double dt = 1e-3;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * dt;
    REQUIRE(fv.step(t, q, qd, ref.sample(t), dt, tau) == Status::ok);
    const Vec2 applied = tau - d;  // τ − d enters the plant: M q̈ + C q̇ + G = τ − d
    for (int i = 0; i < 4; ++i) armctl::rk4_step(armctl::ArmParams{}, dist, t + i * dt / 4, dt / 4,
                                                 applied, q, qd, om);
  }
  CHECK(fv.state().observer.d_hat(0) == doctest::Approx(d(0)).epsilon(1e-3));
  CHECK(fv.state().observer.d_hat(1) == doctest::Approx(d(1)).epsilon(1e-3));
}

TEST_CASE("the step path never allocates, with every option on") {
  FVParams<7> p = FVParams<7>::hardened(1e-3);
  p.safety = scenario_safety(5.0);
  FVController<7> fv(p);
  BacksteppingParams<7> bp;
  bp.observer.enabled = true;
  bp.W_projection = armctl::WeightProjection::ball;
  bp.W_bound = 1.0;
  bp.safety = scenario_safety(5.0);
  BacksteppingController<7> bs(bp);
  const armctl::SinusoidReference ref;
  Vec2 q(0.3, 0.7), qd(0.0, 0.0), tau;
  int ok = 0;
  const long before = g_allocations.load();
  for (int k = 0; k < 20000; ++k) {
    const double t = k * 1e-3;
    ReferenceSample r = ref.sample(t);
    if (k % 97 == 0) r.xd(0) = kNaN;  // the failure path too
    ok += fv.step(t, q, qd, r, 1e-3, tau) == Status::ok;
    ok += bs.step(t, q, qd, r, 1e-3, tau) == Status::ok;
    q = Vec2(std::sin(t), std::cos(t));
  }
  const long after = g_allocations.load();
  CHECK(after == before);
  CHECK(ok > 39000);
  // The counter does count (so a zero above means something).
  auto* probe = new double(1.0);
  CHECK(g_allocations.load() == after + 1);
  delete probe;
}

TEST_CASE("a million steps with 1 in 1000 bad samples: always finite, estimates as if skipped") {
  // Controller A sees the closed-loop measurements with bad samples inserted at random
  // (1 in 1000: NaN/Inf/out-of-range in t, q, q̇ or the reference); controller B sees the same
  // run without them. A must return finite torques on every sample and, after every good
  // sample, hold exactly (bitwise) B's state; the plant is driven by B's torque.
  const double dt = 1e-3;
  FVParams<7> p = FVParams<7>::hardened(dt);
  p.safety = scenario_safety(50.0);
  p.safety.fault_torque = armctl::FaultTorque::last_good;
  FVController<7> a(p), b(p);
  const armctl::ArmParams arm;
  const armctl::DisturbanceParams dist;
  const armctl::SinusoidReference ref;
  std::mt19937_64 rng(20251212);
  Vec2 q(0.3, 0.7), qd(0.0, 0.0), om = dist.omega0, ta, tb;
  long bad_samples = 0, mismatches = 0, non_finite = 0;
  const long n = 1000000;
  for (long k = 0; k < n; ++k) {
    const double t = double(k) * dt;
    const ReferenceSample r = ref.sample(t);
    if (rng() % 1000 == 0) {
      double tt = t;
      Vec2 qq = q, qqd = qd;
      ReferenceSample rr = r;
      corrupt(int(rng() % 11), tt, qq, qqd, rr, rng);
      ++bad_samples;
      const Status s = a.step(tt, qq, qqd, rr, dt, ta);
      if (s == Status::ok) ++mismatches;
      if (!armctl::all_finite(ta) || !std::isfinite(a.state().a_hat) ||
          !std::isfinite(a.state().theta_hat))
        ++non_finite;
    }
    const Status sa = a.step(t, q, qd, r, dt, ta);
    const Status sb = b.step(t, q, qd, r, dt, tb);
    if (sa != Status::ok || sb != Status::ok || !same(ta, tb) || !same(a.state(), b.state()))
      ++mismatches;
    if (!armctl::all_finite(ta) || !std::isfinite(a.state().a_hat) ||
        !std::isfinite(a.state().theta_hat) || !armctl::all_finite(a.state().observer.d_hat))
      ++non_finite;
    rk4_step(arm, dist, t, dt, tb, q, qd, om);  // one RK4 step per period keeps this quick
  }
  std::printf("[injection] %ld steps, %ld bad samples, %ld mismatches, %ld non-finite; "
              "a_hat = %.6f, theta_hat = %.6f\n",
              n, bad_samples, mismatches, non_finite, a.state().a_hat, a.state().theta_hat);
  CHECK(bad_samples > 800);
  CHECK(bad_samples < 1200);
  CHECK(mismatches == 0);
  CHECK(non_finite == 0);
  CHECK(same(a.state(), b.state()));
}

// ---------------------------------------------------------------------------------------------
// The must-hold numbers of docs/REALTIME.md (paper's scenario, 120 s). ~10 s; `ctest -E
// scenario` skips them (scripts/sanitize.sh does).
// ---------------------------------------------------------------------------------------------
TEST_SUITE("scenario") {
  TEST_CASE("hardened FV at 1 kHz: bounded, <= 50 N m, better than backstepping, <= 5 mrad") {
    const double dt = 1e-3;
    const Metrics mb = scenario("backstepping", BacksteppingController<7>{}, dt);
    const Metrics mh = scenario("FV hardened", FVController<7>(FVParams<7>::hardened(dt)), dt);
    FVParams<7> no_obs = FVParams<7>::hardened(dt);
    no_obs.observer.enabled = false;
    const Metrics mn = scenario("FV hardened, observer off", FVController<7>(no_obs), dt);
    BacksteppingParams<7> bpo;
    bpo.observer.enabled = true;
    scenario("backstepping + observer", BacksteppingController<7>(bpo), dt);
    REQUIRE(mh.status == Status::ok);
    CHECK(mh.finite);
    CHECK(mh.est_max <= armctl::kHardenedEstimateMax);
    CHECK(mh.tau_max <= 50.0);
    CHECK(mh.e_max[0] <= mb.e_max[0]);
    CHECK(mh.e_max[1] <= mb.e_max[1]);
    CHECK(mh.e_max[0] <= 0.005);  // the stretch goal
    CHECK(mh.e_max[1] <= 0.005);
    // Within 1.5x of what this run measures today, both sides (measured: max|e| 0.00037,
    // 0.00012 rad; max|tau| 28.4 N m; largest estimate 0.690).
    check_band(mh, {{0.00025, 0.00056}, {0.00008, 0.00018}, {19.0, 42.6}, {0.46, 1.04}});
    // Without the observer the estimates stay bounded too (the precision does not: REALTIME.md).
    CHECK(mn.status == Status::ok);
    CHECK(mn.est_max <= armctl::kHardenedEstimateMax);
    CHECK(mn.tau_max <= 50.0);
  }

  TEST_CASE("hardened FV at 10 kHz: no worse than 2x the unhardened FV at 10 kHz") {
    const double dt = 1e-4;
    const Metrics mp = scenario("FV as designed", FVController<7>{}, dt);
    const Metrics mh = scenario("FV hardened", FVController<7>(FVParams<7>::hardened(dt)), dt);
    REQUIRE(mh.status == Status::ok);
    CHECK(mh.e_max[0] <= 2.0 * mp.e_max[0]);
    CHECK(mh.e_max[1] <= 2.0 * mp.e_max[1]);
    // Against the 20 s numbers DESIGN.md's first runs quote for the unhardened FV at 10 kHz, too.
    CHECK(mh.e_max[0] <= 2.0 * 0.0023);
    CHECK(mh.e_max[1] <= 2.0 * 0.0017);
    CHECK(mh.tau_max <= 50.0);
    // Within 1.5x of what this run measures today, both sides (measured: max|e| 0.00011,
    // 0.00002 rad, printed to 5 decimals; max|tau| 28.4 N m; largest estimate 0.654).
    check_band(mh, {{0.00007, 0.00017}, {0.00001, 0.0000375}, {19.0, 42.6}, {0.44, 0.98}});
  }
}
