// armctl/fv_controller.hpp — the filtered-variable (FV) controller of sec. 3.2.
//
//   e = q − x_d,  ė = q̇ − ẋ_d,  s = β e + ė,  L = β ė − ẍ_d,  φ = ‖S([q, q̇])‖ + 1
//   o(t) = o0 exp(−o_rate t)
//   τ = −R1 s + C̄ q̇ + Ḡ − C̄ s − M̄ L,   R1 = diag(r1) (the paper's scalar r1: every entry r1)
//       − 2 s θ̂² / sqrt(‖s‖² θ̂² + o²) − s â² φ² / sqrt(‖s‖² â² φ² + o²)            (19)
//   θ̂̇ = 2‖s‖,  â̇ = ‖s‖ φ       (consistent with the proof (21)-(22), the default)
//   â̇ = 2‖s‖,  θ̂̇ = ‖s‖ φ       (as printed in (19), AdaptiveLaw::printed)
//
// Departures from the print (DESIGN.md errata): the paper defines L = ÿ_d + β1 ė, but ṡ = β ė + ẍ − ẍ_d
// gives L = β ė − ẍ_d. The printed adaptive laws are swapped with respect to the proof, which
// cancels 2‖s‖θ̃ with θ̃θ̂̇ and ‖s‖ãφ with ãâ̇; the printed form stays available as an option.
//
// Params (constant) are kept apart from State (â, θ̂). `step` computes τ with the current
// estimates, then advances the adaptive laws by one forward-Euler step of dt. It allocates
// nothing and throws nothing; on bad input it returns a status, sets τ to zero and leaves the
// state exactly as it was.
//
// Caution (DESIGN.md first runs): with o(t) → 0 the robust terms become switching terms whose effective gain
// grows with θ̂ and â; sampled at 1-2 kHz the loop chatters and the estimates drift upwards.
//
// Real-time options (not in the paper; docs/REALTIME.md derives them; all off by default, so the
// paper's controller is unchanged bit for bit):
//   * projection of â onto [a_min, a_max] and of θ̂ onto [theta_min, theta_max] after each
//     Euler step (discrete projection = clipping);
//   * σ-modification (leakage): θ̂̇ = 2‖s‖ − sigma_theta θ̂, â̇ = ‖s‖φ − sigma_a â;
//   * a floor o_min on o(t), and a cap robust_gain_max on the small-‖s‖ gain of the robust
//     terms, (2θ̂² + â²φ²)/o, enforced by raising o to (2θ̂² + â²φ²)/robust_gain_max when needed;
//   * a lumped-disturbance observer (disturbance_observer.hpp) whose estimate is added to τ;
//   * the safety layer (safety.hpp): measurement checks before anything is updated, per-joint
//     torque limits with the adaptive laws frozen while a joint saturates, a fault torque.
// FVParams<N>::hardened(dt) is the preset that keeps the loop gain inside the one-period bound.
#pragma once

#include <limits>

#include "armctl/controller.hpp"
#include "armctl/disturbance_observer.hpp"
#include "armctl/model.hpp"
#include "armctl/one_pass.hpp"
#include "armctl/rbf_network.hpp"
#include "armctl/safety.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

/// Which form of the FV adaptive laws to use.
enum class AdaptiveLaw : int {
  consistent = 0,  ///< θ̂̇ = 2‖s‖, â̇ = ‖s‖φ (consistent with the proof of Theorem 2)
  printed = 1,     ///< â̇ = 2‖s‖, θ̂̇ = ‖s‖φ (as printed in (19))
};
/// The values of AdaptiveLaw a field accepts, by name (fields.hpp).
constexpr fields::EnumList<AdaptiveLaw, 2> enum_list(AdaptiveLaw) {
  return {{AdaptiveLaw::consistent, AdaptiveLaw::printed}, {"consistent", "printed"}};
}

