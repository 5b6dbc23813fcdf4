// bench_presets.hpp — the presets group of armctl_bench: every controller and preset at
// N = 7 and the empty function (the floor), each timed per call hot, after a 1 ms sleep and
// after evicting L1 and L2 (see armctl_bench.cpp's header for the method).
#pragma once

#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

#include "armctl/armctl.hpp"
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

// hot: calls back to back (each bracketed by its own clock reads);
// sleep: before each call the thread sleeps to the next absolute 1 ms deadline
//        (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME), as examples/rt_loop lives;
// evict: before each call a buffer of twice the L2 size is written line by line, which
//        evicts L1 and L2 (this VM reports a 480 MB L3, too big to evict per call).
enum class Mode { hot, sleep, evict };
inline const char* mode_name(Mode m) {
  return m == Mode::hot ? "hot" : m == Mode::sleep ? "sleep" : "evict";
}

struct PresetResult {
  std::string label, mode;
  int nodes = 0;
  std::size_t object_bytes = 0;  // sizeof the controller (params + state + last output)
  std::vector<double> raw;       // per-call times (ns), pooled over rounds
  Stats s;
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
  std::vector<double> v(calls);
  (void)evict_buffer();  // allocated before the timed region
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const long long a0 = g_allocs.load();
  for (std::size_t s = 0; s < calls; ++s) {
    if (mode == Mode::sleep) {
      add_ns(next, 1000000L);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
      }
    } else if (mode == Mode::evict) {
      evict_caches();
    }
    const StepInput& x = in[j];
    const auto t0 = Clock::now();
    bad += c.step(x.t, x.q, x.qd, x.ref, dt, tau) != armctl::Status::ok;
    do_not_optimize(tau);
    const auto t1 = Clock::now();
    v[s] = ns_between(t0, t1);
    if (++j == K) j = 0;
  }
  PresetResult r;
  r.allocations = g_allocs.load() - a0;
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

inline std::string preset_json(const PresetResult& r) {
  return "{\"controller\": \"" + r.label + "\", \"mode\": \"" + r.mode +
         "\", \"nodes\": " + std::to_string(r.nodes) +
         ", \"object_bytes\": " + std::to_string(r.object_bytes) + ", \"single\": " +
         stats_json(r.s) + ", \"calls\": " + std::to_string(r.calls) +
         ", \"allocations\": " + std::to_string(r.allocations) + "}";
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
