// armctl/spline_trajectory.hpp — a cubic spline of NJ joints through timed waypoints
// (t_k, y_k), k = 0..K, t_k strictly increasing: C² (position, velocity and acceleration
// continuous at the knots).
//
// On [t_k, t_{k+1}], h_k = t_{k+1} − t_k, with the second derivatives M_k = S''(t_k) (the
// "moments"; de Boor, A Practical Guide to Splines, ch. IV):
//   S(t)   = M_k (t_{k+1} − t)³/(6h_k) + M_{k+1} (t − t_k)³/(6h_k)
//            + (y_k/h_k − M_k h_k/6)(t_{k+1} − t) + (y_{k+1}/h_k − M_{k+1} h_k/6)(t − t_k)    (S1)
//   S'(t)  = −M_k (t_{k+1} − t)²/(2h_k) + M_{k+1} (t − t_k)²/(2h_k)
//            + (y_{k+1} − y_k)/h_k − (M_{k+1} − M_k) h_k/6                                  (S2)
//   S''(t) = M_k (t_{k+1} − t)/h_k + M_{k+1} (t − t_k)/h_k                                  (S3)
// Continuity of S' at the interior knots gives, for k = 1..K−1,
//   h_{k−1} M_{k−1} + 2(h_{k−1} + h_k) M_k + h_k M_{k+1} = 6(δ_k − δ_{k−1}),
//   δ_k = (y_{k+1} − y_k)/h_k,                                                                (S4)
// closed by the boundary condition: clamped (S'(t_0) = S'(t_K) = 0, the default)
//   2h_0 M_0 + h_0 M_1 = 6δ_0,   h_{K−1} M_{K−1} + 2h_{K−1} M_K = −6δ_{K−1},                  (S5)
// or natural (M_0 = M_K = 0).                                                                (S6)
// The tridiagonal, diagonally dominant system (S4)–(S6) is solved once per build (Thomas
// algorithm, all joints at once). Outside [t_0, t_K] the spline holds y_0 or y_K with zero
// velocity and acceleration.
//
// Real-time contract: build() allocates and validates (configure time); sample() is noexcept
// and allocation-free (a binary search of the interval and (S1)–(S3)). A built spline is
// immutable; copying it copies its storage (allocates).
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "armctl/reference_sample.hpp"

namespace armctl {

/// The end conditions of a spline: clamped (zero end velocities, (S5)) or natural (zero end
/// accelerations, (S6)).
enum class SplineBoundary : int { clamped = 0, natural = 1 };

/// Cubic spline through K + 1 >= 2 waypoints of NJ joints.
template <int NJ>
class SplineTrajectory {
 public:
  static constexpr int kDof = NJ;
  using VecN = Eigen::Matrix<double, NJ, 1>;

  /// Builds the spline through `count` waypoints: times[k] (s, strictly increasing) and
  /// positions[k * NJ + j] (rad; row k is waypoint k, row-major count × NJ). On a problem,
  /// returns no spline and sets *problem (if given) to a message naming the waypoint, e.g.
  /// "waypoint 3: time 0.2 is not after waypoint 2's time 0.4" or "waypoint 1: q[4] is NaN".
  static std::optional<SplineTrajectory> build(const double* times, const double* positions,
                                               int count,
                                               SplineBoundary boundary = SplineBoundary::clamped,
                                               std::string* problem = nullptr) {
    std::string why = validate(times, positions, count);
    if (why.empty() && boundary != SplineBoundary::clamped &&
        boundary != SplineBoundary::natural) {
      why = "boundary: expected clamped or natural";
    }
    if (!why.empty()) {
      if (problem != nullptr) *problem = why;
      return std::nullopt;
    }
    if (problem != nullptr) problem->clear();
    SplineTrajectory s;
    s.boundary_ = boundary;
    s.t_.assign(times, times + count);
    s.y_.assign(positions, positions + static_cast<std::size_t>(count) * NJ);
    s.solve_moments();
    return s;
  }

  /// As above, from a vector of times (K + 1) and a vector of positions ((K + 1) × NJ,
  /// row-major); a size mismatch is a problem too.
  static std::optional<SplineTrajectory> build(const std::vector<double>& times,
                                               const std::vector<double>& positions,
                                               SplineBoundary boundary = SplineBoundary::clamped,
                                               std::string* problem = nullptr) {
    if (positions.size() != times.size() * NJ) {
      if (problem != nullptr) {
        *problem = "positions: expected " + std::to_string(times.size()) + " x " +
                   std::to_string(NJ) + " values (one row per waypoint), got " +
                   std::to_string(positions.size());
      }
      return std::nullopt;
    }
    return build(times.data(), positions.data(), static_cast<int>(times.size()), boundary,
                 problem);
  }

  /// Empty when the waypoints are usable, else the first problem in waypoint order.
  static std::string validate(const double* times, const double* positions, int count) {
    if (count < 2) {
      return "a spline needs at least 2 waypoints, got " + std::to_string(count < 0 ? 0 : count);
    }
    for (int k = 0; k < count; ++k) {
      const std::string wp = "waypoint " + std::to_string(k) + ": ";
      if (!std::isfinite(times[k])) return wp + "time is " + detail::shortest_text(times[k]);
      if (k > 0 && !(times[k] > times[k - 1])) {
        return wp + "time " + detail::shortest_text(times[k]) + " is not after waypoint " +
               std::to_string(k - 1) + "'s time " + detail::shortest_text(times[k - 1]);
      }
      for (int j = 0; j < NJ; ++j) {
        const double v = positions[static_cast<std::size_t>(k) * NJ + j];
        if (!std::isfinite(v)) {
          return wp + "q[" + std::to_string(j) + "] is " + detail::shortest_text(v);
        }
      }
    }
    return {};
  }

