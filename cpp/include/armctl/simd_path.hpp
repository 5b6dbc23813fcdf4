// armctl/simd_path.hpp — which vector kernels fast_math.hpp's sin/cos and simd_exp.hpp's exp
// run: the portable SSE2 loops or AVX2 kernels, chosen once per process at run time.
//
// The choice: on first use (not at static-init, so no initialisation-order issue) the CPU is
// asked (__builtin_cpu_supports("avx2")) and the environment variable ARMCTL_SIMD is read:
// "sse2" forces the portable kernels; "avx2", "auto", empty, unset or anything else takes AVX2
// when the CPU has it, else SSE2. set_simd_path() chooses explicitly (at configure time, e.g.
// to compare the kernels in one process). Call simd_path() once at configure time to take the
// first-use work (cpuid, getenv) off the real-time path; after it every use is one relaxed
// atomic load (a plain load on x86) and a predictable branch: no allocation, no exception, no
// system call.
//
// Both kernels give the same bits for every input (the same IEEE operations in the same order,
// no FMA): FMA's single rounding would change the last bit of some results, and the paper's
// FV loop amplifies one-ulp differences (BENCHMARKS.md), so the n = 2 closed-form runs are
// bit-identical whichever kernel the CPU selects. The AVX2 kernels are functions compiled with
// __attribute__((target("avx2"))): the library itself still runs on any x86-64.
//
// ARMCTL_NO_SIMD_DISPATCH (define before including armctl) keeps the portable kernels with no
// dispatch at all; that is also what builds for other CPUs or compilers than x86-64 GCC/Clang
// get.
#pragma once

#include <atomic>
#include <cstdlib>
#include <cstring>

#if !defined(ARMCTL_NO_SIMD_DISPATCH) && defined(__x86_64__) && \
    (defined(__GNUC__) || defined(__clang__))
#define ARMCTL_SIMD_DISPATCH 1
#include <immintrin.h>
#else
#define ARMCTL_SIMD_DISPATCH 0
#endif

namespace armctl {

/// The vector kernels the fast math can run (see the header comment).
enum class SimdPath : int { sse2 = 1, avx2 = 2 };

/// "sse2" or "avx2".
inline const char* simd_path_name(SimdPath p) noexcept {
  return p == SimdPath::avx2 ? "avx2" : "sse2";
}

namespace detail {

/// True when this build and CPU can run the AVX2 kernels.
inline bool cpu_has_avx2() noexcept {
#if ARMCTL_SIMD_DISPATCH
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

/// The path ARMCTL_SIMD and the CPU select.
inline SimdPath simd_path_from_env() noexcept {
  const char* e = std::getenv("ARMCTL_SIMD");
  const bool force_sse2 = e != nullptr && std::strcmp(e, "sse2") == 0;
  return !force_sse2 && cpu_has_avx2() ? SimdPath::avx2 : SimdPath::sse2;
}

/// The selected path as an int: 0 until the first use chooses one.
inline std::atomic<int> g_simd_path{0};

/// True when the AVX2 kernels are selected (makes the first-use choice if none was made yet).
inline bool use_avx2() noexcept {
#if ARMCTL_SIMD_DISPATCH
  int p = g_simd_path.load(std::memory_order_relaxed);
  if (__builtin_expect(p == 0, 0)) {
    p = int(simd_path_from_env());
    g_simd_path.store(p, std::memory_order_relaxed);
  }
  return p == int(SimdPath::avx2);
#else
  return false;
#endif
}

}  // namespace detail

/// The kernels in use (makes the first-use choice if none was made yet).
inline SimdPath simd_path() noexcept {
  return detail::use_avx2() ? SimdPath::avx2 : SimdPath::sse2;
}

/// Selects the kernels for the whole process; false (and no change) when this build or CPU
/// cannot run them. Configure-time only: a step running concurrently on another thread may
/// finish with either kernel (both give the same bits).
inline bool set_simd_path(SimdPath p) noexcept {
  if (p == SimdPath::avx2 && !detail::cpu_has_avx2()) return false;
  detail::g_simd_path.store(int(p), std::memory_order_relaxed);
  return true;
}

}  // namespace armctl
