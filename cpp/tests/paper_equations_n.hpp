// paper_equations_n.hpp — the paper's control laws written out for n joints (sec. 3), for the
// n-joint tests (test_n_joint.cpp), independently of the headers they check: the Gaussian RBF
// of sec. 2.2 on an input of any size, one step of the FV law (19) and of the backstepping law
// (7), (9) from a given state, and the two baselines. M̄, C̄, Ḡ come from the nominal model's
// free functions (the model under test is given; the laws are what is checked).
#pragma once

#include <cmath>

#include "armctl/armctl.hpp"

namespace paper_n {

template <int K>
using VecK = Eigen::Matrix<double, K, 1>;

/// S_j(x) = exp(−‖x − c_j‖² / (2 b_j²)) (sec. 2.2), centres as columns of `c`, widths `b`.
template <int In, int N>
inline VecK<N> gaussian_rbf(const VecK<In>& x, const Eigen::Matrix<double, In, N>& c,
                            const VecK<N>& b) {
  VecK<N> S;
  for (int j = 0; j < N; ++j) {
    double d2 = 0.0;
    for (int i = 0; i < In; ++i) d2 += (x(i) - c(i, j)) * (x(i) - c(i, j));
    S(j) = std::exp(-d2 / (2.0 * b(j) * b(j)));
  }
  return S;
}

/// One FV step (19), consistent adaptive law, no options: τ and the next â, θ̂.
template <int NJ, int N, class Nominal>
struct FVStep {
  VecK<NJ> tau;
  double a_next, theta_next;
};
template <int NJ, int N, class Nominal>
inline FVStep<NJ, N, Nominal> fv_step(const Nominal& nom, double r1, double beta, double o0,
                                      double o_rate, const Eigen::Matrix<double, 2 * NJ, N>& c,
                                      const VecK<N>& b, double a_hat, double theta_hat, double t,
                                      const VecK<NJ>& q, const VecK<NJ>& qd,
                                      const armctl::ReferenceSampleT<NJ>& r, double dt) {
  const VecK<NJ> e = q - r.xd, edot = qd - r.xd_dot;
  const VecK<NJ> s = beta * e + edot;             // filtered variable (sec. 3.2)
  const VecK<NJ> L = beta * edot - r.xd_ddot;     // L of (19) (erratum: β ė − ẍ_d)
  VecK<2 * NJ> x;
  x << q, qd;                                     // network input [q, q̇] (2n)
  const double phi = gaussian_rbf<2 * NJ, N>(x, c, b).norm() + 1.0;
  const double o = o0 * std::exp(-o_rate * t);
  const auto M = inertia(nom, q);
  const auto C = coriolis(nom, q, qd);
  const auto G = gravity(nom, q);
  const double ns = s.norm();
  FVStep<NJ, N, Nominal> out;
  out.tau = -r1 * s + C * qd + G - C * s - M * L -
            2.0 * s * theta_hat * theta_hat / std::sqrt(ns * ns * theta_hat * theta_hat + o * o) -
            s * (a_hat * phi) * (a_hat * phi) /
                std::sqrt(ns * ns * (a_hat * phi) * (a_hat * phi) + o * o);
  out.theta_next = theta_hat + dt * 2.0 * ns;     // θ̂̇ = 2‖s‖ (consistent with (21)-(22))
  out.a_next = a_hat + dt * ns * phi;             // â̇ = ‖s‖ φ
  return out;
}

/// One backstepping step (7), (9), no options: τ and the next Ŵ (N×n), θ̂.
template <int NJ, int N>
struct BSStep {
  VecK<NJ> tau;
  Eigen::Matrix<double, N, NJ> W_next;
  double theta_next;
};
template <int NJ, int N, class Nominal>
inline BSStep<NJ, N> bs_step(const Nominal& nom, double r1, double r2, double kappa,
                             double sigma1, double sigma2,
                             const Eigen::Matrix<double, 4 * NJ, N>& c, const VecK<N>& b,
                             const Eigen::Matrix<double, N, NJ>& W, double theta_hat,
                             const VecK<NJ>& q, const VecK<NJ>& qd,
                             const armctl::ReferenceSampleT<NJ>& r, double dt) {
  const double k1 = (1.0 + 2.0 * r1) / 2.0, k2 = (1.0 + 2.0 * r2) / 2.0;
  const VecK<NJ> z1 = q - r.xd;                             // (7)
  const VecK<NJ> alpha = r.xd_dot - k1 * z1;                // α = ẋ_d − k1 z1
  const VecK<NJ> alpha_dot = r.xd_ddot - k1 * (qd - r.xd_dot);
  const VecK<NJ> z2 = qd - alpha;
  VecK<4 * NJ> Z;
  Z << q, qd, alpha, alpha_dot;                              // Z = [q, q̇, α, α̇] (4n)
  const VecK<N> S = gaussian_rbf<4 * NJ, N>(Z, c, b);
  BSStep<NJ, N> out;
  out.tau = -k2 * z2 + coriolis(nom, q, qd) * alpha + gravity(nom, q) - W.transpose() * S -
            2.0 * kappa * (theta_hat + 0.5) * z2;            // (9)
  out.W_next = W + dt * (S * z2.transpose() - sigma1 * W);   // Ŵ̇ = S z2ᵀ − σ1 Ŵ (erratum)
  out.theta_next = theta_hat + dt * (2.0 * kappa * z2.dot(z2) - sigma2 * theta_hat);
  return out;
}

/// τ = −Kp e − Kd ė + Ḡ(q) (the PD baseline).
template <int NJ, class Nominal>
inline VecK<NJ> pd_tau(const Nominal& nom, double kp, double kd, const VecK<NJ>& q,
                       const VecK<NJ>& qd, const armctl::ReferenceSampleT<NJ>& r) {
  return -kp * (q - r.xd) - kd * (qd - r.xd_dot) + gravity(nom, q);
}

/// τ = M̄ (ẍ_d − Kd ė − Kp e) + C̄ q̇ + Ḡ (the computed-torque baseline).
template <int NJ, class Nominal>
inline VecK<NJ> ct_tau(const Nominal& nom, double kp, double kd, const VecK<NJ>& q,
                       const VecK<NJ>& qd, const armctl::ReferenceSampleT<NJ>& r) {
  const VecK<NJ> v = r.xd_ddot - kd * (qd - r.xd_dot) - kp * (q - r.xd);
  return inertia(nom, q) * v + coriolis(nom, q, qd) * qd + gravity(nom, q);
}

}  // namespace paper_n
