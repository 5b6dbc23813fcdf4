// armctl/disturbance.hpp — the multiple disturbance of sec. 4: f = f_s + f_d.
//
//   f_s = F ω,  ω̇ = 𝓜 ω   (exosystem; 𝓜 is called Mexo here)
//   f_d = [A1 sin(w t), A2 cos(w t)]
//
// ω(0) is not given by the paper; ω(0) = [1, 1] (DESIGN.md defaults) is the default and a parameter.
#pragma once

#include "armctl/fast_math.hpp"
#include "armctl/fields.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// Parameters of the disturbance (sec. 4 defaults).
struct DisturbanceParams {
  Mat2 F = (Mat2() << 10.0, 20.0, 5.0, 6.0).finished();     ///< exosystem output matrix F
  Mat2 Mexo = (Mat2() << -0.5, 0.0, 0.0, -0.1).finished();  ///< exosystem matrix 𝓜
  Vec2 omega0 = Vec2(1.0, 1.0);                             ///< exosystem state ω(0)
  Vec2 fd_amplitude = Vec2(0.1, 0.1);                       ///< amplitudes of f_d (N m)
  double fd_frequency = 1.0;                                ///< frequency of f_d (rad/s)

  /// The field list (fields.hpp): every entry finite.
  template <class V>
  static void visit_fields(V&& v) {
    using fields::field;
    using P = DisturbanceParams;
    v(field("F", &P::F, fields::finite(), "N m", "exosystem output matrix F of f_s = F omega",
            "sec. 4"));
    v(field("Mexo", &P::Mexo, fields::finite(), "1/s",
            "exosystem matrix (the paper's script M) of omega_dot = Mexo omega", "sec. 4"));
    v(field("omega0", &P::omega0, fields::finite(), "1",
            "exosystem state omega(0) (not in the paper: it is silent on omega(0))", ""));
    v(field("fd_amplitude", &P::fd_amplitude, fields::finite(), "N m",
            "amplitudes A_i of f_d = [A1 sin(w t), A2 cos(w t)]", "sec. 4"));
    v(field("fd_frequency", &P::fd_frequency, fields::finite(), "rad/s", "frequency w of f_d",
            "sec. 4"));
  }
};

/// Disturbance torque f(t, ω) = F ω + f_d(t) (2).
inline Vec2 disturbance(const DisturbanceParams& d, double t, const Vec2& omega) noexcept {
  double s, c;
  detail::sincos1(d.fd_frequency * t, s, c);  // one sin/cos evaluation (fast_math.hpp)
  return d.F * omega + Vec2(d.fd_amplitude(0) * s, d.fd_amplitude(1) * c);
}

/// The time-dependent part f_d(t) = [A1 sin(w t), A2 cos(w t)] alone (2), so a caller that
/// needs f at several ω for the same t (RK4 stages 2 and 3) evaluates the trig once.
inline Vec2 disturbance_fd(const DisturbanceParams& d, double t) noexcept {
  double s, c;
  detail::sincos1(d.fd_frequency * t, s, c);
  return Vec2(d.fd_amplitude(0) * s, d.fd_amplitude(1) * c);
}

/// Exosystem rate ω̇ = 𝓜 ω (2).
inline Vec2 exo_rate(const DisturbanceParams& d, const Vec2& omega) noexcept {
  return d.Mexo * omega;
}

}  // namespace armctl
