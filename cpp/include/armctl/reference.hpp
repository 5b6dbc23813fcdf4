// armctl/reference.hpp — desired trajectories. The paper's is x_d = [sin t, cos t] (sec. 4).
//
// Controllers take a ReferenceSample (x_d, ẋ_d, ẍ_d), so any trajectory source can feed them.
#pragma once

#include "armctl/fast_math.hpp"
#include "armctl/fields.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// One sample of a desired trajectory: position, velocity and acceleration (each 2).
struct ReferenceSample {
  Vec2 xd = Vec2::Zero();
  Vec2 xd_dot = Vec2::Zero();
  Vec2 xd_ddot = Vec2::Zero();

  /// The field list (fields.hpp): every entry finite.
  template <class V>
  static void visit_fields(V&& v) {
    using fields::field;
    v(field("xd", &ReferenceSample::xd, fields::finite(), "rad", "desired position x_d", "sec. 4"));
    v(field("xd_dot", &ReferenceSample::xd_dot, fields::finite(), "rad/s",
            "desired velocity of x_d", "sec. 4"));
    v(field("xd_ddot", &ReferenceSample::xd_ddot, fields::finite(), "rad/s^2",
            "desired acceleration of x_d", "sec. 4"));
  }
};

/// x_d,i(t) = amplitude_i sin(frequency_i t + phase_i) + offset_i. The defaults give the
/// paper's x_d = [sin t, cos t] (phase π/2 on joint 2).
struct SinusoidReference {
  Vec2 amplitude = Vec2(1.0, 1.0);
  Vec2 frequency = Vec2(1.0, 1.0);
  Vec2 phase = Vec2(0.0, 1.5707963267948966);
  Vec2 offset = Vec2(0.0, 0.0);

  /// The sample at time t (s); closed-form derivatives.
  ReferenceSample sample(double t) const noexcept {
    ReferenceSample r;
    const double arg[2] = {frequency(0) * t + phase(0), frequency(1) * t + phase(1)};
    double s[2], c[2];
    detail::sincos_n<2>(arg, s, c);  // both joints in one sin/cos evaluation (fast_math.hpp)
    for (int i = 0; i < 2; ++i) {
      r.xd(i) = amplitude(i) * s[i] + offset(i);
      r.xd_dot(i) = amplitude(i) * frequency(i) * c[i];
      r.xd_ddot(i) = -amplitude(i) * frequency(i) * frequency(i) * s[i];
    }
    return r;
  }

  /// The field list (fields.hpp): every entry finite.
  template <class V>
  static void visit_fields(V&& v) {
    using fields::field;
    using R = SinusoidReference;
    v(field("amplitude", &R::amplitude, fields::finite(), "rad", "amplitudes of x_d", "sec. 4"));
    v(field("frequency", &R::frequency, fields::finite(), "rad/s", "frequencies of x_d",
            "sec. 4"));
    v(field("phase", &R::phase, fields::finite(), "rad", "phases of x_d ([0, pi/2]: x_d = "
            "[sin t, cos t])", "sec. 4"));
    v(field("offset", &R::offset, fields::finite(), "rad", "offsets of x_d", "sec. 4"));
  }
};

/// True when every entry of the sample is finite.
inline bool all_finite(const ReferenceSample& r) noexcept {
  return all_finite(r.xd) && all_finite(r.xd_dot) && all_finite(r.xd_ddot);
}

}  // namespace armctl
