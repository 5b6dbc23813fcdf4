// bench_presets.hpp — the presets group of armctl_bench: every controller and preset at
// N = 7 and the empty function (the floor), each timed per call hot (beside a busy loop of the
// step's median duration, the matched floor), after a 1 ms sleep, after a 1 ms sleep with a
// warm-up in the slack (armctl/warm_up.hpp) and after evicting L1 and L2 (see
// armctl_bench.cpp's header for the method).
#pragma once

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <string>
#include <vector>

#include "armctl/armctl.hpp"
#include "armctl/warm_up.hpp"
#include "bench_alloc.hpp"
#include "armctl/bench_inputs.hpp"
#include "bench_util.hpp"

namespace armctl_bench {
namespace presets {
using util::Clock;
using util::clobber;
using util::do_not_optimize;
using util::ns_between;
using util::num;
using util::Stats;
using util::stats_json;

// -------------------------------------------------------------------------------------------
// Every controller and preset at N = 7, hot and cold, against an empty function (the floor).
// -------------------------------------------------------------------------------------------

// The floor (armctl::timing::EmptyController): a call with the step's signature that only
// writes τ, not inlined; everything else (clock reads, input ring, scheduling) is the same as
// for the controllers, so a step's tail minus the floor's is the step's own share.
using armctl::timing::EmptyController;

// hot: calls back to back (each bracketed by its own clock reads), alternating with calls of
//      the matched floor (A B A B: both see the same interruptions);
// sleep: before each call the thread sleeps to the next absolute 1 ms deadline
//        (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME), as examples/rt_loop lives;
// sleep_warm: the same deadlines, but the thread sleeps to deadline − kWarmUpNs, runs
//        armctl::warm_up (a scratch copy stepped on the last sample; timed apart), spins on the
//        clock to the deadline and then times the step (examples/rt_loop's warm-up mode);
// sleep_data: as sleep_warm, but the warm-up only copies the live controller into the scratch
//        (its data lines come back, its code and the predictors stay cold): sleep − sleep_data
//        is what the data costs the cold step, sleep_data − sleep_warm what code, iTLB and
//        predictors cost;
// evict: before each call a buffer of twice the L2 size is written line by line, which
//        evicts L1 and L2 (this VM reports a 480 MB L3, too big to evict per call).
enum class Mode { hot, sleep, sleep_warm, sleep_data, evict };
inline const char* mode_name(Mode m) {
  return m == Mode::hot          ? "hot"
         : m == Mode::sleep      ? "sleep"
         : m == Mode::sleep_warm ? "sleep_warm"
         : m == Mode::sleep_data ? "sleep_data"
                                 : "evict";
}
inline bool warms(Mode m) { return m == Mode::sleep_warm || m == Mode::sleep_data; }

/// How long before the deadline the sleep_warm mode wakes up to warm up (examples/rt_loop's
/// default --warm-up-us).
inline constexpr long kWarmUpNs = 100000;

// The matched floor: `iters` dependent integer multiply-adds (an LCG step each, no memory
// traffic), not inlined. Calibrated to the step's median duration, it is a call as long as the
// step that does no work the step does: a step's tail minus its matched floor's tail is what
// the step adds beyond the interruptions any call of that length collects.
__attribute__((noinline)) inline std::uint64_t busy_loop(std::uint64_t iters,
                                                         std::uint64_t x) noexcept {
  for (std::uint64_t i = 0; i < iters; ++i) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    asm volatile("" : "+r"(x));
  }
  return x;
}

// Median of `n` individually bracketed calls of busy_loop(iters).
inline double busy_median_ns(std::uint64_t iters, std::size_t n) {
  std::vector<double> v(n);
  std::uint64_t x = 1;
  for (std::size_t s = 0; s < n; ++s) {
    const auto t0 = Clock::now();
    x = busy_loop(iters, x);
    const auto t1 = Clock::now();
    v[s] = ns_between(t0, t1);
  }
  do_not_optimize(x);
  return util::stats(std::move(v)).median;
}

// The iteration count whose bracketed median matches `target_ns` (a bracketed median too, so
// the clock reads cancel): slope from 0 and 256 iterations, then one correction.
inline std::uint64_t calibrate_busy(double target_ns) {
  const std::size_t n = 2000;
  const double b0 = busy_median_ns(0, n), b256 = busy_median_ns(256, n);
  const double per = std::max((b256 - b0) / 256.0, 1e-3);
  auto iters = [&](double ns) { return std::uint64_t(std::max(0.0, ns / per + 0.5)); };
  std::uint64_t k = iters(target_ns - b0);
  const double got = busy_median_ns(k, n);
  const double corrected = double(k) + (target_ns - got) / per;
  return std::uint64_t(std::max(0.0, corrected + 0.5));
}

struct PresetResult {
  std::string label, mode;
  int nodes = 0;
  std::size_t object_bytes = 0;  // sizeof the controller (params + state + last output)
  std::vector<double> raw;       // per-call times (ns), pooled over rounds
  Stats s;
  std::vector<double> matched_raw;   // hot: the matched floor's per-call times (ns)
  Stats matched;
  std::vector<long long> matched_iters;  // hot: busy_loop iterations, one per round
  std::vector<double> warm_raw;      // sleep_warm: the warm-up's per-call times (ns)
  Stats warm;
  long long allocations = 0, calls = 0;
};

inline std::vector<unsigned char>& evict_buffer() {
  static std::vector<unsigned char> buf = [] {
    long l2 = sysconf(_SC_LEVEL2_CACHE_SIZE);
    if (l2 <= 0) l2 = 2L << 20;
    return std::vector<unsigned char>(std::size_t(2 * l2), 1);
  }();
  return buf;
}

inline void evict_caches() {
  std::vector<unsigned char>& b = evict_buffer();
  for (std::size_t i = 0; i < b.size(); i += 64) b[i] = (unsigned char)(b[i] + 1);
  clobber();
}

using armctl::timing::add_ns;

template <class Ctrl>
PresetResult bench_preset(const std::vector<StepInput>& in, const Ctrl& proto, const char* label,
                          Mode mode, std::size_t calls) {
  Ctrl c = proto;
  armctl::Vec2 tau;
  const double dt = 1e-3;
  const std::size_t K = armctl_bench::kRing;
  std::size_t j = 0;
  long long bad = 0;
  for (std::size_t w = 0; w < 2000; ++w) {  // warm-up
    bad += c.step(in[j].t, in[j].q, in[j].qd, in[j].ref, dt, tau) != armctl::Status::ok;
    if (++j == K) j = 0;
  }
  std::uint64_t iters = 0;
  if (mode == Mode::hot) {  // calibrate the matched floor on this step's bracketed median
    std::vector<double> cal(4000);
    for (double& x : cal) {
      const auto t0 = Clock::now();
      bad += c.step(in[j].t, in[j].q, in[j].qd, in[j].ref, dt, tau) != armctl::Status::ok;
      do_not_optimize(tau);
      const auto t1 = Clock::now();
      x = ns_between(t0, t1);
      if (++j == K) j = 0;
    }
    iters = calibrate_busy(util::stats(std::move(cal)).median);
  }
  std::vector<double> v(calls), mv(mode == Mode::hot ? calls : 0),
      wv(warms(mode) ? calls : 0);
  Ctrl scratch = proto;  // the warm-up's scratch controller (configure time)
  std::size_t j_last = j;
  std::uint64_t bx = 1;
  (void)evict_buffer();  // allocated before the timed region
  timespec next{}, early{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const long long a0 = g_allocs.load();
  for (std::size_t s = 0; s < calls; ++s) {
    if (mode == Mode::sleep) {
      add_ns(next, 1000000L);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
      }
    } else if (warms(mode)) {
      add_ns(next, 1000000L - kWarmUpNs);
      early = next;
      add_ns(next, kWarmUpNs);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &early, nullptr) == EINTR) {
      }
      const StepInput& p = in[j_last];
      const auto w0 = Clock::now();
      if (mode == Mode::sleep_warm) {
        (void)armctl::warm_up(c, scratch, p.t, p.q, p.qd, p.ref, dt);
      } else {
        scratch = c;  // the data only
        do_not_optimize(scratch);
      }
      const auto w1 = Clock::now();
      wv[s] = ns_between(w0, w1);
      (void)armctl::timing::spin_until(next);
    } else if (mode == Mode::evict) {
      evict_caches();
    }
    const StepInput& x = in[j];
    const auto t0 = Clock::now();
    bad += c.step(x.t, x.q, x.qd, x.ref, dt, tau) != armctl::Status::ok;
    do_not_optimize(tau);
    const auto t1 = Clock::now();
    v[s] = ns_between(t0, t1);
    if (mode == Mode::hot) {  // B: the matched floor, right after A
      const auto b0 = Clock::now();
      bx = busy_loop(iters, bx);
      const auto b1 = Clock::now();
      mv[s] = ns_between(b0, b1);
    }
    j_last = j;
    if (++j == K) j = 0;
  }
  do_not_optimize(bx);
  PresetResult r;
  r.allocations = g_allocs.load() - a0;
  r.matched_raw = std::move(mv);
  r.warm_raw = std::move(wv);
  if (mode == Mode::hot) r.matched_iters.push_back((long long)iters);
  if (bad) {
    std::fprintf(stderr, "armctl_bench: preset %s: %lld steps failed\n", label, bad);
    std::exit(2);
  }
  r.label = label;
  r.mode = mode_name(mode);
  r.nodes = Ctrl::kNodes;
  r.object_bytes = sizeof(Ctrl);
  r.raw = std::move(v);
  r.calls = (long long)calls;
  return r;
}