// Constants of the hardened preset FVParams<N>::hardened (values justified in REALTIME.md).
inline constexpr double kHardenedGainFactor = 1.0;      ///< K_total ≤ factor · λmin(M̄)/dt
inline constexpr double kHardenedMinRobustGain = 0.1;   ///< robust_gain_max never below this
inline constexpr double kHardenedOMin = 1e-3;           ///< o_min
inline constexpr double kHardenedEstimateMax = 10.0;    ///< â, θ̂ projected onto [0, 10]
inline constexpr double kHardenedSigma = 0.01;          ///< sigma_a = sigma_theta
inline constexpr bool kHardenedObserver = true;         ///< observer on
inline constexpr double kHardenedObserverBandwidth = 50.0;  ///< rad/s

/// Constant parameters of the FV controller (sec. 4.2 defaults) with N RBF nodes on the
/// nominal model type `Model` (ArmParams: the paper's 2-link arm; any model of n = dof_v<Model>
/// joints, docs/DESIGN.md "n joints and other models"). The network's input is x = [q, q̇]
/// (2n entries, sec. 3.2); the core φ = ‖S(x)‖ + 1 stays a scalar.
template <int N, class Model = ArmParams>
struct FVParams {
  static constexpr int kDof = dof_v<Model>;  ///< joint count n
  using Network = RbfNetwork<N, 2 * kDof>;
  /// Gain on s (19), per joint (diagonal R1 = diag(r1), dim n; a scalar sets every joint), > 0.
  JointGains<kDof> r1 = 10.0;
  double beta = 10.0;    ///< the paper's β1 in s = β e + ė, > 0
  double o0 = 1.0;       ///< o(0) of o(t) = o0 exp(−o_rate t), > 0 (sec. 4.2: exp(−0.2 t))
  double o_rate = 0.2;   ///< decay rate of o(t), ≥ 0
  AdaptiveLaw adaptive_law = AdaptiveLaw::consistent;
  Model nominal = default_nominal<Model>();  ///< known model M̄, C̄, Ḡ (ArmParams: 60 %, sec. 4)
  Network network{};                         ///< RBF network on x = [q, q̇] (2n inputs)
  double a_hat0 = 0.5;      ///< â(0) (sec. 4.2)
  double theta_hat0 = 0.5;  ///< θ̂(0) (sec. 4.2)

  // --- bounded adaptation (not in the paper; off by default) -------------------------------
  double a_min = -std::numeric_limits<double>::infinity();     ///< projection of â: lower end
  double a_max = std::numeric_limits<double>::infinity();      ///< projection of â: upper end
  double theta_min = -std::numeric_limits<double>::infinity(); ///< projection of θ̂: lower end
  double theta_max = std::numeric_limits<double>::infinity();  ///< projection of θ̂: upper end
  double sigma_a = 0.0;      ///< leakage of â: â̇ = ‖s‖φ − sigma_a â (consistent law), ≥ 0
  double sigma_theta = 0.0;  ///< leakage of θ̂: θ̂̇ = 2‖s‖ − sigma_theta θ̂, ≥ 0
  double o_min = 0.0;        ///< floor on o(t): o = max(o0 exp(−o_rate t), o_min), ≥ 0
  /// Cap on the small-‖s‖ gain (2θ̂² + â²φ²)/o of the robust terms (N m s/rad), > 0; +inf = off.
  double robust_gain_max = std::numeric_limits<double>::infinity();
  DisturbanceObserverParams observer{};  ///< lumped-disturbance observer (off by default)
  SafetyParamsT<kDof> safety{};          ///< limits and measurement ranges (off by default)
  /// The control period (s) the hardened preset computed robust_gain_max for; 0 when these
  /// params are not the preset. While > 0, invalid_field() refuses a robust_gain_max above the
  /// preset's cap for the current nominal model and r1 (a stale cap after either changed).
  double hardened_dt = 0.0;

  FVParams() = default;
  /// The sec. 4.2 defaults with the known model `nominal_model`.
  explicit FVParams(const Model& nominal_model) : nominal(nominal_model) {}

