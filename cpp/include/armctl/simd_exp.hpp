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
// Selection: on first use (not at static-init, so no initialisation-order issue) the CPU is
// asked (__builtin_cpu_supports("avx2")) and the environment variable ARMCTL_SIMD is read:
// "sse2" forces the portable kernel, "avx2" asks for the AVX2 kernel (honoured only when the
// CPU has AVX2), unset, empty or "auto" takes the best the CPU has; other values count as
// "auto". set_simd_path() chooses explicitly (call it at configure time, not on the real-time
// path, e.g. to compare the kernels in one process). The choice is one atomic function pointer,
// read with a relaxed load (a plain load on x86) per block: no allocation, no exception, no
// system call after the first use. Call simd_path() once at configure time to take the
// first-use work (cpuid, getenv) off the real-time path.
//
// Opt-outs: ARMCTL_LIBM_EXP (fast_math.hpp) routes every exp to the C library; defining
// ARMCTL_NO_SIMD_DISPATCH keeps the portable kernel inline with no dispatch (also what builds
// for other CPUs or compilers than x86-64 GCC/Clang get).
//
// The library first: SLEEF's Sleef_expd4_u10avx2 (Debian libsleef-dev) was measured in the
// same harness (bench/codegen_probe.cpp, BENCHMARKS.md) and is not used: its results differ
// from the portable kernel's in the last bit for some arguments (so the kernel would depend on
// the CPU), it is slower than this kernel for the 8 lanes of N = 7 and it would be a compiled
// dependency of a header-only core.
#pragma once

#include <atomic>
#include <cstdlib>
#include <cstring>

#include "armctl/fast_math.hpp"

#if !defined(ARMCTL_NO_SIMD_DISPATCH) && defined(__x86_64__) && \
    (defined(__GNUC__) || defined(__clang__))
#define ARMCTL_SIMD_DISPATCH 1
#include <immintrin.h>
#else
#define ARMCTL_SIMD_DISPATCH 0
#endif

