// bench_util.hpp — timing helpers of armctl_bench: the clock, optimisation barriers, the
// statistics of a sample set (armctl/timing.hpp) and their JSON form.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "armctl/timing.hpp"

namespace armctl_bench {
namespace util {

using Clock = std::chrono::steady_clock;

// Keeps a value alive and opaque to the optimiser (the idiom of Google Benchmark).
template <class T>
inline void do_not_optimize(const T& v) {
  asm volatile("" : : "r,m"(v) : "memory");
}
inline void clobber() { asm volatile("" : : : "memory"); }

inline double ns_between(Clock::time_point a, Clock::time_point b) {
  return double(std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count());
}

using Stats = armctl::timing::Summary;
inline Stats stats(std::vector<double> v) { return armctl::timing::summarize(std::move(v)); }

inline std::string num(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

inline std::string stats_json(const Stats& s) {
  return "{\"median_ns\": " + num(s.median) + ", \"p99_ns\": " + num(s.p99) +
         ", \"p9999_ns\": " + num(s.p9999) + ", \"min_ns\": " + num(s.min) +
         ", \"max_ns\": " + num(s.max) + ", \"mean_ns\": " + num(s.mean) +
         ", \"samples\": " + std::to_string(s.n) + "}";
}

}  // namespace util
}  // namespace armctl_bench
