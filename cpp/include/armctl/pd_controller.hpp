// armctl/pd_controller.hpp — baseline 1: PD feedback plus nominal gravity compensation.
//
//   e = q − x_d,  ė = q̇ − ẋ_d
//   τ = −Kp e − Kd ė + Ḡ(q),   Kp = diag(kp), Kd = diag(kd) (elementwise products)
//
// Not in the paper: a baseline for the comparison study (docs/STUDIES.md). Ḡ is the gravity of
// the nominal (known-fraction) model, the same Ḡ the adaptive controllers of (9) and (19) use,
// so the comparison is at equal model knowledge. Kp, Kd are per-joint (diagonal) gains, like
// r1, r2 of (9) and (19); a scalar sets every joint (joint_gains.hpp). Generic over the model
// (PDParamsT<Model>, n joints).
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

#include "armctl/baseline_law.hpp"
#include "armctl/controller.hpp"
#include "armctl/model.hpp"
#include "armctl/trajectory.hpp"
#include "armctl/safety.hpp"

namespace armctl {

/// Constant parameters of the PD + gravity-compensation baseline on the nominal model type
/// `Model` (ArmParams: the paper's 2-link arm; any model of docs/DESIGN.md, "n joints and
/// other models").
template <class Model = ArmParams>
struct PDParamsT {
  static constexpr int kDof = dof_v<Model>;  ///< joint count n
  JointGains<kDof> kp = 100.0;  ///< proportional gain Kp per joint (N m/rad, dim n), > 0
  JointGains<kDof> kd = 20.0;   ///< derivative gain Kd per joint (N m s/rad, dim n), ≥ 0
  Model nominal = default_nominal<Model>();  ///< known model Ḡ (ArmParams: 60 %, sec. 4)
  SafetyParamsT<kDof> safety{};  ///< torque limits and measurement ranges (safety.hpp; off)

  PDParamsT() = default;
  /// The default gains with the known model `nominal_model`.
  explicit PDParamsT(const Model& nominal_model) : nominal(nominal_model) {}

  /// The field list (fields.hpp), shared with the other baseline.
  template <class V>
  static void visit_fields(V&& v) {
    fields::baseline_fields<PDParamsT>(
        v, "N m/rad", "proportional gain Kp (a baseline, not in the paper)", "N m s/rad",
        "derivative gain Kd (a baseline, not in the paper)", "the known (nominal) model for G_bar");
  }
};
/// The paper's 2-link arm.
using PDParams = PDParamsT<ArmParams>;

/// Mutable state (shared by the laws without adaptive estimates, controller.hpp): only the
/// torque of the last successful step (the FaultTorque::last_good fault torque).
using PDState = NonAdaptiveState<2>;
/// What one step computed: τ, e = q − x_d, ė = q̇ − ẋ_d (internals e, ė; v unused).
using PDOutput = NonAdaptiveOutput<2, 2>;

/// The model error this controller leaves uncompensated, μ = −ΔG(q) = −(G − Ḡ) with the true
/// model `plant`: with it the closed loop reads M ë + … = −Kp e − Kd ė + μ − f (same sign
/// convention as μ of (5)). q: n joint angles.
template <class Model, class Plant>
inline Vec<dof_v<Model>> lumped_uncertainty(const PDParamsT<Model>& p, const Plant& plant,
                                            const Vec<dof_v<Model>>& q) noexcept {
  return -(gravity(plant, q) - gravity(p.nominal, q));
}

/// The same μ in the uniform signature of the controller skeleton (q̇ and the reference unused).
template <class Model, class Plant>
inline Vec<dof_v<Model>> lumped_uncertainty(const PDParamsT<Model>& p, const Plant& plant,
                                            const Vec<dof_v<Model>>& q,
                                            const Vec<dof_v<Model>>& /*qd*/,
                                            const ReferenceSampleT<dof_v<Model>>& /*ref*/) noexcept {
  return lumped_uncertainty(p, plant, q);
}

/// The PD + gravity-compensation formula of the baseline law (baseline_law.hpp).
template <class Model>
struct PDFormula {
  static constexpr int kDof = dof_v<Model>;
  static constexpr int kGroups = 2;  ///< internals e, ė
  using Params = PDParamsT<Model>;
  /// τ = −Kp e − Kd ė + Ḡ(q) from the errors k.e, k.edot (dim n each).
  template <class Terms>
  static Vec<kDof> torque(const Params& p, const Vec<kDof>& q, const Vec<kDof>& /*qd*/,
                          const ReferenceSampleT<kDof>& /*ref*/, const Terms& k) noexcept {
    // Elementwise: −(kp_i e_i) rounds like the scalar (−kp) e_i (negation is exact).
    return -p.kp.cwiseProduct(k.e) - p.kd.cwiseProduct(k.edot) + gravity(p.nominal, q);
  }
};

/// The PD + gravity-compensation law for the controller skeleton (controller.hpp); it adapts
/// nothing and has no observer (internals e, ė).
template <class Model = ArmParams>
using PDLawT = BaselineLaw<PDFormula<Model>>;
/// The 2-link arm's PD law.
using PDLaw = PDLawT<ArmParams>;

/// The law of PDParamsT: the generic free `step(params, state, t, q, qd, ref, dt, out)` of
/// controller.hpp runs controller_step with it.
template <class Model>
struct LawOf<PDParamsT<Model>> {
  using type = PDLawT<Model>;
};

/// The PD + gravity-compensation controller on the nominal model type `Model`.
template <class Model>
using PDControllerT = Controller<PDLawT<Model>>;
/// The 2-link arm's PD controller.
using PDController = PDControllerT<ArmParams>;

}  // namespace armctl
