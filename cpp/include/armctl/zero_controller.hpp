// armctl/zero_controller.hpp — τ = 0: the unforced plant, for open-loop and energy checks.
#pragma once

#include "armctl/model.hpp"
#include "armctl/reference.hpp"

namespace armctl {

/// A controller that always commands zero torque (no adaptive state, no internals).
class ZeroController {
 public:
  static constexpr int kAdaptiveParameters = 0;
  static constexpr int kInternalGroups = 0;
  struct Output {
    static constexpr int kInternals = 0;
  };
  Status step(double t, const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
              Vec2& tau) noexcept {
    tau.setZero();
    if (!valid_dt(dt)) return Status::invalid_dt;
    if (!(std::isfinite(t) && all_finite(q) && all_finite(qd) && all_finite(ref)))
      return Status::non_finite_input;
    return Status::ok;
  }
  Vec2 lumped_uncertainty(const ArmParams&, double, const Vec2&, const Vec2&,
                          const ReferenceSample&) const noexcept {
    return Vec2::Zero();
  }
  void write_internals(double*) const noexcept {}
  static const char* internal_name(int) noexcept { return ""; }
  static int internal_width(int) noexcept { return 0; }
  void reset() noexcept {}
};

}  // namespace armctl
