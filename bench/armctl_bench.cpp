// armctl_bench — the C++ benchmark of the armctl core.
//
//   armctl_bench [--quick] [--presets-only] [--json PATH] [--probe PRESET hot|evict COUNT]
//
// Times, on the fixed input sequence of bench_inputs.hpp:
//   model      M, C, G of the true arm (trig included)
//   rbf        S(x) for In = 8 (backstepping) and In = 4 (FV), N = 7, 16, 32, 64, 128
//   step       one backstepping step and one FV step, same N
//   loop       a whole closed loop (simulate_into, 20 s at 1 kHz, 4 RK4 substeps) per controller
//   presets    every controller and preset at N = 7 (backstepping, FV, FV + observer, hardened
//              FV with and without its observer, backstepping + observer, PD, computed torque)
//              and an empty function through the same harness (the floor), each timed per call
//              hot (back to back, alternating with a busy loop of the step's median duration:
//              the matched floor) and cold (after a 1 ms sleep as in examples/rt_loop, after
//              the same sleep with a warm-up in the slack or with its copy alone, or after
//              evicting L1 and L2);
//              --presets-only runs this group alone
// and counts heap allocations (a replaced global operator new) inside every timed region.
//
// Method. A steady_clock read costs ~15-30 ns, comparable to what is timed, so two estimators:
//   batch   each sample times B consecutive calls with two clock reads and divides by B: the
//           clock's cost is B times smaller than a call; median, p99, p99.99 are of these
//           per-call means (the median is the figure to quote);
//   single  each call bracketed by its own two clock reads (10^6 calls for the steps in full
//           mode): the distribution's tail (p99, p99.99, max) is the honest per-call worst
//           case. These samples include one clock overhead, reported as `clock_overhead_ns`
//           (median of empty brackets), and are not corrected for it — an upper bound.
// Rounds: the whole set of measurements runs 5 times round-robin and each measurement's samples
// are pooled over the rounds (the per-round medians are reported too), so a burst of load on a
// shared machine spoils a fifth of every measurement rather than all of one.
// Warm-up before every measurement (caches, branch predictors, frequency). Results are JSON
// (stdout, or --json PATH), read by bench/make_report.py.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "armctl/armctl.hpp"
#include "armctl/bench_inputs.hpp"
#include "armctl/timing.hpp"

#include "bench_alloc.hpp"
#include "bench_presets.hpp"

