// test_semantics.cpp — the control laws against the paper, with no other implementation in the
// loop. Every expected value is written out from the paper's equations (paper_equations.hpp):
// the arm model of sec. 2.1, Lemma 2 (Ṁ − 2C skew-symmetric) and G = ∂P/∂q, the Gaussian RBF of
// sec. 2.2, the disturbance and the RK4 period, one step of the backstepping law (7), (9) and of
// the FV law (19) in both adaptive-law forms, the momentum observer's trapezoid and gain, and
// the two baselines. None of them calls the header it checks except to run the step itself.
// The real-time options, the properties the theory implies and the closed loops are in
// test_semantics_options.cpp.
//
// This suite alone (CTest, no Python) catches a sign flip of either adaptive law of either
// controller and a dropped σ1 leakage.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armctl/armctl.hpp"
#include "paper_equations.hpp"

using namespace semantics;  // NOLINT: the suite's written-out equations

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
  const double k1 = (1 + 2 * p.r1(0)) / 2;
  const Vec2 alpha = r.xd_dot - k1 * (kQ - r.xd);
  const Vec2 z2 = kQd - alpha;
  const Eigen::Matrix<double, 7, 2> dW = c.state().W_hat - (1 - dt * p.sigma1) * W;
  CHECK((dW.transpose() * Eigen::Matrix<double, 7, 1>::Ones()).dot(z2) > 0.0);
  Eigen::Matrix<double, 8, 1> Z;
  Z << kQ, kQd, alpha, Vec2(r.xd_ddot - k1 * (kQd - r.xd_dot));
  CHECK((c.output().nn_output - W.transpose() * paper_S<7, 8>(Z)).cwiseAbs().maxCoeff() < 1e-14);
}

// ==========================================================================================
TEST_CASE("FV (19), consistent laws: one step from a hand-set state") {
  armctl::FVParams<7> p;
  armctl::FVController<7> c = fv_at(p);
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
  armctl::FVController<7> c = fv_at(p);
  const FvExpect e = expect_fv(p, 0.7, 1.3, kT, kQ, kQd, kRef(), 0.01);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
  CHECK(close(tau, e.tau));
  const double ns = e.s.norm();
  CHECK(std::abs(c.state().a_hat - 0.7 - 2 * ns * 0.01) < 1e-13);
  CHECK(std::abs(c.state().theta_hat - 1.3 - ns * e.phi * 0.01) < 1e-13);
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

// ==========================================================================================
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
