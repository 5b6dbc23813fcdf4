// armctl/computed_torque_controller.hpp — baseline 2: computed torque on the nominal model.
//
//   e = q − x_d,  ė = q̇ − ẋ_d,  v = ẍ_d − Kd ė − Kp e   (Kp, Kd diagonal: elementwise)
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

#include "armctl/baseline_law.hpp"
#include "armctl/controller.hpp"
#include "armctl/model.hpp"
#include "armctl/trajectory.hpp"
#include "armctl/safety.hpp"

namespace armctl {

/// Constant parameters of the computed-torque baseline on the nominal model type `Model`
/// (ArmParams: the paper's 2-link arm; any model of docs/DESIGN.md, "n joints and other
/// models").
template <class Model = ArmParams>
struct ComputedTorqueParamsT {
  static constexpr int kDof = dof_v<Model>;  ///< joint count n
  /// Proportional gain Kp per joint (s⁻², on the acceleration, dim n; a scalar sets every
  /// joint), > 0.
  JointGains<kDof> kp = 400.0;
  JointGains<kDof> kd = 40.0;  ///< derivative gain Kd per joint (s⁻¹, dim n), ≥ 0
  Model nominal = default_nominal<Model>();  ///< known model M̄, C̄, Ḡ (ArmParams: 60 %)
  SafetyParamsT<kDof> safety{};  ///< torque limits and measurement ranges (safety.hpp; off)

  ComputedTorqueParamsT() = default;
  /// The default gains with the known model `nominal_model`.
  explicit ComputedTorqueParamsT(const Model& nominal_model) : nominal(nominal_model) {}

  /// The field list (fields.hpp), shared with the other baseline.
  template <class V>
  static void visit_fields(V&& v) {
    fields::baseline_fields<ComputedTorqueParamsT>(
        v, "1/s^2", "proportional gain Kp on the acceleration (a baseline, not in the paper)",
        "1/s", "derivative gain Kd on the acceleration (a baseline, not in the paper)",
        "the known (nominal) model for M_bar, C_bar, G_bar");
  }
};
/// The paper's 2-link arm.
using ComputedTorqueParams = ComputedTorqueParamsT<ArmParams>;

/// Mutable state (shared by the laws without adaptive estimates, controller.hpp): only the
/// torque of the last successful step (the FaultTorque::last_good fault torque).
using ComputedTorqueState = NonAdaptiveState<2>;
/// What one step computed: τ, e, ė and the commanded acceleration v = ẍ_d − Kd ė − Kp e.
using ComputedTorqueOutput = NonAdaptiveOutput<2, 3>;

/// The computed-torque formula of the baseline law (baseline_law.hpp).
template <class Model>
struct ComputedTorqueFormula {
  static constexpr int kDof = dof_v<Model>;
  static constexpr int kGroups = 3;  ///< internals e, ė, v
  using Params = ComputedTorqueParamsT<Model>;
  using V = Vec<kDof>;
  /// The commanded acceleration v = ẍ_d − Kd ė − Kp e (dim n) from the errors e, ė.
  static V commanded_acceleration(const Params& p, const V& e, const V& edot,
                                  const ReferenceSampleT<kDof>& ref) noexcept {
    return ref.xd_ddot - p.kd.cwiseProduct(edot) - p.kp.cwiseProduct(e);
  }
  /// τ = M̄(q) v + C̄(q, q̇) q̇ + Ḡ(q) from the errors k.e, k.edot; writes v into k.v.
  template <class Terms>
  static V torque(const Params& p, const V& q, const V& qd, const ReferenceSampleT<kDof>& ref,
                  Terms& k) noexcept {
    k.v = commanded_acceleration(p, k.e, k.edot, ref);
    const V& v = k.v;
    const DynamicsTerms<kDof> nom = dynamics_terms(p.nominal, q, qd);
    return nom.M * v + nom.C * qd + nom.G;
  }
};

/// The computed-torque law for the controller skeleton (controller.hpp); it adapts nothing and
/// has no observer (internals e, ė, v).
template <class Model = ArmParams>
using ComputedTorqueLawT = BaselineLaw<ComputedTorqueFormula<Model>>;
/// The 2-link arm's computed-torque law.
using ComputedTorqueLaw = ComputedTorqueLawT<ArmParams>;

/// The model error μ = −ΔM v − ΔC q̇ − ΔG at (q, q̇, reference) for the true model `plant`
/// (n joints).
template <class Model, class Plant>
inline Vec<dof_v<Model>> lumped_uncertainty(const ComputedTorqueParamsT<Model>& p,
                                            const Plant& plant, const Vec<dof_v<Model>>& q,
                                            const Vec<dof_v<Model>>& qd,
                                            const ReferenceSampleT<dof_v<Model>>& ref) noexcept {
  constexpr int NJ = dof_v<Model>;
  const Vec<NJ> v = ComputedTorqueFormula<Model>::commanded_acceleration(p, q - ref.xd,
                                                                        qd - ref.xd_dot, ref);
  const DynamicsTerms<NJ> tru = dynamics_terms(plant, q, qd);
  const DynamicsTerms<NJ> nom = dynamics_terms(p.nominal, q, qd);
  const Mat<NJ> dM = tru.M - nom.M;
  const Mat<NJ> dC = tru.C - nom.C;
  const Vec<NJ> dG = tru.G - nom.G;
  return -dM * v - dC * qd - dG;
}

/// The law of ComputedTorqueParamsT: the generic free `step(params, state, t, q, qd, ref, dt, out)` of
/// controller.hpp runs controller_step with it.
template <class Model>
struct LawOf<ComputedTorqueParamsT<Model>> {
  using type = ComputedTorqueLawT<Model>;
};

/// The computed-torque controller on the nominal model type `Model`.
template <class Model>
using ComputedTorqueControllerT = Controller<ComputedTorqueLawT<Model>>;
/// The 2-link arm's computed-torque controller.
using ComputedTorqueController = ComputedTorqueControllerT<ArmParams>;

}  // namespace armctl
