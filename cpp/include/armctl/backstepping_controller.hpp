// armctl/backstepping_controller.hpp — the NN-based backstepping controller of sec. 3.1.
//
// With k1 = (1 + 2 r1)/2 and k2 = (1 + 2 r2)/2:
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

#include "armctl/disturbance_observer.hpp"
#include "armctl/model.hpp"
#include "armctl/rbf_network.hpp"
#include "armctl/reference.hpp"
#include "armctl/safety.hpp"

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

/// Constant parameters of the backstepping controller (sec. 4.1 defaults).
template <int N>
struct BacksteppingParams {
  using Network = RbfNetwork<N, 8>;
  using Weights = Eigen::Matrix<double, N, 2>;
  double r1 = 10.0;      ///< gain of the virtual control (7), > 0
  double r2 = 10.0;      ///< gain of the z2 feedback (9), > 0
  double kappa = 0.3;    ///< robust gain, the paper's `l1` of (9), > 0
  double sigma1 = 0.002; ///< σ-modification of Ŵ, ≥ 0
  double sigma2 = 0.1;   ///< σ-modification of θ̂, ≥ 0
  ArmParams nominal = armctl::nominal(ArmParams{}, 0.6);  ///< known model C̄, Ḡ (60 %, sec. 4)
  Network network{};                                      ///< RBF network on Z (8 inputs)
  Weights W_hat0 = Weights::Zero();                       ///< Ŵ(0) (N×2), sec. 4.1: 0
  double theta_hat0 = 0.0;                                ///< θ̂(0), sec. 4.1: 0

  // --- bounded adaptation and safety (not in the paper; off by default) --------------------
  double theta_min = -std::numeric_limits<double>::infinity();  ///< projection of θ̂: lower end
  double theta_max = std::numeric_limits<double>::infinity();   ///< projection of θ̂: upper end
  WeightProjection W_projection = WeightProjection::none;       ///< projection of Ŵ
  double W_bound = std::numeric_limits<double>::infinity();     ///< box half-width / ball radius
  DisturbanceObserverParams observer{};  ///< lumped-disturbance observer (off by default)
  SafetyParams safety{};                 ///< limits and measurement ranges (off by default)

  /// The field list (fields.hpp); the defaults are the member initializers above.
  template <class V>
  static void visit_fields(V&& v) {
    using fields::field;
    using fields::group;
    using P = BacksteppingParams;
    v(field("r1", &P::r1, fields::positive(), "1/s", "gain of the virtual control alpha", "(7)"));
    v(field("r2", &P::r2, fields::positive(), "N m s/rad", "gain on z2", "(9)"));
    v(field("kappa", &P::kappa, fields::positive(), "1",
            "robust gain, the paper's l1 (renamed: not a link length)", "(9)"));
    v(field("sigma1", &P::sigma1, fields::non_negative(), "1", "sigma-modification of W_hat",
            "(9)"));
    v(field("sigma2", &P::sigma2, fields::non_negative(), "1",
            "sigma-modification of theta_hat", "(9)"));
    v(group("nominal", &P::nominal, "the known (nominal) model for C_bar, G_bar", "sec. 4"));
    v(group("network", &P::network, "the RBF network on Z = [q, qd, alpha, alpha_dot] (8 inputs)",
            "sec. 2.2"));
    v(field("W_hat0", &P::W_hat0, fields::finite(), "N m", "initial W_hat (N, 2)", "sec. 4.1"));
    v(field("theta_hat0", &P::theta_hat0, fields::finite(), "N m", "initial theta_hat",
            "sec. 4.1"));
    v(field("theta_min", &P::theta_min, fields::lower_end(), "N m",
            "projection of theta_hat: lower end (not in the paper)", ""));
    v(field("theta_max", &P::theta_max,
            fields::upper_end("theta_min", ">= theta_min and not -inf (+inf allowed)"), "N m",
            "projection of theta_hat: upper end (not in the paper)", ""));
    v(field("W_projection", &P::W_projection,
            fields::one_of("one of the WeightProjection values"), "",
            "projection of W_hat: none, box (|W_ij| <= W_bound) or ball (|W|_F <= W_bound) (not "
            "in the paper)", ""));
    v(field("W_bound", &P::W_bound, fields::positive_or_inf(), "N m",
            "half-width of the box or radius of the ball for W_hat (not in the paper)", ""));
    v(group("observer", &P::observer, "the lumped-disturbance observer (not in the paper)", ""));
    v(group("safety", &P::safety, "torque limits and accepted measurement ranges (not in the "
            "paper)", ""));
  }
};

