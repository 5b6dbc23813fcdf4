// armctl/controller.hpp — the controller skeleton: one step and one controller class that every
// controller of armctl runs through; a controller contributes only its law.
//
// One control step (controller_step) is, for every controller:
//   1. the control period check: dt not finite, ≤ 0 or > kMaxDt → Status::invalid_dt;
//   2. the measurement check of the safety layer (safety.hpp) BEFORE anything is computed:
//      non-finite t, q, q̇ or reference sample → Status::non_finite_input, outside the ranges of
//      SafetyParams → Status::out_of_range_input;
//   3. the law's torque τ (Law::torque: (9), (19), or a baseline's) with the current estimates;
//   4. for a law with a disturbance observer (disturbance_observer.hpp): τ += d̂ when it is on;
//   5. per-joint saturation |τ_i| ≤ tau_max_i (safety.hpp);
//   6. the candidate estimates: one forward-Euler step of the law's adaptive laws over dt
//      (Law::adapt), or the current estimates kept (Law::hold) while a joint saturates and
//      safety.freeze_on_saturation is set (conditional integration: no wind-up);
//   7. the finite-only commit: τ, every candidate estimate and the observer state must be finite,
//      else Status::non_finite_output; only then are the state and the output written.
// On every failure the step returns the fault torque of the safety layer (zero, or the last good
// torque) in out.tau and leaves the state exactly as it was. Nothing here allocates or throws:
// the real-time path reports by Status only.
//
// The skeleton adds no arithmetic of its own to τ or to the estimates beyond "τ += d̂" and the
// clamp, so each law's floating-point operations are those it writes, in the order it writes
// them (the paper's runs are reproduced bit for bit).
//
// A law is a struct of types and static hooks (see FVLaw in fv_controller.hpp for an example):
//   types      Params (with members `safety`, and `observer` + `nominal` when kObserver),
//              State (with member `last_tau`, and `observer` when kObserver), Output (with
//              members tau, saturated, d_hat and `static constexpr int kInternals`), Terms
//              (what the torque hook computed and the output records; with `nom`, the
//              nominal model's DynamicsTerms, or MomentumTerms (one_pass.hpp), at q, q̇,
//              for observer_update, when kObserver), Estimates (the
//              candidate adaptive estimates);
//   constants  kDof (the joint count n; every vector of the step has n entries), kObserver,
//              kNodes (RBF nodes N, 0 without a network), kAdaptiveParameters,
//              kInternalLayout (std::array<InternalGroup, G>: the internals' names and widths);
//   hooks      initial_state, torque, adapt, hold, finite, commit, internals, each documented
//              at the law. NonAdaptiveLaw supplies the constants, the shared State and Output,
//              and adapt, hold, finite and internals for a law without adaptive estimates and
//              without observer (the baselines, the zero controller).
// Besides the law, a free function lumped_uncertainty(params, plant, q, qd, ref) (found by
// argument-dependent lookup) gives the true lumped uncertainty the simulator records; `plant`
// is the true model (any model type of docs/DESIGN.md, "n joints and other models").
#pragma once

#include <array>

#include "armctl/disturbance_observer.hpp"
#include "armctl/joint_gains.hpp"
#include "armctl/model.hpp"
#include "armctl/safety.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

/// One group of a controller's internals in a row of write_internals(): its name and how
/// many consecutive doubles it takes (1 for a scalar, n for a per-joint vector).
struct InternalGroup {
  const char* name;
  int width;
};

/// The state of a law that adapts nothing (the baselines, the zero controller): only the
/// torque of the last successful step (for FaultTorque::last_good).
template <int NJ>
struct NonAdaptiveState {
  Vec<NJ> last_tau = Vec<NJ>::Zero();  ///< the torque of the last successful step
};

/// What one step of a law without adaptive estimates computed: τ (after the torque limit),
/// e = q − x_d, ė = q̇ − ẋ_d and, for computed torque, the commanded acceleration v (zero for
/// a law that has none). The first `Groups` of e, ė, v are its internals (PD: 2, computed
/// torque: 3, zero: 0).
template <int NJ, int Groups>
struct NonAdaptiveOutput {
  Vec<NJ> tau = Vec<NJ>::Zero();   ///< control torque (N m), after the torque limit
  Vec<NJ> e = Vec<NJ>::Zero();     ///< q − x_d
  Vec<NJ> edot = Vec<NJ>::Zero();  ///< q̇ − ẋ_d
  Vec<NJ> v = Vec<NJ>::Zero();     ///< commanded acceleration (computed torque only)
  bool saturated = false;          ///< some joint hit its torque limit (safety.tau_max)
  Vec<NJ> d_hat = Vec<NJ>::Zero(); ///< always zero: no disturbance observer (uniform interface)
  static constexpr int kInternals = Groups * NJ;
};

