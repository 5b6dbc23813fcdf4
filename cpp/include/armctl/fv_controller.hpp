// armctl/fv_controller.hpp — the filtered-variable (FV) controller of sec. 3.2.
//
//   e = q − x_d,  ė = q̇ − ẋ_d,  s = β e + ė,  L = β ė − ẍ_d,  φ = ‖S([q, q̇])‖ + 1
//   o(t) = o0 exp(−o_rate t)
//   τ = −r1 s + C̄ q̇ + Ḡ − C̄ s − M̄ L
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

#include "armctl/disturbance_observer.hpp"
#include "armctl/model.hpp"
#include "armctl/rbf_network.hpp"
#include "armctl/reference.hpp"
#include "armctl/safety.hpp"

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

/// Constant parameters of the FV controller (sec. 4.2 defaults).
template <int N>
struct FVParams {
  using Network = RbfNetwork<N, 4>;
  double r1 = 10.0;      ///< gain on s (19), > 0
  double beta = 10.0;    ///< the paper's β1 in s = β e + ė, > 0
  double o0 = 1.0;       ///< o(0) of o(t) = o0 exp(−o_rate t), > 0 (sec. 4.2: exp(−0.2 t))
  double o_rate = 0.2;   ///< decay rate of o(t), ≥ 0
  AdaptiveLaw adaptive_law = AdaptiveLaw::consistent;
  ArmParams nominal = armctl::nominal(ArmParams{}, 0.6);  ///< known model M̄, C̄, Ḡ (60 %, sec. 4)
  Network network{};                                      ///< RBF network on x = [q, q̇] (4 inputs)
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
  SafetyParams safety{};                 ///< limits and measurement ranges (off by default)
  /// The control period (s) the hardened preset computed robust_gain_max for; 0 when these
  /// params are not the preset. While > 0, invalid_field() refuses a robust_gain_max above the
  /// preset's cap for the current nominal model and r1 (a stale cap after either changed).
  double hardened_dt = 0.0;

  /// The hardened preset for control period `dt` (docs/REALTIME.md, "Hardened preset").
  static FVParams hardened(double dt, const FVParams& base = FVParams{}) noexcept;

  /// While hardened_dt is a valid period > 0 (and nominal and r1 are valid), robust_gain_max
  /// must not exceed the preset's cap for the current nominal model and r1.
  static bool hardened_cap_ok(const FVParams& p) noexcept {
    if (!(p.hardened_dt > 0.0 && p.hardened_dt <= kMaxDt)) return true;
    if (invalid_field(p.nominal) != nullptr || !(std::isfinite(p.r1) && p.r1 > 0.0)) return true;
    return !(p.robust_gain_max > hardened_robust_gain_max(p, p.hardened_dt) * (1.0 + 1e-12));
  }

