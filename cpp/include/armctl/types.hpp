// armctl/types.hpp — fixed-size Eigen aliases and the status codes shared by all of armctl.
//
// Everything on the real-time path uses these fixed-size types: no heap, no exceptions.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace armctl {

/// A joint-space vector of NJ joints (positions, velocities, torques), fixed size.
template <int NJ>
using Vec = Eigen::Matrix<double, NJ, 1>;
/// A joint-space NJ×NJ matrix (inertia M(q), Coriolis C(q, q̇)), fixed size.
template <int NJ>
using Mat = Eigen::Matrix<double, NJ, NJ>;
/// The paper's 2-link arm (sec. 2.1): n = 2.
using Vec2 = Vec<2>;
using Mat2 = Mat<2>;

/// The joint count n of a model type (docs/DESIGN.md, "n joints and other models"): every
/// model declares `static constexpr int kDof`.
template <class Model>
inline constexpr int dof_v = Model::kDof;

/// Largest control period (s) a step or a simulation accepts: a dt above it is refused
/// (Status::invalid_dt) because one forward-Euler step of the adaptive laws (19)/(9) over it
/// would push the estimates past any physical scale and make every later step fail.
inline constexpr double kMaxDt = 3600.0;

/// True when dt is a usable control period: finite, > 0 and <= kMaxDt.
inline bool valid_dt(double dt) noexcept { return std::isfinite(dt) && dt > 0.0 && dt <= kMaxDt; }

/// What a step (or a simulation) did. `ok` is the only status under which a controller's
/// adaptive state changed; every other value leaves the state exactly as it was.
enum class Status : int {
  /// The step (or every step of the run) succeeded; τ and the adaptive state were updated.
  ok = 0,
  /// step: t, q, q̇ or the reference sample holds NaN or Inf (state kept, fault torque).
  non_finite_input = 1,
  /// step: dt is not finite, not > 0 or above kMaxDt (state kept, fault torque).
  invalid_dt = 2,
  /// step: τ or the updated estimates would be non-finite (state kept, fault torque).
  non_finite_output = 3,
  /// simulator: the plant state became non-finite (failed_step = that sample; rows before it
  /// are kept).
  diverged = 4,
  /// simulator: a settings or parameter field is invalid (invalid_field() names it), or the
  /// output storage is too small; nothing ran.
  invalid_parameter = 5,
  /// step: t, q, q̇ or the reference is finite but outside the accepted ranges of
  /// SafetyParams (state kept, fault torque returned).
  out_of_range_input = 6,
  /// simulator: the caller's poll hook asked the run to stop (the Python binding: a signal
  /// such as Ctrl-C); failed_step = the sample being computed, rows before it are kept.
  interrupted = 7,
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
    case Status::interrupted: return "interrupted";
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
