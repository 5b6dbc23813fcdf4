// armctl/rbf_network.hpp — the Gaussian radial-basis-function network of sec. 2.2.
//
//   S_j(x) = exp(−‖x − c_j‖² / (2 b_j²)),  j = 1..N
//
// Departure from the print: the paper writes exp(−‖x − ι_j‖ / λ_j), which is not the Gaussian
// its text names; the usual Gaussian above is used (DESIGN.md errata).
//
// The node count N and input size In are compile-time constants: the network lives in fixed
// storage and evaluation allocates nothing. Centres are an In×N matrix (column j is c_j);
// by default every coordinate of centre j is −1.5 + 3 j/(N−1) (the textbook spread over
// [−1.5, 1.5]) and every width is 2 (DESIGN.md defaults).
#pragma once

#include "armctl/fast_math.hpp"
#include "armctl/simd_exp.hpp"
#include "armctl/types.hpp"

namespace armctl {

/// Smallest accepted width b_j: below about 1e-154, b_j² underflows and −1/(2 b_j²) is −inf,
/// so S_j(c_j) = exp(−0 · inf) would be NaN at the centre (sec. 2.2's Gaussian).
inline constexpr double kMinWidth = 1e-150;

template <int N, int In>
class RbfNetwork {
  static_assert(N >= 1 && In >= 1, "RbfNetwork needs at least one node and one input");

 public:
  static constexpr int kNodes = N;
  static constexpr int kInputs = In;
  using Input = Eigen::Matrix<double, In, 1>;
  using Output = Eigen::Matrix<double, N, 1>;
  using Centres = Eigen::Matrix<double, In, N>;
  using Widths = Eigen::Matrix<double, N, 1>;

  /// The default network: centres spread over [−1.5, 1.5], widths `width`.
  explicit RbfNetwork(double width = 2.0) noexcept {
    Centres c;
    for (int j = 0; j < N; ++j) {
      const double v = (N == 1) ? 0.0 : -1.5 + 3.0 * double(j) / double(N - 1);
      c.col(j).setConstant(v);
    }
    set_centres(c);
    set_widths(Widths::Constant(width));
  }

  /// Centres c_j (In×N, column j is c_j).
  const Centres& centres() const noexcept { return centres_; }
  /// Widths b_j (N).
  const Widths& widths() const noexcept { return widths_; }

  /// Sets the centres; returns false (and changes nothing) when any entry is non-finite.
  template <typename Derived>
  bool set_centres(const Eigen::MatrixBase<Derived>& c) noexcept {
    if (!all_finite(c)) return false;
    centres_ = c;
    ct_.setZero();
    ct_.template topRows<N>() = centres_.transpose();
    // Uniform-coordinate centres c_j = v_j·1 (the default spread, DESIGN.md defaults)?
    uniform_ = true;
    v_.setZero();
    for (int j = 0; j < N; ++j) {
      v_(j) = centres_(0, j);
      for (int i = 1; i < In; ++i) uniform_ = uniform_ && centres_(i, j) == centres_(0, j);
    }
    in_v_ = double(In) * v_;
    return true;
  }
  /// Sets the widths; returns false (and changes nothing) unless all are finite and ≥ kMinWidth.
  template <typename Derived>
  bool set_widths(const Eigen::MatrixBase<Derived>& b) noexcept {
    for (int j = 0; j < N; ++j) {
      if (!(std::isfinite(b(j)) && b(j) >= kMinWidth)) return false;
    }
    widths_ = b;
    nib_.setZero();
    nib_.template head<N>() = -0.5 / widths_.array().square();
    return true;
  }

  /// S(x) (N) for the input x (In).
  ///
  /// Fast path: the centres are also kept transposed (node-major, padded to a multiple of
  /// kLanes nodes), so ‖x − c_j‖² is accumulated for all nodes at once, one input coordinate
  /// at a time, and the exponentials run through one vectorised kernel (detail::exp_block of
  /// simd_exp.hpp: AVX2 lanes when the CPU has them, else SSE2, chosen at run time, the same
  /// bits either way; within 1 ulp of std::exp). Padded nodes have centre 0 and exponent 0
  /// and are dropped.
  ///
  /// When every centre has all its coordinates equal, c_j = v_j·1 (the default network),
  /// ‖x − c_j‖² = ‖x‖² + v_j (In v_j − 2 Σ_i x_i): two operations per node instead of 3 In.
  /// Its rounding differs from the direct sum by ~2^-53 (‖x‖² + In v_j²) in the exponent's
  /// numerator, a relative change of S_j far below 1e-12 (tests/test_bench.py,
  /// tests/test_core_vs_reference.py); negative round-off is clamped so S_j ≤ 1.
  template <typename Derived>
  Output evaluate(const Eigen::MatrixBase<Derived>& x) const noexcept {
    Output s;
    evaluate_into(x, s);
    return s;
  }

  /// S(x) (N) for the input x (In), written into `s` (the same values as evaluate(x)): when N
  /// is a whole number of kLanes the exponentials are written into `s` directly, otherwise
  /// through the padded block and its first N entries copied.
  template <typename Derived>
  ARMCTL_ALWAYS_INLINE void evaluate_into(const Eigen::MatrixBase<Derived>& x,
                                          Output& s) const noexcept {
    Padded e;  // the padded exponentials; unused when N is a whole number of kLanes
    double* const y = NP == N ? s.data() : e.data();
    Padded d2;
    bool done = false;
    if (uniform_) {
      const double xx = x.squaredNorm(), sx2 = 2.0 * x.sum();
      // The AVX2 path: the exponents and their exp in one pass (simd_exp.hpp), the same bits.
      done = detail::gaussian_uniform_block(v_.data(), in_v_.data(), nib_.data(), sx2, xx,
                                            d2.data(), y, NP);
      if (!done) d2 = (v_ * (in_v_ - sx2) + xx).max(0.0);
    } else {
      d2 = (ct_.col(0).array() - x(0)).square();
      for (int i = 1; i < In; ++i) d2 += (ct_.col(i).array() - x(i)).square();
    }
    if (!done) {
      const Padded arg = d2 * nib_;
      detail::exp_block(arg.data(), y, NP);
    }
    if constexpr (NP != N) s = e.template head<N>().matrix();
  }

 private:
  static constexpr int kLanes = 4;  // pad to whole SSE2 (2) and AVX (4) packets
  static constexpr int NP = (N + kLanes - 1) / kLanes * kLanes;
  using Padded = Eigen::Array<double, NP, 1>;
  Centres centres_;
  Widths widths_;
  Eigen::Matrix<double, NP, In> ct_;  // centres transposed: column i = coordinate i of all nodes
  Padded nib_;                        // −1/(2 b_j²), cached by set_widths (0 on padding)
  bool uniform_ = false;              // every c_j = v_j·1 (set_centres decides)
  Padded v_ = Padded::Zero();         // v_j (0 on padding)
  Padded in_v_ = Padded::Zero();      // In·v_j
};

}  // namespace armctl
