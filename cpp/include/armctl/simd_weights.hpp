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
//
//   weight_product(W, S, nn)
//       nn = Ŵᵀ S of (9) (nn_j = Σ_i W_ij S_i, the network's estimate of μ), each sum in the
//       order Eigen's coefficient-based product sums it (ProductIsFourLane: N a multiple of 4,
//       not unrolled), all columns in one pass over S.
//
//   copy_weights(from, to)
//       to = from (the commit of the candidate Ŵ into the state), four lanes at a time; a copy
//       is exact on any path.
#pragma once

#include <type_traits>
#include <utility>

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
/// nn_j = Σ_i w[j n + i] S[i] for j = 0..Cols−1 (w: N×Cols column-major, n = N a multiple of
/// 4) in the order Eigen's redux sums a non-unrolled dot product on two lanes (Redux.h,
/// LinearVectorizedTraversal): two accumulators of two lanes start at the first two packets of
/// products w_i S_i (no +0: a −0 product stays −0), each adds every second packet in turn, then
/// res0 + res1 and the horizontal sum res[0] + res[1]. One four-lane accumulator per column is
/// exactly that: lane k holds the products i ≡ k (mod 4) added in turn, lanes 0, 1 are res0 and
/// lanes 2, 3 res1. Each product is w·S with the operands in Eigen's order. The columns share one
/// pass over S (each column's own order untouched).
template <int Cols>
__attribute__((target("avx2"))) inline void weight_product_avx2(const double* w, const double* S,
                                                                 int n, double* nn) noexcept {
  __m256d acc[Cols];
  const __m256d s0 = _mm256_loadu_pd(S);
  for (int j = 0; j < Cols; ++j) acc[j] = _mm256_mul_pd(_mm256_loadu_pd(w + j * n), s0);
  for (int i = 4; i < n; i += 4) {
    const __m256d si = _mm256_loadu_pd(S + i);
    for (int j = 0; j < Cols; ++j)
      acc[j] = _mm256_add_pd(acc[j], _mm256_mul_pd(_mm256_loadu_pd(w + j * n + i), si));
  }
  for (int j = 0; j < Cols; ++j) {
    const __m128d pair =
        _mm_add_pd(_mm256_castpd256_pd128(acc[j]), _mm256_extractf128_pd(acc[j], 1));
    nn[j] = _mm_cvtsd_f64(pair) + _mm_cvtsd_f64(_mm_unpackhi_pd(pair, pair));
  }
}
/// to[i] = from[i], i = 0..Size−1: four lanes at a time (unrolled: no loop counter), the
/// remainder one by one.
template <int Size>
__attribute__((target("avx2"))) inline void copy_avx2(const double* from, double* to) noexcept {
#pragma GCC unroll 64
  for (int i = 0; i + 4 <= Size; i += 4) _mm256_storeu_pd(to + i, _mm256_loadu_pd(from + i));
  for (int i = Size / 4 * 4; i < Size; ++i) to[i] = from[i];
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

/// True when Eigen evaluates Ŵᵀ S (M = Ŵ's type, N×cols; S of N entries) in the order
/// weight_product_avx2 reproduces: a coefficient-based product (ProductEvaluators.h: each
/// coefficient is (Ŵᵀ.row(j)ᵀ ∘ S).sum()) whose dot products are a linear vectorised redux on
/// two-lane packets, not unrolled (an unrolled sum is a tree), N a multiple of 4.
template <class M>
struct ProductIsFourLane {
  using Vn = Eigen::Matrix<double, M::RowsAtCompileTime, 1>;
  using Lhs = Eigen::Transpose<const M>;
  // The expression of one coefficient, exactly as the product evaluator writes it.
  using Xpr = std::decay_t<decltype(std::declval<const Lhs&>().row(0).transpose().cwiseProduct(
      std::declval<const Vn&>().col(0)))>;
  using Traits = Eigen::internal::redux_traits<Eigen::internal::scalar_sum_op<double, double>,
                                               Eigen::internal::redux_evaluator<Xpr>>;
  static constexpr int kMode = Eigen::internal::product_type<Lhs, Vn>::ret;
  static constexpr bool value =
      (kMode == Eigen::CoeffBasedProductMode || kMode == Eigen::LazyCoeffBasedProductMode) &&
      int(Traits::Traversal) == int(Eigen::LinearVectorizedTraversal) &&
      int(Traits::Unrolling) == int(Eigen::NoUnrolling) && int(Traits::PacketSize) == 2 &&
      M::RowsAtCompileTime % 4 == 0 && (int(M::Flags) & Eigen::RowMajorBit) == 0;
};

/// nn = Ŵᵀ S by the AVX2 kernel when this build and CPU run the AVX2 path and Eigen's order is
/// the kernel's (ProductIsFourLane<M>): true, nn (dim cols) written; else false, nothing
/// written (the caller evaluates W.transpose() * S). M: Ŵ's type (N×cols); S: N entries.
template <class M>
inline bool weight_product(const M& w, const double* S, double* nn) noexcept {
#if ARMCTL_SIMD_DISPATCH
  if constexpr (ProductIsFourLane<M>::value) {
    if (use_avx2()) {
      weight_product_avx2<int(M::ColsAtCompileTime)>(w.data(), S, int(M::RowsAtCompileTime), nn);
      return true;
    }
  }
#endif
  (void)w, (void)S, (void)nn;
  return false;
}

/// to = from for a fixed-size matrix type M: the AVX2 copy when this build and CPU run the AVX2
/// path and M has at least 16 entries, else Eigen's assignment (the same values on either path;
/// below 16 entries the dispatch and the call cost more than two-lane moves save).
template <class M>
inline void copy_weights(const M& from, M& to) noexcept {
#if ARMCTL_SIMD_DISPATCH
  if (M::SizeAtCompileTime >= 16 && use_avx2()) {
    copy_avx2<int(M::SizeAtCompileTime)>(from.data(), to.data());
    return;
  }
#endif
  to = from;
}

}  // namespace detail
}  // namespace armctl