  /// The hardened preset for control period `dt` (docs/REALTIME.md, "Hardened preset").
  static FVParams hardened(double dt, const FVParams& base = FVParams{}) noexcept;

  /// While hardened_dt is a valid period > 0 (and nominal and r1 are valid), robust_gain_max
  /// must not exceed the preset's cap for the current nominal model and r1.
  static bool hardened_cap_ok(const FVParams& p) noexcept {
    if (!(p.hardened_dt > 0.0 && p.hardened_dt <= kMaxDt)) return true;
    if (invalid_model(p.nominal) != nullptr || !gains_valid(p.r1)) return true;
    return !(p.robust_gain_max > hardened_robust_gain_max(p, p.hardened_dt) * (1.0 + 1e-12));
  }

  /// The field list (fields.hpp); the defaults are the member initializers above.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<FVParams>(v);
    f("r1", &FVParams::r1, fields::positive(), "N m s/rad",
      "gain on the filtered variable s, per joint (diagonal)", "(19)");
    f("beta", &FVParams::beta, fields::positive(), "1/s", "beta1 of s = beta1 e + e_dot",
      "sec. 3.2, sec. 4.2");
    f("o0", &FVParams::o0, fields::positive(), "N m rad/s", "o(0) of o(t) = o0 exp(-o_rate t)",
      "(19), sec. 4.2");
    f("o_rate", &FVParams::o_rate, fields::non_negative(), "1/s", "decay rate of o(t)",
      "(19), sec. 4.2");
    f("adaptive_law", &FVParams::adaptive_law, fields::one_of("one of the AdaptiveLaw values"), "",
      "form of the adaptive laws: consistent with the proof of Theorem 2, or as printed", "(19)");
    f.group("nominal", &FVParams::nominal, "the known (nominal) model for M_bar, C_bar, G_bar",
            "sec. 4");
    f.group("network", &FVParams::network,
            kDof == 2 ? "the RBF network on x = [q, qd] (4 inputs)"
                      : "the RBF network on x = [q, qd] (2n inputs)",
            "sec. 2.2");
    f("a_hat0", &FVParams::a_hat0, fields::finite(), "N m", "initial a_hat", "sec. 4.2");
    f("theta_hat0", &FVParams::theta_hat0, fields::finite(), "N m", "initial theta_hat",
      "sec. 4.2");
    f("a_min", &FVParams::a_min, fields::lower_end(), "N m",
      "projection of a_hat: lower end (not in the paper)", "");
    f("a_max", &FVParams::a_max, fields::upper_end("a_min", ">= a_min and not -inf (+inf allowed)"),
      "N m", "projection of a_hat: upper end (not in the paper)", "");
    f("theta_min", &FVParams::theta_min, fields::lower_end(), "N m",
      "projection of theta_hat: lower end (not in the paper)", "");
    f("theta_max", &FVParams::theta_max,
      fields::upper_end("theta_min", ">= theta_min and not -inf (+inf allowed)"), "N m",
      "projection of theta_hat: upper end (not in the paper)", "");
    f("sigma_a", &FVParams::sigma_a, fields::non_negative(), "1/s",
      "leakage of a_hat: a_hat_dot = |s| phi - sigma_a a_hat (not in the paper)", "");
    f("sigma_theta", &FVParams::sigma_theta, fields::non_negative(), "1/s",
      "leakage of theta_hat: theta_hat_dot = 2|s| - sigma_theta theta_hat (not in the paper)", "");
    f("o_min", &FVParams::o_min, fields::non_negative(), "N m rad/s",
      "floor on o(t) (not in the paper)", "");
    f("robust_gain_max", &FVParams::robust_gain_max,
      fields::positive_or_inf().with_text(
          "> 0 (inf allowed) and, on hardened params (hardened_dt > 0), at most the "
          "preset's cap max(lambda_min(M_bar)/hardened_dt - max(r1), 0.1) for the current "
          "nominal and r1 (call hardened(dt, params) again after changing them in place)"),
      "N m s/rad",
      "cap on the small-|s| gain (2 theta_hat^2 + a_hat^2 phi^2)/o, enforced by raising o "
      "(not in the paper)",
      "", &FVParams::hardened_cap_ok);
    f.group("observer", &FVParams::observer, fields::kObserverDoc, "");
    f.group("safety", &FVParams::safety, fields::kSafetyDoc, "");
    f("hardened_dt", &FVParams::hardened_dt,
      fields::range(0.0, true, kMaxDt, true,
                    "finite, >= 0 and <= 3600 s (0: not the hardened preset)"),
      "s", "the control period the hardened preset computed robust_gain_max for; 0: not "
      "the preset (not in the paper)", "");
  }
};

