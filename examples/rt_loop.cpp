// rt_loop — the hardened FV controller (or the backstepping controller) in a fixed-rate loop on
// the simulated plant, the way a 1 kHz joint controller runs it (docs/REALTIME.md, "Embedding").
//
//   rt_loop [--seconds N] [--rate HZ] [--controller fv|fv-paper|backstepping] [--no-rt]
//           [--no-floor] [--warm-up-us W]
//
// The loop sleeps to absolute deadlines with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME),
// runs under SCHED_FIFO and with mlockall(MCL_CURRENT | MCL_FUTURE) when the process is allowed
// to (it says so and carries on without them when not), reads the plant's state, calls the
// controller's step (timed), and advances the simulated plant by one period with τ held. After
// the run it prints the wake-up jitter (actual − deadline) and the step time as p50, p99,
// p99.9 and max, and the tracking error. Unless --no-floor, the same loop first runs an empty
// step (the floor: clock reads, wake-up and call with no work) for the same time, and the
// floor's jitter and step time are printed beside the controller's, with the step minus floor.
//
// Warm-up in the slack (armctl/warm_up.hpp; --warm-up-us W, default 100, 0 = off): the run's
// periods alternate in blocks of 250 between two modes, so both see the same machine for the
// same time. Plain: sleep to the deadline, read the measurement, step, apply. Warm-up: sleep to
// deadline − W, warm_up() (a scratch copy of the controller stepped on the last sample, result
// discarded), then spin on the clock until the deadline (spin, not sleep: a second sleep would
// let the CPU idle and cool the code again, which is what the warm-up undoes), then read the
// measurement, step, apply. Both modes' figures are printed, the warm-up's own cost too. The
// live controller is the same in both modes (warm_up only reads it), so the trajectory and the
// tracking error do not depend on W. Everything the loop touches is allocated before it.
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <armctl/armctl.hpp>
#include <armctl/timing.hpp>
#include <armctl/warm_up.hpp>

namespace {

constexpr int kNodes = 7;

double to_us(const timespec& a, const timespec& b) {  // a − b in microseconds
  return (double(a.tv_sec - b.tv_sec) * 1e9 + double(a.tv_nsec - b.tv_nsec)) * 1e-3;
}

using armctl::timing::add_ns;
using Quantiles = armctl::timing::Summary;  // p50 is its median

int usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s [--seconds N] [--rate HZ] [--controller fv|fv-paper|backstepping] "
               "[--no-rt] [--no-floor] [--warm-up-us W]\n",
               argv0);
  return 2;
}

// The floor (armctl::timing::EmptyController): the same loop runs it first, so the
// controller's figures can be read against what the clock reads, the wake-up and this machine
// cost on their own.
using armctl::timing::EmptyController;

// Periods per block of one mode (plain or warm-up); the modes alternate block by block.
constexpr long kBlock = 250;

// Per mode: [0] plain (sleep to the deadline), [1] warm-up in the slack.
struct LoopStats {
  Quantiles jitter[2], step[2], warm;
  long periods[2] = {0, 0};
  long warm_late = 0;  // warm-up periods in which the warm-up ended after the deadline
  long overruns = 0, failures = 0;
  double e_max[2] = {0.0, 0.0}, tau_max = 0.0;
  bool finite = true;
};

// Real-time setup: each part is optional, the loop runs either way.
void realtime_setup(bool want_rt) {
  // The vector kernels (armctl/simd_path.hpp) are chosen here, at configure time, so the first
  // step does not pay for the CPU query and the environment lookup.
  std::printf("vector kernels: %s\n", armctl::simd_path_name(armctl::simd_path()));
  if (want_rt) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      std::printf("mlockall: ok\n");
    } else {
      std::printf("mlockall: not permitted (%s); continuing without locked memory\n",
                  std::strerror(errno));
    }
    sched_param sp{};
    sp.sched_priority = std::min(80, sched_get_priority_max(SCHED_FIFO));
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      std::printf("SCHED_FIFO: ok (priority %d)\n", sp.sched_priority);
    } else {
      std::printf("SCHED_FIFO: not permitted (%s); continuing with the default scheduler\n",
                  std::strerror(errno));
    }
  } else {
    std::printf("real-time setup skipped (--no-rt)\n");
  }
}