// The presets, in a fixed order (the JSON and the report keep it). N = 7, paper gains unless
// named otherwise; the observer rows switch only the disturbance observer.
template <class F>
void for_each_preset(F&& f) {
  using armctl::FVParams;
  f(EmptyController{}, "empty");
  f(armctl::BacksteppingController<7>{}, "backstepping");
  f(armctl::FVController<7>{}, "fv");
  FVParams<7> obs{};
  obs.observer.enabled = true;
  f(armctl::FVController<7>(obs), "fv_observer");
  f(armctl::FVController<7>(FVParams<7>::hardened(1e-3)), "fv_hardened");
  FVParams<7> hno = FVParams<7>::hardened(1e-3);
  hno.observer.enabled = false;
  f(armctl::FVController<7>(hno), "fv_hardened_no_observer");
  armctl::BacksteppingParams<7> bobs{};
  bobs.observer.enabled = true;
  f(armctl::BacksteppingController<7>(bobs), "backstepping_observer");
  f(armctl::PDController{}, "pd");
  f(armctl::ComputedTorqueController{}, "computed_torque");
}

// Pools round `r` of a preset measurement into `acc` (same preset and mode).
inline void pool_preset(PresetResult& acc, PresetResult&& r) {
  acc.raw.insert(acc.raw.end(), r.raw.begin(), r.raw.end());
  acc.matched_raw.insert(acc.matched_raw.end(), r.matched_raw.begin(), r.matched_raw.end());
  acc.warm_raw.insert(acc.warm_raw.end(), r.warm_raw.begin(), r.warm_raw.end());
  acc.matched_iters.insert(acc.matched_iters.end(), r.matched_iters.begin(),
                           r.matched_iters.end());
  acc.allocations += r.allocations;
  acc.calls += r.calls;
}

