// armctl/gain_bound.hpp — the configure-time check of the one-period gain bound, for any model.
//
// A sampled loop that applies a linear gain K to the filtered variable (s of (19), z2 of (9))
// over one control period dt behaves, for small errors, like s_{k+1} ≈ (I − dt M⁻¹ K) s_k
// (docs/REALTIME.md, "One-period bound"); it is stable only while dt K / λmin(M) < 2. The
// nominal M̄ is the controller's model of M (M̄ ≤ M for a known fraction ≤ 1), so
//   K ≤ kGainBoundFactor · λmin(M̄) / dt,   kGainBoundFactor = 2,
// is necessary for the sampled loop; λmin(M̄) comes from the model's free function
// min_inertia_eigenvalue (model.hpp for ArmParams: exact; a model from a URDF: sampled
// configurations, computed at configure time). The mode that leaves the bound first is the
// eigenvector of the smallest eigenvalue of M̄; the check names the joint that dominates it
// (evaluated at the zero configuration q = 0, where the λmin eigenvector is taken).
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
  int joint = -1;              ///< index (0-based) of the joint that dominates the limiting mode
  double gain_value = 0.0;     ///< the total linear gain K the field gives (N m s/rad)
  double bound = 0.0;          ///< kGainBoundFactor · λmin(M̄) / dt (N m s/rad)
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

/// Fills `p` when the gain K exceeds `bound`; true when it did.
template <class Model>
inline bool exceeds(const char* gain, double K, double bound, const Model& nominal,
                    GainBoundProblem& p) noexcept {
  if (!(K > bound)) return false;
  p.gain = gain;
  p.gain_value = K;
  p.bound = bound;
  p.joint = limiting_joint(nominal);
  return true;
}
}  // namespace detail

/// The one-period bound of the FV law (19) at control period dt (s, valid_dt): r1 alone, then
/// r1 + robust_gain_max when the cap is finite (the largest small-‖s‖ gain of the robust
/// terms). Empty when both are inside kGainBoundFactor · λmin(M̄)/dt (or dt is invalid).
template <int N, class Model>
inline GainBoundProblem gain_bound_problem(const FVParams<N, Model>& p, double dt) noexcept {
  GainBoundProblem prob;
  if (!valid_dt(dt)) return prob;
  const double bound = max_loop_gain(p.nominal, dt, kGainBoundFactor);
  if (detail::exceeds("r1", p.r1, bound, p.nominal, prob)) return prob;
  if (p.robust_gain_max < std::numeric_limits<double>::infinity()) {
    detail::exceeds("robust_gain_max", p.r1 + p.robust_gain_max, bound, p.nominal, prob);
  }
  return prob;
}

/// The one-period bound of the backstepping law (9) at control period dt (s): the gain on z2,
/// k2 = (1 + 2 r2)/2 alone, then with the robust term at the initial estimate,
/// k2 + 2κ(θ̂(0) + ½). Empty when both are inside the bound (or dt is invalid).
template <int N, class Model>
inline GainBoundProblem gain_bound_problem(const BacksteppingParams<N, Model>& p,
                                           double dt) noexcept {
  GainBoundProblem prob;
  if (!valid_dt(dt)) return prob;
  const double bound = max_loop_gain(p.nominal, dt, kGainBoundFactor);
  const double k2 = 0.5 + p.r2;
  if (detail::exceeds("r2", k2, bound, p.nominal, prob)) return prob;
  detail::exceeds("kappa", k2 + 2.0 * p.kappa * (p.theta_hat0 + 0.5), bound, p.nominal, prob);
  return prob;
}

/// Writes the message for `p` into buf (at most n bytes, NUL-terminated): "<root>.<gain>: the
/// one-period gain bound ... is exceeded ...". Returns the length it wanted (0 when empty).
inline int describe(const GainBoundProblem& p, const char* root, char* buf,
                    std::size_t n) noexcept {
  if (n == 0) return 0;
  buf[0] = '\0';
  if (!p) return 0;
  return std::snprintf(
      buf, n,
      "%s%s%s: the loop gain %g N m s/rad exceeds the one-period bound 2 lambda_min(M_bar)/dt "
      "= %g N m s/rad (the sampled loop would diverge; the limiting mode moves mostly joint %d, "
      "counted from 0): lower the gain or the control period",
      root != nullptr ? root : "", (root != nullptr && *root != '\0') ? "." : "", p.gain,
      p.gain_value, p.bound, p.joint);
}

}  // namespace armctl
