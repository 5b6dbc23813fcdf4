// step_probe.cpp — a controller step in a loop, for instruction counts (callgrind) at any node
// count; bench/step_profile.py builds (--build-probe) and runs (--probe) it. Not part of the
// CMake build: it is compiled by hand against any checkout's headers (the old core and the new
// one, same flags), e.g.
//   g++ -std=c++17 -O3 -DNDEBUG -g -Icpp/include -I/usr/include/eigen3 bench/step_probe.cpp
//       -o build/step_probe   (one line)
//   valgrind --tool=callgrind build/step_probe backstepping 64 2000
//
//   step_probe PRESET N COUNT
// PRESET: fv, fv_hardened, fv_observer, backstepping, backstepping_observer; N: 7, 16 or 64;
// COUNT steps on the fixed inputs of bench_inputs.hpp (the ring of armctl_bench), dt = 1 ms.
// Prints a checksum of the last τ so the loop is not optimised away.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "armctl/armctl.hpp"
#include "armctl/bench_inputs.hpp"

namespace {

template <class Ctrl>
double run(Ctrl c, long count) {
  const std::vector<armctl_bench::StepInput> in =
      armctl_bench::make_inputs(armctl_bench::kRing, 1e-3);
  armctl::Vec2 tau = armctl::Vec2::Zero();
  double acc = 0.0;
  std::size_t j = 0;
  for (long s = 0; s < count; ++s) {
    c.step(in[j].t, in[j].q, in[j].qd, in[j].ref, 1e-3, tau);
    acc += tau(0);
    if (++j == armctl_bench::kRing) j = 0;
  }
  return acc;
}

template <int N>
int run_preset(const char* preset, long count, double& acc) {
  if (std::strcmp(preset, "fv") == 0) {
    acc = run(armctl::FVController<N>{}, count);
  } else if (std::strcmp(preset, "fv_hardened") == 0) {
    acc = run(armctl::FVController<N>{armctl::FVParams<N>::hardened(1e-3)}, count);
  } else if (std::strcmp(preset, "fv_observer") == 0) {
    armctl::FVParams<N> p;
    p.observer.enabled = true;
    acc = run(armctl::FVController<N>{p}, count);
  } else if (std::strcmp(preset, "backstepping") == 0) {
    acc = run(armctl::BacksteppingController<N>{}, count);
  } else if (std::strcmp(preset, "backstepping_observer") == 0) {
    armctl::BacksteppingParams<N> p;
    p.observer.enabled = true;
    acc = run(armctl::BacksteppingController<N>{p}, count);
  } else {
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: step_probe PRESET N COUNT\n");
    return 2;
  }
  const int n = std::atoi(argv[2]);
  const long count = std::atol(argv[3]);
  double acc = 0.0;
  int rc = 1;
  if (n == 7) rc = run_preset<7>(argv[1], count, acc);
  if (n == 16) rc = run_preset<16>(argv[1], count, acc);
  if (n == 64) rc = run_preset<64>(argv[1], count, acc);
  if (rc != 0) {
    std::fprintf(stderr, "unknown preset or node count (N: 7, 16 or 64)\n");
    return 1;
  }
  std::printf("%.17g\n", acc);
  return 0;
}
