// test_arm_constants.cpp — the paper's arm's forward dynamics (1) from its constant products
// (model.hpp: ArmConstants, formed once per run by prepare_dynamics in simulate_into) gives the
// same bits as the matrix expressions it replaces, M⁻¹(τ − f − C q̇ − G) with M, C, G from
// inertia(), coriolis(), gravity() and the closed-form 2×2 solve; and a whole closed loop on it
// is bit for bit the loop on a plant that evaluates those matrix expressions in every stage.
// Any reordering of a product or a sum in the written-out form shows up here as a bit change.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <random>

#include "armctl/armctl.hpp"
#include "same_bits.hpp"

namespace matrix_plant {
// A plant whose forward dynamics is the matrix form of (1), term by term as sec. 2.1 writes
// it: what every RK4 stage evaluated before the constants were formed once per run.
struct MatrixArm {
  static constexpr int kDof = 2;
  armctl::ArmParams p;
};
inline armctl::Vec2 forward_dynamics(const MatrixArm& a, const armctl::Vec2& q,
                                     const armctl::Vec2& qd, const armctl::Vec2& tau,
                                     const armctl::Vec2& f) noexcept {
  const armctl::ArmTrig tr = armctl::arm_trig(q);
  const armctl::Mat2 M = armctl::inertia(a.p, tr);
  const armctl::Vec2 b = tau - f - armctl::coriolis(a.p, tr, qd) * qd - armctl::gravity(a.p, tr);
  return armctl::solve2(M, b);
}
/// M, C, G of the same arm (the lumped uncertainty μ needs them; not recorded in these runs).
inline armctl::DynamicsTerms<2> dynamics_terms(const MatrixArm& a, const armctl::Vec2& q,
                                               const armctl::Vec2& qd) noexcept {
  return armctl::dynamics_terms(a.p, q, qd);
}
}  // namespace matrix_plant

namespace {
armctl::ArmParams random_arm(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.2, 3.0);
  armctl::ArmParams p;
  p.m1 = u(rng);
  p.m2 = u(rng);
  p.l1 = 0.2 * u(rng);
  p.l2 = 0.2 * u(rng);
  p.lc1 = 0.5 * p.l1 * u(rng) / 3.0;
  p.lc2 = 0.5 * p.l2 * u(rng) / 3.0;
  p.I1 = 0.05 * u(rng);
  p.I2 = 0.02 * u(rng);
  p.g = 3.0 * u(rng);
  return p;
}
}  // namespace

TEST_CASE("forward dynamics from the constants: the matrix expressions' bits") {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> ang(-10.0, 10.0), vel(-50.0, 50.0), trq(-100.0, 100.0);
  int compared = 0;
  for (int a = 0; a < 50; ++a) {
    const armctl::ArmParams p = a == 0 ? armctl::ArmParams{} : random_arm(rng);
    const matrix_plant::MatrixArm m{p};
    const armctl::ArmConstants k = armctl::prepare_dynamics(p);
    for (int i = 0; i < 400; ++i) {
      const armctl::Vec2 q(ang(rng), ang(rng)), tau(trq(rng), trq(rng)), f(trq(rng), trq(rng));
      armctl::Vec2 qd(vel(rng), vel(rng));
      if (i % 10 == 0) qd(i % 20 == 0 ? 0 : 1) = 0.0;  // C's zero entries meet zero rates
      const armctl::Vec2 want = matrix_plant::forward_dynamics(m, q, qd, tau, f);
      REQUIRE(same_bits(armctl::forward_dynamics(k, q, qd, tau, f), want));
      REQUIRE(same_bits(armctl::forward_dynamics(p, q, qd, tau, f), want));
      ++compared;
    }
  }
  CHECK(compared == 50 * 400);
}

TEST_CASE("the closed loop on the constants is the loop on the matrix form, bit for bit") {
  for (int substeps : {4, 1}) {
    armctl::SimSettings s;
    s.duration = 2.0;
    s.substeps = substeps;
    const armctl::ArmParams arm{};
    const armctl::DisturbanceParams dist{};
    const armctl::SinusoidReference ref{};
    armctl::BacksteppingController<7> c1{}, c2{};
    const std::int64_t rows = armctl::n_periods(s) + 1;
    armctl::RowMat2 q1(rows, 2), tau1(rows, 2), q2(rows, 2), tau2(rows, 2);
    armctl::SimOutputView v1, v2;
    using M2 = armctl::SimOutputView::Map2;
    new (&v1.q) M2(q1.data(), rows, 2);
    new (&v1.tau) M2(tau1.data(), rows, 2);
    new (&v2.q) M2(q2.data(), rows, 2);
    new (&v2.tau) M2(tau2.data(), rows, 2);
    const armctl::SimStatus st1 = armctl::simulate_into(arm, dist, ref, c1, s, v1);
    const armctl::SimStatus st2 =
        armctl::simulate_into(matrix_plant::MatrixArm{arm}, dist, ref, c2, s, v2);
    REQUIRE(st1.status == armctl::Status::ok);
    REQUIRE(st2.status == armctl::Status::ok);
    CHECK(st1.rows == rows);
    CHECK(same_bits(q1, q2));
    CHECK(same_bits(tau1, tau2));
    CHECK(q1.cwiseAbs().maxCoeff() > 0.1);  // the arm moved: a real trajectory was compared
  }
}