namespace {

using armctl_bench::StepInput;
using namespace armctl_bench::util;  // NOLINT: this file only

// Every measurement runs in `rounds` rounds, round-robin over all measurements, and the
// samples of all rounds are pooled: a burst of load from other processes then hits a part of
// every measurement's samples instead of the whole of one measurement.
struct Config {
  bool quick = false;
  int rounds = 5;                     // rounds over the whole set of measurements
  std::size_t batch_samples = 4000;   // batch estimator: samples per measurement per round
  int batch = 16;                     // calls per batch sample
  std::size_t single_calls = 200000;  // single estimator (steps): timed calls per round
  int loop_repeats = 3;               // closed-loop runs per round
  double loop_duration = 20.0;
  std::size_t preset_hot = 100000;   // presets, hot mode: timed calls per round
  std::size_t preset_sleep = 1000;   // presets, sleep mode: timed calls per round (1 ms each)
  std::size_t preset_evict = 1000;   // presets, evict mode: timed calls per round
  bool presets_only = false;         // --presets-only: skip the model/RBF/step/loop groups
};

struct Measurement {
  std::string group, name, controller;
  int nodes = 0, inputs = 0;
  Stats batch, single;
  bool has_single = false;
  long long allocations = 0;
  long long calls = 0;
  std::vector<double> batch_raw, single_raw;  // pooled over rounds
  std::vector<double> round_medians;          // batch median of each round
};

// Pools the samples of round `r` (same measurement) into `acc`.
void pool(Measurement& acc, Measurement&& r) {
  acc.batch_raw.insert(acc.batch_raw.end(), r.batch_raw.begin(), r.batch_raw.end());
  acc.single_raw.insert(acc.single_raw.end(), r.single_raw.begin(), r.single_raw.end());
  acc.round_medians.insert(acc.round_medians.end(), r.round_medians.begin(),
                           r.round_medians.end());
  acc.allocations += r.allocations;
  acc.calls += r.calls;
}

void finalize(Measurement& m) {
  m.batch = stats(m.batch_raw);
  if (m.has_single) m.single = stats(m.single_raw);
  std::vector<double>().swap(m.batch_raw);
  std::vector<double>().swap(m.single_raw);
}

// Times f(i) (i = index of the input) with the batch estimator, then optionally the single one.
template <class F>
Measurement measure(const Config& cfg, F&& f, bool single) {
  Measurement m;
  const std::size_t K = armctl_bench::kRing;
  std::size_t j = 0;
  for (std::size_t w = 0; w < 20000; ++w) {  // warm-up
    f(j);
    if (++j == K) j = 0;
  }
  std::vector<double> bs(cfg.batch_samples), ss(single ? cfg.single_calls : 0);
  const long long a0 = g_allocs.load();
  for (std::size_t s = 0; s < cfg.batch_samples; ++s) {
    const auto t0 = Clock::now();
    for (int b = 0; b < cfg.batch; ++b) {
      f(j);
      if (++j == K) j = 0;
    }
    const auto t1 = Clock::now();
    bs[s] = ns_between(t0, t1) / cfg.batch;
  }
  for (std::size_t s = 0; s < ss.size(); ++s) {
    const auto t0 = Clock::now();
    f(j);
    const auto t1 = Clock::now();
    ss[s] = ns_between(t0, t1);
    if (++j == K) j = 0;
  }
  m.allocations = g_allocs.load() - a0;
  m.calls = (long long)(cfg.batch_samples * cfg.batch + ss.size());
  m.round_medians.push_back(stats(bs).median);
  m.batch_raw = std::move(bs);
  m.single_raw = std::move(ss);
  m.has_single = single;
  return m;
}

// The 1, 5 and 15 min load averages as a JSON array (from /proc/loadavg; empty elsewhere).
std::string loadavg_json() {
  std::ifstream f("/proc/loadavg");
  double a = 0, b = 0, c = 0;
  if (!(f >> a >> b >> c)) return "[]";
  return "[" + num(a) + ", " + num(b) + ", " + num(c) + "]";
}

double clock_overhead_ns() {
  std::vector<double> v(200000);
  for (auto& x : v) {
    const auto t0 = Clock::now();
    clobber();
    const auto t1 = Clock::now();
    x = ns_between(t0, t1);
  }
  return stats(v).median;
}

template <int N, int In>
Measurement bench_rbf(const Config& cfg, const std::vector<StepInput>& in, bool general = false) {
  armctl::RbfNetwork<N, In> net{};
  if (general) {  // centres whose coordinates differ: the general distance path
    typename armctl::RbfNetwork<N, In>::Centres c = net.centres();
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < In; ++i) c(i, j) += 0.01 * double(i + 1);
    net.set_centres(c);
  }
  std::vector<Eigen::Matrix<double, In, 1>> xs(in.size());
  for (std::size_t k = 0; k < in.size(); ++k) {
    // In = 4: x = [q, q̇] (FV); In = 8: Z = [q, q̇, α, α̇] with α from (7) at r1 = 10.
    Eigen::Matrix<double, 8, 1> z;
    const double k1 = 10.5;
    const armctl::Vec2 a = in[k].ref.xd_dot - k1 * (in[k].q - in[k].ref.xd);
    const armctl::Vec2 ad = in[k].ref.xd_ddot - k1 * (in[k].qd - in[k].ref.xd_dot);
    z << in[k].q, in[k].qd, a, ad;
    xs[k] = z.template head<In>();
  }
  Measurement m = measure(
      cfg,
      [&](std::size_t i) {
        const auto s = net.evaluate(xs[i]);
        do_not_optimize(s);
      },
      false);
  m.group = "rbf";
  m.name = "rbf_In" + std::to_string(In) + "_N" + std::to_string(N) + (general ? "_general" : "");
  m.controller = general ? "general" : "uniform";  // centre layout (JSON field "centres")
  m.nodes = N;
  m.inputs = In;
  return m;
}

template <class Ctrl>
Measurement bench_step(const Config& cfg, const std::vector<StepInput>& in, const char* label) {
  Ctrl c{};
  armctl::Vec2 tau;
  const double dt = 1e-3;
  long long bad = 0;
  Measurement m = measure(
      cfg,
      [&](std::size_t i) {
        const StepInput& x = in[i];
        bad += c.step(x.t, x.q, x.qd, x.ref, dt, tau) != armctl::Status::ok;
        do_not_optimize(tau);
      },
      true);
  if (bad) {
    std::fprintf(stderr, "armctl_bench: %s N=%d: %lld steps failed\n", label, Ctrl::kNodes, bad);
    std::exit(2);
  }
  m.group = "step";
  m.controller = label;
  m.name = std::string(label) + "_step_N" + std::to_string(Ctrl::kNodes);
  m.nodes = Ctrl::kNodes;
  return m;
}

