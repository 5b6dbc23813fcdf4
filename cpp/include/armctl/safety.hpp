// armctl/safety.hpp — the safety layer every controller's step runs through (docs/REALTIME.md).
//
// Not in the paper: the paper's controllers are continuous-time laws on perfect measurements.
// A real-time loop has actuator limits and sensors that glitch, so each step
//   1. checks the measurement (t, q, q̇ and the reference sample) BEFORE anything is updated:
//      non-finite → Status::non_finite_input, outside the settable ranges →
//      Status::out_of_range_input; the step then returns the fault torque (zero, or the last
//      good torque, by option) and leaves the controller's state exactly as it was;
//   2. clamps τ per joint to ±tau_max (the torque actually applied) and, while any joint
//      saturates, freezes the adaptive laws (conditional integration: the estimates keep their
//      value for that sample) so they do not wind up against an actuator that cannot follow.
// Every default is "off" (infinite ranges and limits), so the paper's behaviour is unchanged
// bit for bit. Nothing here allocates or throws.
#pragma once

#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "armctl/fast_math.hpp"  // ARMCTL_ALWAYS_INLINE
#include "armctl/trajectory.hpp"

namespace armctl {

/// The torque a step returns when it fails (bad measurement, bad dt, non-finite result).
enum class FaultTorque : int {
  zero = 0,       ///< τ = 0 (the default, and the previous behaviour)
  last_good = 1,  ///< the last torque a successful step returned (zero before the first)
};
/// The values of FaultTorque a field accepts, by name (fields.hpp).
constexpr fields::EnumList<FaultTorque, 2> enum_list(FaultTorque) {
  return {{FaultTorque::zero, FaultTorque::last_good}, {"zero", "last_good"}};
}

/// Limits and measurement ranges of the safety layer for NJ joints; the defaults disable every
/// check except the finiteness check (which is always on). Every limit is a per-joint vector
/// (NJ entries; for the 2-link arm the same 2-vectors as before): a robot's torque limits
/// differ by joint (the Panda: 87 N m on joints 1-4, 12 N m on joints 5-7).
template <int NJ>
struct SafetyParamsT {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  using V = Vec<NJ>;
  V tau_max = V::Constant(kInf);      ///< per-joint torque limit |τ_i| ≤ tau_max_i (N m), > 0
  bool freeze_on_saturation = true;   ///< freeze the adaptive laws while any joint saturates
  FaultTorque fault_torque = FaultTorque::zero;  ///< torque returned on a failed step
  V q_min = V::Constant(-kInf);       ///< accepted q_i ≥ q_min_i (rad)
  V q_max = V::Constant(kInf);        ///< accepted q_i ≤ q_max_i (rad)
  V qd_max = V::Constant(kInf);       ///< accepted |q̇_i| ≤ qd_max_i (rad/s), ≥ 0
  double t_min = -kInf;               ///< accepted t ≥ t_min (s)
  double t_max = kInf;                ///< accepted t ≤ t_max (s)
  V xd_max = V::Constant(kInf);       ///< accepted |x_d,i| ≤ xd_max_i (rad)
  V xd_dot_max = V::Constant(kInf);   ///< accepted |ẋ_d,i| ≤ xd_dot_max_i (rad/s)
  V xd_ddot_max = V::Constant(kInf);  ///< accepted |ẍ_d,i| ≤ xd_ddot_max_i (rad/s²)

  /// The field list (fields.hpp). Limits may be +inf (no limit) but never NaN; a range that
  /// rejects every value (q_min = +inf, q_max = -inf, q_max < q_min) would make every later
  /// step fail and is refused too. None of it is in the paper.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<SafetyParamsT>(v);
    f("tau_max", &SafetyParamsT::tau_max, fields::positive_or_inf(), "N m",
      "per-joint torque limit |tau_i| <= tau_max_i (not in the paper)", "");
    f("freeze_on_saturation", &SafetyParamsT::freeze_on_saturation, fields::any_bool(), "",
      "freeze the adaptive laws while any joint saturates (not in the paper)", "");
    f("fault_torque", &SafetyParamsT::fault_torque,
      fields::one_of("one of the FaultTorque values"), "",
      "torque a failed step returns: zero or the last good torque (not in the paper)", "");
    f("q_min", &SafetyParamsT::q_min, fields::lower_end(), "rad",
      "accepted q_i >= q_min_i (not in the paper)", "");
    f("q_max", &SafetyParamsT::q_max,
      fields::upper_end("q_min", ">= q_min and not -inf (+inf allowed)"), "rad",
      "accepted q_i <= q_max_i (not in the paper)", "");
    f("qd_max", &SafetyParamsT::qd_max, fields::non_negative_or_inf(), "rad/s",
      "accepted |qd_i| <= qd_max_i (not in the paper)", "");
    f("t_min", &SafetyParamsT::t_min, fields::lower_end(), "s",
      "accepted t >= t_min (not in the paper)", "");
    f("t_max", &SafetyParamsT::t_max,
      fields::upper_end("t_min", ">= t_min and not -inf (+inf allowed)"), "s",
      "accepted t <= t_max (not in the paper)", "");
    f("xd_max", &SafetyParamsT::xd_max, fields::non_negative_or_inf(), "rad",
      "accepted |xd_i| <= xd_max_i (not in the paper)", "");
    f("xd_dot_max", &SafetyParamsT::xd_dot_max, fields::non_negative_or_inf(), "rad/s",
      "accepted |xd_dot_i| <= xd_dot_max_i (not in the paper)", "");
    f("xd_ddot_max", &SafetyParamsT::xd_ddot_max, fields::non_negative_or_inf(), "rad/s^2",
      "accepted |xd_ddot_i| <= xd_ddot_max_i (not in the paper)", "");
  }
};
/// The 2-link arm's safety layer (the paper's n = 2).
using SafetyParams = SafetyParamsT<2>;

