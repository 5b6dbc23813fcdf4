// armctl/disturbance.hpp — the multiple disturbance of sec. 4: f = f_s + f_d.
//
//   f_s = F ω,  ω̇ = 𝓜 ω   (exosystem; 𝓜 is called Mexo here)
//   f_d = [A1 sin(w t), A2 cos(w t)]
//
// ω(0) is not given by the paper; ω(0) = [1, 1] (DESIGN.md defaults) is the default and a parameter.
//
// For n joints (DisturbanceParamsT<n>) the paper's 2-joint pattern is repeated over the joints:
// joint i uses the pattern of joint i mod 2 — f_d,i = A_i sin(w t) on even joints and
// A_i cos(w t) on odd joints; the defaults of F and 𝓜 are block diagonal with the paper's 2×2
// blocks (a last odd joint gets the first block's diagonal entry), ω(0) = 1, A_i = 0.1 N m.
// For n = 2 this is exactly the paper's (bit for bit).
#pragma once

#include <algorithm>
#include <cmath>

#include "armctl/fast_math.hpp"
#include "armctl/fields.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// Parameters of the disturbance of NJ joints (sec. 4 defaults, repeated over the joints).
template <int NJ>
struct DisturbanceParamsT {
  static constexpr int kDof = NJ;
  Mat<NJ> F = default_F();                      ///< exosystem output matrix F
  Mat<NJ> Mexo = default_Mexo();                ///< exosystem matrix 𝓜
  Vec<NJ> omega0 = Vec<NJ>::Ones();             ///< exosystem state ω(0)
  Vec<NJ> fd_amplitude = Vec<NJ>::Constant(0.1);  ///< amplitudes of f_d (N m)
  double fd_frequency = 1.0;                    ///< frequency of f_d (rad/s)

  /// The paper's F = [10 20; 5 6] repeated block-diagonally (joint i: the block of i mod 2).
  static Mat<NJ> default_F() noexcept {
    return repeat_blocks((Mat2() << 10.0, 20.0, 5.0, 6.0).finished());
  }
  /// The paper's 𝓜 = diag(−0.5, −0.1) repeated block-diagonally.
  static Mat<NJ> default_Mexo() noexcept {
    return repeat_blocks((Mat2() << -0.5, 0.0, 0.0, -0.1).finished());
  }
  /// Block-diagonal repetition of a 2×2 block over the joints (a last odd joint: b(0, 0)).
  static Mat<NJ> repeat_blocks(const Mat2& b) noexcept {
    Mat<NJ> m = Mat<NJ>::Zero();
    for (int i = 0; i < NJ; ++i)
      for (int j = (i / 2) * 2; j < NJ && j < (i / 2) * 2 + 2; ++j) m(i, j) = b(i % 2, j % 2);
    return m;
  }

  /// The field list (fields.hpp): every entry finite.
  template <class V>
  static void visit_fields(V&& v) {
    auto f = fields::of<DisturbanceParamsT>(v);
    f("F", &DisturbanceParamsT::F, fields::finite(), "N m",
      "exosystem output matrix F of f_s = F omega", "sec. 4");
    f("Mexo", &DisturbanceParamsT::Mexo, fields::finite(), "1/s",
      "exosystem matrix (the paper's script M) of omega_dot = Mexo omega", "sec. 4");
    f("omega0", &DisturbanceParamsT::omega0, fields::finite(), "1",
      "exosystem state omega(0) (not in the paper: it is silent on omega(0))", "");
    f("fd_amplitude", &DisturbanceParamsT::fd_amplitude, fields::finite(), "N m",
      "amplitudes A_i of f_d = [A1 sin(w t), A2 cos(w t)]", "sec. 4");
    f("fd_frequency", &DisturbanceParamsT::fd_frequency, fields::finite(), "rad/s",
      "frequency w of f_d", "sec. 4");
  }
};
/// The paper's disturbance of the 2-link arm (sec. 4).
using DisturbanceParams = DisturbanceParamsT<2>;