/// The constants, State, Output and adaptive-law hooks of a law of NJ joints that adapts
/// nothing and has no observer (the baselines, the zero controller): the candidate estimates
/// are empty, always finite, and nothing is frozen or advanced; the internals are the first
/// `Groups` of e, ė, v.
template <int NJ, int Groups>
struct NonAdaptiveLaw {
  static constexpr int kDof = NJ;
  static constexpr bool kObserver = false;
  static constexpr int kNodes = 0;
  static constexpr int kAdaptiveParameters = 0;
  using State = NonAdaptiveState<NJ>;
  using Output = NonAdaptiveOutput<NJ, Groups>;
  struct Estimates {};
  /// Nothing adapted: the initial state holds a zero last torque.
  template <class Params>
  static State initial_state(const Params&) noexcept {
    return State{};
  }
  /// No adaptive law: nothing to advance.
  template <class Params, class State, class Terms>
  static void adapt(const Params&, const State&, const Terms&, double, Estimates&) noexcept {}
  /// No adaptive law: nothing to freeze.
  template <class State>
  static void hold(const State&, Estimates&) noexcept {}
  /// Empty estimates are finite.
  static bool finite(const Estimates&) noexcept { return true; }
  /// The internals of `o`: e, then ė, then v (the first Groups of them), each joint in order.
  static std::array<double, Output::kInternals> internals(const Output& o) noexcept {
    std::array<double, Output::kInternals> r{};
    const Vec<NJ>* groups[3] = {&o.e, &o.edot, &o.v};
    for (int g = 0; g < Groups; ++g)
      for (int i = 0; i < NJ; ++i) r[g * NJ + i] = (*groups[g])(i);
    return r;
  }
};

/// One control step of the controller whose law is `Law` (the sequence at the top of this file).
///
/// \param[in]     p      the law's constant parameters (valid: invalid_field(p) == nullptr).
/// \param[in,out] state  the law's adaptive state; written only when Status::ok is returned.
/// \param[in]     t      time of the sample (s).
/// \param[in]     q      joint positions (dim n = Law::kDof, rad).
/// \param[in]     qd     joint velocities q̇ (dim n, rad/s).
/// \param[in]     ref    the desired trajectory's sample x_d, ẋ_d, ẍ_d (each dim n).
/// \param[in]     dt     control period (s), finite, > 0 and ≤ kMaxDt.
/// \param[out]    out    τ (dim n, N m) and the law's internals; on failure only out.tau is
///                       written (the fault torque).
/// \return Status::ok, or invalid_dt / non_finite_input / out_of_range_input /
///         non_finite_output with the state unchanged.
template <class Law>
inline Status controller_step(const typename Law::Params& p, typename Law::State& state, double t,
                              const Vec<Law::kDof>& q, const Vec<Law::kDof>& qd,
                              const ReferenceSampleT<Law::kDof>& ref, double dt,
                              typename Law::Output& out) noexcept {
  constexpr int NJ = Law::kDof;
  if (!valid_dt(dt)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::invalid_dt;
  }
  Status bad = Status::ok;
  // safety.hpp, before anything else: the packed check inline, the named search only on failure
  if (!detail::measurement_ok(p.safety, t, q, qd, ref) &&
      measurement_fault(p.safety, t, q, qd, ref, bad)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return bad;
  }
  typename Law::Terms terms;
  Vec<NJ> tau = Law::torque(p, state, t, q, qd, ref, terms);
  // Observer compensation (disturbance_observer.hpp) and saturation (safety.hpp); both no-ops
  // by default.
  DisturbanceObserverStateT<NJ> obs_next;
  bool observer_on = false;
  if constexpr (Law::kObserver) {
    observer_on = p.observer.enabled;
    if (observer_on) {
      observer_update(p.observer, state.observer, terms.nom, qd, dt, obs_next);
      tau += obs_next.d_hat;
    }
  }
  const bool saturated = saturate_torque(p.safety, tau);
  typename Law::Estimates next;
  if (saturated && p.safety.freeze_on_saturation) {
    Law::hold(state, next);  // conditional integration: no wind-up against the torque limit
  } else {
    Law::adapt(p, state, terms, dt, next);
  }
  if (!(all_finite(tau) && Law::finite(next) && (!observer_on || all_finite(obs_next)))) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::non_finite_output;
  }
  Law::commit(terms, next, state, out);
  if constexpr (Law::kObserver) {
    if (observer_on) {
      obs_next.tau_prev = tau;
      state.observer = obs_next;
      out.d_hat = obs_next.d_hat;
    }
  }
  state.last_tau = tau;
  out.saturated = saturated;
  out.tau = tau;
  return Status::ok;
}

