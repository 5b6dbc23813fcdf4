// armctl/bench_inputs.hpp — the fixed, realistic input sequence every armctl benchmark times.
//
// Shared by the C++ benchmark (bench/armctl_bench.cpp) and the shipped module's
// armctl_core.time_step / armctl_core.bench_inputs (python/src/bind_bench.cpp), so the C++, the
// bound core, the NumPy reference and the Numba step are all timed on exactly the same samples.
// Not on the real-time path (it builds a std::vector); not included by armctl.hpp.
//
// Sample k (k = 0..K−1) is taken at t_k = k dt on the paper's reference x_d = [sin t, cos t]
// (sec. 4): the arm state is the reference plus a small deterministic perturbation (a few
// milliradians, of the size of the tracking errors of DESIGN.md first runs), so the controllers see the
// errors they see in a closed loop, not exact zeros. No randomness: the sequence is a pure
// function of (K, dt) and identical on every machine.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "armctl/trajectory.hpp"

namespace armctl_bench {

/// One input of a controller step: (t, q, q̇, reference sample).
struct StepInput {
  double t;
  armctl::Vec2 q, qd;
  armctl::ReferenceSample ref;
};

/// The K samples described above (allocates: call before timing).
inline std::vector<StepInput> make_inputs(std::size_t K, double dt) {
  std::vector<StepInput> v(K);
  const armctl::SinusoidReference reference{};
  for (std::size_t k = 0; k < K; ++k) {
    const double t = double(k) * dt;
    StepInput& in = v[k];
    in.t = t;
    in.ref = reference.sample(t);
    // Perturbations: incommensurate sinusoids, amplitude 5 mrad and 50 mrad/s.
    in.q = in.ref.xd + armctl::Vec2(5e-3 * std::sin(7.3 * t + 0.4), -4e-3 * std::cos(11.1 * t));
    in.qd = in.ref.xd_dot +
            armctl::Vec2(5e-2 * std::cos(5.7 * t), 3e-2 * std::sin(13.9 * t + 1.1));
  }
  return v;
}

/// Ring length used by the step benchmarks: the inputs cycle through this many samples
/// (1 s of trajectory at 1 kHz, ~90 kB, resident in L2 so the timing is of the step, not of
/// memory traffic).
inline constexpr std::size_t kRing = 1000;

}  // namespace armctl_bench