// Statistics of the pooled samples (then frees them).
inline void finalize_preset(PresetResult& r) {
  r.s = util::stats(r.raw);
  if (!r.matched_raw.empty()) r.matched = util::stats(r.matched_raw);
  if (!r.warm_raw.empty()) r.warm = util::stats(r.warm_raw);
  std::vector<double>().swap(r.raw);
  std::vector<double>().swap(r.matched_raw);
  std::vector<double>().swap(r.warm_raw);
}

inline std::string preset_json(const PresetResult& r) {
  std::string s = "{\"controller\": \"" + r.label + "\", \"mode\": \"" + r.mode +
                  "\", \"nodes\": " + std::to_string(r.nodes) +
                  ", \"object_bytes\": " + std::to_string(r.object_bytes) + ", \"single\": " +
                  stats_json(r.s) + ", \"calls\": " + std::to_string(r.calls) +
                  ", \"allocations\": " + std::to_string(r.allocations);
  if (r.matched.n) {
    s += ", \"matched_floor\": " + stats_json(r.matched) + ", \"matched_floor_iterations\": [";
    for (std::size_t i = 0; i < r.matched_iters.size(); ++i)
      s += (i ? ", " : "") + std::to_string(r.matched_iters[i]);
    s += "]";
  }
  if (r.warm.n) {
    s += ", \"warm_up\": " + stats_json(r.warm) +
         ", \"warm_up_lead_ns\": " + std::to_string(kWarmUpNs);
  }
  return s + "}";
}

// --probe LABEL MODE COUNT: COUNT calls of one preset and nothing else (no timing output), for
// running under valgrind --tool=cachegrind: the difference to the `empty` preset's counts is
// the step's own instructions, cache misses and branch mispredictions per call.
int probe(const std::vector<StepInput>& in, const std::string& label, const std::string& mode,
          long count) {
  bool found = false;
  for_each_preset([&](const auto& proto, const char* name) {
    if (label != name) return;
    found = true;
    auto c = proto;
    armctl::Vec2 tau;
    std::size_t j = 0;
    for (long s = 0; s < count; ++s) {
      if (mode == "evict") evict_caches();
      c.step(in[j].t, in[j].q, in[j].qd, in[j].ref, 1e-3, tau);
      do_not_optimize(tau);
      if (++j == armctl_bench::kRing) j = 0;
    }
  });
  return found ? 0 : 1;
}

}  // namespace presets
}  // namespace armctl_bench
