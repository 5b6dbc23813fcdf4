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

#include "armctl/controller.hpp"
#include "armctl/model.hpp"
#include "armctl/trajectory.hpp"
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

/// The model error this controller leaves uncompensated, μ = −ΔG(q) = −(G − Ḡ): with it the
/// closed loop reads M ë + … = −Kp e − Kd ė + μ − f (same sign convention as μ of (5)).
inline Vec2 lumped_uncertainty(const PDParams& p, const ArmParams& arm, const Vec2& q) noexcept {
  const ArmTrig tr = arm_trig(q);
  return -(gravity(arm, tr) - gravity(p.nominal, tr));
}

/// The same μ in the uniform signature of the controller skeleton (q̇ and the reference unused).
inline Vec2 lumped_uncertainty(const PDParams& p, const ArmParams& arm, const Vec2& q,
                               const Vec2& /*qd*/, const ReferenceSample& /*ref*/) noexcept {
  return lumped_uncertainty(p, arm, q);
}

/// The PD + gravity-compensation law for the controller skeleton (controller.hpp); it adapts
/// nothing and has no observer (NonAdaptiveLaw).
struct PDLaw : NonAdaptiveLaw {
  using Params = PDParams;
  using State = PDState;
  using Output = PDOutput;
  static constexpr std::array<InternalGroup, 2> kInternalLayout = {{{"e", 2}, {"edot", 2}}};

  /// What the torque computed: e = q − x_d, ė = q̇ − ẋ_d (dim 2 each).
  struct Terms {
    Vec2 e, edot;
  };

  static State initial_state(const Params&) noexcept { return State{}; }

  /// τ = −Kp e − Kd ė + Ḡ(q) at (q, q̇, reference sample); t unused (time-invariant law).
  static Vec2 torque(const Params& p, const State&, double /*t*/, const Vec2& q, const Vec2& qd,
                     const ReferenceSample& ref, Terms& k) noexcept {
    k.e = q - ref.xd;
    k.edot = qd - ref.xd_dot;
    return -p.kp * k.e - p.kd * k.edot + gravity(p.nominal, q);
  }
  /// Writes e, ė into `out` (there is no state to update).
  static void commit(const Terms& k, const Estimates&, State&, Output& out) noexcept {
    out.e = k.e;
    out.edot = k.edot;
  }
  /// The internals of `o` in the order of kInternalLayout.
  static std::array<double, Output::kInternals> internals(const Output& o) noexcept {
    return {o.e(0), o.e(1), o.edot(0), o.edot(1)};
  }
};

/// One control step (controller_step with PDLaw). Arguments as the adaptive controllers' step
/// (t unused: the law is time-invariant; dt checked for the common interface, unused
/// otherwise). Returns Status::ok, or a failure status with out.tau = the fault torque (zero by
/// default) and `state` unchanged.
inline Status step(const PDParams& p, PDState& state, double t, const Vec2& q,
                   const Vec2& qd, const ReferenceSample& ref, double dt,
                   PDOutput& out) noexcept {
  return controller_step<PDLaw>(p, state, t, q, qd, ref, dt, out);
}

/// The PD + gravity-compensation controller: constant parameters and the last output.
using PDController = Controller<PDLaw>;

}  // namespace armctl
