// test_substep_rule.cpp — the default substep rule of the closed loop (simulator.hpp,
// substeps_for_rate; docs/INTEGRATOR.md): with SimSettings.substeps = 0 a control period takes
// the fewest RK4 steps with h = dt/substeps ≤ kMaxStep = 0.25 ms; an explicit count is used as
// given. The count is checked against the definition tried by brute force, and seen from the
// numbers of a run (a rule run is bit for bit the run with that count given, and differs from
// one step more or fewer).
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "armctl/armctl.hpp"

namespace {
// The fewest m ≥ 1 with dt/m ≤ 0.25 ms (the rule's relative 1e-12 allowance for dt's last bit).
int brute_force(double dt) {
  int m = 1;
  while (dt / m > 0.25e-3 * (1.0 + 1e-12)) ++m;
  return m;
}

// q(t_n), q̇(t_n) of the plant alone (τ = 0) after `periods` periods of dt at `substeps`.
std::vector<double> run(double dt, int substeps, int periods = 6) {
  armctl::SimSettings s;
  s.dt = dt;
  s.substeps = substeps;
  s.duration = periods * dt;
  armctl::ZeroController c;
  const armctl::SimResult r = armctl::simulate(armctl::ArmParams{}, armctl::DisturbanceParams{},
                                               armctl::SinusoidReference{}, c, s);
  REQUIRE(r.status.status == armctl::Status::ok);
  const auto n = r.q.rows() - 1;
  return {r.q(n, 0), r.q(n, 1), r.qd(n, 0), r.qd(n, 1)};
}
}  // namespace

TEST_CASE("substeps_for_rate: the counts of the rule") {
  CHECK(armctl::kMaxStep == 0.25e-3);
  CHECK(armctl::substeps_for_rate(1e-3) == 4);           // 1 kHz: the paper study's 4
  CHECK(armctl::substeps_for_rate(1e-4) == 1);           // 10 kHz
  CHECK(armctl::substeps_for_rate(1.0 / 3000.0) == 2);   // 3 kHz
  CHECK(armctl::substeps_for_rate(1.0 / 300.0) == 14);   // 300 Hz
  CHECK(armctl::substeps_for_rate(1.0 / 100.0) == 40);   // 100 Hz
  CHECK(armctl::substeps_for_rate(3600.0) == armctl::kMaxSubsteps);  // capped
  CHECK(armctl::substeps_for_rate(std::nan("")) == 1);
  for (double rate = 40.0; rate <= 40000.0; rate *= 1.07) {  // the definition, rate by rate
    const double dt = 1.0 / rate;
    CHECK(armctl::substeps_for_rate(dt) == brute_force(dt));
  }
}

TEST_CASE("SimSettings: 0 means the rule, a count >= 1 is used as given") {
  armctl::SimSettings s;
  CHECK(s.substeps == 0);
  CHECK(s.steps_per_period() == 4);
  s.dt = 1e-4;
  CHECK(s.steps_per_period() == 1);
  s.substeps = 4;
  CHECK(s.steps_per_period() == 4);
}

TEST_CASE("a run takes the rule's count") {
  for (double dt : {1e-3, 1e-4, 1.0 / 3000.0, 1.0 / 300.0, 1.0 / 100.0}) {
    const int m = brute_force(dt);
    const std::vector<double> rule = run(dt, 0);
    CHECK(rule == run(dt, m));
    CHECK(rule != run(dt, m + 1));
    if (m > 1) CHECK(rule != run(dt, m - 1));
  }
}
