// test_semantics.cpp — the control laws against the paper, with no other implementation in the
// loop. Every expected value here is written out from the paper's equations (or from the
// documented real-time options) in this file: the arm model of sec. 2.1, the Gaussian RBF of
// sec. 2.2, the backstepping law (7), (9), the FV law (19) in both adaptive-law forms, the
// leakage / projection / o-floor / gain-cap options, the momentum observer, the safety layer and
// the two baselines. None of them calls the header it checks except to run the step itself.
// On top of the one-step checks: properties the theory implies (estimates non-decreasing without
// leakage, each robust term opposing its error, Lemma 2: Ṁ − 2C skew-symmetric, G = ∂P/∂q) and
// closed loops of the paper's scenario with lower as well as upper bounds on the estimates.
//
// This suite alone (CTest, no Python) catches a sign flip of either adaptive law of either
// controller and a dropped σ1 leakage.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armctl/armctl.hpp"
#include "paper_loop.hpp"

namespace {

using armctl::ArmParams;
using armctl::Mat2;
using armctl::ReferenceSample;
using armctl::Status;
using armctl::Vec2;

// ------------------------------------------------------------------------------------------
// The paper's model (sec. 2.1, with G1's erratum m1·lc1), written out independently.
// ------------------------------------------------------------------------------------------
Mat2 paper_M(const ArmParams& a, const Vec2& q) {
  const double c2 = std::cos(q(1));
  Mat2 M;
  M(0, 0) = a.m1 * a.lc1 * a.lc1 + a.m2 * (a.l1 * a.l1 + a.lc2 * a.lc2 + 2 * a.l1 * a.lc2 * c2) +
            a.I1 + a.I2;
  M(0, 1) = M(1, 0) = a.m2 * (a.lc2 * a.lc2 + a.l1 * a.lc2 * c2) + a.I2;
  M(1, 1) = a.m2 * a.lc2 * a.lc2 + a.I2;
  return M;
}
Mat2 paper_C(const ArmParams& a, const Vec2& q, const Vec2& qd) {
  const double h = a.m2 * a.l1 * a.lc2 * std::sin(q(1));
  Mat2 C;
  C << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0.0;
  return C;
}
Vec2 paper_G(const ArmParams& a, const Vec2& q) {
  const double g12 = a.m2 * a.lc2 * a.g * std::cos(q(0) + q(1));
  return Vec2((a.m1 * a.lc1 + a.m2 * a.l1) * a.g * std::cos(q(0)) + g12, g12);
}
double paper_P(const ArmParams& a, const Vec2& q) {
  return (a.m1 * a.lc1 + a.m2 * a.l1) * a.g * std::sin(q(0)) +
         a.m2 * a.lc2 * a.g * std::sin(q(0) + q(1));
}
ArmParams scaled(ArmParams a, double f) {  // "60 % of M, C, G known": masses, inertias × f
  a.m1 *= f;
  a.m2 *= f;
  a.I1 *= f;
  a.I2 *= f;
  return a;
}

// Gaussian RBF of sec. 2.2 (erratum: exp(−‖x − c‖²/(2b²))), default centres −1.5 + 3j/(N−1) in
// every coordinate, widths 2.
template <int N, int In>
Eigen::Matrix<double, N, 1> paper_S(const Eigen::Matrix<double, In, 1>& x) {
  Eigen::Matrix<double, N, 1> S;
  for (int j = 0; j < N; ++j) {
    const double c = -1.5 + 3.0 * j / (N - 1);
    double d2 = 0.0;
    for (int i = 0; i < In; ++i) d2 += (x(i) - c) * (x(i) - c);
    S(j) = std::exp(-d2 / (2.0 * 2.0 * 2.0));
  }
  return S;
}

bool close(double a, double b, double rel = 1e-11) {
  return std::abs(a - b) <= rel * std::max({1.0, std::abs(a), std::abs(b)});
}
bool close(const Vec2& a, const Vec2& b, double rel = 1e-11) {
  return close(a(0), b(0), rel) && close(a(1), b(1), rel);
}

// A hand-set operating point away from the reference (all terms of the laws active).
const double kT = 0.4;
const Vec2 kQ(0.3, 0.7), kQd(0.25, -0.6);
ReferenceSample kRef() {
  ReferenceSample r;
  r.xd = Vec2(std::sin(kT), std::cos(kT));  // x_d = [sin t, cos t] (sec. 4)
  r.xd_dot = Vec2(std::cos(kT), -std::sin(kT));
  r.xd_ddot = Vec2(-std::sin(kT), -std::cos(kT));
  return r;
}

// ------------------------------------------------------------------------------------------
// Expected backstepping step (7), (9), Euler update with the corrected Ŵ̇ = S z2ᵀ − σ1 Ŵ.
// ------------------------------------------------------------------------------------------
struct BsExpect {
  Vec2 tau;
  Eigen::Matrix<double, 7, 2> W;
  double theta;
};
BsExpect expect_bs(const armctl::BacksteppingParams<7>& p, const Eigen::Matrix<double, 7, 2>& W,
                   double theta, const Vec2& q, const Vec2& qd, const ReferenceSample& r,
                   double dt) {
  const double k1 = (1 + 2 * p.r1) / 2, k2 = (1 + 2 * p.r2) / 2;
  const Vec2 z1 = q - r.xd;
  const Vec2 alpha = r.xd_dot - k1 * z1;
  const Vec2 alpha_dot = r.xd_ddot - k1 * (qd - r.xd_dot);
  const Vec2 z2 = qd - alpha;
  Eigen::Matrix<double, 8, 1> Z;
  Z << q, qd, alpha, alpha_dot;
  const Eigen::Matrix<double, 7, 1> S = paper_S<7, 8>(Z);
  const ArmParams nom = scaled(ArmParams{}, 0.6);
  BsExpect e;
  e.tau = -k2 * z2 + paper_C(nom, q, qd) * alpha + paper_G(nom, q) - W.transpose() * S -
          2 * p.kappa * (theta + 0.5) * z2;
  e.W = W + dt * (S * z2.transpose() - p.sigma1 * W);
  e.theta = theta + dt * (2 * p.kappa * z2.dot(z2) - p.sigma2 * theta);
  return e;
}

Eigen::Matrix<double, 7, 2> some_weights() {
  Eigen::Matrix<double, 7, 2> W;
  for (int j = 0; j < 7; ++j) {
    W(j, 0) = 0.3 * std::sin(1.0 + j);
    W(j, 1) = -0.2 * std::cos(2.0 * j);
  }
  return W;
}

// ------------------------------------------------------------------------------------------
// Expected FV step (19) with L = β ė − ẍ_d, for either adaptive-law form.
// ------------------------------------------------------------------------------------------
struct FvExpect {
  Vec2 tau, s;
  double phi, o, a, theta;
};
FvExpect expect_fv(const armctl::FVParams<7>& p, double a, double theta, double t, const Vec2& q,
                   const Vec2& qd, const ReferenceSample& r, double dt, double o_override = -1) {
  const Vec2 e = q - r.xd, ed = qd - r.xd_dot;
  const Vec2 s = p.beta * e + ed;
  const Vec2 L = p.beta * ed - r.xd_ddot;
  Eigen::Matrix<double, 4, 1> x;
  x << q, qd;
  const double phi = paper_S<7, 4>(x).norm() + 1.0;
  const double o = o_override >= 0 ? o_override : p.o0 * std::exp(-p.o_rate * t);
  const double ns = s.norm();
  const ArmParams nom = scaled(ArmParams{}, 0.6);
  const Mat2 C = paper_C(nom, q, qd);
  FvExpect x_;
  x_.tau = -p.r1 * s + C * qd + paper_G(nom, q) - C * s - paper_M(nom, q) * L -
           2 * s * theta * theta / std::sqrt(ns * ns * theta * theta + o * o) -
           s * a * a * phi * phi / std::sqrt(ns * ns * a * a * phi * phi + o * o);
  x_.s = s;
  x_.phi = phi;
  x_.o = o;
  if (p.adaptive_law == armctl::AdaptiveLaw::consistent) {  // θ̂̇ = 2‖s‖, â̇ = ‖s‖φ
    x_.theta = theta + dt * (2 * ns - p.sigma_theta * theta);
    x_.a = a + dt * (ns * phi - p.sigma_a * a);
  } else {  // printed (19): â̇ = 2‖s‖, θ̂̇ = ‖s‖φ
    x_.a = a + dt * (2 * ns - p.sigma_a * a);
    x_.theta = theta + dt * (ns * phi - p.sigma_theta * theta);
  }
  return x_;
}

}  // namespace

