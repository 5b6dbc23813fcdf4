// armctl/one_pass.hpp — the laws' nominal-model terms in one recursive pass, when the model
// offers it.
//
// Both adaptive laws need the nominal model M̄, C̄, Ḡ only through one product
//     M̄(q) a + C̄(q, q̇) w + Ḡ(q)
// for one pair (a, w): FV (19), τ = −R1 s + C̄ q̇ + Ḡ − C̄ s − M̄ L + robust terms, is a = −L,
// w = q̇ − s; backstepping (9), τ = −k2 z2 + C̄ α + Ḡ − Ŵᵀ S − 2κ(θ̂ + ½) z2, is a = 0, w = α.
// A model that computes this product in one Newton–Euler pass (the passivity-based form of
// Niemeyer & Slotine: PinocchioModel's mcw_g) provides the free function
//     mcw_g(model, q, qd, a, w)                                  → M a + C(q, q̇) w + G   (NJ)
// and, for the lumped-disturbance observer (disturbance_observer.hpp), which needs the
// momentum M̄ q̇ and C̄ᵀ q̇ − Ḡ (Lemma 2) rather than that product, optionally
//     mcw_g(model, q, qd, a, w, momentum, drift)                 → the same, and
//     momentum = M q̇, drift = C(q, q̇)ᵀ q̇ − G in the same pass   (NJ each),
// both found by argument-dependent lookup like every other model function. The laws then use
// them instead of the matrices; a model without mcw_g (the paper's closed-form 2-link arm,
// ArmParams) keeps the matrix path of dynamics_terms, so its runs stay bit-identical.
// Everything else that reads the nominal matrices (the gain-bound check and the hardened
// preset's cap at configure time: λmin(M̄); lumped_uncertainty, recorded by the simulator)
// keeps them. All evaluations here are real-time safe: no allocation, no exception.
#pragma once

#include <type_traits>
#include <utility>

#include "armctl/disturbance_observer.hpp"
#include "armctl/model.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// What the momentum observer needs of the nominal model at (q_k, q̇_k): p = M̄ q̇ and
/// g = C̄ᵀ q̇ − Ḡ (NJ each). The laws' Terms hold it instead of DynamicsTerms on the one-pass
/// path; observer_update below accepts it.
template <int NJ>
struct MomentumTerms {
  Vec<NJ> p = Vec<NJ>::Zero();  ///< M̄(q) q̇ (N m s)
  Vec<NJ> g = Vec<NJ>::Zero();  ///< C̄(q, q̇)ᵀ q̇ − Ḡ(q) (N m)
};

namespace detail {
template <class Model, class = void>
struct has_mcw_g : std::false_type {};
template <class Model>
struct has_mcw_g<Model, std::void_t<decltype(mcw_g(
                            std::declval<const Model&>(), std::declval<const Vec<dof_v<Model>>&>(),
                            std::declval<const Vec<dof_v<Model>>&>(),
                            std::declval<const Vec<dof_v<Model>>&>(),
                            std::declval<const Vec<dof_v<Model>>&>()))>> : std::true_type {};
template <class Model, class = void>
struct has_mcw_g_momentum : std::false_type {};
template <class Model>
struct has_mcw_g_momentum<
    Model, std::void_t<decltype(mcw_g(
               std::declval<const Model&>(), std::declval<const Vec<dof_v<Model>>&>(),
               std::declval<const Vec<dof_v<Model>>&>(), std::declval<const Vec<dof_v<Model>>&>(),
               std::declval<const Vec<dof_v<Model>>&>(), std::declval<Vec<dof_v<Model>>&>(),
               std::declval<Vec<dof_v<Model>>&>()))>> : std::true_type {};
}  // namespace detail

/// True when the model provides mcw_g(model, q, qd, a, w): the laws then use the one pass.
template <class Model>
inline constexpr bool has_mcw_g_v = detail::has_mcw_g<Model>::value;
/// True when it also provides the observer's momentum and drift in the same pass.
template <class Model>
inline constexpr bool has_mcw_g_momentum_v = detail::has_mcw_g_momentum<Model>::value;

/// What a law's Terms keep of the nominal model for the observer: MomentumTerms on the
/// one-pass path, the matrices (DynamicsTerms) otherwise.
template <class Model>
using ObserverTermsOf = std::conditional_t<has_mcw_g_v<Model>, MomentumTerms<dof_v<Model>>,
                                           DynamicsTerms<dof_v<Model>>>;

/// M̄ a + C̄(q, q̇) w + Ḡ (NJ) of a model with mcw_g; when `observer` (the observer is on) also
/// fills `obs` with M̄ q̇ and C̄ᵀ q̇ − Ḡ — in the same pass if the model offers it, else from the
/// matrices (as observer_update computes them). q, qd, a, w: NJ each.
template <class Model>
inline Vec<dof_v<Model>> passivity_terms(const Model& m, const Vec<dof_v<Model>>& q,
                                         const Vec<dof_v<Model>>& qd,
                                         const Vec<dof_v<Model>>& a, const Vec<dof_v<Model>>& w,
                                         bool observer,
                                         MomentumTerms<dof_v<Model>>& obs) noexcept {
  static_assert(has_mcw_g_v<Model>, "passivity_terms needs a model with mcw_g");
  if (observer) {
    if constexpr (has_mcw_g_momentum_v<Model>) {
      return mcw_g(m, q, qd, a, w, obs.p, obs.g);
    } else {
      const DynamicsTerms<dof_v<Model>> t = dynamics_terms(m, q, qd);
      obs.p = t.M * qd;
      obs.g = t.C.transpose() * qd - t.G;
    }
  }
  return mcw_g(m, q, qd, a, w);
}

/// The observer update of disturbance_observer.hpp from MomentumTerms (the one-pass path):
/// the same update with p_k = nom.p and g_k = nom.g (q̇_k is already in them).
template <int NJ>
inline void observer_update(const DisturbanceObserverParams& p,
                            const DisturbanceObserverStateT<NJ>& s, const MomentumTerms<NJ>& nom,
                            const Vec<NJ>& /*qd*/, double dt,
                            DisturbanceObserverStateT<NJ>& next) noexcept {
  observer_update_pg(p, s, nom.p, nom.g, dt, next);
}

}  // namespace armctl
