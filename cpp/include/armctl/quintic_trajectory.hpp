// armctl/quintic_trajectory.hpp — a point-to-point move of NJ joints along the minimum-jerk
// profile (Flash & Hogan 1985): the quintic with zero velocity and acceleration at both ends.
//
// With T = t1 − t0 and τ = (t − t0)/T ∈ [0, 1],
//   s(τ)   = 10τ³ − 15τ⁴ + 6τ⁵              (s(0) = 0, s(1) = 1, s', s'' = 0 at both ends)
//   x_d    = q0 + (q1 − q0) s(τ)
//   ẋ_d    = (q1 − q0) s'(τ) / T,           s'(τ)  = 30τ² − 60τ³ + 30τ⁴
//   ẍ_d    = (q1 − q0) s''(τ) / T²,         s''(τ) = 60τ − 180τ² + 120τ³
// Before t0 the move holds q0, after t1 it holds q1 (zero velocity and acceleration).
// The controllers take the sample as their x_d, ẋ_d, ẍ_d (sec. 3: e = q − x_d).
#pragma once

#include <string>

#include "armctl/reference_sample.hpp"

namespace armctl {

/// Minimum-jerk move from q0 (NJ, rad) at time t0 (s) to q1 (NJ, rad) at time t1 > t0 (s).
/// A plain value (no heap); check it once with problem() at configure time.
template <int NJ>
struct QuinticTrajectory {
  static constexpr int kDof = NJ;
  using VecN = Eigen::Matrix<double, NJ, 1>;

  VecN q0 = VecN::Zero();  ///< start position (rad), held for t <= t0
  VecN q1 = VecN::Zero();  ///< end position (rad), held for t >= t1
  double t0 = 0.0;         ///< start time (s)
  double t1 = 1.0;         ///< end time (s), > t0

  /// Empty when the move is usable; otherwise what is wrong, naming the field:
  /// "q1[4] is NaN", "t1 = 0.5 is not after t0 = 1". Allocates (configure time only).
  std::string problem() const {
    for (int j = 0; j < NJ; ++j) {
      if (!std::isfinite(q0(j))) {
        return "q0[" + std::to_string(j) + "] is " + detail::shortest_text(q0(j));
      }
      if (!std::isfinite(q1(j))) {
        return "q1[" + std::to_string(j) + "] is " + detail::shortest_text(q1(j));
      }
    }
    if (!std::isfinite(t0)) return "t0 is " + detail::shortest_text(t0);
    if (!std::isfinite(t1)) return "t1 is " + detail::shortest_text(t1);
    if (!(t1 > t0)) {
      return "t1 = " + detail::shortest_text(t1) + " is not after t0 = " +
             detail::shortest_text(t0);
    }
    return {};
  }
};

/// The sample of the move at time t (s): no allocation, never throws. A non-finite t gives a
/// NaN sample (the controller then refuses it with Status::non_finite_input).
template <int NJ>
inline ReferenceSampleT<NJ> sample(const QuinticTrajectory<NJ>& m, double t) noexcept {
  if (std::isnan(t)) return detail::nan_sample<NJ>();
  ReferenceSampleT<NJ> r;  // velocity and acceleration zero unless moving
  if (t <= m.t0) {
    r.xd = m.q0;
    return r;
  }
  if (t >= m.t1) {
    r.xd = m.q1;
    return r;
  }
  const double T = m.t1 - m.t0;
  const double tau = (t - m.t0) / T;
  const double tau2 = tau * tau, tau3 = tau2 * tau;
  const double s = tau3 * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double ds = tau2 * (30.0 + tau * (-60.0 + 30.0 * tau)) / T;
  const double dds = tau * (60.0 + tau * (-180.0 + 120.0 * tau)) / (T * T);
  const auto dq = m.q1 - m.q0;
  r.xd = m.q0 + s * dq;
  r.xd_dot = ds * dq;
  r.xd_ddot = dds * dq;
  return r;
}

}  // namespace armctl
