// armctl/zero_controller.hpp — τ = 0: the unforced plant, for open-loop and energy checks.
//
// It runs through the controller skeleton (controller.hpp) like every controller, with the
// safety layer always at its defaults (off): a bad dt → Status::invalid_dt, a non-finite
// measurement → Status::non_finite_input, τ = 0 in every case.
#pragma once

#include "armctl/controller.hpp"
#include "armctl/model.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

/// The zero controller has no parameters; the safety layer stays at its defaults (only the
/// finiteness check is on, and the fault torque is zero).
struct ZeroParams {
  SafetyParams safety{};  ///< only for the skeleton's checks; stays at its defaults

  /// The field list (fields.hpp): the safety group only.
  template <class V>
  static void visit_fields(V&& v) {
    v(fields::group("safety", &ZeroParams::safety,
                    "accepted measurement ranges (defaults: finiteness only; not in the paper)", ""));
  }
};
/// Nothing is adapted; last_tau (always zero) for the skeleton's fault torque.
struct ZeroState {
  Vec2 last_tau = Vec2::Zero();
};
/// τ (always zero) and the uniform fields; no internals.
struct ZeroOutput {
  Vec2 tau = Vec2::Zero();
  bool saturated = false;
  Vec2 d_hat = Vec2::Zero();
  static constexpr int kInternals = 0;
};

/// Nothing is compensated, nothing is estimated: μ = 0.
inline Vec2 lumped_uncertainty(const ZeroParams&, const ArmParams&, const Vec2&, const Vec2&,
                               const ReferenceSample&) noexcept {
  return Vec2::Zero();
}

/// The law τ = 0 for the controller skeleton.
struct ZeroLaw : NonAdaptiveLaw {
  using Params = ZeroParams;
  using State = ZeroState;
  using Output = ZeroOutput;
  static constexpr std::array<InternalGroup, 0> kInternalLayout{};
  struct Terms {};

  static State initial_state(const Params&) noexcept { return State{}; }
  /// τ = 0 (dim 2) whatever the measurement.
  static Vec2 torque(const Params&, const State&, double, const Vec2&, const Vec2&,
                     const ReferenceSample&, Terms&) noexcept {
    return Vec2::Zero();
  }
  static void commit(const Terms&, const Estimates&, State&, Output&) noexcept {}
  static std::array<double, 0> internals(const Output&) noexcept { return {}; }
};

/// A controller that always commands zero torque (no adaptive state, no internals).
using ZeroController = Controller<ZeroLaw>;

}  // namespace armctl