/// Mutable state: the adaptive estimates.
template <int N>
struct BacksteppingState {
  Eigen::Matrix<double, N, 2> W_hat = Eigen::Matrix<double, N, 2>::Zero();  ///< Ŵ (N×2)
  double theta_hat = 0.0;                                                   ///< θ̂
  DisturbanceObserverState observer{};  ///< used only when params.observer.enabled
  Vec2 last_tau = Vec2::Zero();         ///< the torque of the last successful step
};

/// What one step computed (the quantities the paper plots).
struct BacksteppingOutput {
  Vec2 tau = Vec2::Zero();        ///< control torque (N m)
  Vec2 z1 = Vec2::Zero();         ///< position error q − x_d
  Vec2 z2 = Vec2::Zero();         ///< velocity error q̇ − α
  Vec2 alpha = Vec2::Zero();      ///< virtual control α (7)
  Vec2 alpha_dot = Vec2::Zero();  ///< α̇
  Vec2 nn_output = Vec2::Zero();  ///< Ŵᵀ S, the estimate of μ
  double theta_hat = 0.0;         ///< θ̂ after the update
  double W_norm = 0.0;            ///< ‖Ŵ‖ (Frobenius) after the update
  bool saturated = false;         ///< some joint hit its torque limit (adaptation frozen if set)
  Vec2 d_hat = Vec2::Zero();      ///< observer estimate added to τ (zero when off)
  static constexpr int kInternals = 12;
};

/// The initial state (Ŵ(0), θ̂(0)) of the parameters.
template <int N>
inline BacksteppingState<N> initial_state(const BacksteppingParams<N>& p) noexcept {
  BacksteppingState<N> s;
  s.W_hat = p.W_hat0;
  s.theta_hat = p.theta_hat0;
  return s;
}

/// One control step. Arguments: t (s), q, q̇ (2, rad, rad/s), the reference sample, the
/// control period dt (s, > 0); `out` receives τ and the internals. Returns Status::ok, or a
/// failure status with out.tau = the fault torque (zero by default) and `state` unchanged.
/// Order as for the FV step: checks, τ (9), + d̂, saturation, adaptive laws (frozen while
/// saturated, if so set) and projection, commit only when everything is finite.
template <int N>
inline Status step(const BacksteppingParams<N>& p, BacksteppingState<N>& state, double t,
                   const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
                   BacksteppingOutput& out) noexcept {
  if (!valid_dt(dt)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::invalid_dt;
  }
  Status bad = Status::ok;
  if (measurement_fault(p.safety, t, q, qd, ref, bad)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return bad;
  }
  const double k1 = 0.5 + p.r1, k2 = 0.5 + p.r2;
  const Vec2 z1 = q - ref.xd;
  const Vec2 alpha = ref.xd_dot - k1 * z1;
  const Vec2 alpha_dot = ref.xd_ddot - k1 * (qd - ref.xd_dot);
  const Vec2 z2 = qd - alpha;
  Eigen::Matrix<double, 8, 1> Z;
  Z << q, qd, alpha, alpha_dot;
  const typename BacksteppingParams<N>::Network::Output S = p.network.evaluate(Z);
  const Vec2 nn = state.W_hat.transpose() * S;
  const ArmTrig tr = arm_trig(q);
  const Vec2 tau = -k2 * z2 + coriolis(p.nominal, tr, qd) * alpha + gravity(p.nominal, tr) - nn -
                   2.0 * p.kappa * (state.theta_hat + 0.5) * z2;
  // Observer compensation and saturation (safety.hpp); both no-ops by default.
  Vec2 tau_applied = tau;
  DisturbanceObserverState obs_next;
  if (p.observer.enabled) {
    observer_update(p.observer, state.observer, p.nominal, tr, qd, dt, obs_next);
    tau_applied += obs_next.d_hat;
  }
  const bool saturated = saturate_torque(p.safety, tau_applied);
  // Forward-Euler step of the adaptive laws (9), committed only when everything is finite.
  Eigen::Matrix<double, N, 2> W_new;
  double theta_new;
  if (saturated && p.safety.freeze_on_saturation) {
    W_new = state.W_hat;  // conditional integration: no wind-up against the torque limit
    theta_new = state.theta_hat;
  } else {
    W_new = state.W_hat + dt * (S * z2.transpose() - p.sigma1 * state.W_hat);
    theta_new =
        state.theta_hat + dt * (2.0 * p.kappa * z2.squaredNorm() - p.sigma2 * state.theta_hat);
    theta_new = project(theta_new, p.theta_min, p.theta_max);
    if (p.W_projection == WeightProjection::box) {
      W_new = W_new.cwiseMax(-p.W_bound).cwiseMin(p.W_bound);
    } else if (p.W_projection == WeightProjection::ball) {
      const double nrm = W_new.norm();
      if (nrm > p.W_bound) W_new *= p.W_bound / nrm;
    }
  }
  // A NaN or ±Inf entry makes the sum of squares non-finite, so a finite ‖Ŵ‖² proves every
  // entry finite; only a non-finite one (or an overflow of finite entries) needs the
  // entrywise check. ‖Ŵ‖² is also the W_norm output (Eigen's norm() is sqrt(squaredNorm())).
  const double W_sq = W_new.squaredNorm();
  const bool W_finite = std::isfinite(W_sq) || all_finite(W_new);
  if (!(all_finite(tau_applied) && W_finite && std::isfinite(theta_new) &&
        (!p.observer.enabled || all_finite(obs_next)))) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::non_finite_output;
  }
  state.W_hat = W_new;
  state.theta_hat = theta_new;
  if (p.observer.enabled) {
    obs_next.tau_prev = tau_applied;
    state.observer = obs_next;
    out.d_hat = obs_next.d_hat;
  }
  state.last_tau = tau_applied;
  out.saturated = saturated;
  out.tau = tau_applied;
  out.z1 = z1;
  out.z2 = z2;
  out.alpha = alpha;
  out.alpha_dot = alpha_dot;
  out.nn_output = nn;
  out.theta_hat = theta_new;
  out.W_norm = std::sqrt(W_sq);
  return Status::ok;
}