namespace detail {
/// True when t, q, q̇ and the reference sample are all finite and inside the ranges of `p`:
/// exactly when measurement_fault below finds no fault (the same predicates: x − x == 0 for
/// finiteness, t_min ≤ t ≤ t_max, q_min ≤ q ≤ q_max, |v| ≤ limit), but decided without a branch
/// per entry. Two joints at a time on SSE2 (ordered compares: false for NaN, like the scalar
/// ones), a last odd joint and the scalar build with `&` instead of `&&`; the answer is one
/// test at the end. The common case (a good sample) costs about a third of the field-by-field
/// checks; any fault is then located (and named) by the field-by-field code unchanged.
template <int NJ>
ARMCTL_ALWAYS_INLINE bool measurement_ok(const SafetyParamsT<NJ>& p, double t, const Vec<NJ>& q,
                           const Vec<NJ>& qd, const ReferenceSampleT<NJ>& ref) noexcept {
  bool ok = std::isfinite(t) & (t >= p.t_min) & (t <= p.t_max);
  int i = 0;
#if defined(__SSE2__)
  const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
  __m128d all = _mm_castsi128_pd(_mm_set1_epi64x(-1));
  for (; i + 2 <= NJ; i += 2) {
    const __m128d vq = _mm_loadu_pd(q.data() + i), vqd = _mm_loadu_pd(qd.data() + i);
    const __m128d vx = _mm_loadu_pd(ref.xd.data() + i);
    const __m128d vxd = _mm_loadu_pd(ref.xd_dot.data() + i);
    const __m128d vxdd = _mm_loadu_pd(ref.xd_ddot.data() + i);
    const __m128d fin = _mm_add_pd(
        _mm_add_pd(_mm_add_pd(_mm_add_pd(_mm_sub_pd(vq, vq), _mm_sub_pd(vqd, vqd)),
                              _mm_sub_pd(vx, vx)),
                   _mm_sub_pd(vxd, vxd)),
        _mm_sub_pd(vxdd, vxdd));
    all = _mm_and_pd(all, _mm_cmpeq_pd(fin, _mm_setzero_pd()));
    all = _mm_and_pd(all, _mm_cmpge_pd(vq, _mm_loadu_pd(p.q_min.data() + i)));
    all = _mm_and_pd(all, _mm_cmple_pd(vq, _mm_loadu_pd(p.q_max.data() + i)));
    all = _mm_and_pd(all, _mm_cmple_pd(_mm_and_pd(vqd, abs_mask),
                                       _mm_loadu_pd(p.qd_max.data() + i)));
    all = _mm_and_pd(all, _mm_cmple_pd(_mm_and_pd(vx, abs_mask),
                                       _mm_loadu_pd(p.xd_max.data() + i)));
    all = _mm_and_pd(all, _mm_cmple_pd(_mm_and_pd(vxd, abs_mask),
                                       _mm_loadu_pd(p.xd_dot_max.data() + i)));
    all = _mm_and_pd(all, _mm_cmple_pd(_mm_and_pd(vxdd, abs_mask),
                                       _mm_loadu_pd(p.xd_ddot_max.data() + i)));
  }
  ok &= _mm_movemask_pd(all) == 3;
#endif
  for (; i < NJ; ++i) {
    const double fin = (q(i) - q(i)) + (qd(i) - qd(i)) + (ref.xd(i) - ref.xd(i)) +
                       (ref.xd_dot(i) - ref.xd_dot(i)) + (ref.xd_ddot(i) - ref.xd_ddot(i));
    ok &= (fin == 0.0) & (q(i) >= p.q_min(i)) & (q(i) <= p.q_max(i)) &
          (std::abs(qd(i)) <= p.qd_max(i)) & (std::abs(ref.xd(i)) <= p.xd_max(i)) &
          (std::abs(ref.xd_dot(i)) <= p.xd_dot_max(i)) &
          (std::abs(ref.xd_ddot(i)) <= p.xd_ddot_max(i));
  }
  return ok;
}

template <typename A, typename B>
inline bool within_abs(const Eigen::MatrixBase<A>& x, const Eigen::MatrixBase<B>& lim) noexcept {
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!(std::abs(x.coeff(i)) <= lim.coeff(i))) return false;
  return true;
}
}  // namespace detail

