// test_exosystem.cpp — the closed loop's exosystem advanced exactly and the RK4 step built on
// it (simulator.hpp, disturbance.hpp), against closed forms written out here:
//   * e^{𝓜 s} for a diagonal 𝓜 (the paper's), a Jordan block and a rotation generator, whose
//     exponentials are known in closed form (the last two exercise the squaring);
//   * one rk4_step against the classical RK4 stages written out with f(t_i) = F ω(t_i) +
//     f_d(t_i) evaluated directly at the three stage times (ω(t_i) from the closed form);
//   * the exact-exosystem step against classical RK4 on the whole state (q, q̇, ω): both
//     fourth order, they differ by less than either's error against a fine solution.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>

#include "armctl/armctl.hpp"

namespace {
using armctl::ArmParams;
using armctl::DisturbanceParams;
using armctl::Mat2;
using armctl::Vec2;

double max_abs(const Mat2& m) { return m.cwiseAbs().maxCoeff(); }

// f(t, ω) = F ω + [A1 sin(w t), A2 cos(w t)] (sec. 4), written out.
Vec2 paper_f(const DisturbanceParams& d, double t, const Vec2& om) {
  return d.F * om + Vec2(d.fd_amplitude(0) * std::sin(d.fd_frequency * t),
                         d.fd_amplitude(1) * std::cos(d.fd_frequency * t));
}
// (1): q̈ = M⁻¹(τ − f − C q̇ − G), through the model's own M, C, G (checked elsewhere).
Vec2 accel(const ArmParams& a, const Vec2& q, const Vec2& qd, const Vec2& tau, const Vec2& f) {
  return armctl::inertia(a, q).inverse() *
         (tau - f - armctl::coriolis(a, q, qd) * qd - armctl::gravity(a, q));
}
// ω(t0 + s) for the paper's diagonal 𝓜 = diag(−0.5, −0.1), in closed form.
Vec2 omega_at(const Vec2& om0, double s) {
  return Vec2(std::exp(-0.5 * s) * om0(0), std::exp(-0.1 * s) * om0(1));
}
}  // namespace

TEST_CASE("exo_transition: e^{𝓜 s} against closed forms") {
  const DisturbanceParams d;
  for (double s : {1.25e-4, 2.5e-4, 1e-3, 0.3, 7.0, 60.0}) {
    Mat2 expect = Mat2::Zero();
    expect(0, 0) = std::exp(-0.5 * s);
    expect(1, 1) = std::exp(-0.1 * s);
    const Mat2 e = armctl::exo_transition<2>(d.Mexo, s);
    CHECK(max_abs(e - expect) <= 4e-16 * std::max(1.0, max_abs(expect)) * (1.0 + s));
  }
  // Jordan block [a 1; 0 a]: e^{J s} = e^{a s} [1 s; 0 1] (a ramp-like exosystem)
  for (double s : {1e-3, 0.5, 4.0, 25.0}) {
    const double a = -0.2;
    Mat2 J;
    J << a, 1.0, 0.0, a;
    Mat2 expect;
    expect << std::exp(a * s), s * std::exp(a * s), 0.0, std::exp(a * s);
    const Mat2 e = armctl::exo_transition<2>(J, s);
    CHECK(max_abs(e - expect) <= 1e-13 * max_abs(expect));
  }
  // Rotation generator [0 w; −w 0]: e^{R s} = [cos ws, sin ws; −sin ws, cos ws] (a sinusoid)
  for (double s : {1e-3, 0.7, 3.0, 40.0}) {
    const double w = 2.0;
    Mat2 R;
    R << 0.0, w, -w, 0.0;
    Mat2 expect;
    expect << std::cos(w * s), std::sin(w * s), -std::sin(w * s), std::cos(w * s);
    CHECK(max_abs(armctl::exo_transition<2>(R, s) - expect) <= 1e-13 * (1.0 + w * s));
  }
  // s = 0 is the identity, exactly
  CHECK(max_abs(armctl::exo_transition<2>(d.Mexo, 0.0) - Mat2::Identity()) == 0.0);
  // a propagator's half step squared is its whole step
  const armctl::ExoPropagatorT<2> p = armctl::exo_propagator(d, 2.5e-4);
  CHECK(max_abs(p.half * p.half - p.full) <= 2.5e-16);  // two ulps of 1
}

