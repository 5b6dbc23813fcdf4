// armctl/disturbance_observer.hpp — a generalized-momentum observer of the lumped disturbance.
//
// Not in the paper: its introduction motivates disturbance compensation, but both controllers
// of sec. 3 only bound the disturbance. This observer estimates the LUMPED disturbance d with
// respect to the nominal model the controller already knows,
//     M̄(q) q̈ + C̄(q, q̇) q̇ + Ḡ(q) + d = τ,
//     d = f(t, ω) + ΔM q̈ + ΔC q̇ + ΔG         (f = Fω + f_d of sec. 4; Δ = true − nominal)
// so it covers the exosystem part F ω (without needing 𝓜, F or ω), the bounded part f_d and
// the 40 % model error at once. With the momentum p = M̄ q̇ and Lemma 2 (M̄̇ = C̄ + C̄ᵀ):
//     ṗ = C̄ᵀ q̇ − Ḡ + τ − d,
// so over one control period [t_{k−1}, t_k], with τ_{k−1} held (zero-order hold),
//     d̄_k = τ_{k−1} + ½ (g_{k−1} + g_k) − (p_k − p_{k−1}) / dt,    g = C̄ᵀ q̇ − Ḡ
// is the period-mean of d (trapezoidal rule on the state-dependent part; no acceleration is
// measured), and the estimate is its first-order low-pass
//     d̂_k = d̂_{k−1} + γ (d̄_k − d̂_{k−1}),    γ = 1 − exp(−bandwidth · dt),
// the exact discretization of ḋ̂ = bandwidth (d − d̂) (the continuous momentum observer of
// De Luca & Mattone 2003), stable for every dt. The controller adds d̂ to its torque.
// τ_{k−1} is the torque actually applied (after saturation), so the observer never winds up.
// The first sample only primes the observer (d̂ stays at its initial value, zero).
//
// The state lives in the controller's State; every update is committed by the controller only
// when its step succeeds, so a bad sample leaves it exactly as it was.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "armctl/model.hpp"

namespace armctl {

/// Parameters of the lumped-disturbance observer (off by default).
struct DisturbanceObserverParams {
  bool enabled = false;     ///< add d̂ to the controller's torque
  double bandwidth = 50.0;  ///< rad/s, > 0: d̂ follows d as a first-order lag of this bandwidth
  double d_max = std::numeric_limits<double>::infinity();  ///< |d̂_i| ≤ d_max (N m), > 0

  /// The field list (fields.hpp). Not in the paper.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<DisturbanceObserverParams>(v);
    f("enabled", &DisturbanceObserverParams::enabled, fields::any_bool(), "",
      "add the estimate d_hat to the torque (not in the paper)", "");
    f("bandwidth", &DisturbanceObserverParams::bandwidth, fields::positive(), "rad/s",
      "first-order bandwidth of d_hat (not in the paper)", "");
    f("d_max", &DisturbanceObserverParams::d_max, fields::positive_or_inf(), "N m",
      "clamp |d_hat_i| <= d_max (not in the paper)", "");
  }
};

/// Observer state of NJ joints (part of the controller's State).
template <int NJ>
struct DisturbanceObserverStateT {
  Vec<NJ> d_hat = Vec<NJ>::Zero();     ///< d̂ (N m), the estimate added to τ
  Vec<NJ> p_prev = Vec<NJ>::Zero();    ///< M̄(q_{k−1}) q̇_{k−1}
  Vec<NJ> g_prev = Vec<NJ>::Zero();    ///< C̄ᵀ q̇ − Ḡ at k−1
  Vec<NJ> tau_prev = Vec<NJ>::Zero();  ///< the torque applied over [t_{k−1}, t_k]
  bool primed = false;                 ///< false until the first successful step
};
/// The 2-link arm's observer state.
using DisturbanceObserverState = DisturbanceObserverStateT<2>;

/// One observer update at sample k (not yet committed) from the model's momentum
/// pk = M̄(q_k) q̇_k and gk = C̄ᵀ q̇_k − Ḡ (NJ each, however computed) and dt: writes the
/// candidate next state into `next` (its tau_prev is left for the caller to set).
template <int NJ>
inline void observer_update_pg(const DisturbanceObserverParams& p,
                               const DisturbanceObserverStateT<NJ>& s, const Vec<NJ>& pk,
                               const Vec<NJ>& gk, double dt,
                               DisturbanceObserverStateT<NJ>& next) noexcept {
  next = s;
  if (s.primed) {
    const Vec<NJ> d_bar = s.tau_prev + 0.5 * (s.g_prev + gk) - (pk - s.p_prev) / dt;
    const double gamma = -std::expm1(-p.bandwidth * dt);  // 1 − exp(−K dt), accurate for small
    next.d_hat = s.d_hat + gamma * (d_bar - s.d_hat);
    for (int i = 0; i < NJ; ++i)
      next.d_hat(i) = std::min(std::max(next.d_hat(i), -p.d_max), p.d_max);
  }
  next.p_prev = pk;
  next.g_prev = gk;
  next.primed = true;
}

/// One observer update at sample k (not yet committed): from the committed state `s`, the
/// nominal model's M̄, C̄, Ḡ at (q_k, q̇_k) (`nom`, from dynamics_terms), q̇_k (NJ) and dt,
/// writes the candidate next state into `next` (its tau_prev is left for the caller to set to
/// the applied torque).
template <int NJ>
inline void observer_update(const DisturbanceObserverParams& p,
                            const DisturbanceObserverStateT<NJ>& s, const DynamicsTerms<NJ>& nom,
                            const Vec<NJ>& qd, double dt,
                            DisturbanceObserverStateT<NJ>& next) noexcept {
  const Vec<NJ> pk = nom.M * qd;
  const Vec<NJ> gk = nom.C.transpose() * qd - nom.G;
  observer_update_pg(p, s, pk, gk, dt, next);
}

/// The same update for the 2-link arm from its trig terms (the nominal arm at q_k).
inline void observer_update(const DisturbanceObserverParams& p, const DisturbanceObserverState& s,
                            const ArmParams& nominal, const ArmTrig& tr, const Vec2& qd,
                            double dt, DisturbanceObserverState& next) noexcept {
  const DynamicsTerms<2> nom{inertia(nominal, tr), coriolis(nominal, tr, qd),
                             gravity(nominal, tr)};
  observer_update(p, s, nom, qd, dt, next);
}

/// True when every number of the observer state is finite.
template <int NJ>
inline bool all_finite(const DisturbanceObserverStateT<NJ>& s) noexcept {
  return all_finite(s.d_hat) && all_finite(s.p_prev) && all_finite(s.g_prev) &&
         all_finite(s.tau_prev);
}

}  // namespace armctl