struct LoopResult {
  std::string controller, record;  // record: "all" (every signal) or "q,tau"
  int nodes;
  std::vector<double> ms_raw;  // whole-loop wall times (ms), pooled over rounds
  Stats ms;                    // their statistics (in ms, despite the field names)
  long long allocations;
  long long periods;
  std::string status;
};

// One closed loop (simulate_into, cfg.loop_duration at 1 kHz, 4 RK4 substeps), recording every
// signal (record_all) or only q and τ (what the Numba loop of bench_python.py logs: f, μ and
// the internals are then not computed). With the ZeroController (τ = 0, no work) the q,τ loop
// is the plant alone: RK4 and the loop's own bookkeeping, the floor of the other rows.
struct ZeroLoopController : armctl::ZeroController {  // τ = 0; kNodes for the JSON
  static constexpr int kNodes = 0;
};

template <class Ctrl>
LoopResult bench_loop(const Config& cfg, const char* label, bool record_all) {
  armctl::SimSettings set;
  set.duration = cfg.loop_duration;
  const std::int64_t rows = armctl::n_periods(set) + 1;
  constexpr int K = Ctrl::Output::kInternals;
  std::vector<double> buf(std::size_t(rows) * (1 + 2 * 10 + K));
  double* p = buf.data();
  armctl::SimOutputView v;
  using M2 = armctl::SimOutputView::Map2;
  if (record_all) {
    new (&v.t) armctl::SimOutputView::MapV(p, rows);
    p += rows;
    for (M2* mp : {&v.q, &v.qd, &v.omega, &v.xd, &v.xd_dot, &v.xd_ddot, &v.tau, &v.f, &v.mu}) {
      new (mp) M2(p, rows, 2);
      p += 2 * rows;
    }
    new (&v.internals) armctl::SimOutputView::MapX(p, rows, K);
  } else {
    new (&v.q) M2(p, rows, 2);
    new (&v.tau) M2(p + 2 * rows, rows, 2);
  }
  const armctl::ArmParams arm{};
  const armctl::DisturbanceParams dist{};
  const armctl::SinusoidReference ref{};
  std::vector<double> ms;
  armctl::SimStatus st;
  long long allocs = 0;
  for (int r = -1; r < cfg.loop_repeats; ++r) {  // r = −1: warm-up run
    Ctrl c;  // the default parameters (default-initialised: Controller's constructor is explicit)
    const long long a0 = g_allocs.load();
    const auto t0 = Clock::now();
    st = armctl::simulate_into(arm, dist, ref, c, set, v);
    const auto t1 = Clock::now();
    do_not_optimize(buf[std::size_t(rows) - 1]);
    if (r >= 0) {
      allocs += g_allocs.load() - a0;
      ms.push_back(ns_between(t0, t1) * 1e-6);
    }
  }
  LoopResult lr{label, record_all ? "all" : "q,tau", Ctrl::kNodes, ms, stats(ms), allocs,
                (long long)(rows - 1), armctl::status_name(st.status)};
  return lr;
}

using namespace armctl_bench::presets;  // NOLINT

std::string measurement_json(const Measurement& m) {
  std::string s = "{\"group\": \"" + m.group + "\", \"name\": \"" + m.name + "\"";
  if (!m.controller.empty())
    s += (m.group == "rbf" ? ", \"centres\": \"" : ", \"controller\": \"") + m.controller + "\"";
  if (m.nodes) s += ", \"nodes\": " + std::to_string(m.nodes);
  if (m.inputs) s += ", \"inputs\": " + std::to_string(m.inputs);
  s += ", \"batch\": " + stats_json(m.batch);
  s += ", \"round_medians_ns\": [";
  for (std::size_t i = 0; i < m.round_medians.size(); ++i)
    s += (i ? ", " : "") + num(m.round_medians[i]);
  s += "]";
  if (m.has_single) s += ", \"single\": " + stats_json(m.single);
  s += ", \"calls\": " + std::to_string(m.calls) +
       ", \"allocations\": " + std::to_string(m.allocations) +
       ", \"allocations_per_call\": " + num(double(m.allocations) / double(m.calls)) + "}";
  return s;
}