/// The range half of measurement_fault, for a measurement already known to be finite:
/// nullptr (status ok) when t, q, q̇ and the reference sample are inside the ranges of `p`,
/// else the name of the first field outside (status out_of_range_input).
template <int NJ>
inline const char* range_fault(const SafetyParamsT<NJ>& p, double t, const Vec<NJ>& q,
                               const Vec<NJ>& qd, const ReferenceSampleT<NJ>& ref,
                               Status& status) noexcept {
  status = Status::out_of_range_input;
  if (!(t >= p.t_min && t <= p.t_max)) return "t";
  for (int i = 0; i < NJ; ++i)
    if (!(q(i) >= p.q_min(i) && q(i) <= p.q_max(i))) return "q";
  if (!detail::within_abs(qd, p.qd_max)) return "qd";
  if (!detail::within_abs(ref.xd, p.xd_max)) return "reference.xd";
  if (!detail::within_abs(ref.xd_dot, p.xd_dot_max)) return "reference.xd_dot";
  if (!detail::within_abs(ref.xd_ddot, p.xd_ddot_max)) return "reference.xd_ddot";
  status = Status::ok;
  return nullptr;
}

/// Checks one measurement before anything is updated. Returns nullptr when it is usable;
/// otherwise the name of the first bad field ("t", "q", "qd", "reference.xd",
/// "reference.xd_dot", "reference.xd_ddot") with `status` set to non_finite_input (NaN/Inf
/// anywhere takes precedence) or out_of_range_input.
template <int NJ>
inline const char* measurement_fault(const SafetyParamsT<NJ>& p, double t, const Vec<NJ>& q,
                                     const Vec<NJ>& qd, const ReferenceSampleT<NJ>& ref,
                                     Status& status) noexcept {
  if (detail::measurement_ok(p, t, q, qd, ref)) {  // the common case, no per-entry branch
    status = Status::ok;
    return nullptr;
  }
  // One pass first: x − x is 0 for a finite x and NaN for NaN or ±Inf, and a NaN survives the
  // sums, so one comparison per joint tells whether all 4n + 1 numbers are finite (the common
  // case); only a non-finite measurement needs the field-by-field search for the name.
  const Vec<NJ> fin = (q - q) + (qd - qd) + (ref.xd - ref.xd) + (ref.xd_dot - ref.xd_dot) +
                      (ref.xd_ddot - ref.xd_ddot);
  if (!(std::isfinite(t) && (fin.array() == 0.0).all())) {
    status = Status::non_finite_input;
    if (!std::isfinite(t)) return "t";
    if (!all_finite(q)) return "q";
    if (!all_finite(qd)) return "qd";
    if (!all_finite(ref.xd)) return "reference.xd";
    if (!all_finite(ref.xd_dot)) return "reference.xd_dot";
    if (!all_finite(ref.xd_ddot)) return "reference.xd_ddot";
  }
  return range_fault(p, t, q, qd, ref, status);
}

/// Clamps τ to ±tau_max per joint in place; true when any joint was clamped. With the default
/// infinite limits τ is untouched (bit for bit). A NaN τ is left as it is (caught later).
template <int NJ>
inline bool saturate_torque(const SafetyParamsT<NJ>& p, Vec<NJ>& tau) noexcept {
  bool sat = false;
  for (int i = 0; i < NJ; ++i) {
    if (tau(i) > p.tau_max(i)) {
      tau(i) = p.tau_max(i);
      sat = true;
    } else if (tau(i) < -p.tau_max(i)) {
      tau(i) = -p.tau_max(i);
      sat = true;
    }
  }
  return sat;
}

/// The torque a failed step returns.
template <int NJ>
inline Vec<NJ> fault_torque(const SafetyParamsT<NJ>& p, const Vec<NJ>& last_good) noexcept {
  return p.fault_torque == FaultTorque::last_good ? last_good : Vec<NJ>::Zero().eval();
}

/// Projection of a scalar estimate onto [lo, hi] (a no-op, bit for bit, for ±inf bounds).
inline double project(double x, double lo, double hi) noexcept {
  return x < lo ? lo : (x > hi ? hi : x);
}

}  // namespace armctl
