// armctl/backstepping_controller.hpp — the NN-based backstepping controller of sec. 3.1.
//
// With k1 = (1 + 2 r1)/2 and k2 = (1 + 2 r2)/2 (per joint: r1, r2 are diagonal gains, the
// products below elementwise, k1 z1 = k1 ∘ z1; the paper's scalars are equal entries):
//   z1 = q − x_d,  α = ẋ_d − k1 z1                                                   (7)
//   z2 = q̇ − α,    α̇ = ẍ_d − k1 (q̇ − ẋ_d)
//   τ  = −k2 z2 + C̄ α + Ḡ − Ŵᵀ S(Z) − 2κ(θ̂ + ½) z2,   Z = [q, q̇, α, α̇]              (9)
//   Ŵ̇ = S z2ᵀ − σ1 Ŵ,   θ̂̇ = 2κ z2ᵀz2 − σ2 θ̂                                          (9)
//
// Departures from the print: (9) writes Ŵ̇ = z2ᵀS − σ1Ŵ, which has the wrong shape for Ŵ
// (N×2, one column per joint); S z2ᵀ is what cancels z2ᵀW̃ᵀS in V̇2 (DESIGN.md errata). The paper's
// robust gain `l1` clashes with the link length l1 and is called `kappa` here.
//
// Params (constant) are kept apart from State (the adaptive estimates Ŵ, θ̂). `step` computes τ
// with the current estimates, then advances the adaptive laws by one forward-Euler step of dt.
// It allocates nothing and throws nothing; on bad input it returns a status, sets τ to the
// fault torque (zero by default) and leaves the state exactly as it was.
//
// Real-time options (not in the paper; docs/REALTIME.md; all off by default, so the paper's
// controller is unchanged bit for bit): projection of θ̂ onto [theta_min, theta_max] and of Ŵ onto
// an element box |Ŵ_ij| ≤ W_bound or a Frobenius ball ‖Ŵ‖ ≤ W_bound (radial scaling) after each
// Euler step; the lumped-disturbance observer of disturbance_observer.hpp (d̂ added to τ); the
// safety layer of safety.hpp (measurement checks, torque limits with frozen adaptation).
#pragma once

#include <limits>

#include "armctl/controller.hpp"
#include "armctl/disturbance_observer.hpp"
#include "armctl/model.hpp"
#include "armctl/one_pass.hpp"
#include "armctl/rbf_network.hpp"
#include "armctl/safety.hpp"
#include "armctl/simd_weights.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

/// How Ŵ is kept bounded (besides the paper's σ1 leakage).
enum class WeightProjection : int {
  none = 0,  ///< no projection (the paper)
  box = 1,   ///< every element clipped to [−W_bound, W_bound]
  ball = 2,  ///< scaled back radially onto ‖Ŵ‖_F ≤ W_bound
};
/// The values of WeightProjection a field accepts, by name (fields.hpp).
constexpr fields::EnumList<WeightProjection, 3> enum_list(WeightProjection) {
  using W = WeightProjection;
  return {{W::none, W::box, W::ball}, {"none", "box", "ball"}};
}

/// Constant parameters of the backstepping controller (sec. 4.1 defaults) with N RBF nodes on
/// the nominal model type `Model` (ArmParams: the paper's 2-link arm; any model of
/// n = dof_v<Model> joints, docs/DESIGN.md "n joints and other models"). The network's input
/// is Z = [q, q̇, α, α̇] (4n entries, sec. 3.1); Ŵ is N×n (one column per joint).
template <int N, class Model = ArmParams>
struct BacksteppingParams {
  static constexpr int kDof = dof_v<Model>;  ///< joint count n
  using Network = RbfNetwork<N, 4 * kDof>;
  using Weights = Eigen::Matrix<double, N, kDof>;
  /// Gain of the virtual control (7), per joint (diagonal, dim n; a scalar sets every joint), > 0.
  JointGains<kDof> r1 = 10.0;
  /// Gain of the z2 feedback (9), per joint (diagonal, dim n; a scalar sets every joint), > 0.
  JointGains<kDof> r2 = 10.0;
  double kappa = 0.3;    ///< robust gain, the paper's `l1` of (9), > 0
  double sigma1 = 0.002; ///< σ-modification of Ŵ, ≥ 0
  double sigma2 = 0.1;   ///< σ-modification of θ̂, ≥ 0
  Model nominal = default_nominal<Model>();  ///< known model C̄, Ḡ (ArmParams: 60 %, sec. 4)
  Network network{};                         ///< RBF network on Z (4n inputs)
  Weights W_hat0 = Weights::Zero();          ///< Ŵ(0) (N×n), sec. 4.1: 0
  double theta_hat0 = 0.0;                                ///< θ̂(0), sec. 4.1: 0

