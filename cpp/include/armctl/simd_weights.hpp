// armctl/simd_weights.hpp — one column of the backstepping weight update (9) over four lanes,
// with the instruction set chosen once at run time (simd_path.hpp).
//
//   weight_column_update(w, S, z2j, sigma1, dt, out, n)
//       out[i] = w[i] + dt (S[i] z2j − sigma1 w[i]),  i = 0..n−1
//
// is column j of the forward-Euler step Ŵ_new = Ŵ + dt (S z2ᵀ − σ1 Ŵ) of (9) (w = column j of Ŵ,
// z2j = z2_j, n = N nodes). Elementwise: the same IEEE multiplies, subtractions and additions
// in the same order on every lane, no FMA (the AVX2 function is compiled with
// __attribute__((target("avx2"))), which does not enable FMA, so nothing can be contracted), so
// the AVX2 kernel (four lanes) gives the same bits as the Eigen expression of the law on the
// build's baseline (SSE2's two lanes), which runs when the CPU has no AVX2. Nothing
// allocates or throws. w, S and out may be unaligned; out must not overlap w or S.
#pragma once

#include "armctl/simd_path.hpp"

namespace armctl {
namespace detail {

#if ARMCTL_SIMD_DISPATCH
/// The AVX2 kernel: the portable loop on four lanes, the remainder lane by lane.
__attribute__((target("avx2"))) inline void weight_column_update_avx2(
    const double* w, const double* S, double z2j, double sigma1, double dt, double* out,
    int n) noexcept {
  const __m256d vz = _mm256_set1_pd(z2j), vs = _mm256_set1_pd(sigma1), vdt = _mm256_set1_pd(dt);
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d wi = _mm256_loadu_pd(w + i);
    const __m256d d = _mm256_sub_pd(_mm256_mul_pd(_mm256_loadu_pd(S + i), vz),
                                    _mm256_mul_pd(vs, wi));
    _mm256_storeu_pd(out + i, _mm256_add_pd(wi, _mm256_mul_pd(vdt, d)));
  }
  for (; i < n; ++i) out[i] = w[i] + dt * (S[i] * z2j - sigma1 * w[i]);
}
#endif

/// The AVX2 kernel when this build and CPU run the AVX2 path (true: out written), else false
/// (nothing written: the caller evaluates its Eigen expression, the same bits on two lanes).
inline bool weight_column_update(const double* w, const double* S, double z2j, double sigma1,
                                 double dt, double* out, int n) noexcept {
#if ARMCTL_SIMD_DISPATCH
  if (use_avx2()) {
    weight_column_update_avx2(w, S, z2j, sigma1, dt, out, n);
    return true;
  }
#endif
  (void)w, (void)S, (void)z2j, (void)sigma1, (void)dt, (void)out, (void)n;
  return false;
}

}  // namespace detail
}  // namespace armctl
