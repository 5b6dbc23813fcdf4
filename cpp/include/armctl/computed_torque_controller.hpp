// armctl/computed_torque_controller.hpp — baseline 2: computed torque on the nominal model.
//
//   e = q − x_d,  ė = q̇ − ẋ_d,  v = ẍ_d − Kd ė − Kp e
//   τ = M̄(q) v + C̄(q, q̇) q̇ + Ḡ(q)
//
// Not in the paper: a baseline for the comparison study (docs/STUDIES.md). M̄, C̄, Ḡ are the
// nominal (known-fraction) model the adaptive controllers of (9) and (19) also use, so the
// comparison is at equal model knowledge. With the true model (fraction 1, no disturbance) the
// error obeys ë + Kd ė + Kp e = 0; with the nominal one,
//   M (ë + Kd ė + Kp e) = μ − f,   μ = −ΔM v − ΔC q̇ − ΔG   (ΔX = X − X̄, the sign of μ in (5)).
//
// Defaults Kp = 400 s⁻², Kd = 40 s⁻¹ (a choice of this project, the paper gives no baseline):
// ω_n = 20 rad/s, ζ = 1 for the exact model; at the paper's 60 % the loop gain is 0.6 of that
// (ω_n ≈ 15.5 rad/s, ζ ≈ 0.77). Kd·dt = 0.04 at 1 kHz, well inside one sampling period.
//
// Same step interface and the same safety layer as the adaptive controllers (safety.hpp,
// docs/REALTIME.md): Params (constant, with `safety`), State (nothing is adapted; only the last
// good torque, for FaultTorque::last_good), Output. `step` allocates nothing and throws nothing;
// a bad dt, a non-finite or out-of-range measurement or a non-finite τ returns a status with the
// fault torque (zero by default) and the state untouched; τ is clamped to ±tau_max per joint
// (off by default: with the default SafetyParams the law above is applied bit for bit). There is
// no adaptive law to freeze on saturation.
#pragma once

#include "armctl/model.hpp"
#include "armctl/reference.hpp"
#include "armctl/safety.hpp"

namespace armctl {

/// Constant parameters of the computed-torque baseline.
struct ComputedTorqueParams {
  double kp = 400.0;  ///< proportional gain Kp (s⁻², on the acceleration), > 0
  double kd = 40.0;   ///< derivative gain Kd (s⁻¹), ≥ 0
  ArmParams nominal = armctl::nominal(ArmParams{}, 0.6);  ///< known model M̄, C̄, Ḡ (60 %)
  SafetyParams safety{};  ///< torque limits and measurement ranges (safety.hpp; off by default)