  // --- bounded adaptation and safety (not in the paper; off by default) --------------------
  double theta_min = -std::numeric_limits<double>::infinity();  ///< projection of θ̂: lower end
  double theta_max = std::numeric_limits<double>::infinity();   ///< projection of θ̂: upper end
  WeightProjection W_projection = WeightProjection::none;       ///< projection of Ŵ
  double W_bound = std::numeric_limits<double>::infinity();     ///< box half-width / ball radius
  DisturbanceObserverParams observer{};  ///< lumped-disturbance observer (off by default)
  SafetyParamsT<kDof> safety{};          ///< limits and measurement ranges (off by default)

  BacksteppingParams() = default;
  /// The sec. 4.1 defaults with the known model `nominal_model`.
  explicit BacksteppingParams(const Model& nominal_model) : nominal(nominal_model) {}

  /// The field list (fields.hpp); the defaults are the member initializers above.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<BacksteppingParams>(v);
    f("r1", &BacksteppingParams::r1, fields::positive(), "1/s",
      "gain of the virtual control alpha, per joint (diagonal)", "(7)");
    f("r2", &BacksteppingParams::r2, fields::positive(), "N m s/rad",
      "gain on z2, per joint (diagonal)", "(9)");
    f("kappa", &BacksteppingParams::kappa, fields::positive(), "s/rad",
      "robust gain, the paper's l1 (renamed: not a link length)", "(9)");
    f("sigma1", &BacksteppingParams::sigma1, fields::non_negative(), "1/s",
      "sigma-modification of W_hat", "(9)");
    f("sigma2", &BacksteppingParams::sigma2, fields::non_negative(), "1/s",
      "sigma-modification of theta_hat", "(9)");
    f.group("nominal", &BacksteppingParams::nominal, "the known (nominal) model for C_bar, G_bar",
            "sec. 4");
    f.group("network", &BacksteppingParams::network,
            kDof == 2 ? "the RBF network on Z = [q, qd, alpha, alpha_dot] (8 inputs)"
                      : "the RBF network on Z = [q, qd, alpha, alpha_dot] (4n inputs)",
            "sec. 2.2");
    f("W_hat0", &BacksteppingParams::W_hat0, fields::finite(), "N m",
      kDof == 2 ? "initial W_hat (N, 2)" : "initial W_hat (N, n)", "sec. 4.1");
    f("theta_hat0", &BacksteppingParams::theta_hat0, fields::finite(), "N m", "initial theta_hat",
      "sec. 4.1");
    f("theta_min", &BacksteppingParams::theta_min, fields::lower_end(), "N m",
      "projection of theta_hat: lower end (not in the paper)", "");
    f("theta_max", &BacksteppingParams::theta_max,
      fields::upper_end("theta_min", ">= theta_min and not -inf (+inf allowed)"), "N m",
      "projection of theta_hat: upper end (not in the paper)", "");
    f("W_projection", &BacksteppingParams::W_projection,
      fields::one_of("one of the WeightProjection values"), "",
      "projection of W_hat: none, box (|W_ij| <= W_bound) or ball (|W|_F <= W_bound) (not in the "
      "paper)", "");
    f("W_bound", &BacksteppingParams::W_bound, fields::positive_or_inf(), "N m",
      "half-width of the box or radius of the ball for W_hat (not in the paper)", "");
    f.group("observer", &BacksteppingParams::observer, fields::kObserverDoc, "");
    f.group("safety", &BacksteppingParams::safety, fields::kSafetyDoc, "");
  }
};

/// Mutable state of N nodes and NJ joints: the adaptive estimates.
template <int N, int NJ = 2>
struct BacksteppingState {
  Eigen::Matrix<double, N, NJ> W_hat = Eigen::Matrix<double, N, NJ>::Zero();  ///< Ŵ (N×n)
  double theta_hat = 0.0;                                                     ///< θ̂
  DisturbanceObserverStateT<NJ> observer{};  ///< used only when params.observer.enabled
  Vec<NJ> last_tau = Vec<NJ>::Zero();        ///< the torque of the last successful step
};

