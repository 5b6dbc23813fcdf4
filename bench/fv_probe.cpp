// fv_probe.cpp — a controller step timed in a loop, for an interleaved A/B time of two builds of
// the core (bench/fv_ab.py compiles it against each checkout's headers with the same flags and
// alternates the two binaries round by round). Not part of the CMake build; by hand:
//   g++ -std=c++17 -O3 -DNDEBUG -Icpp/include -I/usr/include/eigen3 bench/fv_probe.cpp
//       -o build/fv_probe   (one line)
//
//   fv_probe PRESET N COUNT
// PRESET: fv, fv_hardened, fv_observer, backstepping; N: 7 or 64. Runs COUNT steps on the fixed
// inputs of bench_inputs.hpp (the ring of armctl_bench, dt = 1 ms) after COUNT / 10 warm-up
// steps and prints the mean time per step (ns) of the timed COUNT, then a checksum of τ.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "armctl/armctl.hpp"
#include "armctl/bench_inputs.hpp"

namespace {

template <class Ctrl>
double run(Ctrl c, long count, double& ns) {
  const std::vector<armctl_bench::StepInput> in =
      armctl_bench::make_inputs(armctl_bench::kRing, 1e-3);
  armctl::Vec2 tau = armctl::Vec2::Zero();
  double acc = 0.0;
  std::size_t j = 0;
  auto loop = [&](long n) {
    for (long s = 0; s < n; ++s) {
      c.step(in[j].t, in[j].q, in[j].qd, in[j].ref, 1e-3, tau);
      acc += tau(0);
      if (++j == armctl_bench::kRing) j = 0;
    }
  };
  loop(count / 10 + 1);
  const auto t0 = std::chrono::steady_clock::now();
  loop(count);
  const auto t1 = std::chrono::steady_clock::now();
  ns = std::chrono::duration<double, std::nano>(t1 - t0).count() / double(count);
  return acc;
}

template <int N>
int run_preset(const char* preset, long count, double& acc, double& ns) {
  if (std::strcmp(preset, "fv") == 0) {
    acc = run(armctl::FVController<N>{}, count, ns);
  } else if (std::strcmp(preset, "fv_hardened") == 0) {
    acc = run(armctl::FVController<N>{armctl::FVParams<N>::hardened(1e-3)}, count, ns);
  } else if (std::strcmp(preset, "fv_observer") == 0) {
    armctl::FVParams<N> p;
    p.observer.enabled = true;
    acc = run(armctl::FVController<N>{p}, count, ns);
  } else if (std::strcmp(preset, "backstepping") == 0) {
    acc = run(armctl::BacksteppingController<N>{}, count, ns);
  } else {
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: fv_probe PRESET N COUNT\n");
    return 2;
  }
  const int n = std::atoi(argv[2]);
  const long count = std::atol(argv[3]);
  double acc = 0.0, ns = 0.0;
  int rc = 1;
  if (n == 7) rc = run_preset<7>(argv[1], count, acc, ns);
  if (n == 64) rc = run_preset<64>(argv[1], count, acc, ns);
  if (rc != 0) {
    std::fprintf(stderr, "unknown preset or node count (N: 7 or 64)\n");
    return 1;
  }
  std::printf("%.3f %.17g\n", ns, acc);
  return 0;
}
