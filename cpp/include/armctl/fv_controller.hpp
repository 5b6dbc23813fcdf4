// armctl/fv_controller.hpp — the filtered-variable (FV) controller of sec. 3.2.
//
//   e = q − x_d,  ė = q̇ − ẋ_d,  s = β e + ė,  L = β ė − ẍ_d,  φ = ‖S([q, q̇])‖ + 1
//   o(t) = o0 exp(−o_rate t)
//   τ = −r1 s + C̄ q̇ + Ḡ − C̄ s − M̄ L
//       − 2 s θ̂² / sqrt(‖s‖² θ̂² + o²) − s â² φ² / sqrt(‖s‖² â² φ² + o²)            (19)
//   θ̂̇ = 2‖s‖,  â̇ = ‖s‖ φ       (consistent with the proof (21)-(22), the default)
//   â̇ = 2‖s‖,  θ̂̇ = ‖s‖ φ       (as printed in (19), AdaptiveLaw::printed)
//
// Departures from the print (NOTES §1): the paper defines L = ÿ_d + β1 ė, but ṡ = β ė + ẍ − ẍ_d
// gives L = β ė − ẍ_d. The printed adaptive laws are swapped with respect to the proof, which
// cancels 2‖s‖θ̃ with θ̃θ̂̇ and ‖s‖ãφ with ãâ̇; the printed form stays available as an option.
//
// Params (constant) are kept apart from State (â, θ̂). `step` computes τ with the current
// estimates, then advances the adaptive laws by one forward-Euler step of dt. It allocates
// nothing and throws nothing; on bad input it returns a status, sets τ to zero and leaves the
// state exactly as it was.
//
// Caution (NOTES §3): with o(t) → 0 the robust terms become switching terms whose effective gain
// grows with θ̂ and â; sampled at 1-2 kHz the loop chatters and the estimates drift upwards.
#pragma once

#include "armctl/model.hpp"
#include "armctl/rbf_network.hpp"
#include "armctl/reference.hpp"

namespace armctl {

/// Which form of the FV adaptive laws to use.
enum class AdaptiveLaw : int {
  consistent = 0,  ///< θ̂̇ = 2‖s‖, â̇ = ‖s‖φ (consistent with the proof of Theorem 2)
  printed = 1,     ///< â̇ = 2‖s‖, θ̂̇ = ‖s‖φ (as printed in (19))
};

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
};

/// Mutable state: the adaptive estimates.
struct FVState {
  double a_hat = 0.5;      ///< â, estimate of a in ‖μ̄‖ ≤ a φ
  double theta_hat = 0.5;  ///< θ̂, estimate of the disturbance bound θ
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
  double o = 0.0;            ///< o(t)
  static constexpr int kInternals = 11;
};

template <int N>
inline const char* invalid_field(const FVParams<N>& p) noexcept {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!pos(p.r1)) return "r1";
  if (!pos(p.beta)) return "beta";
  if (!pos(p.o0)) return "o0";
  if (!(std::isfinite(p.o_rate) && p.o_rate >= 0.0)) return "o_rate";
  if (p.adaptive_law != AdaptiveLaw::consistent && p.adaptive_law != AdaptiveLaw::printed)
    return "adaptive_law";
  if (invalid_field(p.nominal)) return "nominal";
  if (!std::isfinite(p.a_hat0)) return "a_hat0";
  if (!std::isfinite(p.theta_hat0)) return "theta_hat0";
  return nullptr;
}

template <int N>
inline FVState initial_state(const FVParams<N>& p) noexcept {
  return FVState{p.a_hat0, p.theta_hat0};
}

/// One control step; arguments as for the backstepping step. Returns Status::ok, or a failure
/// status with out.tau = 0 and `state` unchanged.
template <int N>
inline Status step(const FVParams<N>& p, FVState& state, double t, const Vec2& q, const Vec2& qd,
                   const ReferenceSample& ref, double dt, FVOutput& out) noexcept {
  if (!(std::isfinite(dt) && dt > 0.0)) {
    out.tau.setZero();
    return Status::invalid_dt;
  }
  if (!(std::isfinite(t) && all_finite(q) && all_finite(qd) && all_finite(ref))) {
    out.tau.setZero();
    return Status::non_finite_input;
  }
  const Vec2 e = q - ref.xd;
  const Vec2 edot = qd - ref.xd_dot;
  const Vec2 s = p.beta * e + edot;
  const Vec2 L = p.beta * edot - ref.xd_ddot;
  Eigen::Matrix<double, 4, 1> x;
  x << q, qd;
  const double phi = p.network.evaluate(x).norm() + 1.0;
  const double o = p.o0 * std::exp(-p.o_rate * t);
  const double ns2 = s.squaredNorm(), ns = std::sqrt(ns2);
  const double th2 = state.theta_hat * state.theta_hat;
  const double ap2 = state.a_hat * state.a_hat * phi * phi;
  const double o2 = o * o;
  const ArmTrig tr = arm_trig(q);
  const Mat2 Cn = coriolis(p.nominal, tr, qd);
  const Vec2 tau = -p.r1 * s + Cn * (qd - s) + gravity(p.nominal, tr) -
                   inertia(p.nominal, tr) * L - (2.0 * th2 / std::sqrt(ns2 * th2 + o2)) * s -
                   (ap2 / std::sqrt(ns2 * ap2 + o2)) * s;
  double a_new, theta_new;
  if (p.adaptive_law == AdaptiveLaw::consistent) {
    theta_new = state.theta_hat + dt * 2.0 * ns;
    a_new = state.a_hat + dt * ns * phi;
  } else {
    a_new = state.a_hat + dt * 2.0 * ns;
    theta_new = state.theta_hat + dt * ns * phi;
  }
  if (!(all_finite(tau) && std::isfinite(a_new) && std::isfinite(theta_new))) {
    out.tau.setZero();
    return Status::non_finite_output;
  }
  out.a_phi = state.a_hat * phi;
  state.a_hat = a_new;
  state.theta_hat = theta_new;
  out.tau = tau;
  out.e = e;
  out.edot = edot;
  out.s = s;
  out.phi = phi;
  out.a_hat = a_new;
  out.theta_hat = theta_new;
  out.o = o;
  return Status::ok;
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
  const State& state() const noexcept { return state_; }
  State& mutable_state() noexcept { return state_; }
  const Output& output() const noexcept { return out_; }

 private:
  Params params_;
  State state_;
  Output out_{};
};

}  // namespace armctl