// ==========================================================================================
TEST_CASE("model: M, C, G as printed in sec. 2.1 (G1 with m1 lc1), nominal = 60 % of each") {
  const ArmParams a;
  const ArmParams nom = armctl::nominal(a, 0.6);
  for (double q1 : {-1.1, 0.0, 0.3, 2.0}) {
    for (double q2 : {-2.5, 0.0, 0.7, 3.0}) {
      const Vec2 q(q1, q2), qd(0.4 - q1, q2 - 0.9);
      CHECK((armctl::inertia(a, q) - paper_M(a, q)).cwiseAbs().maxCoeff() < 1e-14);
      CHECK((armctl::coriolis(a, q, qd) - paper_C(a, q, qd)).cwiseAbs().maxCoeff() < 1e-14);
      CHECK((armctl::gravity(a, q) - paper_G(a, q)).cwiseAbs().maxCoeff() < 1e-13);
      CHECK((armctl::inertia(nom, q) - 0.6 * paper_M(a, q)).cwiseAbs().maxCoeff() < 1e-14);
      CHECK((armctl::gravity(nom, q) - 0.6 * paper_G(a, q)).cwiseAbs().maxCoeff() < 1e-13);
      // forward dynamics (1): M q̈ = τ − f − C q̇ − G
      const Vec2 tau(1.5, -0.7), f(0.2, 0.3);
      const Vec2 qdd = armctl::forward_dynamics(a, q, qd, tau, f);
      CHECK((paper_M(a, q) * qdd - (tau - f - paper_C(a, q, qd) * qd - paper_G(a, q)))
                .cwiseAbs()
                .maxCoeff() < 1e-12);
    }
  }
}

