// armctl/joint_gains.hpp — a per-joint (diagonal) gain: the n-joint form of a scalar gain.
//
// A gain that multiplies a per-joint vector in a control law (r1 of (19); r1, r2 of (7), (9);
// Kp, Kd of the baselines) is a diagonal matrix K = diag(k_0, ..., k_{n−1}) in the n-joint
// form; the paper's scalar gain is the case k_i = k on every joint. JointGains<NJ> stores the
// diagonal as an Eigen vector (dim n) and keeps the scalar spelling working: constructing or
// assigning a double sets every joint to it (`p.r1 = 20.0`), so code and tests written for the
// scalar gain keep their meaning.
//
// The laws apply the gain elementwise, K x = k ∘ x (cwiseProduct), which rounds each entry as
// k_i · x_i exactly like the scalar product k · x does when every k_i = k: the 2-link paper runs
// stay bit-identical (docs/DESIGN.md, "Per-joint gains"). The field list (fields.hpp) gives such
// a member the kind `per_joint`: each entry is checked against the field's rule and an error
// names the entry as `r1[6]` (0-based, like the Python array).
#pragma once

#include "armctl/types.hpp"

namespace armctl {

/// A diagonal gain of NJ joints: the diagonal as a vector, assignable from a scalar (broadcast).
template <int NJ>
struct JointGains : Vec<NJ> {
  using Base = Vec<NJ>;
  JointGains() : Base(Base::Zero()) {}
  /// Every joint `k` (the scalar gain of the paper).
  JointGains(double k) : Base(Base::Constant(k)) {}  // NOLINT(google-explicit-constructor)
  /// The diagonal `d` (dim NJ).
  template <class D>
  JointGains(const Eigen::MatrixBase<D>& d) : Base(d) {}  // NOLINT(google-explicit-constructor)
  /// Every joint `k`.
  JointGains& operator=(double k) {
    this->setConstant(k);
    return *this;
  }
  template <class D>
  JointGains& operator=(const Eigen::MatrixBase<D>& d) {
    Base::operator=(d);
    return *this;
  }
  /// The vector of the diagonal (for Eigen expressions that want the plain type).
  const Base& diag() const noexcept { return *this; }
  /// True when every joint has the same gain (the paper's scalar case).
  bool uniform() const noexcept {
    for (int i = 1; i < NJ; ++i)
      if (!(this->coeff(i) == this->coeff(0))) return false;
    return true;
  }
};

/// True when every joint's gain is finite and > 0 (the rule of the gains r1, r2, Kp).
template <int NJ>
inline bool gains_valid(const JointGains<NJ>& k) noexcept {
  for (int i = 0; i < NJ; ++i)
    if (!(std::isfinite(k.coeff(i)) && k.coeff(i) > 0.0)) return false;
  return true;
}

}  // namespace armctl
