// armctl/gain_bound.hpp — the configure-time check of the one-period gain bound, for any model.
//
// A sampled loop that applies a linear gain K to the filtered variable (s of (19), z2 of (9))
// over one control period dt behaves, for small errors, like s_{k+1} ≈ (I − dt M⁻¹ K) s_k
// (docs/REALTIME.md, "One-period bound"); it is stable only while dt K / λmin(M) < 2. The
// nominal M̄ is the controller's model of M (M̄ ≤ M for a known fraction ≤ 1), so
//   K ≤ kGainBoundFactor · λmin(M̄) / dt,   kGainBoundFactor = 2,
// is necessary for the sampled loop; λmin(M̄) comes from the model's free function
// min_inertia_eigenvalue (model.hpp for ArmParams: exact; a model from a URDF: sampled
// configurations, computed at configure time).
//
// Per-joint (diagonal) gains K = diag(k_i) (joint_gains.hpp): each joint's gain is checked
// against that joint's bound, which is the same λmin-based bound for every joint. It is the
// safe choice: k_i ≤ 2 λmin(M̄)/dt for every i gives λmax(M̄⁻¹K) ≤ max_i k_i / λmin(M̄) ≤ 2/dt,
// so the sampled loop is stable whatever M̄'s coupling; a bound from M̄_ii alone would not be
// (docs/DESIGN.md, "Per-joint gains"). The check names the gain and the joint, `r1[j]`: the
// joint with the largest gain over the bound. A uniform gain (every joint equal: the paper's
// scalar) is named `r1`, with the joint that dominates the eigenvector of λmin(M̄(0)), the mode
// that leaves the bound first.
//
// gain_bound_problem(params, dt) returns the first violated gain — nothing allocates, nothing
// throws — and describe() writes the message the bindings raise as one ValueError. The hardened
// FV preset (fv_controller.hpp) stays inside the bound with factor 1 by construction.
#pragma once

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>

#include "armctl/backstepping_controller.hpp"
#include "armctl/fv_controller.hpp"