namespace armctl {

/// The exp kernels exp_block can run (see the header comment).
enum class SimdPath : int { sse2 = 0, avx2 = 1 };

/// "sse2" or "avx2".
inline const char* simd_path_name(SimdPath p) noexcept {
  return p == SimdPath::avx2 ? "avx2" : "sse2";
}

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
/// True when this CPU can run the AVX2 kernel.
inline bool cpu_has_avx2() noexcept {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}

/// The AVX2 kernel: fast_math.hpp's exp_in_range on four lanes, the same operations in the
/// same order (see there for the method); n a multiple of 4.
__attribute__((target("avx2"))) inline void exp_block_avx2(const double* x, double* y,
                                                           int n) noexcept {
  const __m256d inv_ln2_64 = _mm256_set1_pd(64.0 * 1.44269504088896338700e+00);
  const __m256d ln2_hi_64 = _mm256_set1_pd(6.93147180369123816490e-01 / 64.0);
  const __m256d ln2_lo_64 = _mm256_set1_pd(1.90821492927058770002e-10 / 64.0);
  const __m256d shift = _mm256_set1_pd(6755399441055744.0);  // 1.5·2^52
  const __m256d c2 = _mm256_set1_pd(0.5), c3 = _mm256_set1_pd(1.0 / 6.0),
                c4 = _mm256_set1_pd(1.0 / 24.0), c5 = _mm256_set1_pd(1.0 / 120.0);
  const __m256d lo = _mm256_set1_pd(-708.0), hi = _mm256_set1_pd(709.0);
  const __m256i mask63 = _mm256_set1_epi64x(63), bias = _mm256_set1_epi64x(1023);
  // The range test rides along (ordered compares: false for NaN); a block with any lane
  // outside [−708, 709] is recomputed with std::exp below, as exp_block_sse2 does.
  __m256d in_range = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (int i = 0; i < n; i += 4) {
    const __m256d xi = _mm256_loadu_pd(x + i);
    in_range = _mm256_and_pd(in_range, _mm256_and_pd(_mm256_cmp_pd(xi, lo, _CMP_GE_OQ),
                                                      _mm256_cmp_pd(xi, hi, _CMP_LE_OQ)));
    // fast_math.hpp's exp_in_range, line for line.
    const __m256d shifted = _mm256_add_pd(_mm256_mul_pd(xi, inv_ln2_64), shift);
    const __m256d kd = _mm256_sub_pd(shifted, shift);
    const __m256d r = _mm256_sub_pd(_mm256_sub_pd(xi, _mm256_mul_pd(kd, ln2_hi_64)),
                                    _mm256_mul_pd(kd, ln2_lo_64));
    const __m256d r2 = _mm256_mul_pd(r, r);
    const __m256d inner = _mm256_add_pd(_mm256_add_pd(c2, _mm256_mul_pd(r, c3)),
                                        _mm256_mul_pd(r2, _mm256_add_pd(c4, _mm256_mul_pd(r, c5))));
    const __m256d em1 = _mm256_add_pd(r, _mm256_mul_pd(r2, inner));
    const __m256i k = _mm256_sub_epi64(_mm256_castpd_si256(shifted), _mm256_castpd_si256(shift));
    // The table read: four scalar loads (as fast as vgatherqpd here, BENCHMARKS.md, and
    // cheaper on CPUs whose microcode slows gathers down).
    alignas(32) std::int64_t j[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(j), _mm256_and_si256(k, mask63));
    const __m256d t = _mm256_set_pd(kExp2Table64[j[3]], kExp2Table64[j[2]], kExp2Table64[j[1]],
                                    kExp2Table64[j[0]]);
    const __m256d two_m = _mm256_castsi256_pd(
        _mm256_slli_epi64(_mm256_add_epi64(_mm256_srli_epi64(k, 6), bias), 52));
    _mm256_storeu_pd(y + i, _mm256_mul_pd(_mm256_add_pd(t, _mm256_mul_pd(t, em1)), two_m));
  }
  if (_mm256_movemask_pd(in_range) != 0xF) {
    for (int i = 0; i < n; ++i) y[i] = std::exp(x[i]);
  }
}
#endif

using ExpBlockFn = void (*)(const double*, double*, int) noexcept;

/// The kernel for path p, or nullptr when this build or CPU cannot run it.
inline ExpBlockFn exp_block_kernel(SimdPath p) noexcept {
#if ARMCTL_SIMD_DISPATCH
  if (p == SimdPath::avx2) return cpu_has_avx2() ? &exp_block_avx2 : nullptr;
#else
  if (p == SimdPath::avx2) return nullptr;
#endif
  return &exp_block_sse2;
}

/// The path ARMCTL_SIMD and the CPU select (see the header comment).
inline SimdPath simd_path_from_env() noexcept {
  const char* e = std::getenv("ARMCTL_SIMD");
  const bool force_sse2 = e != nullptr && std::strcmp(e, "sse2") == 0;
  if (!force_sse2 && exp_block_kernel(SimdPath::avx2) != nullptr) return SimdPath::avx2;
  return SimdPath::sse2;
}

inline void exp_block_first_use(const double* x, double* y, int n) noexcept;

/// The selected kernel; starts at the first-use resolver (constant-initialised).
inline std::atomic<ExpBlockFn> g_exp_block{&exp_block_first_use};

inline void exp_block_first_use(const double* x, double* y, int n) noexcept {
  const ExpBlockFn f = exp_block_kernel(simd_path_from_env());
  g_exp_block.store(f, std::memory_order_relaxed);
  f(x, y, n);
}

/// y[i] = exp(x[i]), i = 0..n−1, n a multiple of 4, through the selected kernel.
inline void exp_block(const double* x, double* y, int n) noexcept {
#if defined(ARMCTL_LIBM_EXP)
  for (int i = 0; i < n; ++i) y[i] = std::exp(x[i]);
#elif ARMCTL_SIMD_DISPATCH
  g_exp_block.load(std::memory_order_relaxed)(x, y, n);
#else
  exp_block_sse2(x, y, n);
#endif
}

}  // namespace detail

/// The exp kernel in use (makes the first-use selection if none was made yet).
inline SimdPath simd_path() noexcept {
  detail::ExpBlockFn f = detail::g_exp_block.load(std::memory_order_relaxed);
  if (f == &detail::exp_block_first_use) {
    f = detail::exp_block_kernel(detail::simd_path_from_env());
    detail::g_exp_block.store(f, std::memory_order_relaxed);
  }
  return f == &detail::exp_block_sse2 ? SimdPath::sse2 : SimdPath::avx2;
}

/// Selects the exp kernel for the whole process; false (and no change) when this build or CPU
/// cannot run it. Configure-time only: a step running concurrently on another thread finishes
/// its block with either kernel (both give the same bits).
inline bool set_simd_path(SimdPath p) noexcept {
  const detail::ExpBlockFn f = detail::exp_block_kernel(p);
  if (f == nullptr) return false;
  detail::g_exp_block.store(f, std::memory_order_relaxed);
  return true;
}

}  // namespace armctl
