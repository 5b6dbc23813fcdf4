// armctl/simd_exp.hpp — the Gaussian nodes' exponentials (sec. 2.2) over a block of lanes,
// with the instruction set chosen once at run time.
//
//   exp_block(x, y, n)   y[i] = exp(x[i]), i = 0..n−1, n a multiple of 4 (RbfNetwork pads)
//
// Two kernels, one algorithm (fast_math.hpp's table-driven exp, within 1 ulp of std::exp):
//   sse2   the portable loop of fast_math.hpp (detail::exp_in_range) compiled for the build's
//          baseline (SSE2 on x86-64: two lanes);
//   avx2   the same operations in the same order on four lanes (AVX2 integer shifts and
//          adds for the exponent, the 2^(j/64) table read by four scalar loads), in a function
//          compiled with __attribute__((target("avx2"))), so the library still runs on any
//          x86-64.
// Both give the same bits for every input (IEEE multiplies and adds, identically ordered, no
// FMA): FMA's single rounding would change the last bit of some S_j, and the paper's FV loop
// amplifies one-ulp differences (BENCHMARKS.md), so the n = 2 closed-form runs stay
// bit-identical whichever kernel the CPU selects. A block with any argument outside
// [−708, 709] or NaN takes std::exp for every lane, in both kernels (as exp_n does).
//
// Which kernel runs is chosen once per process (simd_path.hpp: the CPU, ARMCTL_SIMD=sse2|avx2,
// set_simd_path()); ARMCTL_LIBM_EXP (fast_math.hpp) routes every exp to the C library and
// ARMCTL_NO_SIMD_DISPATCH keeps the portable kernel alone. x and y must not overlap.
//
// The library first: SLEEF's Sleef_expd4_u10avx2 (Debian libsleef-dev) was measured in the
// same harness (bench/exp_kernels.cpp, BENCHMARKS.md) and is not used: its results differ
// from the portable kernel's in the last bit for some arguments (so the kernel would depend on
// the CPU), it is slower than this kernel for the 8 lanes of N = 7 and it would be a compiled
// dependency of a header-only core.
#pragma once

#include <cmath>
#include <cstdint>

#include "armctl/fast_math.hpp"
#include "armctl/simd_path.hpp"