namespace armctl {

/// The stability factor of the one-period bound: K ≤ 2 λmin(M̄) / dt.
inline constexpr double kGainBoundFactor = 2.0;

/// The first gain whose one-period bound is exceeded (fields-style: empty when none is).
struct GainBoundProblem {
  const char* gain = nullptr;  ///< the params field: "r1", "robust_gain_max", "r2" or "kappa"
  int joint = -1;              ///< the joint (0-based) whose gain exceeds the bound
  double gain_value = 0.0;     ///< the total linear gain K on that joint (N m s/rad)
  double bound = 0.0;          ///< kGainBoundFactor · λmin(M̄) / dt (N m s/rad)
  bool uniform = false;        ///< every joint has this gain (joint: the limiting mode's)
  explicit operator bool() const noexcept { return gain != nullptr; }
};

namespace detail {
/// The joint that dominates the eigenvector of λmin(M̄(0)) (largest |component|).
template <class Model>
inline int limiting_joint(const Model& nominal) noexcept {
  constexpr int NJ = dof_v<Model>;
  const Mat<NJ> M = inertia(nominal, Vec<NJ>::Zero().eval());
  Eigen::SelfAdjointEigenSolver<Mat<NJ>> es;
  es.compute(M, Eigen::ComputeEigenvectors);  // eigenvalues ascending
  int j = 0;
  es.eigenvectors().col(0).cwiseAbs().maxCoeff(&j);
  return j;
}

/// Fills `p` when some joint's total gain K_i = K(i) exceeds `bound` (the same for every
/// joint); true when one did. The joint named: the largest K_i (the first of equal ones), or,
/// when every K_i is equal, the limiting mode's joint.
template <class Model, int NJ>
inline bool exceeds(const char* gain, const Vec<NJ>& K, double bound, const Model& nominal,
                    GainBoundProblem& p) noexcept {
  int j = 0;
  const double kmax = K.maxCoeff(&j);
  if (!(kmax > bound)) return false;
  p.uniform = (K.array() == kmax).all();
  if (p.uniform) j = limiting_joint(nominal);
  p.gain = gain;
  p.gain_value = kmax;
  p.bound = bound;
  p.joint = j;
  return true;
}
}  // namespace detail

/// The one-period bound of the FV law (19) at control period dt (s, valid_dt), per joint i:
/// r1_i alone, then r1_i + robust_gain_max when the cap is finite (the largest small-‖s‖ gain
/// of the robust terms, the same on every joint). Empty when all are inside
/// kGainBoundFactor · λmin(M̄)/dt (or dt is invalid).
template <int N, class Model>
inline GainBoundProblem gain_bound_problem(const FVParams<N, Model>& p, double dt) noexcept {
  GainBoundProblem prob;
  if (!valid_dt(dt)) return prob;
  const double bound = max_loop_gain(p.nominal, dt, kGainBoundFactor);
  constexpr int NJ = dof_v<Model>;
  if (detail::exceeds("r1", p.r1.diag(), bound, p.nominal, prob)) return prob;
  if (p.robust_gain_max < std::numeric_limits<double>::infinity()) {
    const Vec<NJ> K = p.r1.array() + p.robust_gain_max;
    detail::exceeds("robust_gain_max", K, bound, p.nominal, prob);
  }
  return prob;
}

/// The one-period bound of the backstepping law (9) at control period dt (s), per joint i: the
/// gain on z2, k2_i = (1 + 2 r2_i)/2 alone, then with the robust term at the initial estimate,
/// k2_i + 2κ(θ̂(0) + ½). Empty when all are inside the bound (or dt is invalid).
template <int N, class Model>
inline GainBoundProblem gain_bound_problem(const BacksteppingParams<N, Model>& p,
                                           double dt) noexcept {
  GainBoundProblem prob;
  if (!valid_dt(dt)) return prob;
  const double bound = max_loop_gain(p.nominal, dt, kGainBoundFactor);
  constexpr int NJ = dof_v<Model>;
  const Vec<NJ> k2 = p.r2.array() + 0.5;
  if (detail::exceeds("r2", k2, bound, p.nominal, prob)) return prob;
  const Vec<NJ> K = k2.array() + 2.0 * p.kappa * (p.theta_hat0 + 0.5);
  detail::exceeds("kappa", K, bound, p.nominal, prob);
  return prob;
}

/// Writes the message for `p` into buf (at most n bytes, NUL-terminated): "<root>.<gain>[j]:
/// the loop gain ... of joint j exceeds the one-period bound ..." (the per-joint convention of
/// fields.hpp), or for a uniform gain "<root>.<gain>: the loop gain ... exceeds ... (the
/// limiting mode moves mostly joint j ...)". Returns the length it wanted (0 when empty).
inline int describe(const GainBoundProblem& p, const char* root, char* buf,
                    std::size_t n) noexcept {
  if (n == 0) return 0;
  buf[0] = '\0';
  if (!p) return 0;
  const char* dot = (root != nullptr && *root != '\0') ? "." : "";
  if (p.uniform) {
    return std::snprintf(
        buf, n,
        "%s%s%s: the loop gain %g N m s/rad exceeds the one-period bound 2 lambda_min(M_bar)/dt "
        "= %g N m s/rad (the sampled loop would diverge; the limiting mode moves mostly joint "
        "%d, counted from 0): lower the gain or the control period",
        root != nullptr ? root : "", dot, p.gain, p.gain_value, p.bound, p.joint);
  }
  return std::snprintf(
      buf, n,
      "%s%s%s[%d]: the loop gain %g N m s/rad of joint %d (counted from 0) exceeds the "
      "one-period bound 2 lambda_min(M_bar)/dt = %g N m s/rad (the sampled loop would "
      "diverge): lower the gain or the control period",
      root != nullptr ? root : "", dot, p.gain, p.joint, p.gain_value, p.joint, p.bound);
}

}  // namespace armctl
