// test_core.cpp — doctest tests of the core: the step functions and the simulator loop
// allocate nothing (Eigen's EIGEN_RUNTIME_NO_MALLOC with set_is_malloc_allowed(false), plus a
// counting global operator new: NoAllocRegion of no_alloc_region.hpp, which also says why
// eigen_assert is redefined); non-finite inputs return the right Status, set τ = 0 and leave
// the adaptive state bit for bit unchanged; model values that tests/test_model_core.py checks
// too (hand-computed from Table 1).
// First: it defines eigen_assert before any Eigen header (and the counting operator new).
#include "no_alloc_region.hpp"

#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "armctl/armctl.hpp"

namespace {

using armctl::ReferenceSample;
using armctl::Status;
using armctl::Vec2;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
template <typename D>
bool same_bits_m(const Eigen::MatrixBase<D>& a, const Eigen::MatrixBase<D>& b) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = a.derived().coeff(i), y = b.derived().coeff(i);
    if (std::memcmp(&x, &y, sizeof x) != 0) return false;
  }
  return true;
}

// A pseudo-measurement near the paper's reference: keeps the loop in a realistic regime.
struct Measurements {
  std::mt19937_64 rng{12345};
  std::normal_distribution<double> n{0.0, 0.2};
  armctl::SinusoidReference traj{};
  void at(double t, Vec2& q, Vec2& qd, ReferenceSample& r) {
    r = traj.sample(t);
    q = r.xd + Vec2(n(rng), n(rng));
    qd = r.xd_dot + Vec2(n(rng), n(rng));
  }
};

template <class Ctrl>
long steps_allocations(Ctrl& ctrl, int steps, double dt) {
  Measurements m;
  Vec2 q, qd, tau;
  ReferenceSample r;
  int bad = 0;
  NoAllocRegion region;
  for (int k = 0; k < steps; ++k) {
    m.at(k * dt, q, qd, r);
    if (ctrl.step(k * dt, q, qd, r, dt, tau) != Status::ok) ++bad;
  }
  // the failure paths too
  if (ctrl.step(kNaN, q, qd, r, dt, tau) == Status::ok) ++bad;
  if (ctrl.step(0.0, q, qd, r, -1.0, tau) == Status::ok) ++bad;
  const long n = region.count();
  CHECK(bad == 0);
  return n;
}

template <int N>
void check_step_allocations() {
  CAPTURE(N);
  armctl::BacksteppingController<N> bs;
  CHECK(steps_allocations(bs, 5000, 1e-3) == 0);
  for (auto law : {armctl::AdaptiveLaw::consistent, armctl::AdaptiveLaw::printed}) {
    armctl::FVParams<N> p;
    p.adaptive_law = law;
    armctl::FVController<N> fv(p);
    CHECK(steps_allocations(fv, 5000, 1e-4) == 0);
  }
}

// Owned storage for simulate_into, allocated before the no-malloc region.
struct Storage {
  Eigen::VectorXd t;
  armctl::RowMat2 q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu;
  armctl::RowMatX internals;
  armctl::SimOutputView view;
  Storage(std::int64_t rows, int k) {
    using M2 = armctl::SimOutputView::Map2;
    t.resize(rows);
    new (&view.t) armctl::SimOutputView::MapV(t.data(), rows);
    // Each (rows, 2) array and the view's map of it, in SimOutputView's order.
    const std::pair<armctl::RowMat2*, M2*> pairs[] = {
        {&q, &view.q},   {&qd, &view.qd},         {&omega, &view.omega},
        {&xd, &view.xd}, {&xd_dot, &view.xd_dot}, {&xd_ddot, &view.xd_ddot},
        {&tau, &view.tau}, {&f, &view.f},         {&mu, &view.mu}};
    for (const auto& [array, map] : pairs) {
      array->resize(rows, 2);
      new (map) M2(array->data(), rows, 2);
    }
    internals.resize(rows, k);
    new (&view.internals) armctl::SimOutputView::MapX(internals.data(), rows, k);
  }
};