/// What one step of NJ joints computed (the quantities the paper plots).
template <int NJ>
struct BacksteppingOutputT {
  Vec<NJ> tau = Vec<NJ>::Zero();        ///< control torque (N m)
  Vec<NJ> z1 = Vec<NJ>::Zero();         ///< position error q − x_d
  Vec<NJ> z2 = Vec<NJ>::Zero();         ///< velocity error q̇ − α
  Vec<NJ> alpha = Vec<NJ>::Zero();      ///< virtual control α (7)
  Vec<NJ> alpha_dot = Vec<NJ>::Zero();  ///< α̇
  Vec<NJ> nn_output = Vec<NJ>::Zero();  ///< Ŵᵀ S, the estimate of μ
  double theta_hat = 0.0;  ///< θ̂ after the update
  double W_norm = 0.0;     ///< ‖Ŵ‖ (Frobenius) after the update
  bool saturated = false;  ///< some joint hit its torque limit (adaptation frozen if set)
  Vec<NJ> d_hat = Vec<NJ>::Zero();      ///< observer estimate added to τ (zero when off)
  static constexpr int kInternals = 5 * NJ + 2;
};
/// The 2-link arm's backstepping output.
using BacksteppingOutput = BacksteppingOutputT<2>;

/// The initial state (Ŵ(0), θ̂(0)) of the parameters.
template <int N, class Model>
inline BacksteppingState<N, dof_v<Model>> initial_state(
    const BacksteppingParams<N, Model>& p) noexcept {
  BacksteppingState<N, dof_v<Model>> s;
  s.W_hat = p.W_hat0;
  s.theta_hat = p.theta_hat0;
  return s;
}

/// The backstepping errors of (7) at (q, q̇, reference sample), with k1 = (1 + 2 r1)/2 per
/// joint: z1 = q − x_d, α = ẋ_d − k1 ∘ z1, α̇ = ẍ_d − k1 ∘ (q̇ − ẋ_d), z2 = q̇ − α (dim n each).
template <int NJ>
struct BacksteppingErrorsT {
  Vec<NJ> z1, alpha, alpha_dot, z2;
};
/// The 2-link arm's.
using BacksteppingErrors = BacksteppingErrorsT<2>;
template <int N, class Model>
inline BacksteppingErrorsT<dof_v<Model>> backstepping_errors(
    const BacksteppingParams<N, Model>& p, const Vec<dof_v<Model>>& q,
    const Vec<dof_v<Model>>& qd, const ReferenceSampleT<dof_v<Model>>& ref) noexcept {
  const Vec<dof_v<Model>> k1 = p.r1.array() + 0.5;  // per joint; 0.5 + r1_i rounds alike
  BacksteppingErrorsT<dof_v<Model>> b;
  b.z1 = q - ref.xd;
  b.alpha = ref.xd_dot - k1.cwiseProduct(b.z1);
  b.alpha_dot = ref.xd_ddot - k1.cwiseProduct(qd - ref.xd_dot);
  b.z2 = qd - b.alpha;
  return b;
}

/// The true lumped uncertainty μ = −ΔC α − ΔG − M α̇ (5) that the network estimates, computed
/// with the true model `plant` and the nominal model of `p` at (q, q̇, reference) (n joints).
template <int N, class Model, class Plant>
inline Vec<dof_v<Model>> lumped_uncertainty(const BacksteppingParams<N, Model>& p,
                                            const Plant& plant, const Vec<dof_v<Model>>& q,
                                            const Vec<dof_v<Model>>& qd,
                                            const ReferenceSampleT<dof_v<Model>>& ref) noexcept {
  constexpr int NJ = dof_v<Model>;
  const BacksteppingErrorsT<NJ> b = backstepping_errors(p, q, qd, ref);
  const DynamicsTerms<NJ> tru = dynamics_terms(plant, q, qd);
  const DynamicsTerms<NJ> nom = dynamics_terms(p.nominal, q, qd);
  const Mat<NJ> dC = tru.C - nom.C;
  const Vec<NJ> dG = tru.G - nom.G;
  return -dC * b.alpha - dG - tru.M * b.alpha_dot;
}

/// The backstepping law (9) for the controller skeleton (controller.hpp): τ with the current
/// estimates Ŵ, θ̂, then the candidate estimates of one forward-Euler step of the adaptive laws;
/// n = dof_v<Model>.
template <int N, class Model = ArmParams>
struct BacksteppingLaw {
  static constexpr int kDof = dof_v<Model>;
  using Params = BacksteppingParams<N, Model>;
  using State = BacksteppingState<N, kDof>;
  using Output = BacksteppingOutputT<kDof>;
  using Weights = typename Params::Weights;
  using V = Vec<kDof>;
  static constexpr bool kObserver = true;
  static constexpr int kNodes = N;
  static constexpr int kAdaptiveParameters = kDof * N + 1;
  static constexpr std::array<InternalGroup, 7> kInternalLayout = {
      {{"z1", kDof}, {"z2", kDof}, {"alpha", kDof}, {"alpha_dot", kDof}, {"nn_output", kDof},
       {"theta_hat", 1}, {"W_norm", 1}}};

