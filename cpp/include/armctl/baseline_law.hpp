// armctl/baseline_law.hpp — the law skeleton the two baselines share (PD, computed torque).
//
// Both baselines (not in the paper; docs/STUDIES.md) compute the tracking errors
//   e = q − x_d,  ė = q̇ − ẋ_d
// first, then a torque from them by their own formula; neither adapts anything nor has an
// observer (NonAdaptiveLaw, controller.hpp), and both report e, ė (computed torque also its
// commanded acceleration v) as internals. BaselineLaw<Formula> is that law, written once; a
// baseline contributes only its Formula:
//   kDof      the joint count n;
//   kGroups   how many of e, ė, v it reports (PD: 2, computed torque: 3);
//   Params    its constant parameters;
//   torque(p, q, qd, ref, k)   τ (dim n) from the errors k.e, k.edot already in the Terms `k`
//             (and k.v written there when kGroups == 3).
// The arithmetic is the formula's own, in the order it writes it: the baselines' runs stay bit
// for bit what they were.
#pragma once

#include <array>

#include "armctl/controller.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

namespace detail {
/// The first `Groups` of the internals e, ė, v (each n = NJ wide).
template <int NJ, int Groups>
constexpr std::array<InternalGroup, Groups> baseline_layout() noexcept {
  const std::array<InternalGroup, 3> all = {{{"e", NJ}, {"edot", NJ}, {"v", NJ}}};
  std::array<InternalGroup, Groups> r{};
  for (int g = 0; g < Groups; ++g) r[g] = all[g];
  return r;
}
}  // namespace detail

/// The law of a baseline whose torque formula is `Formula` (see the top of this file), for the
/// controller skeleton (controller.hpp).
template <class Formula>
struct BaselineLaw : NonAdaptiveLaw<Formula::kDof, Formula::kGroups> {
  static constexpr int NJ = Formula::kDof;
  static constexpr int kGroups = Formula::kGroups;
  static_assert(kGroups == 2 || kGroups == 3, "a baseline reports e, edot and optionally v");
  using Base = NonAdaptiveLaw<NJ, kGroups>;
  using Params = typename Formula::Params;
  using State = typename Base::State;
  using Output = typename Base::Output;
  using Estimates = typename Base::Estimates;
  using V = Vec<NJ>;
  static constexpr std::array<InternalGroup, kGroups> kInternalLayout =
      detail::baseline_layout<NJ, kGroups>();

  /// What the torque computed: e = q − x_d, ė = q̇ − ẋ_d and, for computed torque, the
  /// commanded acceleration v (dim n each; v unused when kGroups == 2).
  struct Terms {
    V e, edot, v;
  };

  /// e, ė, then τ by the baseline's formula at (q, q̇, reference sample); t unused (the
  /// baselines are time-invariant).
  static V torque(const Params& p, const State&, double /*t*/, const V& q, const V& qd,
                  const ReferenceSampleT<NJ>& ref, Terms& k) noexcept {
    k.e = q - ref.xd;
    k.edot = qd - ref.xd_dot;
    return Formula::torque(p, q, qd, ref, k);
  }
  /// Writes e, ė (and v) into `out` (there is no state to update).
  static void commit(const Terms& k, const Estimates&, State&, Output& out) noexcept {
    out.e = k.e;
    out.edot = k.edot;
    if constexpr (kGroups == 3) out.v = k.v;
  }
};

}  // namespace armctl
