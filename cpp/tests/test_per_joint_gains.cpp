// test_per_joint_gains.cpp — doctest tests of the per-joint (diagonal) gains (joint_gains.hpp,
// docs/DESIGN.md "Per-joint gains") on the 3-joint test model of toy_model.hpp and on the
// paper's 2-link arm:
//   * equal entries give the scalar gain's torque bit for bit (the paper's case);
//   * changing only joint k's gain changes only joint k's torque, by exactly −Δk times that
//     joint's error term of the law (a gain applied to the wrong joint, transposed, or joint 0's
//     gain used for every joint fails here);
//   * the field list: kind per_joint, each entry checked, the bad entry named `r1[i]`.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "armctl/armctl.hpp"
#include "toy_model.hpp"
#include "same_bits.hpp"

namespace {

using toy::Toy3;
using toy::V3;
using Ref3 = armctl::ReferenceSampleT<3>;

const Toy3 kNominal = toy::scaled(Toy3{}, 0.6);

/// A state away from the reference so every term of the laws is non-zero.
struct Sample3 {
  double t = 0.37, dt = 1e-3;
  V3 q = V3(0.4, -0.3, 1.1), qd = V3(0.2, 0.5, -0.7);
  Ref3 ref = armctl::SinusoidReferenceT<3>{}.sample(0.37);
};


/// τ of one step of a fresh controller with params p at the sample.
template <class Controller, class Params>
V3 tau_of(const Params& p, const Sample3& s) {
  Controller c(p);
  V3 tau;
  REQUIRE(c.step(s.t, s.q, s.qd, s.ref, s.dt, tau) == armctl::Status::ok);
  return tau;
}

/// |a − b| ≤ tol · max(1, |b|).
bool near(double a, double b, double tol = 1e-9) {
  return std::abs(a - b) <= tol * std::max(1.0, std::abs(b));
}

}  // namespace

TEST_CASE("a per-joint gain with equal entries is the scalar gain, bit for bit (n = 2, 3)") {
  armctl::JointGains<3> g = 12.5;
  CHECK(g == V3::Constant(12.5));
  CHECK(g.uniform());
  g(1) = 3.0;
  CHECK(!g.uniform());
  // The 2-link arm: the defaults are the paper's scalars on every joint.
  const armctl::FVParams<7> fv;
  CHECK(fv.r1 == armctl::Vec2(10.0, 10.0));
  const armctl::BacksteppingParams<7> bs;
  CHECK(bs.r2 == armctl::Vec2(10.0, 10.0));
  CHECK(armctl::PDParams{}.kp == armctl::Vec2(100.0, 100.0));
  CHECK(armctl::ComputedTorqueParams{}.kd == armctl::Vec2(40.0, 40.0));
  // Assigning the scalar and the vector of equal entries gives the same bits.
  const Sample3 s;
  armctl::FVParams<5, Toy3> a(kNominal), b(kNominal);
  a.r1 = 17.0;
  b.r1 = V3(17.0, 17.0, 17.0);
  CHECK(same_bits(tau_of<armctl::FVController<5, Toy3>>(a, s),
                  tau_of<armctl::FVController<5, Toy3>>(b, s)));
}

TEST_CASE("FV (19): changing joint k's r1 changes only joint k's torque, by -dr1 s_k") {
  const Sample3 s;
  armctl::FVParams<5, Toy3> p(kNominal);
  p.r1 = V3(4.0, 9.0, 16.0);
  const V3 base = tau_of<armctl::FVController<5, Toy3>>(p, s);
  const V3 sv = p.beta * (s.q - s.ref.xd) + (s.qd - s.ref.xd_dot);
  for (int k = 0; k < 3; ++k) {
    armctl::FVParams<5, Toy3> m = p;
    m.r1(k) += 5.0;
    const V3 tau = tau_of<armctl::FVController<5, Toy3>>(m, s);
    for (int i = 0; i < 3; ++i) {
      const double want = i == k ? base(i) - 5.0 * sv(i) : base(i);
      CHECK_MESSAGE(near(tau(i), want), "joint ", i, " after changing joint ", k);
    }
  }
}