  /// Whether the nominal model gives M̄ a + C̄ w + Ḡ in one pass (one_pass.hpp): then C̄ α + Ḡ
  /// of (9) is that pass with a = 0, w = α, without the matrices.
  static constexpr bool kOnePass = has_mcw_g_v<Model>;

  /// What the torque computed: the errors of (7), S(Z) (dim N), Ŵᵀ S (dim n), and what the
  /// observer reads of the nominal model at (q, q̇): M̄, C̄, Ḡ on the matrix path (C̄, Ḡ also
  /// for (9)), M̄ q̇ and C̄ᵀ q̇ − Ḡ on the one-pass path (filled only while the observer is on).
  struct Terms {
    BacksteppingErrorsT<kDof> b;
    typename Params::Network::Output S;
    V nn;
    ObserverTermsOf<Model> nom;
  };
  /// The candidate estimates Ŵ (N×n), θ̂, and ‖Ŵ‖² (set by adapt() when its kernel summed it
  /// in Eigen's order, W_sq_known; else by finite()).
  struct Estimates {
    Weights W;
    double theta_hat;
    double W_sq;
    bool W_sq_known = false;
  };

  static State initial_state(const Params& p) noexcept { return armctl::initial_state(p); }

  /// τ of (9), −k2 ∘ z2 + C̄ α + Ḡ − Ŵᵀ S(Z) − 2κ(θ̂ + ½) z2 with Z = [q, q̇, α, α̇] and the
  /// current Ŵ, θ̂ of `state`, at (q, q̇, reference sample); t unused. Fills `k`; returns τ.
  static V torque(const Params& p, const State& state, double /*t*/, const V& q, const V& qd,
                  const ReferenceSampleT<kDof>& ref, Terms& k) noexcept {
    const V k2 = p.r2.array() + 0.5;  // per joint (9)
    k.b = backstepping_errors(p, q, qd, ref);
    const V& z2 = k.b.z2;
    Eigen::Matrix<double, 4 * kDof, 1> Z;
    Z << q, qd, k.b.alpha, k.b.alpha_dot;
    p.network.evaluate_into(Z, k.S);  // S(Z) straight into the terms (no copy)
    // Ŵᵀ S: from the AVX2 kernel of simd_weights.hpp where it sums in Eigen's order, else Eigen.
    if (!detail::weight_product(state.W_hat, k.S.data(), k.nn.data()))
      k.nn = state.W_hat.transpose() * k.S;
    if constexpr (kOnePass) {
      // C̄ α + Ḡ of (9) = M̄ 0 + C̄(q, q̇) α + Ḡ in one recursive pass
      const V cg = passivity_terms(p.nominal, q, qd, V::Zero().eval(), k.b.alpha,
                                   p.observer.enabled, k.nom);
      return -k2.cwiseProduct(z2) + cg - k.nn - 2.0 * p.kappa * (state.theta_hat + 0.5) * z2;
    } else {
      k.nom = dynamics_terms(p.nominal, q, qd);
      return -k2.cwiseProduct(z2) + k.nom.C * k.b.alpha + k.nom.G - k.nn -
             2.0 * p.kappa * (state.theta_hat + 0.5) * z2;
    }
  }

