// toy_model.hpp — a 3-joint test model for the n-joint tests (test_n_joint.cpp): not a robot,
// only a valid instance of the model interface (docs/DESIGN.md, "n joints and other models")
// whose M, C, G are simple enough to write down by hand:
//   M(q) = diag(m0, a + b cos q0, m2)                         (SPD for a > |b|)
//   C(q, q̇): the Christoffel form of this M (Ṁ − 2C skew, Lemma 2), with d = −b sin q0,
//     C11 = ½ d q̇0,  C10 = ½ d q̇1,  C01 = −½ d q̇1,  all other entries 0
//   G(q) = g (w0 cos q0, w1 cos q1, w2 cos q2)               (P = g Σ w_i sin q_i)
#pragma once

#include <algorithm>
#include <cmath>

#include "armctl/armctl.hpp"

namespace toy {

using V3 = armctl::Vec<3>;
using M3 = armctl::Mat<3>;

struct Toy3 {
  static constexpr int kDof = 3;
  double m0 = 1.2, a = 0.8, b = 0.3, m2 = 0.05, g = 9.8;
  double w0 = 2.0, w1 = 1.0, w2 = 0.2;
};

/// The model with its masses scaled by `fraction` (M, C, G are linear in them).
inline Toy3 scaled(const Toy3& t, double fraction) {
  Toy3 s = t;
  s.m0 *= fraction;
  s.a *= fraction;
  s.b *= fraction;
  s.m2 *= fraction;
  s.w0 *= fraction;
  s.w1 *= fraction;
  s.w2 *= fraction;
  return s;
}

inline M3 inertia(const Toy3& t, const V3& q) noexcept {
  M3 M = M3::Zero();
  M(0, 0) = t.m0;
  M(1, 1) = t.a + t.b * std::cos(q(0));
  M(2, 2) = t.m2;
  return M;
}
inline M3 coriolis(const Toy3& t, const V3& q, const V3& qd) noexcept {
  const double d = -t.b * std::sin(q(0));
  M3 C = M3::Zero();
  C(1, 1) = 0.5 * d * qd(0);
  C(1, 0) = 0.5 * d * qd(1);
  C(0, 1) = -0.5 * d * qd(1);
  return C;
}
inline V3 gravity(const Toy3& t, const V3& q) noexcept {
  return V3(t.g * t.w0 * std::cos(q(0)), t.g * t.w1 * std::cos(q(1)), t.g * t.w2 * std::cos(q(2)));
}
inline armctl::DynamicsTerms<3> dynamics_terms(const Toy3& t, const V3& q, const V3& qd) noexcept {
  return armctl::DynamicsTerms<3>{inertia(t, q), coriolis(t, q, qd), gravity(t, q)};
}
inline V3 forward_dynamics(const Toy3& t, const V3& q, const V3& qd, const V3& tau,
                           const V3& f) noexcept {
  const V3 rhs = tau - f - coriolis(t, q, qd) * qd - gravity(t, q);
  return inertia(t, q).diagonal().cwiseInverse().cwiseProduct(rhs);
}
/// λmin of M over all q: min(m0, a − |b|, m2).
inline double min_inertia_eigenvalue(const Toy3& t) noexcept {
  return std::min({t.m0, t.a - std::abs(t.b), t.m2});
}

}  // namespace toy
