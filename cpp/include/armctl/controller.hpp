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
//              (what the torque hook computed and the output records; with `tr`, the ArmTrig
//              of q, when kObserver), Estimates (the candidate adaptive estimates);
//   constants  kObserver, kNodes (RBF nodes N, 0 without a network), kAdaptiveParameters,
//              kInternalLayout (std::array<InternalGroup, G>: the internals' names and widths);
//   hooks      initial_state, torque, adapt, hold, finite, commit, internals, each documented
//              at the law. NonAdaptiveLaw supplies the constants and adapt, hold and finite for
//              a law without adaptive estimates and without observer.
// Besides the law, a free function lumped_uncertainty(params, arm, q, qd, ref) (found by
// argument-dependent lookup) gives the true lumped uncertainty the simulator records.
#pragma once

#include <array>

#include "armctl/disturbance_observer.hpp"
#include "armctl/model.hpp"
#include "armctl/safety.hpp"
#include "armctl/trajectory.hpp"

namespace armctl {

/// One group of a controller's internals in a row of write_internals(): its name and how
/// many consecutive doubles it takes (1 for a scalar, 2 for a per-joint 2-vector).
struct InternalGroup {
  const char* name;
  int width;
};

/// The constants and adaptive-law hooks of a law that adapts nothing and has no observer (the
/// baselines, the zero controller): the candidate estimates are empty, always finite, and
/// nothing is frozen or advanced.
struct NonAdaptiveLaw {
  static constexpr bool kObserver = false;
  static constexpr int kNodes = 0;
  static constexpr int kAdaptiveParameters = 0;
  struct Estimates {};
  /// No adaptive law: nothing to advance.
  template <class Params, class State, class Terms>
  static void adapt(const Params&, const State&, const Terms&, double, Estimates&) noexcept {}
  /// No adaptive law: nothing to freeze.
  template <class State>
  static void hold(const State&, Estimates&) noexcept {}
  /// Empty estimates are finite.
  static bool finite(const Estimates&) noexcept { return true; }
};

/// One control step of the controller whose law is `Law` (the sequence at the top of this file).
///
/// \param[in]     p      the law's constant parameters (valid: invalid_field(p) == nullptr).
/// \param[in,out] state  the law's adaptive state; written only when Status::ok is returned.
/// \param[in]     t      time of the sample (s).
/// \param[in]     q      joint positions (dim 2, rad).
/// \param[in]     qd     joint velocities q̇ (dim 2, rad/s).
/// \param[in]     ref    the desired trajectory's sample x_d, ẋ_d, ẍ_d (each dim 2).
/// \param[in]     dt     control period (s), finite, > 0 and ≤ kMaxDt.
/// \param[out]    out    τ (dim 2, N m) and the law's internals; on failure only out.tau is
///                       written (the fault torque).
/// \return Status::ok, or invalid_dt / non_finite_input / out_of_range_input /
///         non_finite_output with the state unchanged.
template <class Law>
inline Status controller_step(const typename Law::Params& p, typename Law::State& state, double t,
                              const Vec2& q, const Vec2& qd, const ReferenceSample& ref,
                              double dt, typename Law::Output& out) noexcept {
  if (!valid_dt(dt)) {
    out.tau = fault_torque(p.safety, state.last_tau);
    return Status::invalid_dt;
  }
  Status bad = Status::ok;
  if (measurement_fault(p.safety, t, q, qd, ref, bad)) {  // safety.hpp: before anything else
    out.tau = fault_torque(p.safety, state.last_tau);
    return bad;
  }
  typename Law::Terms terms;
  Vec2 tau = Law::torque(p, state, t, q, qd, ref, terms);
  // Observer compensation (disturbance_observer.hpp) and saturation (safety.hpp); both no-ops
  // by default.
  DisturbanceObserverState obs_next;
  bool observer_on = false;
  if constexpr (Law::kObserver) {
    observer_on = p.observer.enabled;
    if (observer_on) {
      observer_update(p.observer, state.observer, p.nominal, terms.tr, qd, dt, obs_next);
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

namespace detail {
// Unqualified, so that argument-dependent lookup finds the overload of Params at instantiation.
template <class Params>
inline Vec2 law_lumped_uncertainty(const Params& p, const ArmParams& arm, const Vec2& q,
                                   const Vec2& qd, const ReferenceSample& ref) noexcept {
  return lumped_uncertainty(p, arm, q, qd, ref);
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
  static constexpr int kNodes = Law::kNodes;                            ///< RBF nodes N
  static constexpr int kAdaptiveParameters = Law::kAdaptiveParameters;  ///< adapted scalars
  static constexpr int kInternalGroups = static_cast<int>(Law::kInternalLayout.size());

  explicit Controller(const Params& params = Params{}) noexcept
      : params_(params), state_(Law::initial_state(params)) {}

  /// One control step (controller_step); τ (dim 2, N m) is written to `tau`, also on failure
  /// (the fault torque).
  Status step(double t, const Vec2& q, const Vec2& qd, const ReferenceSample& ref, double dt,
              Vec2& tau) noexcept {
    const Status s = controller_step<Law>(params_, state_, t, q, qd, ref, dt, out_);
    tau = out_.tau;
    return s;
  }
  /// The true lumped uncertainty (dim 2, N m) the law leaves to its adaptation, for the true
  /// arm `arm` at (q, q̇, reference sample) (t unused: no law's μ depends on t); the
  /// simulator records it as `mu`.
  Vec2 lumped_uncertainty(const ArmParams& arm, double /*t*/, const Vec2& q, const Vec2& qd,
                          const ReferenceSample& ref) const noexcept {
    return detail::law_lumped_uncertainty(params_, arm, q, qd, ref);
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
