// armctl/types.hpp — fixed-size Eigen aliases and the status codes shared by all of armctl.
//
// Everything on the real-time path uses these fixed-size types: no heap, no exceptions.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace armctl {

using Vec2 = Eigen::Matrix<double, 2, 1>;
using Mat2 = Eigen::Matrix<double, 2, 2>;

/// What a step (or a simulation) did. `ok` is the only status under which a controller's
/// adaptive state changed; every other value leaves the state exactly as it was.
enum class Status : int {
  ok = 0,
  non_finite_input = 1,   ///< t, q, q̇ or the reference sample holds NaN or Inf
  invalid_dt = 2,         ///< dt is not finite and positive
  non_finite_output = 3,  ///< τ or the updated estimates would be non-finite (state kept)
  diverged = 4,           ///< simulator: the plant state became non-finite
  invalid_parameter = 5,  ///< simulator: settings or parameters are non-physical
  out_of_range_input = 6, ///< t, q, q̇ or the reference is finite but outside the accepted
                          ///< ranges of SafetyParams (state kept, fault torque returned)
};

/// Human-readable name of a status (static storage, never allocates).
inline const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::non_finite_input: return "non_finite_input";
    case Status::invalid_dt: return "invalid_dt";
    case Status::non_finite_output: return "non_finite_output";
    case Status::diverged: return "diverged";
    case Status::invalid_parameter: return "invalid_parameter";
    case Status::out_of_range_input: return "out_of_range_input";
  }
  return "unknown";
}

/// True when every coefficient of `x` is finite.
template <typename Derived>
inline bool all_finite(const Eigen::MatrixBase<Derived>& x) noexcept {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x.coeff(i))) return false;
  }
  return true;
}

}  // namespace armctl