/// The true lumped uncertainty μ = −ΔC α − ΔG − M α̇ (5) that the network estimates, computed
/// with the true arm `arm` and the nominal model of `p` at (q, q̇, reference).
template <int N>
inline Vec2 lumped_uncertainty(const BacksteppingParams<N>& p, const ArmParams& arm,
                               const Vec2& q, const Vec2& qd,
                               const ReferenceSample& ref) noexcept {
  const double k1 = 0.5 + p.r1;
  const Vec2 alpha = ref.xd_dot - k1 * (q - ref.xd);
  const Vec2 alpha_dot = ref.xd_ddot - k1 * (qd - ref.xd_dot);
  const ArmTrig tr = arm_trig(q);
  const Mat2 dC = coriolis(arm, tr, qd) - coriolis(p.nominal, tr, qd);
  const Vec2 dG = gravity(arm, tr) - gravity(p.nominal, tr);
  return -dC * alpha - dG - inertia(arm, tr) * alpha_dot;
}

/// The backstepping controller: constant parameters, adaptive state and the last output.
template <int N>
class BacksteppingController {
 public:
  using Params = BacksteppingParams<N>;
  using State = BacksteppingState<N>;
  using Output = BacksteppingOutput;
  static constexpr int kNodes = N;
  static constexpr int kAdaptiveParameters = 2 * N + 1;

  explicit BacksteppingController(const Params& params = Params{}) noexcept
      : params_(params), state_(initial_state(params)) {}

  /// One control step (see armctl::step); τ is written to `tau`.
  Status step(double t, const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
              Vec2& tau) noexcept {
    const Status s = armctl::step(params_, state_, t, q, qd, ref, dt, out_);
    tau = out_.tau;
    return s;
  }
  /// True lumped uncertainty μ (5) at (q, q̇, reference) for the true arm.
  Vec2 lumped_uncertainty(const ArmParams& arm, double /*t*/, const Vec2& q, const Vec2& qd,
                          const ReferenceSample& ref) const noexcept {
    return armctl::lumped_uncertainty(params_, arm, q, qd, ref);
  }
  /// Writes the internals of the last step (layout: internal_names()) into `row`.
  void write_internals(double* row) const noexcept {
    const Output& o = out_;
    const double v[Output::kInternals] = {o.z1(0), o.z1(1), o.z2(0), o.z2(1),
                                          o.alpha(0), o.alpha(1), o.alpha_dot(0), o.alpha_dot(1),
                                          o.nn_output(0), o.nn_output(1), o.theta_hat, o.W_norm};
    for (int i = 0; i < Output::kInternals; ++i) row[i] = v[i];
  }
  /// Names and widths of the internals, in row order.
  static constexpr int kInternalGroups = 7;
  static const char* internal_name(int i) noexcept {
    static const char* const names[kInternalGroups] = {"z1", "z2", "alpha", "alpha_dot",
                                                       "nn_output", "theta_hat", "W_norm"};
    return names[i];
  }
  static int internal_width(int i) noexcept { return i < 5 ? 2 : 1; }

  /// Back to the initial estimates of the parameters.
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
