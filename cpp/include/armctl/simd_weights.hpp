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
//
//   weight_update_sq(W, S, z2, sigma1, dt, W_new, &sq)
//       all columns at once and, in the same pass, sq = ‖W_new‖²_F summed in the order of
//       Eigen's squaredNorm() for that matrix type (which the step needs for its finiteness
//       check and the W_norm output): only for the types SquaredNormIsFourLane admits (N a
//       multiple of 4 and enough entries that Eigen does not unroll the sum).
#pragma once

#include <Eigen/Core>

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
/// The whole update of an N×cols weight matrix (column-major, N = n a multiple of 4) and,
/// in the same pass, the sum of squares of the result in the order Eigen's squaredNorm() sums
/// such a matrix on two lanes without unrolling (SquaredNormIsFourLane below): lane k of a
/// four-lane accumulator holds the entries ≡ k (mod 4), each added in turn starting from the
/// first packet, then (lane 0 + lane 2) + (lane 1 + lane 3) — which is exactly Eigen's two
/// accumulators of two lanes, res0 + res1, then its horizontal sum. Returns the sum.
__attribute__((target("avx2"))) inline double weight_update_sq_avx2(
    const double* w, const double* S, const double* z2, int cols, double sigma1, double dt,
    double* out, int n) noexcept {
  const __m256d vs = _mm256_set1_pd(sigma1), vdt = _mm256_set1_pd(dt);
  __m256d acc = _mm256_setzero_pd();
  for (int j = 0; j < cols; ++j) {
    const __m256d vz = _mm256_set1_pd(z2[j]);
    const double* wj = w + j * n;
    double* oj = out + j * n;
    for (int i = 0; i < n; i += 4) {
      const __m256d wi = _mm256_loadu_pd(wj + i);
      const __m256d d = _mm256_sub_pd(_mm256_mul_pd(_mm256_loadu_pd(S + i), vz),
                                      _mm256_mul_pd(vs, wi));
      const __m256d r = _mm256_add_pd(wi, _mm256_mul_pd(vdt, d));
      _mm256_storeu_pd(oj + i, r);
      // From acc = +0: +0 + r² is r² bit for bit (r² is never −0, a NaN stays that NaN), so
      // the first packet starts the sum as Eigen's first packet does.
      acc = _mm256_add_pd(acc, _mm256_mul_pd(r, r));
    }
  }
  const __m128d pair = _mm_add_pd(_mm256_castpd256_pd128(acc), _mm256_extractf128_pd(acc, 1));
  return _mm_cvtsd_f64(pair) + _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair));
}
#endif

/// True when Eigen sums the squares of the matrix type M (squaredNorm()) in the order
/// weight_update_sq_avx2 reproduces: linear vectorised traversal on two-lane packets, not
/// unrolled (an unrolled sum is a tree), and a size that is a multiple of 4 (no scalar tail).
template <class M>
struct SquaredNormIsFourLane {
  using Xpr = Eigen::CwiseUnaryOp<Eigen::internal::scalar_abs2_op<double>, const M>;
  using Traits = Eigen::internal::redux_traits<Eigen::internal::scalar_sum_op<double, double>,
                                               Eigen::internal::redux_evaluator<Xpr>>;
  static constexpr bool value =
      int(Traits::Traversal) == int(Eigen::LinearVectorizedTraversal) &&
      int(Traits::Unrolling) == int(Eigen::NoUnrolling) && int(Traits::PacketSize) == 2 &&
      M::RowsAtCompileTime % 4 == 0 && (int(M::Flags) & Eigen::RowMajorBit) == 0;
};

/// The AVX2 kernel of the whole update with its sum of squares when this build and CPU run
/// the AVX2 path (true: out and *sq written), else false (nothing written). M is the weight
/// type (N×cols); only for SquaredNormIsFourLane<M>.
template <class M>
inline bool weight_update_sq(const M& w, const double* S, const double* z2, double sigma1,
                             double dt, M& out, double* sq) noexcept {
  static_assert(SquaredNormIsFourLane<M>::value, "the sum would not be Eigen's order");
#if ARMCTL_SIMD_DISPATCH
  if (use_avx2()) {
    *sq = weight_update_sq_avx2(w.data(), S, z2, int(M::ColsAtCompileTime), sigma1, dt,
                                out.data(), int(M::RowsAtCompileTime));
    return true;
  }
#endif
  (void)w, (void)S, (void)z2, (void)sigma1, (void)dt, (void)out, (void)sq;
  return false;
}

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