  /// The field list (fields.hpp); the defaults are the member initializers above.
  template <class V>
  static void visit_fields(V&& v) {
    using fields::field;
    using fields::group;
    using P = FVParams;
    v(field("r1", &P::r1, fields::positive(), "N m s/rad", "gain on the filtered variable s",
            "(19)"));
    v(field("beta", &P::beta, fields::positive(), "1/s", "beta1 of s = beta1 e + e_dot",
            "(12), sec. 4.2"));
    v(field("o0", &P::o0, fields::positive(), "1", "o(0) of o(t) = o0 exp(-o_rate t)",
            "(19), sec. 4.2"));
    v(field("o_rate", &P::o_rate, fields::non_negative(), "1/s", "decay rate of o(t)",
            "(19), sec. 4.2"));
    v(field("adaptive_law", &P::adaptive_law, fields::one_of("one of the AdaptiveLaw values"),
            "", "form of the adaptive laws: consistent with the proof of Theorem 2, or as printed",
            "(19)"));
    v(group("nominal", &P::nominal, "the known (nominal) model for M_bar, C_bar, G_bar",
            "sec. 4"));
    v(group("network", &P::network, "the RBF network on x = [q, qd] (4 inputs)", "sec. 2.2"));
    v(field("a_hat0", &P::a_hat0, fields::finite(), "1", "initial a_hat", "sec. 4.2"));
    v(field("theta_hat0", &P::theta_hat0, fields::finite(), "N m", "initial theta_hat",
            "sec. 4.2"));
    v(field("a_min", &P::a_min, fields::lower_end(), "1",
            "projection of a_hat: lower end (not in the paper)", ""));
    v(field("a_max", &P::a_max, fields::upper_end("a_min", ">= a_min and not -inf (+inf allowed)"),
            "1", "projection of a_hat: upper end (not in the paper)", ""));
    v(field("theta_min", &P::theta_min, fields::lower_end(), "N m",
            "projection of theta_hat: lower end (not in the paper)", ""));
    v(field("theta_max", &P::theta_max,
            fields::upper_end("theta_min", ">= theta_min and not -inf (+inf allowed)"), "N m",
            "projection of theta_hat: upper end (not in the paper)", ""));
    v(field("sigma_a", &P::sigma_a, fields::non_negative(), "1/s",
            "leakage of a_hat: a_hat_dot = |s| phi - sigma_a a_hat (not in the paper)", ""));
    v(field("sigma_theta", &P::sigma_theta, fields::non_negative(), "1/s",
            "leakage of theta_hat: theta_hat_dot = 2|s| - sigma_theta theta_hat (not in the "
            "paper)", ""));
    v(field("o_min", &P::o_min, fields::non_negative(), "1",
            "floor on o(t) (not in the paper)", ""));
    v(field("robust_gain_max", &P::robust_gain_max,
            fields::positive_or_inf().with_text(
                "> 0 (inf allowed) and, on hardened params (hardened_dt > 0), at most the "
                "preset's cap max(lambda_min(M_bar)/hardened_dt - r1, 0.1) for the current "
                "nominal and r1 (call hardened(dt, params) again after changing them in place)"),
            "N m s/rad",
            "cap on the small-|s| gain (2 theta_hat^2 + a_hat^2 phi^2)/o, enforced by raising o "
            "(not in the paper)", "")
          .also(&P::hardened_cap_ok));
    v(group("observer", &P::observer, "the lumped-disturbance observer (not in the paper)", ""));
    v(group("safety", &P::safety, "torque limits and accepted measurement ranges (not in the "
            "paper)", ""));
    v(field("hardened_dt", &P::hardened_dt,
            fields::range(0.0, true, kMaxDt, true,
                          "finite, >= 0 and <= 3600 s (0: not the hardened preset)"),
            "s", "the control period the hardened preset computed robust_gain_max for; 0: not "
            "the preset (not in the paper)", ""));
  }
};

/// Mutable state: the adaptive estimates, the observer state and the last good torque.
struct FVState {
  double a_hat = 0.5;      ///< â, estimate of a in ‖μ̄‖ ≤ a φ
  double theta_hat = 0.5;  ///< θ̂, estimate of the disturbance bound θ
  DisturbanceObserverState observer{};  ///< used only when params.observer.enabled
  Vec2 last_tau = Vec2::Zero();         ///< the torque of the last successful step
};

/// What one step computed (the quantities the paper plots).
struct FVOutput {
  Vec2 tau = Vec2::Zero();   ///< control torque (N m)
  Vec2 e = Vec2::Zero();     ///< q − x_d
  Vec2 edot = Vec2::Zero();  ///< q̇ − ẋ_d
  Vec2 s = Vec2::Zero();     ///< filtered variable β e + ė
  double phi = 0.0;          ///< φ = ‖S‖ + 1
  double a_phi = 0.0;        ///< â φ (â before the update), the bound on ‖μ̄‖ (Fig. 12)
  double a_hat = 0.0;        ///< â after the update
  double theta_hat = 0.0;    ///< θ̂ after the update
  double o = 0.0;            ///< o(t) as used (after the floor and the gain cap)
  bool saturated = false;    ///< some joint hit its torque limit (adaptation frozen if set)
  Vec2 d_hat = Vec2::Zero(); ///< observer estimate added to τ (zero when the observer is off)
  static constexpr int kInternals = 11;
};

inline double max_loop_gain(const ArmParams& nominal, double dt, double factor = 1.0) noexcept;

/// The robust-gain cap of the hardened preset for p.nominal, p.r1 and dt (REALTIME.md): the
/// one-period bound max_loop_gain(nominal, dt, kHardenedGainFactor) minus r1, never below
/// kHardenedMinRobustGain.
template <int N>
inline double hardened_robust_gain_max(const FVParams<N>& p, double dt) noexcept {
  return std::max(max_loop_gain(p.nominal, dt, kHardenedGainFactor) - p.r1,
                  kHardenedMinRobustGain);
}

template <int N>
inline FVState initial_state(const FVParams<N>& p) noexcept {
  return FVState{p.a_hat0, p.theta_hat0};
}

