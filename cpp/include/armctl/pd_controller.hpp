// armctl/pd_controller.hpp — baseline 1: PD feedback plus nominal gravity compensation.
//
//   e = q − x_d,  ė = q̇ − ẋ_d
//   τ = −Kp e − Kd ė + Ḡ(q)
//
// Not in the paper: a baseline for the comparison study (docs/STUDIES.md). Ḡ is the gravity of
// the nominal (known-fraction) model, the same Ḡ the adaptive controllers of (9) and (19) use,
// so the comparison is at equal model knowledge. Kp, Kd are scalars (the same gain on both
// joints), like the gains of (9) and (19).
//
// Defaults Kp = 100 N m/rad, Kd = 20 N m s/rad (a choice of this project, the paper gives no
// baseline): stiffness comparable with the backstepping loop (k1 k2 ≈ 110, k2 ≈ 10.5), and
// Kd·dt / M22 ≈ 0.5 at 1 kHz (M22 ≈ 0.041 kg m²), well inside what one sampling period allows;
// both joints are at least critically damped (ζ ≈ 1.7 on joint 1, ≈ 4.9 on joint 2 about q = 0).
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

/// Constant parameters of the PD + gravity-compensation baseline.
struct PDParams {
  double kp = 100.0;  ///< proportional gain Kp (N m/rad), > 0
  double kd = 20.0;   ///< derivative gain Kd (N m s/rad), ≥ 0
  ArmParams nominal = armctl::nominal(ArmParams{}, 0.6);  ///< known model Ḡ (60 %, sec. 4)
  SafetyParams safety{};  ///< torque limits and measurement ranges (safety.hpp; off by default)

  /// The field list (fields.hpp), shared with the other baseline.
  template <class V>
  static void visit_fields(V&& v) {
    fields::baseline_fields<PDParams>(
        v, "N m/rad", "proportional gain Kp (a baseline, not in the paper)", "N m s/rad",
        "derivative gain Kd (a baseline, not in the paper)", "the known (nominal) model for G_bar");
  }
};

/// Mutable state: nothing is adapted; only the torque of the last successful step is kept
/// (the FaultTorque::last_good fault torque of the safety layer).
struct PDState {
  Vec2 last_tau = Vec2::Zero();  ///< the torque of the last successful step
};

/// What one step computed.
struct PDOutput {
  Vec2 tau = Vec2::Zero();   ///< control torque (N m), after the torque limit
  Vec2 e = Vec2::Zero();     ///< q − x_d
  Vec2 edot = Vec2::Zero();  ///< q̇ − ẋ_d
  bool saturated = false;    ///< some joint hit its torque limit (safety.tau_max)
  Vec2 d_hat = Vec2::Zero(); ///< always zero: no disturbance observer (uniform interface)
  static constexpr int kInternals = 4;
};

/// One control step. Arguments as the adaptive controllers' step (t unused: the law is
/// time-invariant; dt checked for the common interface, unused otherwise). Returns Status::ok,
/// or a failure status with out.tau = the fault torque (zero by default) and `state`
/// unchanged.
inline Status step(const PDParams& p, PDState& state, double t, const Vec2& q,
                   const Vec2& qd, const ReferenceSample& ref, double dt,
                   PDOutput& out) noexcept {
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
  const Vec2 tau = -p.kp * e - p.kd * edot + gravity(p.nominal, q);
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
  return Status::ok;
}

/// The model error this controller leaves uncompensated, μ = −ΔG(q) = −(G − Ḡ): with it the
/// closed loop reads M ë + … = −Kp e − Kd ė + μ − f (same sign convention as μ of (5)).
inline Vec2 lumped_uncertainty(const PDParams& p, const ArmParams& arm, const Vec2& q) noexcept {
  const ArmTrig tr = arm_trig(q);
  return -(gravity(arm, tr) - gravity(p.nominal, tr));
}

/// The PD + gravity-compensation controller: constant parameters and the last output.
class PDController {
 public:
  using Params = PDParams;
  using State = PDState;
  using Output = PDOutput;
  static constexpr int kNodes = 0;
  static constexpr int kAdaptiveParameters = 0;

  explicit PDController(const Params& params = Params{}) noexcept : params_(params) {}

  /// One control step (see armctl::step); τ is written to `tau`.
  Status step(double t, const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
              Vec2& tau) noexcept {
    const Status s = armctl::step(params_, state_, t, q, qd, ref, dt, out_);
    tau = out_.tau;
    return s;
  }
  /// μ = −ΔG(q) for the true arm (see armctl::lumped_uncertainty(const PDParams&, ...)).
  Vec2 lumped_uncertainty(const ArmParams& arm, double /*t*/, const Vec2& q, const Vec2& /*qd*/,
                          const ReferenceSample& /*ref*/) const noexcept {
    return armctl::lumped_uncertainty(params_, arm, q);
  }
  /// Writes e, ė of the last step into `row` (layout: internal_name()).
  void write_internals(double* row) const noexcept {
    row[0] = out_.e(0);
    row[1] = out_.e(1);
    row[2] = out_.edot(0);
    row[3] = out_.edot(1);
  }
  static constexpr int kInternalGroups = 2;
  static const char* internal_name(int i) noexcept {
    static const char* const names[kInternalGroups] = {"e", "edot"};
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
