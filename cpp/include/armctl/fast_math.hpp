// armctl/fast_math.hpp — exp, sin and cos of a few arguments at once, inline and vectorisable.
//
// Why: a control step needs cos q1, cos(q1+q2), sin q2, cos q2 (sec. 2.1), every RK4 stage of
// the simulator needs them again, and the disturbance and reference need sin/cos of time. As
// separate libm calls these dominate the step (~10 ns each, opaque to the vectoriser). Here the
// arguments of one evaluation go through one branch-free loop over K lanes that the compiler
// unrolls and vectorises (SSE2 by default, AVX with ARMCTL_NATIVE).
//
// Accuracy (this is not a low-precision approximation): Cody-Waite reduction by π/2 with π/2
// split in three parts (fdlibm's pio2_1, pio2_2, pio2_3, 33 + 33 + 53 bits: k·pio2_1 and
// k·pio2_2 are exact for |k| < 2^20), then fdlibm's minimax kernels __kernel_sin/__kernel_cos on
// [−π/4, π/4] (errors < 1 ulp there). The result is within ~2 ulp of the correctly rounded
// value for |x| ≤ kFastTrigMax (checked against std::sin/std::cos in the C++ tests), i.e. a
// relative difference of ~5e-16, far inside the 1e-12 agreement with the NumPy reference.
// Lanes with |x| > kFastTrigMax or non-finite x take std::sin/std::cos (same result as libm,
// NaN for non-finite input).
//
// exp (for the Gaussian nodes, sec. 2.2): fdlibm's e_exp.c algorithm — x = k ln2 + r with ln2
// split in two (k·ln2_hi exact), the rational kernel of e_exp.c on |r| ≤ ln2/2 (error < 1 ulp),
// then 2^k applied through the exponent bits. Branch-free over the lanes, so it vectorises
// under plain SSE2, where Eigen 3.4's packet exp is slower than libm (it emulates floor and the
// 64-bit integer conversions SSE2 lacks). Calls with any lane outside [−708, 709] (where the
// result would be subnormal or overflow) or NaN take std::exp for every lane.
//
// Define ARMCTL_LIBM_TRIG to route every sin/cos call, and ARMCTL_LIBM_EXP every exp call, to
// the C library (for comparisons; both are off by default).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace armctl {
namespace detail {

/// Largest |x| handled by the inline kernel (k = round(x·2/π) < 2^20 keeps the reduction exact).
inline constexpr double kFastTrigMax = 1.0e5;

/// s[i] = sin(x[i]), c[i] = cos(x[i]) for i = 0..K−1.
template <int K>
inline void sincos_n(const double* x, double* s, double* c) noexcept {
#ifdef ARMCTL_LIBM_TRIG
  for (int i = 0; i < K; ++i) {
    s[i] = std::sin(x[i]);
    c[i] = std::cos(x[i]);
  }
#else
  constexpr double two_over_pi = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00;   // first 33 bits of π/2
  constexpr double pio2_2 = 6.07710050630396597660e-11;   // next 33 bits
  constexpr double pio2_3 = 2.02226624871116645580e-21;   // next 53 bits
  constexpr double round_shift = 6755399441055744.0;      // 1.5·2^52: adds, rounds to integer
  // fdlibm __kernel_sin / __kernel_cos coefficients.
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  bool slow = false;
  for (int i = 0; i < K; ++i) slow |= !(std::fabs(x[i]) <= kFastTrigMax);  // also NaN
  if (slow) {
    for (int i = 0; i < K; ++i) {
      s[i] = std::sin(x[i]);
      c[i] = std::cos(x[i]);
    }
    return;
  }
  for (int i = 0; i < K; ++i) {
    const double xi = x[i];
    // k = nearest integer to x·2/π: adding 1.5·2^52 rounds to an integer and leaves k, in two's
    // complement, in the low mantissa bits (no libm call, no float-to-int conversion).
    const double shifted = xi * two_over_pi + round_shift;
    const double kd = shifted - round_shift;
    const double r = ((xi - kd * pio2_1) - kd * pio2_2) - kd * pio2_3;  // |r| ≤ π/4 (+tiny)
    // The polynomials in Estrin's form (three independent pairs, then z², z⁴): the same
    // coefficients as Horner's form with a third of its dependency chain (latency-bound here).
    const double z = r * r, z2 = z * z, z4 = z2 * z2;
    const double ps = (S1 + z * S2) + z2 * (S3 + z * S4) + z4 * (S5 + z * S6);
    const double pc = (C1 + z * C2) + z2 * (C3 + z * C4) + z4 * (C5 + z * C6);
    const double sr = r + r * z * ps;
    const double cr = 1.0 - 0.5 * z + z2 * pc;
    // Quadrant q = k mod 4: sin x = (sr, cr, −sr, −cr)[q], cos x = (cr, −sr, −cr, sr)[q];
    // selected with bit masks so the loop stays branch-free and vectorises.
    std::uint64_t q, ub_s, ub_c;
    std::memcpy(&q, &shifted, 8);
    std::memcpy(&ub_s, &sr, 8);
    std::memcpy(&ub_c, &cr, 8);
    const std::uint64_t swap = std::uint64_t(0) - (q & 1u);  // all ones in odd quadrants
    const std::uint64_t us = (ub_c & swap) | (ub_s & ~swap);
    const std::uint64_t uc = (ub_s & swap) | (ub_c & ~swap);
    const std::uint64_t sign_s = (q & 2u) << 62;        // negate sin in quadrants 2, 3
    const std::uint64_t sign_c = ((q + 1u) & 2u) << 62;  // negate cos in quadrants 1, 2
    const std::uint64_t rs = us ^ sign_s, rc = uc ^ sign_c;
    std::memcpy(&s[i], &rs, 8);
    std::memcpy(&c[i], &rc, 8);
  }
#endif
}

/// y[i] = exp(x[i]) for i = 0..K−1 (see the header comment for the method and accuracy).
template <int K>
inline void exp_n(const double* x, double* y) noexcept {
#ifdef ARMCTL_LIBM_EXP
  for (int i = 0; i < K; ++i) y[i] = std::exp(x[i]);
#else
  constexpr double inv_ln2 = 1.44269504088896338700e+00;
  constexpr double ln2_hi = 6.93147180369123816490e-01;  // 32 bits: k·ln2_hi exact, |k| < 2^21
  constexpr double ln2_lo = 1.90821492927058770002e-10;
  constexpr double round_shift = 6755399441055744.0;     // 1.5·2^52
  constexpr double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
                   P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
                   P5 = 4.13813679705723846039e-08;
  bool slow = false;
  for (int i = 0; i < K; ++i) slow |= !(x[i] >= -708.0 && x[i] <= 709.0);  // also NaN
  if (slow) {
    for (int i = 0; i < K; ++i) y[i] = std::exp(x[i]);
    return;
  }
  std::uint64_t shift_bits;
  std::memcpy(&shift_bits, &round_shift, 8);
  for (int i = 0; i < K; ++i) {
    const double xi = x[i];
    const double shifted = xi * inv_ln2 + round_shift;
    const double kd = shifted - round_shift;  // k = nearest integer to x/ln2
    const double hi = xi - kd * ln2_hi;
    const double lo = kd * ln2_lo;
    const double r = hi - lo;
    const double t = r * r;
    const double c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    const double er = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);  // exp(r), e_exp.c
    std::uint64_t sb;
    std::memcpy(&sb, &shifted, 8);
    // 2^k: k = bits(shifted) − bits(1.5·2^52) (same binade); added to the exponent field.
    const std::uint64_t scale = (sb - shift_bits + 1023u) << 52;
    double two_k;
    std::memcpy(&two_k, &scale, 8);
    y[i] = er * two_k;
  }
#endif
}

/// sin x and cos x of one argument through the same kernel.
inline void sincos1(double x, double& s, double& c) noexcept { sincos_n<1>(&x, &s, &c); }

}  // namespace detail
}  // namespace armctl