/// The law run by a params type: each controller specialises it beside its law
/// (`using type = ...`: fv_controller.hpp, backstepping_controller.hpp, pd_controller.hpp,
/// computed_torque_controller.hpp); empty for every other type, so that the one `step` below
/// is only a candidate for a controller's params.
template <class Params>
struct LawOf {};

/// One control step of the controller whose params `p` are (controller_step with the law of
/// its params: FV, backstepping, PD, computed torque). Arguments: t (s; unused by the
/// time-invariant baselines), q, q̇ (dim n, rad, rad/s), the reference sample, the control
/// period dt (s, finite, > 0 and ≤ kMaxDt); `out` receives τ (dim n, N m) and the internals.
/// Returns Status::ok, or a failure status with out.tau = the fault torque (zero by default)
/// and `state` unchanged.
template <class Params, class Law = typename LawOf<Params>::type>
inline Status step(const Params& p, typename Law::State& state, double t,
                   const Vec<Law::kDof>& q, const Vec<Law::kDof>& qd,
                   const ReferenceSampleT<Law::kDof>& ref, double dt,
                   typename Law::Output& out) noexcept {
  return controller_step<Law>(p, state, t, q, qd, ref, dt, out);
}

namespace detail {
// Unqualified, so that argument-dependent lookup finds the overload of Params at instantiation.
template <class Params, class Plant, int NJ>
inline Vec<NJ> law_lumped_uncertainty(const Params& p, const Plant& plant, const Vec<NJ>& q,
                                      const Vec<NJ>& qd, const ReferenceSampleT<NJ>& ref) noexcept {
  return lumped_uncertainty(p, plant, q, qd, ref);
}
}  // namespace detail

/// A controller: the constant parameters, the adaptive state and the last output of the law
/// `Law`, with the interface the simulator (simulator.hpp) and the bindings use. FVController,
/// BacksteppingController, PDController, ComputedTorqueController and ZeroController are this
/// template for their law (aliases: they add nothing but their name).
template <class Law>
class Controller {
 public:
  using Params = typename Law::Params;
  using State = typename Law::State;
  using Output = typename Law::Output;
  static constexpr int kDof = Law::kDof;                                ///< joint count n
  using Vector = Vec<kDof>;
  using Reference = ReferenceSampleT<kDof>;
  static constexpr int kNodes = Law::kNodes;                            ///< RBF nodes N
  static constexpr int kAdaptiveParameters = Law::kAdaptiveParameters;  ///< adapted scalars
  static constexpr int kInternalGroups = static_cast<int>(Law::kInternalLayout.size());

  explicit Controller(const Params& params = Params{}) noexcept
      : params_(params), state_(Law::initial_state(params)) {}

  /// One control step (controller_step); τ (dim n, N m) is written to `tau`, also on failure
  /// (the fault torque).
  Status step(double t, const Vector& q, const Vector& qd, const Reference& ref, double dt,
              Vector& tau) noexcept {
    const Status s = controller_step<Law>(params_, state_, t, q, qd, ref, dt, out_);
    tau = out_.tau;
    return s;
  }
  /// The true lumped uncertainty (dim n, N m) the law leaves to its adaptation, for the true
  /// model `plant` (ArmParams for the 2-link arm, or another model of n joints) at (q, q̇,
  /// reference sample) (t unused: no law's μ depends on t); the simulator records it as `mu`.
  template <class Plant>
  Vector lumped_uncertainty(const Plant& plant, double /*t*/, const Vector& q, const Vector& qd,
                            const Reference& ref) const noexcept {
    return detail::law_lumped_uncertainty(params_, plant, q, qd, ref);
  }
  /// Writes the Output::kInternals internals of the last step into `row` (layout:
  /// internal_name(g), internal_width(g) for g = 0..kInternalGroups − 1, in order).
  void write_internals(double* row) const noexcept {
    const std::array<double, Output::kInternals> v = Law::internals(out_);
    for (int i = 0; i < Output::kInternals; ++i) row[i] = v[i];
  }
  /// Name of internal group g ("" out of range).
  static const char* internal_name(int g) noexcept {
    return g >= 0 && g < kInternalGroups ? Law::kInternalLayout[g].name : "";
  }
  /// Width of internal group g (0 out of range).
  static int internal_width(int g) noexcept {
    return g >= 0 && g < kInternalGroups ? Law::kInternalLayout[g].width : 0;
  }

  /// Back to the initial estimates of the parameters; forgets the last output.
  void reset() noexcept {
    state_ = Law::initial_state(params_);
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