/// Mutable state of an FV controller of NJ joints: the adaptive estimates, the observer state
/// and the last good torque.
template <int NJ>
struct FVStateT {
  double a_hat = 0.5;      ///< â, estimate of a in ‖μ̄‖ ≤ a φ
  double theta_hat = 0.5;  ///< θ̂, estimate of the disturbance bound θ
  DisturbanceObserverStateT<NJ> observer{};  ///< used only when params.observer.enabled
  Vec<NJ> last_tau = Vec<NJ>::Zero();        ///< the torque of the last successful step
};
/// The 2-link arm's FV state.
using FVState = FVStateT<2>;

/// What one step of an FV controller of NJ joints computed (the quantities the paper plots).
template <int NJ>
struct FVOutputT {
  Vec<NJ> tau = Vec<NJ>::Zero();    ///< control torque (N m)
  Vec<NJ> e = Vec<NJ>::Zero();      ///< q − x_d
  Vec<NJ> edot = Vec<NJ>::Zero();   ///< q̇ − ẋ_d
  Vec<NJ> s = Vec<NJ>::Zero();      ///< filtered variable β e + ė
  double phi = 0.0;          ///< φ = ‖S‖ + 1
  double a_phi = 0.0;        ///< â φ (â before the update), the bound on ‖μ̄‖ (Fig. 12)
  double a_hat = 0.0;        ///< â after the update
  double theta_hat = 0.0;    ///< θ̂ after the update
  double o = 0.0;            ///< o(t) as used (after the floor and the gain cap)
  bool saturated = false;    ///< some joint hit its torque limit (adaptation frozen if set)
  Vec<NJ> d_hat = Vec<NJ>::Zero();  ///< observer estimate added to τ (zero when it is off)
  static constexpr int kInternals = 3 * NJ + 5;
};
/// The 2-link arm's FV output.
using FVOutput = FVOutputT<2>;

/// The largest total linear gain on s, r1 + (2θ̂² + â²φ²)/o, that one control period allows with
/// the given safety factor (REALTIME.md): the sampled loop s_{k+1} ≈ (I − dt M⁻¹K) s_k is stable
/// for dt K / λmin(M) < 2; using the nominal M̄ (≤ the true M for known_fraction ≤ 1) and
/// `factor` ≤ 2 gives K ≤ factor · λmin(M̄) / dt. λmin(M̄) comes from the model's free function
/// min_inertia_eigenvalue (model.hpp for ArmParams; a model from a URDF computes it at
/// configure time).
template <class Model>
inline double max_loop_gain(const Model& nominal, double dt, double factor = 1.0) noexcept {
  return factor * min_inertia_eigenvalue(nominal) / dt;
}

