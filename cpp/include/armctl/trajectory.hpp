// armctl/trajectory.hpp — desired trajectories. The paper's is x_d = [sin t, cos t] (sec. 4).
//
// Controllers take a ReferenceSampleT<n> (x_d, ẋ_d, ẍ_d), so any trajectory source can feed
// them. A trajectory type T declares `static constexpr int kDof` and is sampled by the free
// function `sample(const T&, double t)` (found by argument-dependent lookup; the simulator
// also accepts a member `T::sample(t)`).
#pragma once

#include "armctl/fast_math.hpp"
#include "armctl/fields.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// One sample of a desired trajectory of NJ joints: position, velocity and acceleration (each NJ).
template <int NJ>
struct ReferenceSampleT {
  static constexpr int kDof = NJ;
  Vec<NJ> xd = Vec<NJ>::Zero();
  Vec<NJ> xd_dot = Vec<NJ>::Zero();
  Vec<NJ> xd_ddot = Vec<NJ>::Zero();

  /// The field list (fields.hpp): every entry finite.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<ReferenceSampleT>(v);
    f("xd", &ReferenceSampleT::xd, fields::finite(), "rad", "desired position x_d", "sec. 4");
    f("xd_dot", &ReferenceSampleT::xd_dot, fields::finite(), "rad/s", "desired velocity of x_d",
      "sec. 4");
    f("xd_ddot", &ReferenceSampleT::xd_ddot, fields::finite(), "rad/s^2",
      "desired acceleration of x_d", "sec. 4");
  }
};
/// The paper's 2-link sample.
using ReferenceSample = ReferenceSampleT<2>;

/// x_d,i(t) = amplitude_i sin(frequency_i t + phase_i) + offset_i for NJ joints. The defaults
/// repeat the paper's pattern x_d = [sin t, cos t] over the joints: joint i has phase 0 when i
/// is even and π/2 when i is odd (for n = 2 exactly the paper's).
template <int NJ>
struct SinusoidReferenceT {
  static constexpr int kDof = NJ;
  Vec<NJ> amplitude = Vec<NJ>::Ones();
  Vec<NJ> frequency = Vec<NJ>::Ones();
  Vec<NJ> phase = default_phase();
  Vec<NJ> offset = Vec<NJ>::Zero();

  /// 0 on even joints, π/2 on odd joints (the paper's [sin t, cos t] repeated).
  static Vec<NJ> default_phase() noexcept {
    Vec<NJ> p;
    for (int i = 0; i < NJ; ++i) p(i) = (i % 2 == 0) ? 0.0 : 1.5707963267948966;
    return p;
  }

  /// The sample at time t (s); closed-form derivatives.
  ReferenceSampleT<NJ> sample(double t) const noexcept {
    ReferenceSampleT<NJ> r;
    double arg[NJ], s[NJ], c[NJ];
    for (int i = 0; i < NJ; ++i) arg[i] = frequency(i) * t + phase(i);
    detail::sincos_n<NJ>(arg, s, c);  // every joint in one sin/cos evaluation (fast_math.hpp)
    for (int i = 0; i < NJ; ++i) {
      r.xd(i) = amplitude(i) * s[i] + offset(i);
      r.xd_dot(i) = amplitude(i) * frequency(i) * c[i];
      r.xd_ddot(i) = -amplitude(i) * frequency(i) * frequency(i) * s[i];
    }
    return r;
  }

  /// The field list (fields.hpp): every entry finite.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<SinusoidReferenceT>(v);
    f("amplitude", &SinusoidReferenceT::amplitude, fields::finite(), "rad", "amplitudes of x_d",
      "sec. 4");
    f("frequency", &SinusoidReferenceT::frequency, fields::finite(), "rad/s",
      "frequencies of x_d", "sec. 4");
    f("phase", &SinusoidReferenceT::phase, fields::finite(), "rad",
      "phases of x_d ([0, pi/2]: x_d = [sin t, cos t])", "sec. 4");
    f("offset", &SinusoidReferenceT::offset, fields::finite(), "rad", "offsets of x_d", "sec. 4");
  }
};
/// The paper's x_d = [sin t, cos t] (sec. 4).
using SinusoidReference = SinusoidReferenceT<2>;

/// The trajectory interface (sample(const T&, t)) for the sinusoid.
template <int NJ>
inline ReferenceSampleT<NJ> sample(const SinusoidReferenceT<NJ>& r, double t) noexcept {
  return r.sample(t);
}

/// True when every entry of the sample is finite.
template <int NJ>
inline bool all_finite(const ReferenceSampleT<NJ>& r) noexcept {
  return all_finite(r.xd) && all_finite(r.xd_dot) && all_finite(r.xd_ddot);
}

}  // namespace armctl