template <int... Ns>
void bench_all_n(const Config& cfg, const std::vector<StepInput>& in,
                 std::vector<Measurement>& out, std::integer_sequence<int, Ns...>) {
  (out.push_back(bench_rbf<Ns, 8>(cfg, in)), ...);
  (out.push_back(bench_rbf<Ns, 4>(cfg, in)), ...);
  out.push_back(bench_rbf<7, 8>(cfg, in, true));
  out.push_back(bench_rbf<64, 8>(cfg, in, true));
  out.push_back(bench_rbf<7, 4>(cfg, in, true));
  out.push_back(bench_rbf<64, 4>(cfg, in, true));
  (out.push_back(bench_step<armctl::BacksteppingController<Ns>>(cfg, in, "backstepping")), ...);
  (out.push_back(bench_step<armctl::FVController<Ns>>(cfg, in, "fv")), ...);
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  std::string json_path, probe_label, probe_mode;
  long probe_count = 0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      cfg.quick = true;
      cfg.rounds = 1;
      cfg.batch_samples = 2000;
      cfg.single_calls = 20000;
      cfg.loop_repeats = 2;
      cfg.loop_duration = 2.0;
      cfg.preset_hot = 20000;
      cfg.preset_sleep = 200;
      cfg.preset_evict = 200;
    } else if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) {
      json_path = argv[++i];
    } else if (std::strcmp(argv[i], "--presets-only") == 0) {
      cfg.presets_only = true;
    } else if (std::strcmp(argv[i], "--probe") == 0 && i + 3 < argc) {
      probe_label = argv[i + 1];
      probe_mode = argv[i + 2];
      probe_count = std::atol(argv[i + 3]);
      i += 3;
    } else {
      std::fprintf(stderr,
                   "usage: armctl_bench [--quick] [--presets-only] [--json PATH] "
                   "[--probe PRESET hot|evict COUNT]\n");
      return 1;
    }
  }
  const std::vector<StepInput> in = armctl_bench::make_inputs(armctl_bench::kRing, 1e-3);
  if (!probe_label.empty()) return probe(in, probe_label, probe_mode, probe_count);
  const std::string load_start = loadavg_json();
  const double clk = clock_overhead_ns();
  std::vector<Measurement> all;
  std::vector<LoopResult> loops;
  std::vector<PresetResult> presets;
  for (int round = 0; round < cfg.rounds; ++round) {
  {  // every preset, every mode; modes interleaved per preset, presets in a fixed order
    std::size_t idx = 0;
    for_each_preset([&](const auto& proto, const char* name) {
      for (Mode mode :
           {Mode::hot, Mode::sleep, Mode::sleep_warm, Mode::sleep_data, Mode::evict}) {
        const std::size_t n = mode == Mode::hot     ? cfg.preset_hot
                              : mode == Mode::evict ? cfg.preset_evict
                                                    : cfg.preset_sleep;
        PresetResult r = bench_preset(in, proto, name, mode, n);
        if (round == 0) {
          presets.push_back(std::move(r));
        } else {
          pool_preset(presets[idx], std::move(r));
        }
        ++idx;
      }
    });
  }
  if (cfg.presets_only) continue;
  std::vector<Measurement> ms;
  ms.reserve(64);

  {  // model evaluation: trig + M + C + G of the true arm
    const armctl::ArmParams arm{};
    Measurement m = measure(
        cfg,
        [&](std::size_t i) {
          const armctl::ArmTrig tr = armctl::arm_trig(in[i].q);
          const armctl::Mat2 M = armctl::inertia(arm, tr);
          const armctl::Mat2 C = armctl::coriolis(arm, tr, in[i].qd);
          const armctl::Vec2 G = armctl::gravity(arm, tr);
          do_not_optimize(M);
          do_not_optimize(C);
          do_not_optimize(G);
        },
        false);
    m.group = "model";
    m.name = "model_MCG";
    ms.push_back(m);
  }
  {  // forward dynamics (one RK4 stage's model work)
    const armctl::ArmParams arm{};
    const armctl::Vec2 tau(1.0, 0.5), f(0.3, 0.1);
    Measurement m = measure(
        cfg,
        [&](std::size_t i) {
          const armctl::Vec2 a = armctl::forward_dynamics(arm, in[i].q, in[i].qd, tau, f);
          do_not_optimize(a);
        },
        false);
    m.group = "model";
    m.name = "forward_dynamics";
    ms.push_back(m);
  }
  bench_all_n(cfg, in, ms, std::integer_sequence<int, 7, 16, 32, 64, 128>{});

  LoopResult lr[] = {
      bench_loop<armctl::BacksteppingController<7>>(cfg, "backstepping", true),
      bench_loop<armctl::FVController<7>>(cfg, "fv", true),
      bench_loop<armctl::BacksteppingController<7>>(cfg, "backstepping", false),
      bench_loop<armctl::FVController<7>>(cfg, "fv", false),
      bench_loop<ZeroLoopController>(cfg, "zero", false)};
  if (round == 0) {
    all = std::move(ms);
    for (LoopResult& l : lr) loops.push_back(std::move(l));
  } else {
    for (std::size_t i = 0; i < all.size(); ++i) pool(all[i], std::move(ms[i]));
    for (std::size_t i = 0; i < loops.size(); ++i) {
      LoopResult& acc = loops[i];
      acc.ms_raw.insert(acc.ms_raw.end(), lr[i].ms_raw.begin(), lr[i].ms_raw.end());
      acc.allocations += lr[i].allocations;
      if (lr[i].status != "ok") acc.status = lr[i].status;
    }
  }
  }  // rounds
  for (Measurement& m : all) finalize(m);
  for (LoopResult& l : loops) l.ms = stats(l.ms_raw);
  for (PresetResult& r : presets) finalize_preset(r);
  std::vector<Measurement>& ms = all;

  std::ostringstream js;
  js << "{\n  \"tool\": \"armctl_bench\",\n  \"quick\": " << (cfg.quick ? "true" : "false")
     << ",\n  \"clock\": \"std::chrono::steady_clock\",\n  \"clock_overhead_ns\": " << num(clk)
     << ",\n  \"loadavg_start\": " << load_start << ",\n  \"loadavg_end\": "
     << loadavg_json() << ",\n  \"rounds\": " << cfg.rounds << ",\n  \"batch\": " << cfg.batch
     << ",\n  \"batch_samples\": " << cfg.batch_samples * cfg.rounds
     << ",\n  \"single_calls\": " << cfg.single_calls * cfg.rounds
