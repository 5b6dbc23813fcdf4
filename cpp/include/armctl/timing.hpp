// armctl/timing.hpp — helpers for programs that time a control loop: the empty step that
// measures the floor of a timing harness, absolute-deadline arithmetic and the quantiles of
// the measured times. Used by examples/rt_loop and the benchmark; not part of the control
// path (summarize() sorts a copy of its samples, so it allocates: call it after the loop).
#pragma once

#include <time.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "armctl/trajectory.hpp"
#include "armctl/types.hpp"

namespace armctl {
namespace timing {

/// The floor: a call with a controller step's signature that does nothing but write τ = 0.
/// Not inlined, so a harness pays a real call; timed through the same loop as a controller,
/// its figures are what the clock reads, the wake-up and the machine cost on their own.
struct EmptyController {
  static constexpr int kNodes = 0;
  __attribute__((noinline)) Status step(double, const Vec2&, const Vec2&, const ReferenceSample&,
                                        double, Vec2& tau) noexcept {
    tau.setZero();
    asm volatile("" : : : "memory");
    return Status::ok;
  }
};

/// t += ns for a CLOCK_MONOTONIC deadline (ns of either sign; tv_nsec kept in [0, 1e9)).
inline void add_ns(timespec& t, long ns) noexcept {
  t.tv_nsec += ns;
  while (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
  while (t.tv_nsec < 0) {
    t.tv_nsec += 1000000000L;
    --t.tv_sec;
  }
}

/// Busy-waits on CLOCK_MONOTONIC until `deadline` and returns the first reading at or after
/// it (a wait that keeps the CPU busy, unlike a sleep, so its caches and predictors stay warm:
/// the end of a warm-up in the slack, armctl/warm_up.hpp).
inline timespec spin_until(const timespec& deadline) noexcept {
  timespec now{};
  do {
    clock_gettime(CLOCK_MONOTONIC, &now);
  } while (now.tv_sec < deadline.tv_sec ||
           (now.tv_sec == deadline.tv_sec && now.tv_nsec < deadline.tv_nsec));
  return now;
}

/// Summary statistics of a set of measured times (any unit; the samples' own).
struct Summary {
  double median = 0, p99 = 0, p999 = 0, p9999 = 0, min = 0, max = 0, mean = 0;
  std::size_t n = 0;
};

/// The quantiles of `v` by linear interpolation between order statistics (the p-quantile
/// of n sorted samples sits at index p (n − 1)), with min, max and mean. Empty input: zeros.
inline Summary summarize(std::vector<double> v) {
  Summary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double p) {
    const double idx = p * double(v.size() - 1);
    const std::size_t i = std::size_t(idx);
    const double f = idx - double(i);
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
  };
  s.n = v.size();
  s.median = q(0.5);
  s.p99 = q(0.99);
  s.p999 = q(0.999);
  s.p9999 = q(0.9999);
  s.min = v.front();
  s.max = v.back();
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  return s;
}

}  // namespace timing
}  // namespace armctl