template <class Ctrl>
void check_simulate_allocations(Ctrl& ctrl, double dt, double duration) {
  armctl::SimSettings set;
  set.dt = dt;
  set.duration = duration;
  Storage s(armctl::n_periods(set) + 1, Ctrl::Output::kInternals);
  const armctl::ArmParams arm{};
  const armctl::DisturbanceParams dist{};
  const armctl::SinusoidReference traj{};
  armctl::SimStatus st;
  long n;
  {
    NoAllocRegion region;
    st = armctl::simulate_into(arm, dist, traj, ctrl, set, s.view);
    n = region.count();
  }
  CHECK(st.status == Status::ok);
  CHECK(st.rows == armctl::n_periods(set) + 1);
  CHECK(n == 0);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST_CASE("the allocation hook and Eigen's no-malloc guard are live") {
  const long before = g_allocations.load();
  std::vector<int>* v = new std::vector<int>(100);
  delete v;
  CHECK(g_allocations.load() - before >= 1);  // the counter sees operator new
  Eigen::VectorXd x(10);               // allowed outside a region
  CHECK(x.size() == 10);
  CHECK(Eigen::internal::is_malloc_allowed());
  long n;
  {
    NoAllocRegion region;
    Eigen::VectorXd y(1000);  // refused by Eigen's guard inside a region: counted
    y.setZero();
    n = region.count();
  }
  CHECK(n >= 1);
  CHECK(Eigen::internal::is_malloc_allowed());
  {
    NoAllocRegion region;
    Eigen::Matrix<double, 8, 8> z = Eigen::Matrix<double, 8, 8>::Identity();  // fixed: no heap
    CHECK(z.trace() == 8.0);
    CHECK(region.count() == 0);
  }
}

TEST_CASE("controller steps allocate nothing (several N, both controllers, both FV laws)") {
  check_step_allocations<3>();
  check_step_allocations<7>();
  check_step_allocations<16>();
  check_step_allocations<128>();
}

TEST_CASE("the simulate_into loop allocates nothing") {
  armctl::BacksteppingController<7> bs;
  check_simulate_allocations(bs, 1e-3, 2.0);
  armctl::FVController<7> fv;
  check_simulate_allocations(fv, 1e-4, 0.5);
  armctl::BacksteppingController<64> bs64;
  check_simulate_allocations(bs64, 1e-3, 0.5);
  armctl::ZeroController zero;
  check_simulate_allocations(zero, 1e-3, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Non-finite inputs: the right Status, τ = 0, the state bit for bit unchanged.
// ---------------------------------------------------------------------------------------------
namespace {

struct Input {
  double t = 1.3;
  Vec2 q = Vec2(0.2, 0.9), qd = Vec2(-0.4, 0.7);
  ReferenceSample ref = armctl::SinusoidReference{}.sample(1.3);
  double dt = 1e-3;
};

// Every way of putting `bad` into one input field; calls f(input, expected status, label).
template <class F>
void for_each_bad_input(double bad, F f) {
  {
    Input in;
    in.t = bad;
    f(in, Status::non_finite_input, "t");
  }
  for (int i = 0; i < 2; ++i) {
    Input a, b;
    a.q(i) = bad;
    f(a, Status::non_finite_input, "q");
    b.qd(i) = bad;
    f(b, Status::non_finite_input, "qd");
    Input c, d, e;
    c.ref.xd(i) = bad;
    f(c, Status::non_finite_input, "reference.xd");
    d.ref.xd_dot(i) = bad;
    f(d, Status::non_finite_input, "reference.xd_dot");
    e.ref.xd_ddot(i) = bad;
    f(e, Status::non_finite_input, "reference.xd_ddot");
  }
  Input g;
  g.dt = bad;
  f(g, Status::invalid_dt, "dt");
}

// Makes the controller's state non-trivial (a few good steps), so "unchanged" means something.
template <class Ctrl>
void warm_up(Ctrl& c) {
  Measurements m;
  Vec2 q, qd, tau;
  ReferenceSample r;
  for (int k = 0; k < 50; ++k) {
    m.at(k * 1e-3, q, qd, r);
    REQUIRE(c.step(k * 1e-3, q, qd, r, 1e-3, tau) == Status::ok);
  }
}

}  // namespace

TEST_CASE("backstepping: non-finite input -> status, tau = 0, state unchanged") {
  armctl::BacksteppingController<7> c;
  warm_up(c);
  for (double bad : {kNaN, kInf, -kInf}) {
    for_each_bad_input(bad, [&](const Input& in, Status want, const char* field) {
      CAPTURE(field);
      CAPTURE(bad);
      const auto before = c.state();
      Vec2 tau(5.0, 5.0);
      const Status s = c.step(in.t, in.q, in.qd, in.ref, in.dt, tau);
      CHECK(s == want);
      CHECK(tau(0) == 0.0);
      CHECK(tau(1) == 0.0);
      CHECK(same_bits_m(c.state().W_hat, before.W_hat));
      CHECK(same_bits(c.state().theta_hat, before.theta_hat));
    });
  }
  for (double dt : {0.0, -1e-3}) {
    const auto before = c.state();
    Vec2 tau(1.0, 1.0);
    const Input in;
    CHECK(c.step(in.t, in.q, in.qd, in.ref, dt, tau) == Status::invalid_dt);
    CHECK(tau.isZero(0.0));
    CHECK(same_bits_m(c.state().W_hat, before.W_hat));
  }
  // a good step after the rejected ones works and changes the state
  const Input in;
  Vec2 tau;
  const double th = c.state().theta_hat;
  CHECK(c.step(in.t, in.q, in.qd, in.ref, in.dt, tau) == Status::ok);
  CHECK(c.state().theta_hat != th);
}

TEST_CASE("FV: non-finite input -> status, tau = 0, state unchanged") {
  for (auto law : {armctl::AdaptiveLaw::consistent, armctl::AdaptiveLaw::printed}) {
    armctl::FVParams<7> p;
    p.adaptive_law = law;
    armctl::FVController<7> c(p);
    warm_up(c);
    for (double bad : {kNaN, kInf, -kInf}) {
      for_each_bad_input(bad, [&](const Input& in, Status want, const char* field) {
        CAPTURE(field);
        CAPTURE(bad);
        const armctl::FVState before = c.state();
        Vec2 tau(5.0, 5.0);
        CHECK(c.step(in.t, in.q, in.qd, in.ref, in.dt, tau) == want);
        CHECK(tau(0) == 0.0);
        CHECK(tau(1) == 0.0);
        CHECK(same_bits(c.state().a_hat, before.a_hat));
        CHECK(same_bits(c.state().theta_hat, before.theta_hat));
      });
    }
  }
}

TEST_CASE("zero controller: tau = 0 always, the skeleton's statuses for bad input") {
  armctl::ZeroController z;
  for (double bad : {kNaN, kInf, -kInf}) {
    for_each_bad_input(bad, [&](const Input& in, Status want, const char* field) {
      CAPTURE(field);
      CAPTURE(bad);
      Vec2 tau(5.0, 5.0);
      CHECK(z.step(in.t, in.q, in.qd, in.ref, in.dt, tau) == want);
      CHECK(tau.isZero(0.0));
    });
  }
  const Input in;
  Vec2 tau(5.0, 5.0);
  CHECK(z.step(in.t, in.q, in.qd, in.ref, in.dt, tau) == Status::ok);
  CHECK(tau.isZero(0.0));
  // far outside any range: the zero controller checks finiteness only (its safety is off)
  CHECK(z.step(in.t, Vec2(1e6, -1e6), Vec2(1e9, 0.0), in.ref, in.dt, tau) == Status::ok);
  CHECK(armctl::ZeroController::kInternalGroups == 0);
  CHECK(std::string(armctl::ZeroController::internal_name(0)).empty());
  CHECK(armctl::ZeroController::internal_width(0) == 0);
  CHECK(z.lumped_uncertainty(armctl::ArmParams{}, in.t, in.q, in.qd, in.ref).isZero(0.0));
}

TEST_CASE("controller internals: names and widths cover Output::kInternals, none out of range") {
  auto check = [](auto tag) {
    using C = decltype(tag);
    int width = 0;
    for (int g = 0; g < C::kInternalGroups; ++g) {
      CHECK(std::string(C::internal_name(g)).size() > 0);
      width += C::internal_width(g);
    }
    CHECK(width == C::Output::kInternals);
    CHECK(std::string(C::internal_name(C::kInternalGroups)).empty());
    CHECK(std::string(C::internal_name(-1)).empty());
  };
  check(armctl::FVController<7>{});
  check(armctl::BacksteppingController<7>{});
  check(armctl::PDController{});
  check(armctl::ComputedTorqueController{});
  check(armctl::ZeroController{});
}

TEST_CASE("a non-finite result is refused: non_finite_output, tau = 0, state unchanged") {
  armctl::BacksteppingParams<7> p;
  p.r2 = 1e308;  // k2 z2 overflows
  armctl::BacksteppingController<7> c(p);
  const Input in;
  const auto before = c.state();
  Vec2 tau(3.0, 3.0);
  CHECK(c.step(in.t, in.q, in.qd, in.ref, in.dt, tau) == Status::non_finite_output);
  CHECK(tau.isZero(0.0));
  CHECK(same_bits_m(c.state().W_hat, before.W_hat));
  CHECK(same_bits(c.state().theta_hat, before.theta_hat));

  armctl::FVParams<7> fp;
  fp.r1 = 1e308;
  armctl::FVController<7> fv(fp);
  const armctl::FVState fb = fv.state();
  CHECK(fv.step(in.t, in.q, in.qd, in.ref, in.dt, tau) == Status::non_finite_output);
  CHECK(tau.isZero(0.0));
  CHECK(same_bits(fv.state().a_hat, fb.a_hat));
  CHECK(same_bits(fv.state().theta_hat, fb.theta_hat));
}

TEST_CASE("simulator stopping rule: failed_step = k, rows 0..k-1") {
  armctl::BacksteppingParams<7> p;
  p.r2 = 1e308;
  armctl::BacksteppingController<7> c(p);
  armctl::SimSettings set;
  set.duration = 0.1;
  const auto r = armctl::simulate(armctl::ArmParams{}, armctl::DisturbanceParams{},
                                  armctl::SinusoidReference{}, c, set);
  CHECK(r.status.status == Status::non_finite_output);
  CHECK(r.status.failed_step == 0);
  CHECK(r.status.rows == 0);
}

// ---------------------------------------------------------------------------------------------
// Model values (Table 1, lc = l/2), hand-computed; tests/test_model_core.py checks the same
// numbers for both implementations.
// ---------------------------------------------------------------------------------------------
TEST_CASE("model values at known configurations") {
  const armctl::ArmParams a{};
  const double tol = 1e-14;
  // q = (0, 0): M11 = m1 lc1² + m2 (l1 + lc2)² + I1 + I2, M12 = m2 (lc2² + l1 lc2) + I2
  const armctl::Mat2 M0 = armctl::inertia(a, Vec2(0.0, 0.0));
  CHECK(M0(0, 0) == doctest::Approx(0.35969125).epsilon(tol));
  CHECK(M0(0, 1) == doctest::Approx(0.08695375).epsilon(tol));
  CHECK(M0(1, 0) == M0(0, 1));
  CHECK(M0(1, 1) == doctest::Approx(0.04084125).epsilon(tol));
  // q2 = π/2: the coupling terms vanish
  const armctl::Mat2 M1 = armctl::inertia(a, Vec2(0.4, 1.5707963267948966));
  CHECK(M1(0, 0) == doctest::Approx(0.26746625).epsilon(tol));
  CHECK(M1(0, 1) == doctest::Approx(0.04084125).epsilon(tol));
  // C at q2 = π/2, q̇ = (1, 2): h = m2 l1 lc2 = 0.0461125
  const armctl::Mat2 C = armctl::coriolis(a, Vec2(0.4, 1.5707963267948966), Vec2(1.0, 2.0));
  CHECK(C(0, 0) == doctest::Approx(-0.092225).epsilon(tol));
  CHECK(C(0, 1) == doctest::Approx(-0.1383375).epsilon(tol));
  CHECK(C(1, 0) == doctest::Approx(0.0461125).epsilon(tol));
  CHECK(C(1, 1) == 0.0);
  // G at q = 0: G1 = (m1 lc1 + m2 l1 + m2 lc2) g, G2 = m2 lc2 g (corrected G1: m1 lc1)
  const Vec2 G = armctl::gravity(a, Vec2(0.0, 0.0));
  CHECK(G(0) == doctest::Approx(7.63665).epsilon(tol));
  CHECK(G(1) == doctest::Approx(1.29115).epsilon(tol));
  // P at q = (π/2, 0): both links vertical
  CHECK(armctl::potential_energy(a, Vec2(1.5707963267948966, 0.0)) ==
        doctest::Approx(7.63665).epsilon(tol));
  // the nominal model is exactly 0.6 of the parameters
  const armctl::ArmParams n = armctl::nominal(a, 0.6);
  CHECK(n.m1 == 0.6 * a.m1);
  CHECK(n.I2 == 0.6 * a.I2);
  CHECK(n.l1 == a.l1);
  // disturbance at t = 0 with ω(0) = [1, 1]: F ω + f_d(0) = [30, 11 + 0.1]
  const Vec2 f = armctl::disturbance(armctl::DisturbanceParams{}, 0.0, Vec2(1.0, 1.0));
  CHECK(f(0) == doctest::Approx(30.0).epsilon(tol));
  CHECK(f(1) == doctest::Approx(11.1).epsilon(tol));
}