/// One control step; arguments as for the backstepping step. Returns Status::ok, or a failure
/// status with out.tau = the fault torque (zero by default, see SafetyParams) and `state`
/// unchanged. Order: dt and measurement checks (nothing touched yet), τ of (19) with the current
/// estimates (o floored/capped), + d̂ of the observer, per-joint saturation, then the adaptive
/// laws (frozen while saturated, if so set), leakage and projection; everything is committed
/// only when τ and every new estimate are finite.
template <int N>
inline Status step(const FVParams<N>& p, FVState& state, double t, const Vec2& q, const Vec2& qd,
                   const ReferenceSample& ref, double dt, FVOutput& out) noexcept {
  if (!valid_dt(dt)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::invalid_dt;
  }
  Status bad = Status::ok;
  if (measurement_fault(p.safety, t, q, qd, ref, bad)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return bad;
  }
  const Vec2 e = q - ref.xd;
  const Vec2 edot = qd - ref.xd_dot;
  const Vec2 s = p.beta * e + edot;
  const Vec2 L = p.beta * edot - ref.xd_ddot;
  Eigen::Matrix<double, 4, 1> x;
  x << q, qd;
  const double phi = p.network.evaluate(x).norm() + 1.0;
  double o = p.o0 * std::exp(-p.o_rate * t);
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
  const ArmTrig tr = arm_trig(q);
  const Mat2 Cn = coriolis(p.nominal, tr, qd);
  // The terms of (19) in its printed order and grouping, as armctl.reference computes them
  // (C̄q̇ and C̄s apart; (2 s θ̂²)/√(‖s‖²θ̂² + o²) with ‖s‖² = ‖s‖·‖s‖), so that both round
  // alike: the sampled FV loop amplifies ulp-level differences (tests/test_core_vs_reference.py).
  const Vec2 tau = -p.r1 * s + Cn * qd + gravity(p.nominal, tr) - Cn * s -
                   inertia(p.nominal, tr) * L - 2.0 * s * th2 / std::sqrt(ns2 * th2 + o2) -
                   s * ap2 / std::sqrt(ns2 * ap2 + o2);
  // Observer compensation and saturation (safety.hpp); both no-ops by default.
  Vec2 tau_applied = tau;
  DisturbanceObserverState obs_next;
  if (p.observer.enabled) {
    observer_update(p.observer, state.observer, p.nominal, tr, qd, dt, obs_next);
    tau_applied += obs_next.d_hat;
  }
  const bool saturated = saturate_torque(p.safety, tau_applied);
  double a_new, theta_new;
  if (saturated && p.safety.freeze_on_saturation) {
    a_new = state.a_hat;  // conditional integration: no wind-up against the torque limit
    theta_new = state.theta_hat;
  } else {
  if (p.adaptive_law == AdaptiveLaw::consistent) {
    theta_new = state.theta_hat + dt * 2.0 * ns;
    a_new = state.a_hat + dt * ns * phi;
  } else {
    a_new = state.a_hat + dt * 2.0 * ns;
    theta_new = state.theta_hat + dt * ns * phi;
  }
    // σ-modification (leakage) and projection; skipped / identity when off.
    if (p.sigma_theta != 0.0) theta_new -= dt * p.sigma_theta * state.theta_hat;
    if (p.sigma_a != 0.0) a_new -= dt * p.sigma_a * state.a_hat;
    theta_new = project(theta_new, p.theta_min, p.theta_max);
    a_new = project(a_new, p.a_min, p.a_max);
  }
  if (!(all_finite(tau_applied) && std::isfinite(a_new) && std::isfinite(theta_new) &&
        (!p.observer.enabled || all_finite(obs_next)))) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::non_finite_output;
  }
  out.a_phi = state.a_hat * phi;
  state.a_hat = a_new;
  state.theta_hat = theta_new;
  if (p.observer.enabled) {
    obs_next.tau_prev = tau_applied;
    state.observer = obs_next;
    out.d_hat = obs_next.d_hat;
  }
  state.last_tau = tau_applied;
  out.saturated = saturated;
  out.tau = tau_applied;
  out.e = e;
  out.edot = edot;
  out.s = s;
  out.phi = phi;
  out.a_hat = a_new;
  out.theta_hat = theta_new;
  out.o = o;
  return Status::ok;
}