  /// The field list (fields.hpp), shared with the other baseline.
  template <class V>
  static void visit_fields(V&& v) {
    fields::baseline_fields<ComputedTorqueParams>(
        v, "1/s^2", "proportional gain Kp on the acceleration (a baseline, not in the paper)",
        "1/s", "derivative gain Kd on the acceleration (a baseline, not in the paper)",
        "the known (nominal) model for M_bar, C_bar, G_bar");
  }
};

/// Mutable state: nothing is adapted; only the torque of the last successful step is kept
/// (the FaultTorque::last_good fault torque of the safety layer).
struct ComputedTorqueState {
  Vec2 last_tau = Vec2::Zero();  ///< the torque of the last successful step
};

/// What one step computed.
struct ComputedTorqueOutput {
  Vec2 tau = Vec2::Zero();   ///< control torque (N m), after the torque limit
  Vec2 e = Vec2::Zero();     ///< q − x_d
  Vec2 edot = Vec2::Zero();  ///< q̇ − ẋ_d
  Vec2 v = Vec2::Zero();     ///< commanded acceleration ẍ_d − Kd ė − Kp e
  bool saturated = false;    ///< some joint hit its torque limit (safety.tau_max)
  Vec2 d_hat = Vec2::Zero(); ///< always zero: no disturbance observer (uniform interface)
  static constexpr int kInternals = 6;
};

/// One control step. Arguments as the adaptive controllers' step (t unused: the law is
/// time-invariant; dt checked for the common interface, unused otherwise). Returns Status::ok,
/// or a failure status with out.tau = the fault torque (zero by default) and `state`
/// unchanged.
inline Status step(const ComputedTorqueParams& p, ComputedTorqueState& state, double t,
                   const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
                   ComputedTorqueOutput& out) noexcept {
  if (!valid_dt(dt)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::invalid_dt;
  }
  Status bad = Status::ok;
  if (measurement_fault(p.safety, t, q, qd, ref, bad)) {  // safety.hpp: before anything else
    out.tau = fault_torque(p.safety, state.last_tau);
    return bad;
  }
  const Vec2 e = q - ref.xd;
  const Vec2 edot = qd - ref.xd_dot;
  const Vec2 v = ref.xd_ddot - p.kd * edot - p.kp * e;
  const ArmTrig tr = arm_trig(q);
  const Vec2 tau = inertia(p.nominal, tr) * v + coriolis(p.nominal, tr, qd) * qd +
                   gravity(p.nominal, tr);
  Vec2 tau_applied = tau;
  const bool saturated = saturate_torque(p.safety, tau_applied);  // no-op by default
  if (!all_finite(tau_applied)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::non_finite_output;
  }
  state.last_tau = tau_applied;
  out.saturated = saturated;
  out.tau = tau_applied;
  out.e = e;
  out.edot = edot;
  out.v = v;
  return Status::ok;
}

/// The model error μ = −ΔM v − ΔC q̇ − ΔG at (q, q̇, reference) for the true arm `arm`.
inline Vec2 lumped_uncertainty(const ComputedTorqueParams& p, const ArmParams& arm,
                               const Vec2& q, const Vec2& qd,
                               const ReferenceSample& ref) noexcept {
  const Vec2 v = ref.xd_ddot - p.kd * (qd - ref.xd_dot) - p.kp * (q - ref.xd);
  const ArmTrig tr = arm_trig(q);
  const Mat2 dM = inertia(arm, tr) - inertia(p.nominal, tr);
  const Mat2 dC = coriolis(arm, tr, qd) - coriolis(p.nominal, tr, qd);
  const Vec2 dG = gravity(arm, tr) - gravity(p.nominal, tr);
  return -dM * v - dC * qd - dG;
}

/// The computed-torque controller: constant parameters and the last output.
class ComputedTorqueController {
 public:
  using Params = ComputedTorqueParams;
  using State = ComputedTorqueState;
  using Output = ComputedTorqueOutput;
  static constexpr int kNodes = 0;
  static constexpr int kAdaptiveParameters = 0;

  explicit ComputedTorqueController(const Params& params = Params{}) noexcept
      : params_(params) {}

  /// One control step (see armctl::step); τ is written to `tau`.
  Status step(double t, const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
              Vec2& tau) noexcept {
    const Status s = armctl::step(params_, state_, t, q, qd, ref, dt, out_);
    tau = out_.tau;
    return s;
  }
  /// μ = −ΔM v − ΔC q̇ − ΔG for the true arm.
  Vec2 lumped_uncertainty(const ArmParams& arm, double /*t*/, const Vec2& q, const Vec2& qd,
                          const ReferenceSample& ref) const noexcept {
    return armctl::lumped_uncertainty(params_, arm, q, qd, ref);
  }
  /// Writes e, ė, v of the last step into `row` (layout: internal_name()).
  void write_internals(double* row) const noexcept {
    const double x[Output::kInternals] = {out_.e(0),    out_.e(1), out_.edot(0),
                                          out_.edot(1), out_.v(0), out_.v(1)};
    for (int i = 0; i < Output::kInternals; ++i) row[i] = x[i];
  }
  static constexpr int kInternalGroups = 3;
  static const char* internal_name(int i) noexcept {
    static const char* const names[kInternalGroups] = {"e", "edot", "v"};
    return names[i];
  }
  static int internal_width(int /*i*/) noexcept { return 2; }

  /// Forgets the last output (there is no adaptive state).
  void reset() noexcept {
    state_ = State{};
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
  State state_{};
  Output out_{};
};

}  // namespace armctl