// The loop, for any controller with step(t, q, qd, ref, dt, tau).
// warm_ns = W (0: plain mode only).
template <class Ctrl>
LoopStats run_loop(Ctrl& ctrl, double seconds, double rate, long warm_ns) {
  const double dt = 1.0 / rate;
  const long period_ns = std::lround(1e9 / rate);
  const long n = std::lround(seconds * rate);

  // Everything the loop writes is allocated (and touched) here.
  std::vector<double> lateness(std::size_t(n), 0.0), step_us(std::size_t(n), 0.0);
  std::vector<double> warm_us(std::size_t(n), 0.0);
  std::vector<char> warm_mode(std::size_t(n), 0);
  Ctrl scratch = ctrl;  // the warm-up's scratch controller, allocated at configure time
  long warm_late = 0;
  const armctl::ArmParams arm;
  const armctl::DisturbanceParams dist;
  const armctl::SinusoidReference reference;
  armctl::Vec2 q(0.3, 0.7), qd(0.0, 0.0), omega = dist.omega0, tau(0.0, 0.0);
  // The plant's integration step follows the rate (SimSettings' rule, docs/INTEGRATOR.md):
  // the fewest RK4 steps with h = dt/substeps <= 0.25 ms (4 at 1 kHz, 1 at 10 kHz), and the
  // exosystem's propagator e^{𝓜 h/2}, e^{𝓜 h} computed once, before the loop.
  const int substeps = armctl::substeps_for_rate(dt);
  const double h = dt / substeps;
  const auto exo = armctl::exo_propagator(dist, h);
  long failures = 0, overruns = 0;
  double e_max[2] = {0.0, 0.0}, tau_max = 0.0;

  // The last sample the controller was stepped with (what the warm-up replays).
  double t_last = 0.0;
  armctl::Vec2 q_last = q, qd_last = qd;
  armctl::ReferenceSample ref_last = reference.sample(0.0);

  timespec next{}, wake{}, t0{}, t1{}, early{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  add_ns(next, 10 * period_ns);  // start on a clean deadline
  for (long k = 0; k < n; ++k) {
    const bool warm = warm_ns > 0 && (k / kBlock) % 2 == 1;
    warm_mode[std::size_t(k)] = warm;
    if (warm) {
      // Sleep to deadline − W, warm up, spin to the deadline.
      early = next;
      add_ns(early, -warm_ns);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &early, nullptr) == EINTR) {
      }
      clock_gettime(CLOCK_MONOTONIC, &t0);
      (void)armctl::warm_up(ctrl, scratch, t_last, q_last, qd_last, ref_last, dt);
      clock_gettime(CLOCK_MONOTONIC, &t1);
      warm_us[std::size_t(k)] = to_us(t1, t0);
      if (to_us(t1, next) > 0.0) ++warm_late;
      wake = armctl::timing::spin_until(next);
    } else {
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
      }
      clock_gettime(CLOCK_MONOTONIC, &wake);
    }
    lateness[std::size_t(k)] = to_us(wake, next);

    const double t = double(k) * dt;
    const armctl::ReferenceSample ref = reference.sample(t);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    const armctl::Status st = ctrl.step(t, q, qd, ref, dt, tau);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    step_us[std::size_t(k)] = to_us(t1, t0);
    if (st != armctl::Status::ok) ++failures;  // τ is then the fault torque; keep going
    t_last = t;
    q_last = q;
    qd_last = qd;
    ref_last = ref;

    if (t >= 0.5 * seconds) {
      for (int i = 0; i < 2; ++i) e_max[i] = std::max(e_max[i], std::abs(q(i) - ref.xd(i)));
      tau_max = std::max(tau_max, tau.cwiseAbs().maxCoeff());
    }
    // The "hardware": the simulated plant over one period with τ held.
    for (int i = 0; i < substeps; ++i) armctl::rk4_step(arm, dist, exo, t + i * h, h, tau, q, qd, omega);

    add_ns(next, period_ns);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (to_us(t1, next) > 0.0) ++overruns;  // the next deadline has already passed
  }

  LoopStats r;
  std::vector<double> lat[2], stp[2], wrm;  // split by mode (after the loop: allocates)
  for (long k = 0; k < n; ++k) {
    const int m = warm_mode[std::size_t(k)];
    lat[m].push_back(lateness[std::size_t(k)]);
    stp[m].push_back(step_us[std::size_t(k)]);
    if (m) wrm.push_back(warm_us[std::size_t(k)]);
  }
  for (int m = 0; m < 2; ++m) {
    r.jitter[m] = armctl::timing::summarize(lat[m]);
    r.step[m] = armctl::timing::summarize(stp[m]);
    r.periods[m] = long(stp[m].size());
  }
  r.warm = armctl::timing::summarize(wrm);
  r.warm_late = warm_late;
  r.overruns = overruns;
  r.failures = failures;
  r.e_max[0] = e_max[0];
  r.e_max[1] = e_max[1];
  r.tau_max = tau_max;
  r.finite = std::isfinite(q(0)) && std::isfinite(q(1));
  return r;
}

void print_quantiles(const char* what, const Quantiles& a, int digits) {
  std::printf("%s us: p50 %.*f p99 %.*f p99.9 %.*f max %.*f\n", what, digits, a.median, digits,
              a.p99, digits, a.p999, digits, a.max);
}

Quantiles minus(const Quantiles& a, const Quantiles& b) {
  Quantiles d;
  d.median = a.median - b.median;
  d.p99 = a.p99 - b.p99;
  d.p999 = a.p999 - b.p999;
  d.max = a.max - b.max;
  return d;
}