/// The smallest eigenvalue of M(q) over all configurations (kg m²). M depends on q2 only, and
/// affinely on cos q2, so λmin (a concave function of the matrix) is smallest at cos q2 = ±1.
inline double min_inertia_eigenvalue(const ArmParams& arm) noexcept {
  double lo = std::numeric_limits<double>::infinity();
  for (double q2 : {0.0, 3.141592653589793}) {
    const Mat2 M = inertia(arm, Vec2(0.0, q2));
    const double tr = M(0, 0) + M(1, 1), det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    const double lmin = 0.5 * (tr - std::sqrt(std::max(tr * tr - 4.0 * det, 0.0)));
    lo = std::min(lo, lmin);
  }
  return lo;
}

/// The largest total linear gain on s, r1 + (2θ̂² + â²φ²)/o, that one control period allows with
/// the given safety factor (REALTIME.md): the sampled loop s_{k+1} ≈ (I − dt M⁻¹K) s_k is stable
/// for dt K / λmin(M) < 2; using the nominal M̄ (≤ the true M for known_fraction ≤ 1) and
/// `factor` ≤ 2 gives K ≤ factor · λmin(M̄) / dt.
inline double max_loop_gain(const ArmParams& nominal, double dt, double factor) noexcept {
  return factor * min_inertia_eigenvalue(nominal) / dt;
}

template <int N>
inline FVParams<N> FVParams<N>::hardened(double dt, const FVParams<N>& base) noexcept {
  FVParams<N> p = base;  // gains, nominal model and network from `base`; the cap uses them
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

/// The true lumped uncertainty μ̄ = −ΔC q̇ − ΔG + ΔC s + ΔM L (17), with the true arm `arm` and
/// the nominal model of `p`.
template <int N>
inline Vec2 lumped_uncertainty(const FVParams<N>& p, const ArmParams& arm, const Vec2& q,
                               const Vec2& qd, const ReferenceSample& ref) noexcept {
  const Vec2 edot = qd - ref.xd_dot;
  const Vec2 s = p.beta * (q - ref.xd) + edot;
  const Vec2 L = p.beta * edot - ref.xd_ddot;
  const ArmTrig tr = arm_trig(q);
  const Mat2 dC = coriolis(arm, tr, qd) - coriolis(p.nominal, tr, qd);
  const Vec2 dG = gravity(arm, tr) - gravity(p.nominal, tr);
  const Mat2 dM = inertia(arm, tr) - inertia(p.nominal, tr);
  return -dC * qd - dG + dC * s + dM * L;
}

/// The FV controller: constant parameters, adaptive state and the last output.
template <int N>
class FVController {
 public:
  using Params = FVParams<N>;
  using State = FVState;
  using Output = FVOutput;
  static constexpr int kNodes = N;
  static constexpr int kAdaptiveParameters = 2;

  explicit FVController(const Params& params = Params{}) noexcept
      : params_(params), state_(initial_state(params)) {}

  Status step(double t, const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
              Vec2& tau) noexcept {
    const Status s = armctl::step(params_, state_, t, q, qd, ref, dt, out_);
    tau = out_.tau;
    return s;
  }
  Vec2 lumped_uncertainty(const ArmParams& arm, double /*t*/, const Vec2& q, const Vec2& qd,
                          const ReferenceSample& ref) const noexcept {
    return armctl::lumped_uncertainty(params_, arm, q, qd, ref);
  }
  void write_internals(double* row) const noexcept {
    const Output& o = out_;
    const double v[Output::kInternals] = {o.e(0),  o.e(1),    o.edot(0), o.edot(1),
                                          o.s(0),  o.s(1),    o.phi,     o.a_phi,
                                          o.a_hat, o.theta_hat, o.o};
    for (int i = 0; i < Output::kInternals; ++i) row[i] = v[i];
  }
  static constexpr int kInternalGroups = 8;
  static const char* internal_name(int i) noexcept {
    static const char* const names[kInternalGroups] = {"e",     "edot",      "s", "phi",
                                                       "a_phi", "a_hat", "theta_hat", "o"};
    return names[i];
  }
  static int internal_width(int i) noexcept { return i < 3 ? 2 : 1; }

  void reset() noexcept {
    state_ = initial_state(params_);
    out_ = Output{};
  }
  const Params& params() const noexcept { return params_; }
  /// The parameters for retuning between steps (never while step() runs on another thread);
  /// the caller keeps them valid (invalid_field() == nullptr).
  Params& mutable_params() noexcept { return params_; }
  const State& state() const noexcept { return state_; }
  State& mutable_state() noexcept { return state_; }
  const Output& output() const noexcept { return out_; }

 private:
  Params params_;
  State state_;
  Output out_{};
};

}  // namespace armctl