TEST_CASE("rk4_step: the disturbance at the three stage times equals direct evaluation") {
  const ArmParams a;
  DisturbanceParams d;
  d.fd_frequency = 3.0;  // f_d changes noticeably within a step
  const double h = 0.01;
  for (double t : {0.0, 0.37, 5.2}) {
    const Vec2 q0(0.3, 0.7), qd0(0.5, -0.4), om0(1.0, -2.0), tau(3.0, -1.0);
    // the classical RK4 stages of (q, q̇) with f(t_i) = F ω(t_i) + f_d(t_i), written out
    const Vec2 f1 = paper_f(d, t, om0), fm = paper_f(d, t + h / 2, omega_at(om0, h / 2)),
               f4 = paper_f(d, t + h, omega_at(om0, h));
    const Vec2 a1 = accel(a, q0, qd0, tau, f1);
    const Vec2 a2 = accel(a, q0 + h / 2 * qd0, qd0 + h / 2 * a1, tau, fm);
    const Vec2 v2 = qd0 + h / 2 * a1;
    const Vec2 a3 = accel(a, q0 + h / 2 * v2, qd0 + h / 2 * a2, tau, fm);
    const Vec2 v3 = qd0 + h / 2 * a2;
    const Vec2 a4 = accel(a, q0 + h * v3, qd0 + h * a3, tau, f4);
    const Vec2 v4 = qd0 + h * a3;
    const Vec2 q_exp = q0 + h / 6 * (qd0 + 2 * v2 + 2 * v3 + v4);
    const Vec2 qd_exp = qd0 + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    Vec2 q = q0, qd = qd0, om = om0;
    armctl::rk4_step(a, d, armctl::exo_propagator(d, h), t, h, tau, q, qd, om);
    CHECK((q - q_exp).cwiseAbs().maxCoeff() < 1e-14);
    CHECK((qd - qd_exp).cwiseAbs().maxCoeff() < 1e-13);
    CHECK((om - omega_at(om0, h)).cwiseAbs().maxCoeff() < 1e-15);
    // the overload without a propagator computes the same one: the same bits
    Vec2 q2 = q0, qd2 = qd0, om2 = om0;
    armctl::rk4_step(a, d, t, h, tau, q2, qd2, om2);
    CHECK(q2 == q);
    CHECK(qd2 == qd);
    CHECK(om2 == om);
  }
}

TEST_CASE("rk4_step: the exact exosystem against classical RK4 on the whole state") {
  // Both schemes are fourth order; over 1 s they differ by far less than their (tiny) errors
  // against a 64× finer solution of the same scheme, and the exact ω is exact.
  const ArmParams a;
  const DisturbanceParams d;
  const Vec2 tau(3.0, -1.0);
  struct X {
    Vec2 q, qd, om;
  };
  auto classical = [&](X x, double t, double h) {  // RK4 on (q, q̇, ω), ω̇ = 𝓜 ω
    auto rate = [&](double ti, const X& s) {
      return X{s.qd, accel(a, s.q, s.qd, tau, paper_f(d, ti, s.om)), d.Mexo * s.om};
    };
    auto ax = [](const X& s, double k, const X& r) {
      return X{s.q + k * r.q, s.qd + k * r.qd, s.om + k * r.om};
    };
    const X k1 = rate(t, x), k2 = rate(t + h / 2, ax(x, h / 2, k1));
    const X k3 = rate(t + h / 2, ax(x, h / 2, k2)), k4 = rate(t + h, ax(x, h, k3));
    return X{x.q + h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q),
             x.qd + h / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd),
             x.om + h / 6 * (k1.om + 2 * k2.om + 2 * k3.om + k4.om)};
  };
  const double h = 1e-3;
  const int n = 1000;
  X old_x{Vec2(0.3, 0.7), Vec2(0.0, 0.0), d.omega0};
  X new_x = old_x, fine = old_x;
  const armctl::ExoPropagatorT<2> p = armctl::exo_propagator(d, h);
  const armctl::ExoPropagatorT<2> pf = armctl::exo_propagator(d, h / 64);
  for (int i = 0; i < n; ++i) {
    old_x = classical(old_x, i * h, h);
    armctl::rk4_step(a, d, p, i * h, h, tau, new_x.q, new_x.qd, new_x.om);
    for (int j = 0; j < 64; ++j)
      armctl::rk4_step(a, d, pf, i * h + j * (h / 64), h / 64, tau, fine.q, fine.qd, fine.om);
  }
  const double diff = (new_x.q - old_x.q).cwiseAbs().maxCoeff();
  const double err_new = (new_x.q - fine.q).cwiseAbs().maxCoeff();
  const double err_old = (old_x.q - fine.q).cwiseAbs().maxCoeff();
  MESSAGE("1 s at h = 1 ms: |q_exact-exo − q_classical| = " << diff << ", errors against h/64: "
          << err_new << " (exact exosystem), " << err_old << " (classical)");
  CHECK(diff > 0.0);               // the schemes do differ...
  CHECK(diff < 1e-3 * err_old);    // ...by far less than the integration error itself
  CHECK(err_new < 1e-4);           // (τ = (3, −1) held for 1 s: the arm swings fast)
  CHECK(err_new <= 1.01 * err_old);  // no less accurate
  // ω after 1000 exact steps: rounding only
  CHECK((new_x.om - omega_at(d.omega0, n * h)).cwiseAbs().maxCoeff() < 1e-13);
}