TEST_CASE("Lemma 2: Ṁ − 2C is skew-symmetric; G = ∂P/∂q") {
  const ArmParams a;
  for (double q2 : {-2.0, 0.4, 1.3}) {
    const Vec2 q(0.5, q2), qd(0.8, -1.7);
    const double h = 1e-6;
    const Mat2 Mdot = (armctl::inertia(a, Vec2(q + h * qd)) - armctl::inertia(a, Vec2(q - h * qd))) /
                      (2 * h);
    const Mat2 K = Mdot - 2.0 * armctl::coriolis(a, q, qd);
    CHECK(std::abs(K(0, 0)) < 1e-8);
    CHECK(std::abs(K(1, 1)) < 1e-8);
    CHECK(std::abs(K(0, 1) + K(1, 0)) < 1e-8);
    CHECK(std::abs(K(0, 1)) > 1e-3);  // not trivially zero
    const Vec2 G = armctl::gravity(a, q);
    for (int i = 0; i < 2; ++i) {
      Vec2 dq = Vec2::Zero();
      dq(i) = h;
      CHECK(std::abs((paper_P(a, q + dq) - paper_P(a, q - dq)) / (2 * h) - G(i)) < 1e-7);
    }
  }
}

TEST_CASE("RBF network: Gaussian exp(−‖x − c‖²/(2b²)) with the default centres and widths") {
  const armctl::RbfNetwork<7, 4> net4;
  const armctl::RbfNetwork<7, 8> net8;
  Eigen::Matrix<double, 4, 1> x4(0.3, -0.7, 1.2, 0.05);
  Eigen::Matrix<double, 8, 1> x8;
  x8 << 0.3, -0.7, 1.2, 0.05, -1.4, 2.2, 0.0, 0.9;
  CHECK((net4.evaluate(x4) - paper_S<7, 4>(x4)).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((net8.evaluate(x8) - paper_S<7, 8>(x8)).cwiseAbs().maxCoeff() < 1e-14);
  // At a centre the node is exactly 1.
  Eigen::Matrix<double, 4, 1> c = Eigen::Matrix<double, 4, 1>::Constant(-1.5 + 3.0 * 2 / 6);
  CHECK(std::abs(net4.evaluate(c)(2) - 1.0) < 1e-15);
}

TEST_CASE("disturbance: f = F ω + [0.1 sin t, 0.1 cos t]; exosystem ω̇ = 𝓜ω by RK4") {
  const armctl::DisturbanceParams d;
  const Vec2 om(0.7, -1.2);
  const double t = 0.9;
  const Vec2 expect(10 * om(0) + 20 * om(1) + 0.1 * std::sin(t), 5 * om(0) + 6 * om(1) +
                                                                   0.1 * std::cos(t));
  CHECK(close(armctl::disturbance(d, t, om), expect, 1e-13));
  // One RK4 period of the plant: ω(t + h) = exp(𝓜 h) ω to RK4 accuracy (𝓜 diagonal).
  const ArmParams a;
  Vec2 q(0.3, 0.7), qd(0.0, 0.0), w = d.omega0;
  const double h = 0.01;
  armctl::rk4_step(a, d, 0.0, h, Vec2(0.0, 0.0), q, qd, w);
  CHECK(std::abs(w(0) - std::exp(-0.5 * h)) < 1e-11);
  CHECK(std::abs(w(1) - std::exp(-0.1 * h)) < 1e-11);
}

TEST_CASE("RK4 period: fourth-order accurate against a fine-step solution of (1)") {
  // Plant (1) with constant τ: one RK4 step of h against 64 steps of h/64 (fourth order: the
  // one-step error falls ~32× when h halves; an Euler or midpoint-weighted step would not).
  const ArmParams a;
  const armctl::DisturbanceParams d;
  const Vec2 tau(3.0, -1.0);
  auto run = [&](double h, int n, Vec2& q, Vec2& qd, Vec2& w) {
    for (int i = 0; i < n; ++i) armctl::rk4_step(a, d, i * h, h, tau, q, qd, w);
  };
  double err[2];
  int idx = 0;
  for (double h : {0.02, 0.01}) {
    Vec2 q(0.3, 0.7), qd(0.5, -0.4), w(1.0, 1.0);
    Vec2 qf = q, qdf = qd, wf = w;
    run(h, 1, q, qd, w);
    run(h / 64, 64, qf, qdf, wf);
    err[idx++] = (qd - qdf).norm() + (q - qf).norm();
  }
  CHECK(err[0] / err[1] > 20.0);  // 2^5 = 32 for the local error of a fourth-order method
  CHECK(err[0] / err[1] < 45.0);
}

// ==========================================================================================
TEST_CASE("backstepping (9): one step from a hand-set state, Ŵ and θ̂ updates with leakage") {
  armctl::BacksteppingParams<7> p;
  armctl::BacksteppingController<7> c(p);
  const Eigen::Matrix<double, 7, 2> W = some_weights();
  c.mutable_state().W_hat = W;
  c.mutable_state().theta_hat = 0.4;
  const double dt = 0.01;
  const ReferenceSample r = kRef();
  const BsExpect e = expect_bs(p, W, 0.4, kQ, kQd, r, dt);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, r, dt, tau) == Status::ok);
  CHECK(close(tau, e.tau));
  CHECK((c.state().W_hat - e.W).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(close(c.state().theta_hat, e.theta, 1e-13));
  // σ1 leakage is really there: without it Ŵ would differ by dt σ1 Ŵ (well above rounding).
  CHECK((c.state().W_hat - (W + (e.W - W + dt * p.sigma1 * W))).cwiseAbs().maxCoeff() >
        0.5 * dt * p.sigma1 * W.cwiseAbs().maxCoeff());
  // The update direction is +S z2ᵀ (the sign that cancels z2ᵀW̃ᵀS in V̇2).
  const double k1 = (1 + 2 * p.r1) / 2;
  const Vec2 alpha = r.xd_dot - k1 * (kQ - r.xd);
  const Vec2 z2 = kQd - alpha;
  const Eigen::Matrix<double, 7, 2> dW = c.state().W_hat - (1 - dt * p.sigma1) * W;
  CHECK((dW.transpose() * Eigen::Matrix<double, 7, 1>::Ones()).dot(z2) > 0.0);
  Eigen::Matrix<double, 8, 1> Z;
  Z << kQ, kQd, alpha, Vec2(r.xd_ddot - k1 * (kQd - r.xd_dot));
  CHECK((c.output().nn_output - W.transpose() * paper_S<7, 8>(Z)).cwiseAbs().maxCoeff() < 1e-14);
}

