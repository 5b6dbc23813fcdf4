// closed_loop_bench.cpp — the paper's closed loop (sec. 4: 20 s at 1 kHz, the 2-link arm, the
// default disturbance, x_d = [sin t, cos t], N = 7) through armctl::simulate_into, timed per
// control period, in interleaved rounds (every case once per round; medians over rounds).
//
//   g++ -O3 -DNDEBUG -std=c++17 -I cpp/include -I /usr/include/eigen3 \
//       bench/closed_loop_bench.cpp -o build/closed_loop_bench && build/closed_loop_bench [rounds [case]]
//
// `case` (e.g. "backstepping/4/q,tau") runs that case alone: for instruction counts under
// `valgrind --tool=callgrind`, which a shared machine's load does not move.
//
// Cases: backstepping, FV and the ZeroController (τ = 0: the plant, RK4 and the loop alone),
// each recording every signal or only q and τ, at 4 substeps (what the default rule,
// SimSettings.substeps = 0, gives at 1 kHz: h ≤ 0.25 ms) and 1 substep.
// Compiling the same file against another checkout's cpp/include times that core's loop on
// the same machine in the same way. `bench/make_report.py --closed-loop-callgrind` builds it
// and counts every case's instructions a period under callgrind (2 rounds minus 1 round, over
// 20,000 periods) for BENCHMARKS.md's closed-loop section; `--closed-loop-callgrind-against
// OTHER/cpp/include` adds the other checkout's counts beside them (before/after a change).
// Output: one line per case, ns a period (median, min, max over rounds) and the last run's
// final q, so two builds can also be compared for their results.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "armctl/armctl.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Case {
  std::string name;
  int substeps;
  bool record_all;
  std::vector<double> ns_per_period;
  double q_end[2] = {0.0, 0.0};
};

template <class Ctrl>
void run_case(Case& cs) {
  armctl::SimSettings set;
  set.substeps = cs.substeps;
  const std::int64_t rows = armctl::n_periods(set) + 1;
  constexpr int K = Ctrl::Output::kInternals;
  static std::vector<double> buf;
  buf.assign(std::size_t(rows) * (1 + 2 * 9 + K), 0.0);
  double* p = buf.data();
  armctl::SimOutputView v;
  using M2 = armctl::SimOutputView::Map2;
  new (&v.q) M2(p, rows, 2);
  new (&v.tau) M2(p + 2 * rows, rows, 2);
  if (cs.record_all) {
    p += 4 * rows;
    new (&v.t) armctl::SimOutputView::MapV(p, rows);
    p += rows;
    for (M2* mp : {&v.qd, &v.omega, &v.xd, &v.xd_dot, &v.xd_ddot, &v.f, &v.mu}) {
      new (mp) M2(p, rows, 2);
      p += 2 * rows;
    }
    new (&v.internals) armctl::SimOutputView::MapX(p, rows, K);
  }
  const armctl::ArmParams arm{};
  const armctl::DisturbanceParams dist{};
  const armctl::SinusoidReference ref{};
  Ctrl c{};
  const auto t0 = Clock::now();
  const armctl::SimStatus st = armctl::simulate_into(arm, dist, ref, c, set, v);
  const auto t1 = Clock::now();
  if (st.status != armctl::Status::ok) {
    std::fprintf(stderr, "%s: status %s\n", cs.name.c_str(), armctl::status_name(st.status));
    std::exit(1);
  }
  cs.ns_per_period.push_back(
      double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()) /
      double(rows - 1));
  cs.q_end[0] = v.q(rows - 1, 0);
  cs.q_end[1] = v.q(rows - 1, 1);
}

void run_any(Case& cs) {
  if (cs.name.rfind("backstepping", 0) == 0) {
    run_case<armctl::BacksteppingController<7>>(cs);
  } else if (cs.name.rfind("fv", 0) == 0) {
    run_case<armctl::FVController<7>>(cs);
  } else {
    run_case<armctl::ZeroController>(cs);
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::atoi(argv[1]) : 9;
  std::vector<Case> cases;
  for (const char* ctrl : {"backstepping", "fv", "zero"})
    for (int sub : {4, 1})
      for (bool all : {true, false}) {
        if (std::string(ctrl) == "zero" && all) continue;
        const std::string key =
            std::string(ctrl) + "/" + std::to_string(sub) + "/" + (all ? "all" : "q,tau");
        if (argc > 2 && key != argv[2]) continue;
        cases.push_back(Case{ctrl, sub, all, {}, {0.0, 0.0}});
      }
  for (Case& cs : cases) run_any(cs);  // warm-up
  for (Case& cs : cases) cs.ns_per_period.clear();
  for (int r = 0; r < rounds; ++r)
    for (Case& cs : cases) run_any(cs);
  std::printf("%-13s %8s %-10s %10s %10s %10s  %s\n", "controller", "substeps", "records",
              "median_ns", "min_ns", "max_ns", "q(20 s)");
  for (const Case& cs : cases) {
    const auto& v = cs.ns_per_period;
    std::printf("%-13s %8d %-10s %10.1f %10.1f %10.1f  %.17g %.17g\n", cs.name.c_str(),
                cs.substeps, cs.record_all ? "all" : "q,tau", median(v),
                *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()),
                cs.q_end[0], cs.q_end[1]);
  }
  return 0;
}
