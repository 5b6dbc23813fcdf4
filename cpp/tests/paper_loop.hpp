// paper_loop.hpp — the closed loop of the paper's scenario (sec. 4) for the doctest suites,
// with no output storage: the true arm, the default disturbance and x_d = [sin t, cos t]
// (DESIGN.md, "Closed-loop simulator"), q(0) = (0.3, 0.7), q̇(0) = 0, τ held over each control
// period while the plant advances by 4 RK4 substeps (h = dt/4, the exosystem's propagator
// computed once per run, as simulate_into does). After every successful step the callback
// on_sample(t, q, reference sample, τ) sees the sample; the first failed step ends the run.
#pragma once

#include <cmath>

#include "armctl/armctl.hpp"

namespace paper_loop {

/// Runs `c` for `duration` s at control period `dt`; returns the first failed step's status,
/// or Status::ok.
template <class Ctrl, class OnSample>
armctl::Status run(Ctrl& c, double dt, double duration, OnSample&& on_sample) {
  const armctl::ArmParams arm;
  const armctl::DisturbanceParams dist;
  const armctl::SinusoidReference ref;
  armctl::Vec2 q(0.3, 0.7), qd(0.0, 0.0), om = dist.omega0, tau;
  const long n = std::lround(duration / dt);
  constexpr int kSubsteps = 4;
  const double h = dt / kSubsteps;
  const auto exo = armctl::exo_propagator(dist, h);  // e^{𝓜 h/2}, e^{𝓜 h} (sec. 4)
  for (long k = 0; k <= n; ++k) {
    const double t = double(k) * dt;
    const armctl::ReferenceSample r = ref.sample(t);
    const armctl::Status s = c.step(t, q, qd, r, dt, tau);
    if (s != armctl::Status::ok) return s;
    on_sample(t, q, r, tau);
    if (k == n) break;
    for (int i = 0; i < kSubsteps; ++i) armctl::rk4_step(arm, dist, exo, t + i * h, h, tau, q, qd, om);
  }
  return armctl::Status::ok;
}

}  // namespace paper_loop