TEST_CASE("backstepping (7), (9): r1 and r2 act on their own joint only") {
  const Sample3 s;
  armctl::BacksteppingParams<7, Toy3> p(kNominal);
  p.r1 = V3(2.0, 6.0, 11.0);
  p.r2 = V3(3.0, 8.0, 13.0);
  const V3 base = tau_of<armctl::BacksteppingController<7, Toy3>>(p, s);
  const armctl::BacksteppingErrorsT<3> b0 = armctl::backstepping_errors(p, s.q, s.qd, s.ref);
  for (int k = 0; k < 3; ++k) {
    // r2: the z2 feedback −k2 z2 of (9), k2 = (1 + 2 r2)/2 per joint (the errors unchanged).
    armctl::BacksteppingParams<7, Toy3> m = p;
    m.r2(k) += 4.0;
    const V3 tau = tau_of<armctl::BacksteppingController<7, Toy3>>(m, s);
    for (int i = 0; i < 3; ++i) {
      const double want = i == k ? base(i) - 4.0 * b0.z2(i) : base(i);
      CHECK_MESSAGE(near(tau(i), want), "r2: joint ", i, " after changing joint ", k);
    }
    // r1: α = ẋ_d − k1 z1 of (7) per joint: only joint k's α, α̇ and z2 move.
    armctl::BacksteppingParams<7, Toy3> r = p;
    r.r1(k) += 4.0;
    const armctl::BacksteppingErrorsT<3> b = armctl::backstepping_errors(r, s.q, s.qd, s.ref);
    for (int i = 0; i < 3; ++i) {
      const double k1 = 0.5 + r.r1(i);
      CHECK(near(b.alpha(i), s.ref.xd_dot(i) - k1 * (s.q(i) - s.ref.xd(i)), 1e-14));
      CHECK(near(b.alpha_dot(i), s.ref.xd_ddot(i) - k1 * (s.qd(i) - s.ref.xd_dot(i)), 1e-14));
      if (i != k) CHECK(b.alpha(i) == b0.alpha(i));
    }
    CHECK(b.alpha(k) != b0.alpha(k));
  }
}

TEST_CASE("PD and computed torque: kp, kd per joint") {
  const Sample3 s;
  const V3 e = s.q - s.ref.xd, ed = s.qd - s.ref.xd_dot;
  armctl::PDParamsT<Toy3> pd(kNominal);
  pd.kp = V3(50.0, 100.0, 150.0);
  pd.kd = V3(5.0, 10.0, 15.0);
  const V3 tp = tau_of<armctl::PDControllerT<Toy3>>(pd, s);
  const V3 G = gravity(kNominal, s.q);
  for (int i = 0; i < 3; ++i)
    CHECK(near(tp(i), -pd.kp(i) * e(i) - pd.kd(i) * ed(i) + G(i), 1e-13));
  armctl::ComputedTorqueParamsT<Toy3> ct(kNominal);
  ct.kp = V3(100.0, 400.0, 900.0);
  ct.kd = V3(20.0, 40.0, 60.0);
  const V3 tc = tau_of<armctl::ComputedTorqueControllerT<Toy3>>(ct, s);
  const armctl::DynamicsTerms<3> nom = dynamics_terms(kNominal, s.q, s.qd);
  V3 v;
  for (int i = 0; i < 3; ++i) v(i) = s.ref.xd_ddot(i) - ct.kd(i) * ed(i) - ct.kp(i) * e(i);
  const V3 want = nom.M * v + nom.C * s.qd + nom.G;
  for (int i = 0; i < 3; ++i) CHECK(near(tc(i), want(i), 1e-12));
}

TEST_CASE("the field list: kind per_joint, each entry checked, the bad entry named") {
  armctl::FVParams<5, Toy3> p(kNominal);
  CHECK(armctl::invalid_field(p) == nullptr);
  p.r1 = V3(10.0, -1.0, 10.0);
  armctl::fields::Problem prob;
  REQUIRE(armctl::fields::first_problem(p, prob));
  CHECK(prob.kind == armctl::fields::Kind::per_joint);
  CHECK(prob.index == 1);
  char buf[256];
  armctl::fields::describe(prob, "FVParams", buf, sizeof buf);
  CHECK(std::string(buf) == "FVParams.r1[1]: must be finite and > 0 (got -1)");
  p.r1 = -2.0;  // every joint: named as the scalar
  REQUIRE(armctl::fields::first_problem(p, prob));
  armctl::fields::describe(prob, "FVParams", buf, sizeof buf);
  CHECK(std::string(buf) == "FVParams.r1: must be finite and > 0 (got -2)");
  p.r1 = V3(10.0, 10.0, std::nan(""));
  REQUIRE(armctl::fields::first_problem(p, prob));
  CHECK(prob.index == 2);
  armctl::PDParamsT<Toy3> pd(kNominal);
  pd.kd = V3(0.0, 1.0, 2.0);  // kd >= 0: zero allowed
  CHECK(armctl::invalid_field(pd) == nullptr);
  pd.kp = V3(1.0, 0.0, 2.0);  // kp > 0
  CHECK(std::string(armctl::invalid_field(pd)) == "kp");
}

TEST_CASE("the hardened cap leaves room for the joint with the largest r1") {
  const double dt = 1e-3;
  armctl::FVParams<5, Toy3> p(kNominal);
  p.r1 = V3(5.0, 20.0, 10.0);
  const armctl::FVParams<5, Toy3> h = armctl::FVParams<5, Toy3>::hardened(dt, p);
  CHECK(h.robust_gain_max ==
        doctest::Approx(armctl::max_loop_gain(kNominal, dt, 1.0) - 20.0).epsilon(1e-15));
  CHECK(!armctl::gain_bound_problem(h, dt));
  CHECK(armctl::FVParams<5, Toy3>::hardened_cap_ok(h));
}