namespace {
// Sample k of a path that wanders smoothly off the paper's reference (t = 0.01 k): the
// measurement the property tests step through.
struct OffReference {
  double t;
  ReferenceSample r;
  Vec2 q, qd;
};
OffReference off_reference(int k) {
  OffReference w;
  w.t = 0.01 * k;
  const double t = w.t;
  w.r = armctl::SinusoidReference{}.sample(t);
  w.q = w.r.xd + Vec2(0.2 * std::sin(3 * t), -0.1 * std::cos(2 * t));
  w.qd = w.r.xd_dot + Vec2(0.3 * std::cos(t), 0.2 * std::sin(5 * t));
  return w;
}
}  // namespace

TEST_CASE("backstepping: properties — θ̂ non-decreasing without σ2, robust term opposes z2") {
  armctl::BacksteppingParams<7> p;
  p.sigma2 = 0.0;
  armctl::BacksteppingController<7> c(p);
  Vec2 tau;
  double prev = c.state().theta_hat;
  for (int k = 0; k < 200; ++k) {
    const OffReference w = off_reference(k);
    REQUIRE(c.step(w.t, w.q, w.qd, w.r, 1e-3, tau) == Status::ok);
    CHECK(c.state().theta_hat >= prev);
    prev = c.state().theta_hat;
  }
  CHECK(prev > 1e-3);
  // τ(θ̂) − τ(0) = −2κθ̂ z2: points against z2.
  armctl::BacksteppingController<7> c0(armctl::BacksteppingParams<7>{}), c1(armctl::BacksteppingParams<7>{});
  c1.mutable_state().theta_hat = 2.0;
  Vec2 t0, t1;
  REQUIRE(c0.step(kT, kQ, kQd, kRef(), 1e-3, t0) == Status::ok);
  REQUIRE(c1.step(kT, kQ, kQd, kRef(), 1e-3, t1) == Status::ok);
  CHECK((t1 - t0).dot(c0.output().z2) < 0.0);
  CHECK(close(t1 - t0, Vec2(-2 * 0.3 * 2.0 * c0.output().z2), 1e-10));
}

TEST_CASE("backstepping: θ̂ projection, Ŵ box and ball projections") {
  for (int mode = 0; mode < 3; ++mode) {
    armctl::BacksteppingParams<7> p;
    p.theta_max = 0.41;
    p.W_projection = mode == 0 ? armctl::WeightProjection::none
                     : mode == 1 ? armctl::WeightProjection::box
                                 : armctl::WeightProjection::ball;
    p.W_bound = 0.25;
    armctl::BacksteppingController<7> c(p);
    c.mutable_state().W_hat = some_weights();
    c.mutable_state().theta_hat = 0.4;
    const BsExpect e = expect_bs(p, some_weights(), 0.4, kQ, kQd, kRef(), 0.01);
    Vec2 tau;
    REQUIRE(c.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
    REQUIRE(e.theta > 0.41);
    CHECK(c.state().theta_hat == 0.41);
    if (mode == 0) {
      CHECK((c.state().W_hat - e.W).cwiseAbs().maxCoeff() < 1e-14);
    } else if (mode == 1) {
      CHECK((c.state().W_hat - e.W.cwiseMax(-0.25).cwiseMin(0.25)).cwiseAbs().maxCoeff() < 1e-15);
    } else {
      REQUIRE(e.W.norm() > 0.25);
      CHECK((c.state().W_hat - e.W * (0.25 / e.W.norm())).cwiseAbs().maxCoeff() < 1e-14);
    }
  }
}

// ==========================================================================================
TEST_CASE("FV (19), consistent laws: one step from a hand-set state") {
  armctl::FVParams<7> p;
  armctl::FVController<7> c(p);
  c.mutable_state().a_hat = 0.7;
  c.mutable_state().theta_hat = 1.3;
  const double dt = 0.01;
  const FvExpect e = expect_fv(p, 0.7, 1.3, kT, kQ, kQd, kRef(), dt);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), dt, tau) == Status::ok);
  CHECK(close(tau, e.tau));
  CHECK(close(c.output().s, e.s));
  CHECK(close(c.output().phi, e.phi));
  CHECK(close(c.output().o, e.o));
  CHECK(close(c.output().a_phi, 0.7 * e.phi));  // â before the update
  CHECK(close(c.state().theta_hat, e.theta, 1e-13));
  CHECK(close(c.state().a_hat, e.a, 1e-13));
  // both estimates rise, θ̂ by exactly 2‖s‖dt and â by ‖s‖φ dt
  const double ns = e.s.norm();
  CHECK(std::abs(c.state().theta_hat - 1.3 - 2 * ns * dt) < 1e-13);
  CHECK(std::abs(c.state().a_hat - 0.7 - ns * e.phi * dt) < 1e-13);
}