/// The robust-gain cap of the hardened preset for p.nominal, p.r1 and dt (REALTIME.md): the
/// one-period bound max_loop_gain(nominal, dt, kHardenedGainFactor) minus the largest joint's
/// r1, never below kHardenedMinRobustGain. The robust terms of (19) are a scalar gain times s
/// (the same on every joint), so their cap is one number: the joint with the largest r1 leaves
/// the least room (docs/DESIGN.md, "Per-joint gains"); with equal r1 it is the scalar case.
template <int N, class Model>
inline double hardened_robust_gain_max(const FVParams<N, Model>& p, double dt) noexcept {
  return std::max(max_loop_gain(p.nominal, dt, kHardenedGainFactor) - p.r1.maxCoeff(),
                  kHardenedMinRobustGain);
}

template <int N, class Model>
inline FVStateT<dof_v<Model>> initial_state(const FVParams<N, Model>& p) noexcept {
  FVStateT<dof_v<Model>> s;
  s.a_hat = p.a_hat0;
  s.theta_hat = p.theta_hat0;
  return s;
}

template <int N, class Model>
inline FVParams<N, Model> FVParams<N, Model>::hardened(double dt,
                                                       const FVParams<N, Model>& base) noexcept {
  FVParams<N, Model> p = base;  // gains, nominal model and network from `base`; the cap uses them
  // Keep the small-‖s‖ loop gain r1 + (2θ̂² + â²φ²)/o inside the one-period bound with factor 1
  // (dead-beat on the nominal inertia; the true inertia gives a further margin of 1/0.6).
  p.robust_gain_max = hardened_robust_gain_max(p, dt);
  p.hardened_dt = dt;
  p.o_min = kHardenedOMin;
  p.a_min = 0.0;
  p.a_max = kHardenedEstimateMax;
  p.theta_min = 0.0;
  p.theta_max = kHardenedEstimateMax;
  p.sigma_a = kHardenedSigma;
  p.sigma_theta = kHardenedSigma;
  p.observer.enabled = kHardenedObserver;
  p.observer.bandwidth = kHardenedObserverBandwidth;
  return p;
}

/// The true lumped uncertainty μ̄ = −ΔC q̇ − ΔG + ΔC s + ΔM L (17), with the true model
/// `plant` and the nominal model of `p` (n joints).
template <int N, class Model, class Plant>
inline Vec<dof_v<Model>> lumped_uncertainty(const FVParams<N, Model>& p, const Plant& plant,
                                            const Vec<dof_v<Model>>& q,
                                            const Vec<dof_v<Model>>& qd,
                                            const ReferenceSampleT<dof_v<Model>>& ref) noexcept {
  constexpr int NJ = dof_v<Model>;
  const Vec<NJ> edot = qd - ref.xd_dot;
  const Vec<NJ> s = p.beta * (q - ref.xd) + edot;
  const Vec<NJ> L = p.beta * edot - ref.xd_ddot;
  const DynamicsTerms<NJ> tru = dynamics_terms(plant, q, qd);
  const DynamicsTerms<NJ> nom = dynamics_terms(p.nominal, q, qd);
  const Mat<NJ> dC = tru.C - nom.C;
  const Vec<NJ> dG = tru.G - nom.G;
  const Mat<NJ> dM = tru.M - nom.M;
  return -dC * qd - dG + dC * s + dM * L;
}

/// The FV law (19) for the controller skeleton (controller.hpp): τ with the current estimates,
/// then the candidate â, θ̂ of one forward-Euler step of the adaptive laws; n = dof_v<Model>.
template <int N, class Model = ArmParams>
struct FVLaw {
  static constexpr int kDof = dof_v<Model>;
  using Params = FVParams<N, Model>;
  using State = FVStateT<kDof>;
  using Output = FVOutputT<kDof>;
  using V = Vec<kDof>;
  static constexpr bool kObserver = true;
  static constexpr int kNodes = N;
  static constexpr int kAdaptiveParameters = 2;
  static constexpr std::array<InternalGroup, 8> kInternalLayout = {
      {{"e", kDof}, {"edot", kDof}, {"s", kDof}, {"phi", 1}, {"a_phi", 1}, {"a_hat", 1},
       {"theta_hat", 1}, {"o", 1}}};

