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

/// The zero controller of NJ joints has no parameters; the safety layer stays at its defaults
/// (only the finiteness check is on, and the fault torque is zero).
template <int NJ>
struct ZeroParamsT {
  static constexpr int kDof = NJ;
  SafetyParamsT<NJ> safety{};  ///< only for the skeleton's checks; stays at its defaults

  /// The field list (fields.hpp): the safety group only.
  template <class V>
  static void visit_fields(V&& v) {
    fields::of<ZeroParamsT>(v).group(
        "safety", &ZeroParamsT::safety,
        "accepted measurement ranges (defaults: finiteness only; not in the paper)", "");
  }
};
/// The 2-link arm's.
using ZeroParams = ZeroParamsT<2>;
/// Nothing is adapted; last_tau (always zero) for the skeleton's fault torque.
using ZeroState = NonAdaptiveState<2>;
/// τ (always zero) and the uniform fields; no internals.
using ZeroOutput = NonAdaptiveOutput<2, 0>;

/// Nothing is compensated, nothing is estimated: μ = 0.
template <int NJ, class Plant>
inline Vec<NJ> lumped_uncertainty(const ZeroParamsT<NJ>&, const Plant&, const Vec<NJ>&,
                                  const Vec<NJ>&, const ReferenceSampleT<NJ>&) noexcept {
  return Vec<NJ>::Zero();
}

/// The law τ = 0 for the controller skeleton.
template <int NJ>
struct ZeroLawT : NonAdaptiveLaw<NJ, 0> {
  using Base = NonAdaptiveLaw<NJ, 0>;
  using Params = ZeroParamsT<NJ>;
  using State = typename Base::State;
  using Output = typename Base::Output;
  using Estimates = typename Base::Estimates;
  static constexpr std::array<InternalGroup, 0> kInternalLayout{};
  struct Terms {};

  /// τ = 0 (dim n) whatever the measurement.
  static Vec<NJ> torque(const Params&, const State&, double, const Vec<NJ>&, const Vec<NJ>&,
                        const ReferenceSampleT<NJ>&, Terms&) noexcept {
    return Vec<NJ>::Zero();
  }
  static void commit(const Terms&, const Estimates&, State&, Output&) noexcept {}
};
/// The 2-link arm's zero law.
using ZeroLaw = ZeroLawT<2>;

/// A controller of NJ joints that always commands zero torque (no adaptive state, no internals).
template <int NJ>
using ZeroControllerT = Controller<ZeroLawT<NJ>>;
/// The 2-link arm's zero controller.
using ZeroController = ZeroControllerT<2>;

}  // namespace armctl