TEST_CASE("FV (19), printed laws (AdaptiveLaw::printed): â̇ = 2‖s‖, θ̂̇ = ‖s‖φ") {
  armctl::FVParams<7> p;
  p.adaptive_law = armctl::AdaptiveLaw::printed;
  armctl::FVController<7> c(p);
  c.mutable_state().a_hat = 0.7;
  c.mutable_state().theta_hat = 1.3;
  const FvExpect e = expect_fv(p, 0.7, 1.3, kT, kQ, kQd, kRef(), 0.01);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
  CHECK(close(tau, e.tau));
  const double ns = e.s.norm();
  CHECK(std::abs(c.state().a_hat - 0.7 - 2 * ns * 0.01) < 1e-13);
  CHECK(std::abs(c.state().theta_hat - 1.3 - ns * e.phi * 0.01) < 1e-13);
}

TEST_CASE("FV: leakage σ_a, σ_θ and projections onto [min, max]") {
  armctl::FVParams<7> p;
  p.sigma_a = 3.0;
  p.sigma_theta = 5.0;
  armctl::FVController<7> c(p);
  c.mutable_state().a_hat = 0.7;
  c.mutable_state().theta_hat = 1.3;
  const FvExpect e = expect_fv(p, 0.7, 1.3, kT, kQ, kQd, kRef(), 0.01);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
  CHECK(close(c.state().a_hat, e.a, 1e-13));
  CHECK(close(c.state().theta_hat, e.theta, 1e-13));
  // leakage pulls each estimate down by dt σ x̂ against the pure law
  const double ns = e.s.norm();
  CHECK(close(0.7 + 0.01 * ns * e.phi - c.state().a_hat, 0.01 * 3.0 * 0.7, 1e-10));
  CHECK(close(1.3 + 0.01 * 2 * ns - c.state().theta_hat, 0.01 * 5.0 * 1.3, 1e-10));

  armctl::FVParams<7> q = armctl::FVParams<7>{};
  q.a_max = 0.71;
  q.theta_min = 1.2;
  q.theta_max = 1.31;
  armctl::FVController<7> d(q);
  d.mutable_state().a_hat = 0.7;
  d.mutable_state().theta_hat = 1.3;
  const FvExpect f = expect_fv(q, 0.7, 1.3, kT, kQ, kQd, kRef(), 0.01);
  REQUIRE(f.a > 0.71);
  REQUIRE(f.theta > 1.31);
  REQUIRE(d.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
  CHECK(d.state().a_hat == 0.71);
  CHECK(d.state().theta_hat == 1.31);
  // lower end: a state below theta_min is lifted onto it
  d.mutable_state().theta_hat = 0.0;
  REQUIRE(d.step(kT, kQ, kQd, kRef(), 1e-6, tau) == Status::ok);
  CHECK(d.state().theta_hat == 1.2);
}

TEST_CASE("FV: the floor o_min on o(t) and the cap on the robust gain") {
  // Late in the run o(t) = exp(−0.2·100) ≈ 2e-9: the floor replaces it.
  armctl::FVParams<7> p;
  p.o_min = 0.05;
  armctl::FVController<7> c(p);
  c.mutable_state().a_hat = 0.7;
  c.mutable_state().theta_hat = 1.3;
  const double t = 100.0;
  const ReferenceSample r = armctl::SinusoidReference{}.sample(t);
  const Vec2 q = r.xd + Vec2(0.001, -0.002), qd = r.xd_dot + Vec2(0.003, 0.0);
  const FvExpect e = expect_fv(p, 0.7, 1.3, t, q, qd, r, 1e-3, 0.05);
  Vec2 tau;
  REQUIRE(c.step(t, q, qd, r, 1e-3, tau) == Status::ok);
  CHECK(c.output().o == 0.05);
  CHECK(close(tau, e.tau, 1e-10));
  // and without the floor, o is the paper's o0 exp(−o_rate t)
  armctl::FVController<7> c0{armctl::FVParams<7>{}};
  REQUIRE(c0.step(t, q, qd, r, 1e-3, tau) == Status::ok);
  CHECK(close(c0.output().o, std::exp(-0.2 * t), 1e-12));

  // Gain cap: o raised to (2θ̂² + â²φ²)/robust_gain_max when that is larger.
  armctl::FVParams<7> g;
  g.robust_gain_max = 40.0;
  armctl::FVController<7> cg(g);
  cg.mutable_state().a_hat = 0.7;
  cg.mutable_state().theta_hat = 1.3;
  REQUIRE(cg.step(t, q, qd, r, 1e-3, tau) == Status::ok);
  const double phi = cg.output().phi;
  const double o_cap = (2 * 1.3 * 1.3 + 0.7 * 0.7 * phi * phi) / 40.0;
  CHECK(close(cg.output().o, o_cap, 1e-12));
  CHECK(close(tau, expect_fv(g, 0.7, 1.3, t, q, qd, r, 1e-3, o_cap).tau, 1e-10));
  // the small-‖s‖ gain of the robust terms is then at most the cap
  CHECK((2 * 1.3 * 1.3 + 0.7 * 0.7 * phi * phi) / cg.output().o <= 40.0 * (1 + 1e-12));
}

TEST_CASE("FV: properties — estimates non-decreasing without leakage, robust terms oppose s") {
  for (auto law : {armctl::AdaptiveLaw::consistent, armctl::AdaptiveLaw::printed}) {
    armctl::FVParams<7> p;
    p.adaptive_law = law;
    armctl::FVController<7> c(p);
    Vec2 tau;
    double a = c.state().a_hat, th = c.state().theta_hat;
    for (int k = 0; k < 300; ++k) {
      const OffReference w = off_reference(k);
      REQUIRE(c.step(w.t, w.q, w.qd, w.r, 1e-3, tau) == Status::ok);
      CHECK(c.state().a_hat >= a);
      CHECK(c.state().theta_hat >= th);
      a = c.state().a_hat;
      th = c.state().theta_hat;
    }
    CHECK(a > 0.5 + 1e-3);
    CHECK(th > 0.5 + 1e-3);
  }
  // τ(θ̂, â) − τ(0, 0) = the two robust terms: both along −s.
  armctl::FVController<7> c0{armctl::FVParams<7>{}}, c1{armctl::FVParams<7>{}},
      c2{armctl::FVParams<7>{}};
  c0.mutable_state().a_hat = 0.0;
  c0.mutable_state().theta_hat = 0.0;
  c1.mutable_state().a_hat = 0.0;
  c1.mutable_state().theta_hat = 1.0;
  c2.mutable_state().a_hat = 1.0;
  c2.mutable_state().theta_hat = 0.0;
  Vec2 t0, t1, t2;
  REQUIRE(c0.step(kT, kQ, kQd, kRef(), 1e-3, t0) == Status::ok);
  REQUIRE(c1.step(kT, kQ, kQd, kRef(), 1e-3, t1) == Status::ok);
  REQUIRE(c2.step(kT, kQ, kQd, kRef(), 1e-3, t2) == Status::ok);
  const Vec2 s = c0.output().s;
  CHECK((t1 - t0).dot(s) < 0.0);
  CHECK((t2 - t0).dot(s) < 0.0);
  // parallel to s: the cross product vanishes
  CHECK(std::abs((t1 - t0)(0) * s(1) - (t1 - t0)(1) * s(0)) < 1e-12);
}

// ==========================================================================================
TEST_CASE("observer: trapezoid d̄ = τ_{k−1} + ½(g_{k−1} + g_k) − Δp/dt, gain 1 − exp(−K dt)") {
  const double dt = 0.01, K = 50.0;  // K dt = 0.5: exp and its linearisation differ clearly
  for (int ctrl = 0; ctrl < 2; ++ctrl) {
    armctl::DisturbanceObserverParams op;
    op.enabled = true;
    op.bandwidth = K;
    const ArmParams nom = scaled(ArmParams{}, 0.6);
    const Vec2 q0(0.3, 0.7), qd0(0.2, -0.5), q1(0.302, 0.695), qd1(0.26, -0.43);
    auto g_of = [&](const Vec2& q, const Vec2& qd) {
      return Vec2(paper_C(nom, q, qd).transpose() * qd - paper_G(nom, q));
    };
    Vec2 tau0, tau1, tau_plain1;
    ReferenceSample r0 = armctl::SinusoidReference{}.sample(0.0),
                    r1 = armctl::SinusoidReference{}.sample(dt);
    Vec2 d_hat;
    if (ctrl == 0) {
      armctl::FVParams<7> p;
      p.observer = op;
      armctl::FVController<7> c(p);
      REQUIRE(c.step(0.0, q0, qd0, r0, dt, tau0) == Status::ok);
      CHECK(c.output().d_hat.isZero());  // the first sample only primes the observer
      REQUIRE(c.step(dt, q1, qd1, r1, dt, tau1) == Status::ok);
      // the same two samples without the observer: the law's own torque at the second one
      armctl::FVController<7> p2{armctl::FVParams<7>{}};
      Vec2 tmp;
      REQUIRE(p2.step(0.0, q0, qd0, r0, dt, tmp) == Status::ok);
      REQUIRE(p2.step(dt, q1, qd1, r1, dt, tau_plain1) == Status::ok);
      d_hat = c.output().d_hat;
    } else {
      armctl::BacksteppingParams<7> p;
      p.observer = op;
      armctl::BacksteppingController<7> c(p), p2{armctl::BacksteppingParams<7>{}};
      REQUIRE(c.step(0.0, q0, qd0, r0, dt, tau0) == Status::ok);
      CHECK(c.output().d_hat.isZero());
      REQUIRE(c.step(dt, q1, qd1, r1, dt, tau1) == Status::ok);
      Vec2 tmp;
      REQUIRE(p2.step(0.0, q0, qd0, r0, dt, tmp) == Status::ok);
      REQUIRE(p2.step(dt, q1, qd1, r1, dt, tau_plain1) == Status::ok);
      d_hat = c.output().d_hat;
    }
    const Vec2 d_bar = tau0 + 0.5 * (g_of(q0, qd0) + g_of(q1, qd1)) -
                       (paper_M(nom, q1) * qd1 - paper_M(nom, q0) * qd0) / dt;
    const double gamma = 1.0 - std::exp(-K * dt);
    CHECK(close(d_hat, gamma * d_bar, 1e-10));
    CHECK(close(tau1, tau_plain1 + d_hat, 1e-10));  // d̂ is added to the law's torque
  }
}

TEST_CASE("observer: on the nominal plant with a constant disturbance, d̂ → d") {
  // M̄ q̈ + C̄ q̇ + Ḡ + d = τ with d constant: the observer's estimate converges to d.
  const ArmParams nom = scaled(ArmParams{}, 0.6);
  armctl::DisturbanceObserverParams op;
  op.enabled = true;
  op.bandwidth = 20.0;
  armctl::DisturbanceObserverState s, next;
  const Vec2 d(1.5, -0.8), tau(2.0, 0.5);
  Vec2 q(0.3, 0.7), qd(0.0, 0.0);
  const double dt = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    armctl::observer_update(op, s, nom, armctl::arm_trig(q), qd, dt, next);
    next.tau_prev = tau;
    s = next;
    // advance the nominal plant with fine explicit steps (the observer only sees samples)
    for (int i = 0; i < 20; ++i) {
      const Mat2 M = paper_M(nom, q);
      const Vec2 b = tau - d - paper_C(nom, q, qd) * qd - paper_G(nom, q);
      const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
      const Vec2 qdd((M(1, 1) * b(0) - M(0, 1) * b(1)) / det, (M(0, 0) * b(1) - M(1, 0) * b(0)) / det);
      q += dt / 20 * qd;
      qd += dt / 20 * qdd;
    }
  }
  CHECK((s.d_hat - d).norm() < 0.02 * d.norm());
}