  /// Whether the nominal model gives M̄ a + C̄ w + Ḡ in one pass (one_pass.hpp): then (19) is
  /// evaluated as −R1 s + [M̄ (−L) + C̄ (q̇ − s) + Ḡ] + robust terms, without the matrices.
  static constexpr bool kOnePass = has_mcw_g_v<Model>;

  /// What the torque computed: e, ė, s (dim n each), φ, â φ, o as used, ‖s‖, and what the
  /// observer reads of the nominal model at (q, q̇): M̄, C̄, Ḡ on the matrix path, M̄ q̇ and
  /// C̄ᵀ q̇ − Ḡ on the one-pass path (filled only while the observer is on).
  struct Terms {
    V e, edot, s;
    double phi, a_phi, o, ns;
    ObserverTermsOf<Model> nom;
  };
  /// The candidate estimates.
  struct Estimates {
    double a_hat, theta_hat;
  };

  static State initial_state(const Params& p) noexcept { return armctl::initial_state(p); }

  /// τ of (19) with the current estimates â, θ̂ of `state` at (t, q, q̇, reference sample); o(t)
  /// floored by o_min and raised by the gain cap robust_gain_max. Fills `k`; returns τ (dim n).
  static V torque(const Params& p, const State& state, double t, const V& q, const V& qd,
                  const ReferenceSampleT<kDof>& ref, Terms& k) noexcept {
    // o(t) first: the libm call clobbers every vector register, so nothing computed before it
    // would survive it in a register (the same operations: o depends on t and p only).
    // Then the other calls, the network and the nominal model's sin/cos (matrix path), before
    // the vector algebra, for the same reason (S lives in memory across the second call).
    double o = p.o0 * std::exp(-p.o_rate * t);
    Eigen::Matrix<double, 2 * kDof, 1> x;
    x << q, qd;
    typename Params::Network::Output S;
    p.network.evaluate_into(x, S);  // S(x) without the copy out of evaluate()
    [[maybe_unused]] const auto& cfg = configuration_terms(p.nominal, q);
    const V e = q - ref.xd;
    const V edot = qd - ref.xd_dot;
    const V s = p.beta * e + edot;
    const V L = p.beta * edot - ref.xd_ddot;
    const double phi = S.norm() + 1.0;
    if (o < p.o_min) o = p.o_min;  // floor (off: o_min = 0)
    if (p.robust_gain_max < std::numeric_limits<double>::infinity()) {
      // Gain cap (REALTIME.md): (2θ̂² + â²φ²)/o ≤ robust_gain_max.
      const double a_phi = state.a_hat * phi;
      const double o_gain =
          (2.0 * state.theta_hat * state.theta_hat + a_phi * a_phi) / p.robust_gain_max;
      if (o < o_gain) o = o_gain;
    }
    const double ns = s.norm();
    const double ns2 = ns * ns;
    const double th2 = state.theta_hat * state.theta_hat;
    const double a_phi = state.a_hat * phi;
    const double ap2 = a_phi * a_phi;
    const double o2 = o * o;
    if constexpr (kOnePass) {
      // (19) with C̄ q̇ − C̄ s − M̄ L + Ḡ = M̄ (−L) + C̄ (q̇ − s) + Ḡ in one recursive pass
      k.e = e, k.edot = edot, k.s = s;
      k.phi = phi, k.a_phi = a_phi, k.o = o, k.ns = ns;
      const V mcw = passivity_terms(p.nominal, q, qd, (-L).eval(), (qd - s).eval(),
                                    p.observer.enabled, k.nom);
      return -p.r1.cwiseProduct(s) + mcw - 2.0 * s * th2 / std::sqrt(ns2 * th2 + o2) -
             s * ap2 / std::sqrt(ns2 * ap2 + o2);
    } else {
      k.e = e, k.edot = edot, k.s = s;
      k.phi = phi, k.a_phi = a_phi, k.o = o, k.ns = ns;
      k.nom = dynamics_terms(p.nominal, cfg, qd);  // cfg: configuration_terms(p.nominal, q)
      const Mat<kDof>& Cn = k.nom.C;
      // The terms of (19) in its printed order and grouping, as armctl.reference computes them
      // (C̄q̇ and C̄s apart; (2 s θ̂²)/√(‖s‖²θ̂² + o²) with ‖s‖² = ‖s‖·‖s‖), so that both round
      // alike: the sampled FV loop amplifies ulp-level differences (tests/test_core_vs_reference.py).
      // −R1 s elementwise: −(r1_i s_i) rounds like the scalar (−r1) s_i (negation is exact).
      return -p.r1.cwiseProduct(s) + Cn * qd + k.nom.G - Cn * s - k.nom.M * L -
             2.0 * s * th2 / std::sqrt(ns2 * th2 + o2) - s * ap2 / std::sqrt(ns2 * ap2 + o2);
    }
  }