  int waypoint_count() const noexcept { return static_cast<int>(t_.size()); }
  SplineBoundary boundary() const noexcept { return boundary_; }
  double start_time() const noexcept { return t_.front(); }
  double end_time() const noexcept { return t_.back(); }
  /// Time of waypoint k (s), 0 <= k < waypoint_count().
  double time(int k) const noexcept { return t_[k]; }
  /// Position of waypoint k (rad, NJ).
  VecN position(int k) const noexcept { return row(y_, k); }
  /// Second derivative S''(t_k) of the spline at waypoint k (rad/s², NJ): the moments M_k.
  VecN moment(int k) const noexcept { return row(m_, k); }

  /// The sample at time t (s): (S1)–(S3) on the interval holding t, found by binary search;
  /// the end positions held outside [t_0, t_K]. No allocation, never throws; a NaN t gives a
  /// NaN sample (the controller refuses it with Status::non_finite_input).
  ReferenceSampleT<NJ> sample(double t) const noexcept {
    if (std::isnan(t)) return detail::nan_sample<NJ>();
    ReferenceSampleT<NJ> r;
    const int K = waypoint_count() - 1;
    if (t < t_[0]) {
      r.xd = row(y_, 0);
      return r;
    }
    if (t > t_[K]) {
      r.xd = row(y_, K);
      return r;
    }
    // first knot after t, minus one: t_k <= t < t_{k+1}; t = t_K falls in the last interval
    int k = static_cast<int>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    k = std::min(std::max(k, 0), K - 1);
    const double h = t_[k + 1] - t_[k];
    const double a = t_[k + 1] - t, b = t - t_[k];
    const double* y0 = &y_[static_cast<std::size_t>(k) * NJ];
    const double* y1 = y0 + NJ;
    const double* m0 = &m_[static_cast<std::size_t>(k) * NJ];
    const double* m1 = m0 + NJ;
    for (int j = 0; j < NJ; ++j) {
      r.xd(j) = (m0[j] * a * a * a + m1[j] * b * b * b) / (6.0 * h) +
                (y0[j] / h - m0[j] * h / 6.0) * a + (y1[j] / h - m1[j] * h / 6.0) * b;  // (S1)
      r.xd_dot(j) = (m1[j] * b * b - m0[j] * a * a) / (2.0 * h) + (y1[j] - y0[j]) / h -
                    (m1[j] - m0[j]) * h / 6.0;                                           // (S2)
      r.xd_ddot(j) = (m0[j] * a + m1[j] * b) / h;                                        // (S3)
    }
    return r;
  }

 private:
  SplineTrajectory() = default;

  static VecN row(const std::vector<double>& v, int k) noexcept {
    return Eigen::Map<const VecN>(&v[static_cast<std::size_t>(k) * NJ]);
  }

  // (S4)–(S6) by the Thomas algorithm, every joint's right-hand side at once.
  void solve_moments() {
    const int n = waypoint_count(), K = n - 1;
    std::vector<double> sub(n, 0.0), diag(n, 1.0), sup(n, 0.0);
    m_.assign(static_cast<std::size_t>(n) * NJ, 0.0);  // the right-hand sides, then M
    auto at = [](std::vector<double>& v, int k, int j) -> double& {
      return v[static_cast<std::size_t>(k) * NJ + j];
    };
    auto delta = [&](int k, int j) {
      return (at(y_, k + 1, j) - at(y_, k, j)) / (t_[k + 1] - t_[k]);
    };
    for (int k = 1; k < K; ++k) {  // (S4)
      const double h0 = t_[k] - t_[k - 1], h1 = t_[k + 1] - t_[k];
      sub[k] = h0;
      diag[k] = 2.0 * (h0 + h1);
      sup[k] = h1;
      for (int j = 0; j < NJ; ++j) at(m_, k, j) = 6.0 * (delta(k, j) - delta(k - 1, j));
    }
    if (boundary_ == SplineBoundary::clamped) {  // (S5)
      const double h0 = t_[1] - t_[0], hK = t_[K] - t_[K - 1];
      diag[0] = 2.0 * h0;
      sup[0] = h0;
      sub[K] = hK;
      diag[K] = 2.0 * hK;
      for (int j = 0; j < NJ; ++j) {
        at(m_, 0, j) = 6.0 * delta(0, j);
        at(m_, K, j) = -6.0 * delta(K - 1, j);
      }
    }  // natural (S6): rows 0 and K read M = 0 (diag 1, right-hand side 0)
    for (int k = 1; k < n; ++k) {  // forward elimination
      const double w = sub[k] / diag[k - 1];
      diag[k] -= w * sup[k - 1];
      for (int j = 0; j < NJ; ++j) at(m_, k, j) -= w * at(m_, k - 1, j);
    }
    for (int k = n - 1; k >= 0; --k) {  // back substitution
      for (int j = 0; j < NJ; ++j) {
        double& x = at(m_, k, j);
        if (k < n - 1) x -= sup[k] * at(m_, k + 1, j);
        x /= diag[k];
      }
    }
  }

  SplineBoundary boundary_ = SplineBoundary::clamped;
  std::vector<double> t_;  ///< knot times t_k (K + 1)
  std::vector<double> y_;  ///< waypoint positions y_k, row-major (K + 1) × NJ
  std::vector<double> m_;  ///< moments M_k = S''(t_k), row-major (K + 1) × NJ
};

/// The sample of the spline at time t (s), the free function every trajectory type has.
template <int NJ>
inline ReferenceSampleT<NJ> sample(const SplineTrajectory<NJ>& s, double t) noexcept {
  return s.sample(t);
}

}  // namespace armctl