// Runs the floor (the empty step) and then the controller through the same loop (both with the
// same alternation of plain and warm-up blocks), and prints both, and the controller's step
// quantiles minus the floor's, per mode. The plain mode's lines come first and keep their
// names; the warm-up mode's lines are prefixed "warm-up mode: ".
template <class Ctrl>
int run(Ctrl& ctrl, const char* name, double seconds, double rate, bool want_rt, bool floor,
        long warm_ns) {
  realtime_setup(want_rt);
  LoopStats f;
  if (floor) {
    EmptyController empty;
    f = run_loop(empty, seconds, rate, warm_ns);
  }
  const LoopStats r = run_loop(ctrl, seconds, rate, warm_ns);
  std::printf("controller: %s, rate %.0f Hz, %ld periods\n", name, rate,
              std::lround(seconds * rate));
  const bool warm = warm_ns > 0 && r.periods[1] > 0;  // (runs under 250 periods: plain only)
  if (warm) {
    std::printf("warm-up: %.1f us before the deadline, then spin to it; plain and warm-up "
                "blocks of %ld periods alternate (%ld plain, %ld warm-up periods)\n",
                double(warm_ns) * 1e-3, kBlock, r.periods[0], r.periods[1]);
  } else if (warm_ns > 0) {
    std::printf("warm-up: %.1f us, but the run is shorter than two blocks of %ld periods: "
                "plain mode only\n", double(warm_ns) * 1e-3, kBlock);
  } else {
    std::printf("warm-up: off\n");
  }
  for (int m = 0; m < (warm ? 2 : 1); ++m) {
    const std::string p = m ? "warm-up mode: " : "";
    print_quantiles((p + "period jitter (wake-up - deadline)").c_str(), r.jitter[m], 2);
    print_quantiles((p + "step time").c_str(), r.step[m], 3);
    if (floor) {
      print_quantiles((p + "floor: period jitter with the empty step").c_str(), f.jitter[m], 2);
      print_quantiles((p + "floor: empty step time").c_str(), f.step[m], 3);
      print_quantiles((p + "step time minus floor").c_str(), minus(r.step[m], f.step[m]), 3);
    }
  }
  if (warm) {
    print_quantiles("warm-up mode: warm-up cost", r.warm, 3);
    std::printf("warm-up mode: warm-up ended after the deadline in %ld of %ld periods\n",
                r.warm_late, r.periods[1]);
  }
  std::printf("overruns: %ld, failed steps: %ld\n", r.overruns, r.failures);
  std::printf("max |e| over the second half (rad): %.5f %.5f; max |tau| (N m): %.2f\n",
              r.e_max[0], r.e_max[1], r.tau_max);
  std::printf("result: %s\n", r.finite && r.failures == 0 ? "ok" : "FAILED");
  return r.finite && r.failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 5.0, rate = 1000.0;
  std::string controller = "fv";
  bool want_rt = true, floor = true;
  // 100 us: W must cover the warm-up's own cold cost (~1.5-2.5 us) plus the sleep's wake-up
  // lateness, whose p99 under SCHED_FIFO on the development VM is ~100 us (p50 30-40 us); at
  // 1 kHz it spends up to 10 % of a core spinning. A PREEMPT_RT machine with isolated cores,
  // where the lateness is a few tens of us at most, can use less.
  double warm_us = 100.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (a == "--rate" && i + 1 < argc) {
      rate = std::atof(argv[++i]);
    } else if (a == "--controller" && i + 1 < argc) {
      controller = argv[++i];
    } else if (a == "--no-rt") {
      want_rt = false;
    } else if (a == "--no-floor") {
      floor = false;
    } else if (a == "--warm-up-us" && i + 1 < argc) {
      warm_us = std::atof(argv[++i]);
    } else {
      return usage(argv[0]);
    }
  }
  if (!(seconds > 0.0 && seconds < 1e6 && rate >= 1.0 && rate <= 1e5)) return usage(argv[0]);
  if (!(warm_us >= 0.0 && warm_us * 1e-6 < 0.5 / rate)) {
    std::fprintf(stderr, "--warm-up-us: must be >= 0 and below half the period\n");
    return 2;
  }
  const long warm_ns = std::lround(warm_us * 1e3);

  armctl::SafetyParams safety;  // actuator limits and sane measurement ranges
  safety.tau_max = armctl::Vec2::Constant(50.0);
  safety.q_min = armctl::Vec2::Constant(-4.0);
  safety.q_max = armctl::Vec2::Constant(4.0);
  safety.qd_max = armctl::Vec2::Constant(50.0);
  safety.fault_torque = armctl::FaultTorque::last_good;
  if (controller == "fv" || controller == "fv-paper") {
    armctl::FVParams<kNodes> p =
        controller == "fv" ? armctl::FVParams<kNodes>::hardened(1.0 / rate) : armctl::FVParams<kNodes>{};
    p.safety = safety;
    armctl::FVController<kNodes> c(p);
    return run(c, controller == "fv" ? "FV, hardened preset" : "FV as in the paper", seconds, rate,
               want_rt, floor, warm_ns);
  }
  if (controller == "backstepping") {
    armctl::BacksteppingParams<kNodes> p;
    p.safety = safety;
    armctl::BacksteppingController<kNodes> c(p);
    return run(c, "backstepping", seconds, rate, want_rt, floor, warm_ns);
  }
  return usage(argv[0]);
}