  /// One forward-Euler step over dt of the adaptive laws (19) (consistent or printed form),
  /// then the σ-leakage and the projections; skipped / identity when off.
  static void adapt(const Params& p, const State& state, const Terms& k, double dt,
                    Estimates& next) noexcept {
    const double ns = k.ns, phi = k.phi;
    double a_new, theta_new;
    if (p.adaptive_law == AdaptiveLaw::consistent) {
      theta_new = state.theta_hat + dt * 2.0 * ns;
      a_new = state.a_hat + dt * ns * phi;
    } else {
      a_new = state.a_hat + dt * 2.0 * ns;
      theta_new = state.theta_hat + dt * ns * phi;
    }
    if (p.sigma_theta != 0.0) theta_new -= dt * p.sigma_theta * state.theta_hat;
    if (p.sigma_a != 0.0) a_new -= dt * p.sigma_a * state.a_hat;
    next.theta_hat = project(theta_new, p.theta_min, p.theta_max);
    next.a_hat = project(a_new, p.a_min, p.a_max);
  }
  /// The estimates kept while a joint saturates.
  static void hold(const State& state, Estimates& next) noexcept {
    next.a_hat = state.a_hat;
    next.theta_hat = state.theta_hat;
  }
  static bool finite(const Estimates& next) noexcept {
    return std::isfinite(next.a_hat) && std::isfinite(next.theta_hat);
  }
  /// Writes the new estimates into `state` and the law's quantities into `out`.
  static void commit(const Terms& k, const Estimates& next, State& state, Output& out) noexcept {
    state.a_hat = next.a_hat;
    state.theta_hat = next.theta_hat;
    out.e = k.e;
    out.edot = k.edot;
    out.s = k.s;
    out.phi = k.phi;
    out.a_phi = k.a_phi;
    out.a_hat = next.a_hat;
    out.theta_hat = next.theta_hat;
    out.o = k.o;
  }
  /// The internals of `o` in the order of kInternalLayout.
  static std::array<double, Output::kInternals> internals(const Output& o) noexcept {
    std::array<double, Output::kInternals> r{};
    for (int i = 0; i < kDof; ++i) {
      r[i] = o.e(i);
      r[kDof + i] = o.edot(i);
      r[2 * kDof + i] = o.s(i);
    }
    const double scalars[5] = {o.phi, o.a_phi, o.a_hat, o.theta_hat, o.o};
    for (int j = 0; j < 5; ++j) r[3 * kDof + j] = scalars[j];
    return r;
  }
};

/// The law of FVParams: the generic free `step(params, state, t, q, qd, ref, dt, out)` of
/// controller.hpp runs controller_step with it.
template <int N, class Model>
struct LawOf<FVParams<N, Model>> {
  using type = FVLaw<N, Model>;
};

/// The FV controller (N nodes; nominal model type Model, the 2-link arm by default): constant
/// parameters, adaptive state and the last output.
template <int N, class Model = ArmParams>
using FVController = Controller<FVLaw<N, Model>>;

}  // namespace armctl
