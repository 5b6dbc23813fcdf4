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
// exp (for the Gaussian nodes, sec. 2.2): table-driven — x = (64 m + j) ln2/64 + r with ln2
// split in two (k·ln2_hi exact), |r| ≤ ln2/128, exp x = 2^m · 2^(j/64) · e^r with a 64-entry
// table of 2^(j/64) and e^r − 1 by a degree-5 polynomial (no division); within 1 ulp of
// std::exp over [−708, 709] (checked against libm in tests/test_bench.py). Branch-free over the lanes, so it vectorises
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

#include "armctl/simd_path.hpp"

// Forces inlining (GCC, Clang): the exp kernel below is inlined into simd_exp.hpp's
// target-specific functions, where it is vectorised for that target.
#if defined(__GNUC__) || defined(__clang__)
#define ARMCTL_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define ARMCTL_ALWAYS_INLINE inline
#endif

namespace armctl {
namespace detail {

/// Largest |x| handled by the inline kernel (k = round(x·2/π) < 2^20 keeps the reduction exact).
inline constexpr double kFastTrigMax = 1.0e5;

/// Constants of the sin/cos kernel (both the portable loop and the AVX2 kernel read them).
namespace trig {
inline constexpr double two_over_pi = 6.36619772367581382433e-01;
inline constexpr double pio2_1 = 1.57079632673412561417e+00;  // first 33 bits of π/2
inline constexpr double pio2_2 = 6.07710050630396597660e-11;  // next 33 bits
inline constexpr double pio2_3 = 2.02226624871116645580e-21;  // next 53 bits
inline constexpr double round_shift = 6755399441055744.0;     // 1.5·2^52: adds, rounds to int
// fdlibm __kernel_sin / __kernel_cos coefficients.
inline constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                        S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                        S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
inline constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                        C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                        C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
}  // namespace trig

/// s[i] = sin x[i], c[i] = cos x[i] by libm, i = 0..K−1: the way out of the fast kernels (and
/// every lane with ARMCTL_LIBM_TRIG).
template <int K>
inline void sincos_libm(const double* x, double* s, double* c) noexcept {
  for (int i = 0; i < K; ++i) {
    s[i] = std::sin(x[i]);
    c[i] = std::cos(x[i]);
  }
}

/// True when any of x[0..K) is outside the fast kernels' range |x| ≤ kFastTrigMax, NaN included
/// (then every lane goes to libm, so that a block's lanes never mix the two).
template <int K>
inline bool trig_out_of_range(const double* x) noexcept {
  bool slow = false;
  for (int i = 0; i < K; ++i) slow |= !(std::fabs(x[i]) <= kFastTrigMax);  // also NaN
  return slow;
}

/// The portable sin/cos kernel for lanes with |x| ≤ kFastTrigMax: s[i] = sin x[i],
/// c[i] = cos x[i], i = 0..K−1.
template <int K>
ARMCTL_ALWAYS_INLINE void sincos_lanes(const double* x, double* s, double* c) noexcept {
  constexpr double two_over_pi = trig::two_over_pi, pio2_1 = trig::pio2_1,
                   pio2_2 = trig::pio2_2, pio2_3 = trig::pio2_3, round_shift = trig::round_shift;
  constexpr double S1 = trig::S1, S2 = trig::S2, S3 = trig::S3, S4 = trig::S4, S5 = trig::S5,
                   S6 = trig::S6;
  constexpr double C1 = trig::C1, C2 = trig::C2, C3 = trig::C3, C4 = trig::C4, C5 = trig::C5,
                   C6 = trig::C6;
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
}

#if ARMCTL_SIMD_DISPATCH
/// The AVX2 kernel's way out for arguments outside its range: s[i] = std::sin, c[i] = std::cos
/// of the first k of (x0, x1, x2, x3). Kept out of line (and its call last in the kernel, a tail
/// call) so that the kernel itself stays a leaf function without a stack frame.
__attribute__((noinline, cold)) inline void sincos4_libm(double x0, double x1, double x2,
                                                         double x3, double* s, double* c,
                                                         int k) noexcept {
  const double x[4] = {x0, x1, x2, x3};
  for (int i = 0; i < k; ++i) {
    s[i] = std::sin(x[i]);
    c[i] = std::cos(x[i]);
  }
}

/// sincos_lanes<4> of (x0, x1, x2, x3) on one AVX2 vector: the same operations in the same order
/// (no FMA), so the same bits (simd_path.hpp). The arguments come in registers, not through
/// memory: the caller writes them with scalar stores, and one 32-byte load of four 8-byte
/// stores cannot be forwarded from the store buffer (a stall of about a dozen cycles, larger
/// than the gain, measured in BENCHMARKS.md). s and c receive four lanes each. The range test
/// of sincos_pad4 rides along (one packed compare of |x| ≤ kFastTrigMax, false for NaN): when
/// any of the first `k` lanes fails it, those k lanes are std::sin / std::cos instead (the
/// portable path's rule: then every lane is libm), so the caller makes no test of its own and
/// keeps nothing live across the call.
__attribute__((target("avx2"))) inline void sincos4_avx2(double x0, double x1, double x2,
                                                         double x3, double* s, double* c,
                                                         int k) noexcept {
#define ARMCTL_K(v) _mm256_set1_pd(trig::v)
#define ARMCTL_PAIR(a, b) _mm256_add_pd(ARMCTL_K(a), _mm256_mul_pd(z, ARMCTL_K(b)))
  const __m256d xi = _mm256_set_pd(x3, x2, x1, x0), shift = ARMCTL_K(round_shift);
  const __m256d abs_x = _mm256_and_pd(xi, _mm256_castsi256_pd(_mm256_set1_epi64x(
                                              0x7fffffffffffffffLL)));
  const int in_range = _mm256_movemask_pd(
      _mm256_cmp_pd(abs_x, _mm256_set1_pd(kFastTrigMax), _CMP_LE_OQ));  // NaN: false
  const __m256d shifted = _mm256_add_pd(_mm256_mul_pd(xi, ARMCTL_K(two_over_pi)), shift);
  const __m256d kd = _mm256_sub_pd(shifted, shift);
  const __m256d r1 = _mm256_sub_pd(xi, _mm256_mul_pd(kd, ARMCTL_K(pio2_1)));
  const __m256d r2 = _mm256_sub_pd(r1, _mm256_mul_pd(kd, ARMCTL_K(pio2_2)));
  const __m256d r = _mm256_sub_pd(r2, _mm256_mul_pd(kd, ARMCTL_K(pio2_3)));
  const __m256d z = _mm256_mul_pd(r, r), z2 = _mm256_mul_pd(z, z), z4 = _mm256_mul_pd(z2, z2);
  const __m256d ps =
      _mm256_add_pd(_mm256_add_pd(ARMCTL_PAIR(S1, S2), _mm256_mul_pd(z2, ARMCTL_PAIR(S3, S4))),
                    _mm256_mul_pd(z4, ARMCTL_PAIR(S5, S6)));
  const __m256d pc =
      _mm256_add_pd(_mm256_add_pd(ARMCTL_PAIR(C1, C2), _mm256_mul_pd(z2, ARMCTL_PAIR(C3, C4))),
                    _mm256_mul_pd(z4, ARMCTL_PAIR(C5, C6)));
#undef ARMCTL_PAIR
#undef ARMCTL_K
  const __m256d sr = _mm256_add_pd(r, _mm256_mul_pd(_mm256_mul_pd(r, z), ps));
  const __m256d cr = _mm256_add_pd(_mm256_sub_pd(_mm256_set1_pd(1.0),
                                                 _mm256_mul_pd(_mm256_set1_pd(0.5), z)),
                                   _mm256_mul_pd(z2, pc));
  // The quadrant selection of sincos_lanes, on the bit patterns.
  const __m256i q = _mm256_castpd_si256(shifted), one = _mm256_set1_epi64x(1),
                two = _mm256_set1_epi64x(2);
  const __m256i swap = _mm256_sub_epi64(_mm256_setzero_si256(), _mm256_and_si256(q, one));
  const __m256i ub_s = _mm256_castpd_si256(sr), ub_c = _mm256_castpd_si256(cr);
  const __m256i us =
      _mm256_or_si256(_mm256_and_si256(ub_c, swap), _mm256_andnot_si256(swap, ub_s));
  const __m256i uc =
      _mm256_or_si256(_mm256_and_si256(ub_s, swap), _mm256_andnot_si256(swap, ub_c));
  const __m256i sign_s = _mm256_slli_epi64(_mm256_and_si256(q, two), 62);
  const __m256i sign_c = _mm256_slli_epi64(_mm256_and_si256(_mm256_add_epi64(q, one), two), 62);
  _mm256_storeu_pd(s, _mm256_castsi256_pd(_mm256_xor_si256(us, sign_s)));
  _mm256_storeu_pd(c, _mm256_castsi256_pd(_mm256_xor_si256(uc, sign_c)));
  const int used = (1 << k) - 1;  // the first k lanes (the padding lanes pass anyway)
  if (__builtin_expect((in_range & used) != used, 0)) sincos4_libm(x0, x1, x2, x3, s, c, k);
}
#endif

/// s[i] = sin(x[i]), c[i] = cos(x[i]) for i = 0..K−1, K = 2..4, written as four lanes: s and
/// c hold four doubles each, lanes K..3 are those of the padding argument 0 (sin 0, cos 0) and
/// unused. One block of four lanes: on one AVX2 vector when simd_path.hpp selects AVX2 (the range
/// test inside the kernel), else as two SSE2 pairs (three lanes alone would leave one lane to
/// scalar code). Any of the K lanes with |x| > kFastTrigMax or non-finite x: all K lanes are
/// libm. Same bits either way. Writing the padded lanes straight into the caller's arrays spares
/// the copy out of a padded block (arm_trig reads its four terms from them).
template <int K>
inline void sincos_pad4(const double* x, double* s, double* c) noexcept {
  static_assert(K >= 2 && K <= 4, "sincos_pad4: K = 2..4");
#ifdef ARMCTL_LIBM_TRIG
  sincos_libm<K>(x, s, c);
  return;
#endif
#if ARMCTL_SIMD_DISPATCH
  if (use_avx2()) {
    sincos4_avx2(x[0], x[1], K > 2 ? x[K > 2 ? 2 : 0] : 0.0, K > 3 ? x[K > 3 ? 3 : 0] : 0.0, s,
                 c, K);
    return;
  }
#endif
  if (trig_out_of_range<K>(x)) {
    sincos_libm<K>(x, s, c);
    return;
  }
  double xp[4] = {0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < K; ++i) xp[i] = x[i];
  sincos_lanes<4>(xp, s, c);
}

/// s[i] = sin(x[i]), c[i] = cos(x[i]) for i = 0..K−1.
///
/// K = 2..4 (the model's three angles, the RK4 disturbance's three times) run as one block of
/// four lanes (sincos_pad4) and the first K copied out. Other K: the portable kernel lane by
/// lane (libm for every lane when any is out of its range). Same bits either way.
template <int K>
inline void sincos_n(const double* x, double* s, double* c) noexcept {
#ifdef ARMCTL_LIBM_TRIG
  sincos_libm<K>(x, s, c);
#else
  if constexpr (K >= 2 && K <= 4) {
    double sp[4], cp[4];
    sincos_pad4<K>(x, sp, cp);
    for (int i = 0; i < K; ++i) {
      s[i] = sp[i];
      c[i] = cp[i];
    }
  } else {
    if (trig_out_of_range<K>(x)) {
      sincos_libm<K>(x, s, c);
      return;
    }
    sincos_lanes<K>(x, s, c);
  }
#endif
}

/// 2^(j/64), j = 0..63: each the double nearest to the exact value (generated with 80-digit
/// decimal arithmetic, correctly rounded).
inline constexpr double kExp2Table64[64] = {
    0x1.0000000000000p+0, 0x1.02c9a3e778061p+0, 0x1.059b0d3158574p+0, 0x1.0874518759bc8p+0,
    0x1.0b5586cf9890fp+0, 0x1.0e3ec32d3d1a2p+0, 0x1.11301d0125b51p+0, 0x1.1429aaea92de0p+0,
    0x1.172b83c7d517bp+0, 0x1.1a35beb6fcb75p+0, 0x1.1d4873168b9aap+0, 0x1.2063b88628cd6p+0,
    0x1.2387a6e756238p+0, 0x1.26b4565e27cddp+0, 0x1.29e9df51fdee1p+0, 0x1.2d285a6e4030bp+0,
    0x1.306fe0a31b715p+0, 0x1.33c08b26416ffp+0, 0x1.371a7373aa9cbp+0, 0x1.3a7db34e59ff7p+0,
    0x1.3dea64c123422p+0, 0x1.4160a21f72e2ap+0, 0x1.44e086061892dp+0, 0x1.486a2b5c13cd0p+0,
    0x1.4bfdad5362a27p+0, 0x1.4f9b2769d2ca7p+0, 0x1.5342b569d4f82p+0, 0x1.56f4736b527dap+0,
    0x1.5ab07dd485429p+0, 0x1.5e76f15ad2148p+0, 0x1.6247eb03a5585p+0, 0x1.6623882552225p+0,
    0x1.6a09e667f3bcdp+0, 0x1.6dfb23c651a2fp+0, 0x1.71f75e8ec5f74p+0, 0x1.75feb564267c9p+0,
    0x1.7a11473eb0187p+0, 0x1.7e2f336cf4e62p+0, 0x1.82589994cce13p+0, 0x1.868d99b4492edp+0,
    0x1.8ace5422aa0dbp+0, 0x1.8f1ae99157736p+0, 0x1.93737b0cdc5e5p+0, 0x1.97d829fde4e50p+0,
    0x1.9c49182a3f090p+0, 0x1.a0c667b5de565p+0, 0x1.a5503b23e255dp+0, 0x1.a9e6b5579fdbfp+0,
    0x1.ae89f995ad3adp+0, 0x1.b33a2b84f15fbp+0, 0x1.b7f76f2fb5e47p+0, 0x1.bcc1e904bc1d2p+0,
    0x1.c199bdd85529cp+0, 0x1.c67f12e57d14bp+0, 0x1.cb720dcef9069p+0, 0x1.d072d4a07897cp+0,
    0x1.d5818dcfba487p+0, 0x1.da9e603db3285p+0, 0x1.dfc97337b9b5fp+0, 0x1.e502ee78b3ff6p+0,
    0x1.ea4afa2a490dap+0, 0x1.efa1bee615a27p+0, 0x1.f50765b6e4540p+0, 0x1.fa7c1819e90d8p+0,
};

/// The exp kernel of the header comment for lanes already known to lie in [−708, 709]:
/// y[i] = exp(x[i]), i = 0..n−1 (x, y: n doubles). Branch-free, so the compiler vectorises the
/// loop for whatever target the caller is compiled for; simd_exp.hpp's AVX2 kernel performs the
/// same operations in the same order (bit-identical results).
ARMCTL_ALWAYS_INLINE void exp_in_range(const double* x, double* y, int n) noexcept {
  constexpr double inv_ln2_64 = 64.0 * 1.44269504088896338700e+00;
  constexpr double ln2_hi_64 = 6.93147180369123816490e-01 / 64.0;  // 32 bits, /64 exact
  constexpr double ln2_lo_64 = 1.90821492927058770002e-10 / 64.0;
  constexpr double round_shift = 6755399441055744.0;  // 1.5·2^52
  std::uint64_t shift_bits;
  std::memcpy(&shift_bits, &round_shift, 8);
  for (int i = 0; i < n; ++i) {
    const double xi = x[i];
    // x = (64 m + j) ln2/64 + r, |r| ≤ ln2/128: k = 64 m + j nearest to 64 x/ln2, read from the
    // low mantissa bits after the 1.5·2^52 shift (two's complement, so negative k works).
    const double shifted = xi * inv_ln2_64 + round_shift;
    const double kd = shifted - round_shift;
    const double r = (xi - kd * ln2_hi_64) - kd * ln2_lo_64;
    // exp(r) − 1 by its Taylor series to r^5 (remainder < r^6/720 < 4e-17 relative).
    const double r2 = r * r;
    const double em1 =
        r + r2 * ((0.5 + r * (1.0 / 6.0)) + r2 * (1.0 / 24.0 + r * (1.0 / 120.0)));
    std::uint64_t sb;
    std::memcpy(&sb, &shifted, 8);
    const std::uint64_t k = sb - shift_bits;
    const double t = kExp2Table64[k & 63u];
    // 2^m with m = k >> 6: only the low 11 bits of m + 1023 reach the exponent field, so the
    // logical shift of a negative k gives the same bits as an arithmetic one.
    const std::uint64_t scale = ((k >> 6) + 1023u) << 52;
    double two_m;
    std::memcpy(&two_m, &scale, 8);
    y[i] = (t + t * em1) * two_m;  // 2^(j/64) e^r 2^m, the 1 of e^r added exactly last
  }
}

/// True when every x[i], i = 0..n−1, lies in [−708, 709] (false for NaN): the kernel's range.
ARMCTL_ALWAYS_INLINE bool exp_all_in_range(const double* x, int n) noexcept {
  bool slow = false;
  for (int i = 0; i < n; ++i) slow |= !(x[i] >= -708.0 && x[i] <= 709.0);  // also NaN
  return !slow;
}

/// y[i] = exp(x[i]) for i = 0..K−1 (see the header comment for the method and accuracy).
template <int K>
inline void exp_n(const double* x, double* y) noexcept {
#ifdef ARMCTL_LIBM_EXP
  for (int i = 0; i < K; ++i) y[i] = std::exp(x[i]);
#else
  if (!exp_all_in_range(x, K)) {
    for (int i = 0; i < K; ++i) y[i] = std::exp(x[i]);
    return;
  }
  exp_in_range(x, y, K);
#endif
}

/// sin x and cos x of one argument through the same kernel.
inline void sincos1(double x, double& s, double& c) noexcept { sincos_n<1>(&x, &s, &c); }

}  // namespace detail
}  // namespace armctl