  /// One forward-Euler step over dt of the adaptive laws (9), Ŵ̇ = S z2ᵀ − σ1 Ŵ and
  /// θ̂̇ = 2κ z2ᵀz2 − σ2 θ̂, then the projections of θ̂ and Ŵ (identity when off).
  static void adapt(const Params& p, const State& state, const Terms& k, double dt,
                    Estimates& next) noexcept {
    const typename Params::Network::Output& S = k.S;
    const V& z2 = k.b.z2;
    // Ŵ_new = Ŵ + dt (S z2ᵀ − σ1 Ŵ), entry by entry Ŵ_ij + dt (S_i z2_j − σ1 Ŵ_ij): one column
    // (joint) at a time, written straight into the candidate (no N×n temporary for the outer
    // product S z2ᵀ, none for Ŵ_new); the same operations in the same order as the matrix
    // expression, so the same bits.
    // From 8 nodes on, the AVX2 kernels of simd_weights.hpp (four lanes) when the CPU has them;
    // for a weight type whose ‖Ŵ‖² Eigen sums in four-lane order, ‖Ŵ_new‖² comes along.
    Weights& W_new = next.W;
    next.W_sq_known = false;
    if constexpr (detail::SquaredNormIsFourLane<Weights>::value) {
      next.W_sq_known = detail::weight_update_sq(state.W_hat, S.data(), z2.data(), p.sigma1, dt,
                                                 W_new, &next.W_sq);
    }
    for (int j = 0; j < kDof && !next.W_sq_known; ++j) {
      if constexpr (N >= 8) {
        if (detail::weight_column_update(state.W_hat.col(j).data(), S.data(), z2(j), p.sigma1,
                                         dt, W_new.col(j).data(), N))
          continue;
      }
      W_new.col(j) = state.W_hat.col(j) + dt * (S * z2(j) - p.sigma1 * state.W_hat.col(j));
    }
    double theta_new =
        state.theta_hat + dt * (2.0 * p.kappa * z2.squaredNorm() - p.sigma2 * state.theta_hat);
    next.theta_hat = project(theta_new, p.theta_min, p.theta_max);
    if (p.W_projection == WeightProjection::box) {
      W_new = W_new.cwiseMax(-p.W_bound).cwiseMin(p.W_bound);
      next.W_sq_known = false;
    } else if (p.W_projection == WeightProjection::ball) {
      // Eigen's norm() is sqrt(squaredNorm()): the sum of the kernel when it ran.
      const double nrm = next.W_sq_known ? std::sqrt(next.W_sq) : W_new.norm();
      if (nrm > p.W_bound) {
        W_new *= p.W_bound / nrm;
        next.W_sq_known = false;
      }
    }
  }
  /// The estimates kept while a joint saturates.
  static void hold(const State& state, Estimates& next) noexcept {
    detail::copy_weights(state.W_hat, next.W);
    next.theta_hat = state.theta_hat;
    next.W_sq_known = false;
  }
  /// A NaN or ±Inf entry makes the sum of squares non-finite, so a finite ‖Ŵ‖² proves every
  /// entry finite; only a non-finite one (or an overflow of finite entries) needs the entrywise
  /// check. ‖Ŵ‖² is kept for the W_norm output (Eigen's norm() is sqrt(squaredNorm())).
  static bool finite(Estimates& next) noexcept {
    if (!next.W_sq_known) next.W_sq = next.W.squaredNorm();
    return (std::isfinite(next.W_sq) || all_finite(next.W)) && std::isfinite(next.theta_hat);
  }
  /// Writes the new estimates into `state` and the law's quantities into `out`.
  static void commit(const Terms& k, const Estimates& next, State& state, Output& out) noexcept {
    detail::copy_weights(next.W, state.W_hat);  // four lanes on the AVX2 path
    state.theta_hat = next.theta_hat;
    out.z1 = k.b.z1;
    out.z2 = k.b.z2;
    out.alpha = k.b.alpha;
    out.alpha_dot = k.b.alpha_dot;
    out.nn_output = k.nn;
    out.theta_hat = next.theta_hat;
    out.W_norm = std::sqrt(next.W_sq);
  }
  /// The internals of `o` in the order of kInternalLayout.
  static std::array<double, Output::kInternals> internals(const Output& o) noexcept {
    std::array<double, Output::kInternals> r{};
    const V* groups[5] = {&o.z1, &o.z2, &o.alpha, &o.alpha_dot, &o.nn_output};
    for (int g = 0; g < 5; ++g)
      for (int i = 0; i < kDof; ++i) r[g * kDof + i] = (*groups[g])(i);
    r[5 * kDof] = o.theta_hat;
    r[5 * kDof + 1] = o.W_norm;
    return r;
  }
};

/// The law of BacksteppingParams: the generic free `step(params, state, t, q, qd, ref, dt, out)` of
/// controller.hpp runs controller_step with it.
template <int N, class Model>
struct LawOf<BacksteppingParams<N, Model>> {
  using type = BacksteppingLaw<N, Model>;
};

/// The backstepping controller (N nodes; nominal model type Model, the 2-link arm by
/// default): constant parameters, adaptive state and the last output.
template <int N, class Model = ArmParams>
using BacksteppingController = Controller<BacksteppingLaw<N, Model>>;

}  // namespace armctl