/// f_d from sin(w t), cos(w t): A_i sin on even joints, A_i cos on odd joints (NJ).
template <int NJ>
inline Vec<NJ> disturbance_fd_from(const DisturbanceParamsT<NJ>& d, double s, double c) noexcept {
  Vec<NJ> fd;
  for (int i = 0; i < NJ; ++i) fd(i) = d.fd_amplitude(i) * ((i % 2 == 0) ? s : c);
  return fd;
}

/// Disturbance torque f(t, ω) = F ω + f_d(t) (2) of NJ joints.
template <int NJ>
inline Vec<NJ> disturbance(const DisturbanceParamsT<NJ>& d, double t, const Vec<NJ>& omega) noexcept {
  double s, c;
  detail::sincos1(d.fd_frequency * t, s, c);  // one sin/cos evaluation (fast_math.hpp)
  return d.F * omega + disturbance_fd_from(d, s, c);
}

/// The time-dependent part f_d(t) = [A1 sin(w t), A2 cos(w t), ...] alone (NJ), so a caller
/// that needs f at several ω for the same t (RK4 stages 2 and 3) evaluates the trig once.
template <int NJ>
inline Vec<NJ> disturbance_fd(const DisturbanceParamsT<NJ>& d, double t) noexcept {
  double s, c;
  detail::sincos1(d.fd_frequency * t, s, c);
  return disturbance_fd_from(d, s, c);
}

/// Exosystem rate ω̇ = 𝓜 ω (NJ).
template <int NJ>
inline Vec<NJ> exo_rate(const DisturbanceParamsT<NJ>& d, const Vec<NJ>& omega) noexcept {
  return d.Mexo * omega;
}

/// The exosystem's transition matrix e^{𝓜 s} (NJ × NJ): the exact solution of the linear
/// exosystem ω̇ = 𝓜 ω of sec. 4 over a time s is ω(t + s) = e^{𝓜 s} ω(t). Scaling and
/// squaring: A = 𝓜 s / 2^j with ‖A‖₁ ≤ 1/2, the Taylor series of e^A to degree 18 (remainder
/// below 0.5^19 / 19! ≈ 2e-23 relative), then j squarings. Fixed-size matrices only: no
/// allocation, no exception (a huge ‖𝓜 s‖ overflows to inf, which the loop reports as diverged).
template <int NJ>
inline Mat<NJ> exo_transition(const Mat<NJ>& Mexo, double s) noexcept {
  Mat<NJ> A = Mexo * s;
  const double norm = A.cwiseAbs().colwise().sum().maxCoeff();
  int j = 0;
  if (norm > 0.5) j = std::min(2100, static_cast<int>(std::ceil(std::log2(norm / 0.5))));
  A *= std::ldexp(1.0, -j);
  Mat<NJ> E = Mat<NJ>::Identity(), term = Mat<NJ>::Identity();
  for (int k = 1; k <= 18; ++k) {
    term = (term * A) / static_cast<double>(k);
    E += term;
  }
  for (int i = 0; i < j; ++i) E = (E * E).eval();
  return E;
}

/// The exosystem advanced exactly over the RK4 stage times of one step of length h: ω at
/// t + h/2 (stages 2 and 3) and t + h (stage 4 and the next step), from the matrices computed
/// once per run (exo_propagator), so the loop advances ω by two matrix–vector products.
template <int NJ>
struct ExoPropagatorT {
  Mat<NJ> half = Mat<NJ>::Identity();  ///< e^{𝓜 h/2}
  Mat<NJ> full = Mat<NJ>::Identity();  ///< e^{𝓜 h}
};

/// The propagator of the exosystem of `d` for steps of length h (s).
template <int NJ>
inline ExoPropagatorT<NJ> exo_propagator(const DisturbanceParamsT<NJ>& d, double h) noexcept {
  return ExoPropagatorT<NJ>{exo_transition<NJ>(d.Mexo, 0.5 * h), exo_transition<NJ>(d.Mexo, h)};
}

}  // namespace armctl
