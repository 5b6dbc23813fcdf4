// paper_equations.hpp — the paper's equations written out for the C++ semantics suites
// (test_semantics.cpp, test_semantics_options.cpp), independently of the headers they check: the
// arm model of sec. 2.1 (G1 with m1·lc1), the Gaussian RBF of sec. 2.2, one step of the
// backstepping law (7), (9) and of the FV law (19) from a given state, and the fixed sample the
// one-step tests use (sample and FV state).
#pragma once

#include <cmath>

#include "armctl/armctl.hpp"

namespace semantics {


using armctl::ArmParams;
using armctl::Mat2;
using armctl::ReferenceSample;
using armctl::Status;
using armctl::Vec2;

// ------------------------------------------------------------------------------------------
// The paper's model (sec. 2.1, with G1's erratum m1·lc1), written out independently.
// ------------------------------------------------------------------------------------------
inline Mat2 paper_M(const ArmParams& a, const Vec2& q) {
  const double c2 = std::cos(q(1));
  Mat2 M;
  M(0, 0) = a.m1 * a.lc1 * a.lc1 + a.m2 * (a.l1 * a.l1 + a.lc2 * a.lc2 + 2 * a.l1 * a.lc2 * c2) +
            a.I1 + a.I2;
  M(0, 1) = M(1, 0) = a.m2 * (a.lc2 * a.lc2 + a.l1 * a.lc2 * c2) + a.I2;
  M(1, 1) = a.m2 * a.lc2 * a.lc2 + a.I2;
  return M;
}
inline Mat2 paper_C(const ArmParams& a, const Vec2& q, const Vec2& qd) {
  const double h = a.m2 * a.l1 * a.lc2 * std::sin(q(1));
  Mat2 C;
  C << -h * qd(1), -h * (qd(0) + qd(1)), h * qd(0), 0.0;
  return C;
}
inline Vec2 paper_G(const ArmParams& a, const Vec2& q) {
  const double g12 = a.m2 * a.lc2 * a.g * std::cos(q(0) + q(1));
  return Vec2((a.m1 * a.lc1 + a.m2 * a.l1) * a.g * std::cos(q(0)) + g12, g12);
}
inline double paper_P(const ArmParams& a, const Vec2& q) {
  return (a.m1 * a.lc1 + a.m2 * a.l1) * a.g * std::sin(q(0)) +
         a.m2 * a.lc2 * a.g * std::sin(q(0) + q(1));
}
inline ArmParams scaled(ArmParams a, double f) {  // "60 % of M, C, G known": masses, inertias × f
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

inline bool close(double a, double b, double rel = 1e-11) {
  return std::abs(a - b) <= rel * std::max({1.0, std::abs(a), std::abs(b)});
}
inline bool close(const Vec2& a, const Vec2& b, double rel = 1e-11) {
  return close(a(0), b(0), rel) && close(a(1), b(1), rel);
}

// A hand-set operating point away from the reference (all terms of the laws active).
const double kT = 0.4;
const Vec2 kQ(0.3, 0.7), kQd(0.25, -0.6);
inline ReferenceSample kRef() {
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
inline BsExpect expect_bs(const armctl::BacksteppingParams<7>& p, const Eigen::Matrix<double, 7, 2>& W,
                   double theta, const Vec2& q, const Vec2& qd, const ReferenceSample& r,
                   double dt) {
  const double k1 = (1 + 2 * p.r1(0)) / 2, k2 = (1 + 2 * p.r2(0)) / 2;  // equal per-joint gains: the paper's scalars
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

inline Eigen::Matrix<double, 7, 2> some_weights() {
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
inline FvExpect expect_fv(const armctl::FVParams<7>& p, double a, double theta, double t, const Vec2& q,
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
  x_.tau = -p.r1(0) * s + C * qd + paper_G(nom, q) - C * s - paper_M(nom, q) * L -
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

// An FV controller with parameters p and the hand-set estimates â = 0.7, θ̂ = 1.3 of the
// one-step tests.
inline armctl::FVController<7> fv_at(const armctl::FVParams<7>& p) {
  armctl::FVController<7> c(p);
  c.mutable_state().a_hat = 0.7;
  c.mutable_state().theta_hat = 1.3;
  return c;
}

}  // namespace semantics