#ifdef ARMCTL_BENCH_COMPILER
     << ",\n  \"compiler\": \"" << ARMCTL_BENCH_COMPILER << "\""
#endif
#ifdef ARMCTL_BENCH_FLAGS
     << ",\n  \"flags\": \"" << ARMCTL_BENCH_FLAGS << "\""
#endif
     << ",\n  \"eigen\": \"" << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
     << EIGEN_MINOR_VERSION << "\",\n  \"simd\": \"" << Eigen::SimdInstructionSetsInUse()
     << "\",\n  \"measurements\": [\n";
  for (std::size_t i = 0; i < ms.size(); ++i)
    js << "    " << measurement_json(ms[i]) << (i + 1 < ms.size() ? ",\n" : "\n");
  js << "  ],\n  \"loops\": [\n";
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const LoopResult& l = loops[i];
    js << "    {\"controller\": \"" << l.controller << "\", \"record\": \"" << l.record
       << "\", \"nodes\": " << l.nodes
       << ", \"duration_s\": " << num(cfg.loop_duration) << ", \"periods\": " << l.periods
       << ", \"substeps\": 4, \"repeats\": " << l.ms.n << ", \"median_ms\": " << num(l.ms.median)
       << ", \"min_ms\": " << num(l.ms.min) << ", \"max_ms\": " << num(l.ms.max)
       << ", \"allocations\": " << l.allocations << ", \"status\": \"" << l.status << "\"}"
       << (i + 1 < loops.size() ? ",\n" : "\n");
  }
  js << "  ],\n  \"presets_only\": " << (cfg.presets_only ? "true" : "false")
     << ",\n  \"evict_bytes\": " << evict_buffer().size() << ",\n  \"presets\": [\n";
  for (std::size_t i = 0; i < presets.size(); ++i)
    js << "    " << preset_json(presets[i]) << (i + 1 < presets.size() ? ",\n" : "\n");
  js << "  ]\n}\n";
  if (json_path.empty()) {
    std::fputs(js.str().c_str(), stdout);
  } else {
    std::ofstream(json_path) << js.str();
  }
  return 0;
}