namespace armctl {

namespace detail {

/// The portable kernel: y[i] = exp(x[i]), i = 0..n−1.
inline void exp_block_sse2(const double* x, double* y, int n) noexcept {
  if (!exp_all_in_range(x, n)) {
    for (int i = 0; i < n; ++i) y[i] = std::exp(x[i]);
    return;
  }
  exp_in_range(x, y, n);
}

#if ARMCTL_SIMD_DISPATCH
/// The AVX2 kernels' way out for a block with an argument outside [−708, 709] or NaN:
/// y[i] = std::exp(x[i]), i = 0..n−1. Out of line (its call the kernels' last statement, a tail
/// call), so that the kernels stay leaf functions that save no registers on the common path.
__attribute__((noinline, cold)) inline void exp_block_libm(const double* x, double* y,
                                                           int n) noexcept {
  for (int i = 0; i < n; ++i) y[i] = std::exp(x[i]);
}

/// The constants of the AVX2 kernel (fast_math.hpp's exp_in_range, four lanes).
struct Exp4Constants {
  __m256d inv_ln2_64, ln2_hi_64, ln2_lo_64, shift, c2, c3, c4, c5, lo, hi;
  __m256i mask63, bias;
  __attribute__((target("avx2"))) Exp4Constants() noexcept
      : inv_ln2_64(_mm256_set1_pd(64.0 * 1.44269504088896338700e+00)),
        ln2_hi_64(_mm256_set1_pd(6.93147180369123816490e-01 / 64.0)),
        ln2_lo_64(_mm256_set1_pd(1.90821492927058770002e-10 / 64.0)),
        shift(_mm256_set1_pd(6755399441055744.0)),  // 1.5·2^52
        c2(_mm256_set1_pd(0.5)),
        c3(_mm256_set1_pd(1.0 / 6.0)),
        c4(_mm256_set1_pd(1.0 / 24.0)),
        c5(_mm256_set1_pd(1.0 / 120.0)),
        lo(_mm256_set1_pd(-708.0)),
        hi(_mm256_set1_pd(709.0)),
        mask63(_mm256_set1_epi64x(63)),
        bias(_mm256_set1_epi64x(1023)) {}
};

/// exp of four lanes: fast_math.hpp's exp_in_range, line for line; `in_range` is and-ed with
/// the lanes' range test (ordered compares: false for NaN).
__attribute__((target("avx2"))) inline __m256d exp4_avx2(const Exp4Constants& c, __m256d xi,
                                                         __m256d& in_range) noexcept {
  in_range = _mm256_and_pd(in_range, _mm256_and_pd(_mm256_cmp_pd(xi, c.lo, _CMP_GE_OQ),
                                                    _mm256_cmp_pd(xi, c.hi, _CMP_LE_OQ)));
  const __m256d shifted = _mm256_add_pd(_mm256_mul_pd(xi, c.inv_ln2_64), c.shift);
  const __m256d kd = _mm256_sub_pd(shifted, c.shift);
  const __m256d r = _mm256_sub_pd(_mm256_sub_pd(xi, _mm256_mul_pd(kd, c.ln2_hi_64)),
                                  _mm256_mul_pd(kd, c.ln2_lo_64));
  const __m256d r2 = _mm256_mul_pd(r, r);
  const __m256d inner =
      _mm256_add_pd(_mm256_add_pd(c.c2, _mm256_mul_pd(r, c.c3)),
                    _mm256_mul_pd(r2, _mm256_add_pd(c.c4, _mm256_mul_pd(r, c.c5))));
  const __m256d em1 = _mm256_add_pd(r, _mm256_mul_pd(r2, inner));
  const __m256i k = _mm256_sub_epi64(_mm256_castpd_si256(shifted), _mm256_castpd_si256(c.shift));
  // The table read: four scalar loads (as fast as vgatherqpd here, BENCHMARKS.md, and
  // cheaper on CPUs whose microcode slows gathers down).
  alignas(32) std::int64_t j[4];
  _mm256_store_si256(reinterpret_cast<__m256i*>(j), _mm256_and_si256(k, c.mask63));
  const __m256d t = _mm256_set_pd(kExp2Table64[j[3]], kExp2Table64[j[2]], kExp2Table64[j[1]],
                                  kExp2Table64[j[0]]);
  const __m256d two_m = _mm256_castsi256_pd(
      _mm256_slli_epi64(_mm256_add_epi64(_mm256_srli_epi64(k, 6), c.bias), 52));
  return _mm256_mul_pd(_mm256_add_pd(t, _mm256_mul_pd(t, em1)), two_m);
}

/// The AVX2 kernel: fast_math.hpp's exp_in_range on four lanes, the same operations in the
/// same order (see there for the method); n a multiple of 4.
__attribute__((target("avx2"))) inline void exp_block_avx2(const double* x, double* y,
                                                           int n) noexcept {
  const Exp4Constants c;
  // The range test rides along; a block with any lane outside [−708, 709] is recomputed with
  // std::exp below, as exp_block_sse2 does.
  __m256d in_range = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (int i = 0; i < n; i += 4) {
    // Two 16-byte loads, not one 32-byte load: the arguments were just written by SSE2 code in
    // 16-byte stores, and only a load within one store is forwarded from the store buffer.
    const __m256d xi = _mm256_loadu2_m128d(x + i + 2, x + i);
    _mm256_storeu_pd(y + i, exp4_avx2(c, xi, in_range));
  }
  if (__builtin_expect(_mm256_movemask_pd(in_range) != 0xF, 0)) exp_block_libm(x, y, n);
}

/// The Gaussian nodes of uniform-coordinate centres (rbf_network.hpp) on four lanes: the
/// exponent arg_i = max(v_i (in_v_i − sx2) + xx, 0) · nib_i (the operations, operand order and
/// NaN rule of the SSE2 expression there: max(0, NaN) is NaN, as Eigen's pmax) written to
/// `arg`, and y_i = exp(arg_i) as exp_block_avx2 computes it, in one pass (the exponents stay in
/// registers). n a multiple of 4; arg and y must not overlap the inputs or each other.
__attribute__((target("avx2"))) inline void gaussian_uniform_avx2(
    const double* v, const double* in_v, const double* nib, double sx2, double xx, double* arg,
    double* y, int n) noexcept {
  const Exp4Constants c;
  const __m256d vsx2 = _mm256_set1_pd(sx2), vxx = _mm256_set1_pd(xx);
  const __m256d zero = _mm256_setzero_pd();
  __m256d in_range = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (int i = 0; i < n; i += 4) {
    const __m256d d = _mm256_add_pd(
        _mm256_mul_pd(_mm256_loadu_pd(v + i), _mm256_sub_pd(_mm256_loadu_pd(in_v + i), vsx2)),
        vxx);
    const __m256d a = _mm256_mul_pd(_mm256_max_pd(zero, d), _mm256_loadu_pd(nib + i));
    _mm256_storeu_pd(arg + i, a);
    _mm256_storeu_pd(y + i, exp4_avx2(c, a, in_range));
  }
  if (__builtin_expect(_mm256_movemask_pd(in_range) != 0xF, 0)) exp_block_libm(arg, y, n);
}
#endif

/// y[i] = exp(x[i]), i = 0..n−1, n a multiple of 4, through the selected kernel.
inline void exp_block(const double* x, double* y, int n) noexcept {
#if defined(ARMCTL_LIBM_EXP)
  for (int i = 0; i < n; ++i) y[i] = std::exp(x[i]);
#elif ARMCTL_SIMD_DISPATCH
  if (use_avx2()) {
    exp_block_avx2(x, y, n);
  } else {
    exp_block_sse2(x, y, n);
  }
#else
  exp_block_sse2(x, y, n);
#endif
}

/// The one-pass AVX2 Gaussian kernel above when this build and CPU run the AVX2 path (true:
/// arg and y written), else false (nothing written: the caller computes the exponents and
/// calls exp_block). Arguments as gaussian_uniform_avx2.
inline bool gaussian_uniform_block(const double* v, const double* in_v, const double* nib,
                                   double sx2, double xx, double* arg, double* y,
                                   int n) noexcept {
#if !defined(ARMCTL_LIBM_EXP) && ARMCTL_SIMD_DISPATCH
  if (use_avx2()) {
    gaussian_uniform_avx2(v, in_v, nib, sx2, xx, arg, y, n);
    return true;
  }
#endif
  (void)v, (void)in_v, (void)nib, (void)sx2, (void)xx, (void)arg, (void)y, (void)n;
  return false;
}

}  // namespace detail
}  // namespace armctl