// ==========================================================================================
TEST_CASE("saturation: ANY joint at its limit freezes the adaptation; none does not") {
  for (int which = 0; which < 3; ++which) {  // 0: joint 1 only, 1: joint 2 only, 2: neither
    armctl::FVParams<7> p;
    armctl::FVController<7> probe(p);
    Vec2 tau;
    REQUIRE(probe.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
    const Vec2 free_tau = tau;
    // a limit just below |τ_j| on one joint and well above on the other
    Vec2 lim = free_tau.cwiseAbs() * 2.0;
    if (which < 2) lim(which) = 0.5 * std::abs(free_tau(which));
    p.safety.tau_max = lim;
    armctl::FVController<7> c(p);
    REQUIRE(c.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
    if (which < 2) {
      CHECK(c.output().saturated);
      CHECK(tau(which) == std::copysign(lim(which), free_tau(which)));
      CHECK(tau(1 - which) == free_tau(1 - which));
      CHECK(c.state().a_hat == 0.5);
      CHECK(c.state().theta_hat == 0.5);
    } else {
      CHECK_FALSE(c.output().saturated);
      CHECK(c.state().a_hat > 0.5);
    }
    // the same for backstepping
    armctl::BacksteppingParams<7> bp;
    armctl::BacksteppingController<7> bprobe(bp);
    REQUIRE(bprobe.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
    Vec2 blim = tau.cwiseAbs() * 2.0;
    if (which < 2) blim(which) = 0.5 * std::abs(tau(which));
    bp.safety.tau_max = blim;
    armctl::BacksteppingController<7> bc(bp);
    REQUIRE(bc.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
    if (which < 2) {
      CHECK(bc.state().theta_hat == 0.0);
      CHECK(bc.state().W_hat.isZero());
    } else {
      CHECK(bc.state().theta_hat > 0.0);
    }
  }
  // freeze_on_saturation = false: saturated, but the laws run
  armctl::FVParams<7> p;
  p.safety.tau_max = Vec2(1e-3, 1e-3);
  p.safety.freeze_on_saturation = false;
  armctl::FVController<7> c(p);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
  CHECK(c.output().saturated);
  CHECK(c.state().a_hat > 0.5);
}

TEST_CASE("fault torque: zero, or the last good torque, on a bad sample") {
  for (int mode = 0; mode < 2; ++mode) {
    armctl::FVParams<7> p;
    p.safety.fault_torque = mode ? armctl::FaultTorque::last_good : armctl::FaultTorque::zero;
    armctl::FVController<7> c(p);
    Vec2 good, bad;
    REQUIRE(c.step(kT, kQ, kQd, kRef(), 1e-3, good) == Status::ok);
    REQUIRE(!good.isZero());
    const Vec2 nanq(std::nan(""), 0.7);
    CHECK(c.step(kT, nanq, kQd, kRef(), 1e-3, bad) == Status::non_finite_input);
    if (mode) {
      CHECK(bad == good);
    } else {
      CHECK(bad.isZero());
    }
    armctl::PDParams pp;
    pp.safety.fault_torque = p.safety.fault_torque;
    armctl::PDController pd(pp);
    REQUIRE(pd.step(kT, kQ, kQd, kRef(), 1e-3, good) == Status::ok);
    CHECK(pd.step(kT, kQ, kQd, kRef(), -1.0, bad) == Status::invalid_dt);
    CHECK(bad == (mode ? good : Vec2::Zero().eval()));
    CHECK(pd.state().last_tau == good);
  }
}

// ==========================================================================================
TEST_CASE("baselines: PD + Ḡ and computed torque M̄ v + C̄ q̇ + Ḡ, by hand") {
  const ArmParams nom = scaled(ArmParams{}, 0.6);
  const ReferenceSample r = kRef();
  const Vec2 e = kQ - r.xd, ed = kQd - r.xd_dot;
  armctl::PDController pd;
  Vec2 tau;
  REQUIRE(pd.step(kT, kQ, kQd, r, 1e-3, tau) == Status::ok);
  CHECK(close(tau, Vec2(-100.0 * e - 20.0 * ed + paper_G(nom, kQ)), 1e-12));
  armctl::ComputedTorqueController ct;
  REQUIRE(ct.step(kT, kQ, kQd, r, 1e-3, tau) == Status::ok);
  const Vec2 v = r.xd_ddot - 40.0 * ed - 400.0 * e;
  const Vec2 expect = paper_M(nom, kQ) * v + paper_C(nom, kQ, kQd) * kQd + paper_G(nom, kQ);
  CHECK(close(tau, expect, 1e-12));
  CHECK(close(ct.output().v, v, 1e-12));
  // the C̄ q̇ term is not negligible at this state (so its absence would show)
  CHECK((paper_C(nom, kQ, kQd) * kQd).norm() > 1e-3);
  // with the true model and no disturbance, computed torque gives ë + Kd ė + Kp e = 0:
  armctl::ComputedTorqueParams tp;
  tp.nominal = ArmParams{};
  armctl::ComputedTorqueController exact(tp);
  REQUIRE(exact.step(kT, kQ, kQd, r, 1e-3, tau) == Status::ok);
  const Vec2 qdd = armctl::forward_dynamics(ArmParams{}, kQ, kQd, tau, Vec2::Zero());
  CHECK(close(Vec2(qdd - r.xd_ddot), Vec2(-40.0 * ed - 400.0 * e), 1e-10));
}

// ==========================================================================================
// Closed loops of the paper's scenario (sec. 4): bounds on both sides of what they measure.
// ==========================================================================================
namespace {
struct Loop {
  double e_max[2] = {0, 0};
  double est[2] = {0, 0};  // FV: â, θ̂ at the end; backstepping: θ̂, ‖Ŵ‖
  double est_min = 1e300;  // smallest estimate over the run
  Status status = Status::ok;
};
template <class Ctrl>
Loop run_paper(Ctrl& c, double dt, double duration) {
  Loop m;
  m.status = paper_loop::run(c, dt, duration, [&](double t, const Vec2& q,
                                                  const ReferenceSample& r, const Vec2&) {
    if (t >= 10.0 - 1e-9)
      for (int i = 0; i < 2; ++i) m.e_max[i] = std::max(m.e_max[i], std::abs(q(i) - r.xd(i)));
    if constexpr (std::is_same_v<typename Ctrl::State, armctl::FVState>) {
      m.est[0] = c.state().a_hat;
      m.est[1] = c.state().theta_hat;
    } else {
      m.est[0] = c.state().theta_hat;
      m.est[1] = c.state().W_hat.norm();
    }
    m.est_min = std::min({m.est_min, m.est[0], m.est[1]});
  });
  std::printf("[semantics] dt=%g: max|e| t>=10 s = %.5f, %.5f; estimates at end %.4f, %.4f; "
              "min estimate %.4f\n",
              dt, m.e_max[0], m.e_max[1], m.est[0], m.est[1], m.est_min);
  return m;
}

// Bounds [lo, hi] on both sides of what a closed loop measures, and a floor on every estimate.
struct LoopBounds {
  double e0[2], e1[2], est0[2], est1[2];  // max|e_1|, max|e_2| (t ≥ 10 s), estimates at the end
  double est_min;
};
void check_loop(const Loop& m, const LoopBounds& b) {
  REQUIRE(m.status == Status::ok);
  CHECK(m.e_max[0] >= b.e0[0]);
  CHECK(m.e_max[0] <= b.e0[1]);
  CHECK(m.e_max[1] >= b.e1[0]);
  CHECK(m.e_max[1] <= b.e1[1]);
  CHECK(m.est[0] >= b.est0[0]);
  CHECK(m.est[0] <= b.est0[1]);
  CHECK(m.est[1] >= b.est1[0]);
  CHECK(m.est[1] <= b.est1[1]);
  CHECK(m.est_min >= b.est_min);
}
}  // namespace

TEST_CASE("closed loop: FV as designed at 10 kHz, 20 s (measured values beside each bound)") {
  armctl::FVController<7> fv;
  // measured: max|e| 0.00228, 0.00170 rad; â = 9.09, θ̂ = 7.34 at 20 s; never below 0.5
  // (with θ̂̇ = −2‖s‖ the loop still tracks, but θ̂ falls below zero: the lower bounds catch it);
  // the floor 0.5: the laws only ever increase â, θ̂ from 0.5
  check_loop(run_paper(fv, 1e-4, 20.0),
             {{0.0015, 0.0034}, {0.0011, 0.0026}, {6.0, 13.7}, {4.9, 11.0}, 0.5});
}

TEST_CASE("closed loop: backstepping at 1 kHz, 20 s (measured values beside each bound)") {
  armctl::BacksteppingController<7> bs;
  // measured: max|e| 0.0230, 0.0060 rad; θ̂ = 1.59, ‖Ŵ‖ = 6.78 at 20 s
  check_loop(run_paper(bs, 1e-3, 20.0),
             {{0.015, 0.034}, {0.0040, 0.0090}, {1.06, 2.4}, {4.5, 10.2}, 0.0});
}
