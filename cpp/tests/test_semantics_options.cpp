// test_semantics_options.cpp — the real-time options and properties of the laws against the
// paper's equations and the documented options, with no other implementation in the loop (the
// companion of test_semantics.cpp, which checks the laws themselves): estimates non-decreasing
// without leakage and each robust term opposing its error; the θ̂/Ŵ projections of the
// backstepping law; leakage, projections, the o floor and the gain cap of the FV law; the
// observer on the nominal plant; saturation freezing the adaptation and the fault torque; and
// closed loops of the paper's scenario with lower as well as upper bounds on the estimates.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "armctl/armctl.hpp"
#include "paper_equations.hpp"
#include "paper_loop.hpp"

using namespace semantics;  // NOLINT: the suite's written-out equations

namespace {
// Sample k of a path that wanders smoothly off the paper's reference (t = 0.01 k): the
// measurement the property tests step through.
struct OffReference {
  double t;
  ReferenceSample r;
  Vec2 q, qd;
};
OffReference off_reference(int k) {
  OffReference w;
  w.t = 0.01 * k;
  const double t = w.t;
  w.r = armctl::SinusoidReference{}.sample(t);
  w.q = w.r.xd + Vec2(0.2 * std::sin(3 * t), -0.1 * std::cos(2 * t));
  w.qd = w.r.xd_dot + Vec2(0.3 * std::cos(t), 0.2 * std::sin(5 * t));
  return w;
}
}  // namespace

TEST_CASE("backstepping: properties — θ̂ non-decreasing without σ2, robust term opposes z2") {
  armctl::BacksteppingParams<7> p;
  p.sigma2 = 0.0;
  armctl::BacksteppingController<7> c(p);
  Vec2 tau;
  double prev = c.state().theta_hat;
  for (int k = 0; k < 200; ++k) {
    const OffReference w = off_reference(k);
    REQUIRE(c.step(w.t, w.q, w.qd, w.r, 1e-3, tau) == Status::ok);
    CHECK(c.state().theta_hat >= prev);
    prev = c.state().theta_hat;
  }
  CHECK(prev > 1e-3);
  // τ(θ̂) − τ(0) = −2κθ̂ z2: points against z2.
  armctl::BacksteppingController<7> c0(armctl::BacksteppingParams<7>{}), c1(armctl::BacksteppingParams<7>{});
  c1.mutable_state().theta_hat = 2.0;
  Vec2 t0, t1;
  REQUIRE(c0.step(kT, kQ, kQd, kRef(), 1e-3, t0) == Status::ok);
  REQUIRE(c1.step(kT, kQ, kQd, kRef(), 1e-3, t1) == Status::ok);
  CHECK((t1 - t0).dot(c0.output().z2) < 0.0);
  CHECK(close(t1 - t0, Vec2(-2 * 0.3 * 2.0 * c0.output().z2), 1e-10));
}

TEST_CASE("backstepping: θ̂ projection, Ŵ box and ball projections") {
  for (int mode = 0; mode < 3; ++mode) {
    armctl::BacksteppingParams<7> p;
    p.theta_max = 0.41;
    p.W_projection = mode == 0 ? armctl::WeightProjection::none
                     : mode == 1 ? armctl::WeightProjection::box
                                 : armctl::WeightProjection::ball;
    p.W_bound = 0.25;
    armctl::BacksteppingController<7> c(p);
    c.mutable_state().W_hat = some_weights();
    c.mutable_state().theta_hat = 0.4;
    const BsExpect e = expect_bs(p, some_weights(), 0.4, kQ, kQd, kRef(), 0.01);
    Vec2 tau;
    REQUIRE(c.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
    REQUIRE(e.theta > 0.41);
    CHECK(c.state().theta_hat == 0.41);
    if (mode == 0) {
      CHECK((c.state().W_hat - e.W).cwiseAbs().maxCoeff() < 1e-14);
    } else if (mode == 1) {
      CHECK((c.state().W_hat - e.W.cwiseMax(-0.25).cwiseMin(0.25)).cwiseAbs().maxCoeff() < 1e-15);
    } else {
      REQUIRE(e.W.norm() > 0.25);
      CHECK((c.state().W_hat - e.W * (0.25 / e.W.norm())).cwiseAbs().maxCoeff() < 1e-14);
    }
  }
}

TEST_CASE("FV: leakage σ_a, σ_θ and projections onto [min, max]") {
  armctl::FVParams<7> p;
  p.sigma_a = 3.0;
  p.sigma_theta = 5.0;
  armctl::FVController<7> c = fv_at(p);
  const FvExpect e = expect_fv(p, 0.7, 1.3, kT, kQ, kQd, kRef(), 0.01);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
  CHECK(close(c.state().a_hat, e.a, 1e-13));
  CHECK(close(c.state().theta_hat, e.theta, 1e-13));
  // leakage pulls each estimate down by dt σ x̂ against the pure law
  const double ns = e.s.norm();
  CHECK(close(0.7 + 0.01 * ns * e.phi - c.state().a_hat, 0.01 * 3.0 * 0.7, 1e-10));
  CHECK(close(1.3 + 0.01 * 2 * ns - c.state().theta_hat, 0.01 * 5.0 * 1.3, 1e-10));

  armctl::FVParams<7> q = armctl::FVParams<7>{};
  q.a_max = 0.71;
  q.theta_min = 1.2;
  q.theta_max = 1.31;
  armctl::FVController<7> d = fv_at(q);
  const FvExpect f = expect_fv(q, 0.7, 1.3, kT, kQ, kQd, kRef(), 0.01);
  REQUIRE(f.a > 0.71);
  REQUIRE(f.theta > 1.31);
  REQUIRE(d.step(kT, kQ, kQd, kRef(), 0.01, tau) == Status::ok);
  CHECK(d.state().a_hat == 0.71);
  CHECK(d.state().theta_hat == 1.31);
  // lower end: a state below theta_min is lifted onto it
  d.mutable_state().theta_hat = 0.0;
  REQUIRE(d.step(kT, kQ, kQd, kRef(), 1e-6, tau) == Status::ok);
  CHECK(d.state().theta_hat == 1.2);
}

TEST_CASE("FV: the floor o_min on o(t) and the cap on the robust gain") {
  // Late in the run o(t) = exp(−0.2·100) ≈ 2e-9: the floor replaces it.
  armctl::FVParams<7> p;
  p.o_min = 0.05;
  armctl::FVController<7> c = fv_at(p);
  const double t = 100.0;
  const ReferenceSample r = armctl::SinusoidReference{}.sample(t);
  const Vec2 q = r.xd + Vec2(0.001, -0.002), qd = r.xd_dot + Vec2(0.003, 0.0);
  const FvExpect e = expect_fv(p, 0.7, 1.3, t, q, qd, r, 1e-3, 0.05);
  Vec2 tau;
  REQUIRE(c.step(t, q, qd, r, 1e-3, tau) == Status::ok);
  CHECK(c.output().o == 0.05);
  CHECK(close(tau, e.tau, 1e-10));
  // and without the floor, o is the paper's o0 exp(−o_rate t)
  armctl::FVController<7> c0{armctl::FVParams<7>{}};
  REQUIRE(c0.step(t, q, qd, r, 1e-3, tau) == Status::ok);
  CHECK(close(c0.output().o, std::exp(-0.2 * t), 1e-12));

  // Gain cap: o raised to (2θ̂² + â²φ²)/robust_gain_max when that is larger.
  armctl::FVParams<7> g;
  g.robust_gain_max = 40.0;
  armctl::FVController<7> cg = fv_at(g);
  REQUIRE(cg.step(t, q, qd, r, 1e-3, tau) == Status::ok);
  const double phi = cg.output().phi;
  const double o_cap = (2 * 1.3 * 1.3 + 0.7 * 0.7 * phi * phi) / 40.0;
  CHECK(close(cg.output().o, o_cap, 1e-12));
  CHECK(close(tau, expect_fv(g, 0.7, 1.3, t, q, qd, r, 1e-3, o_cap).tau, 1e-10));
  // the small-‖s‖ gain of the robust terms is then at most the cap
  CHECK((2 * 1.3 * 1.3 + 0.7 * 0.7 * phi * phi) / cg.output().o <= 40.0 * (1 + 1e-12));
}

TEST_CASE("FV: properties — estimates non-decreasing without leakage, robust terms oppose s") {
  for (auto law : {armctl::AdaptiveLaw::consistent, armctl::AdaptiveLaw::printed}) {
    armctl::FVParams<7> p;
    p.adaptive_law = law;
    armctl::FVController<7> c(p);
    Vec2 tau;
    double a = c.state().a_hat, th = c.state().theta_hat;
    for (int k = 0; k < 300; ++k) {
      const OffReference w = off_reference(k);
      REQUIRE(c.step(w.t, w.q, w.qd, w.r, 1e-3, tau) == Status::ok);
      CHECK(c.state().a_hat >= a);
      CHECK(c.state().theta_hat >= th);
      a = c.state().a_hat;
      th = c.state().theta_hat;
    }
    CHECK(a > 0.5 + 1e-3);
    CHECK(th > 0.5 + 1e-3);
  }
  // τ(θ̂, â) − τ(0, 0) = the two robust terms: both along −s.
  armctl::FVController<7> c0{armctl::FVParams<7>{}}, c1{armctl::FVParams<7>{}},
      c2{armctl::FVParams<7>{}};
  c0.mutable_state().a_hat = 0.0;
  c0.mutable_state().theta_hat = 0.0;
  c1.mutable_state().a_hat = 0.0;
  c1.mutable_state().theta_hat = 1.0;
  c2.mutable_state().a_hat = 1.0;
  c2.mutable_state().theta_hat = 0.0;
  Vec2 t0, t1, t2;
  REQUIRE(c0.step(kT, kQ, kQd, kRef(), 1e-3, t0) == Status::ok);
  REQUIRE(c1.step(kT, kQ, kQd, kRef(), 1e-3, t1) == Status::ok);
  REQUIRE(c2.step(kT, kQ, kQd, kRef(), 1e-3, t2) == Status::ok);
  const Vec2 s = c0.output().s;
  CHECK((t1 - t0).dot(s) < 0.0);
  CHECK((t2 - t0).dot(s) < 0.0);
  // parallel to s: the cross product vanishes
  CHECK(std::abs((t1 - t0)(0) * s(1) - (t1 - t0)(1) * s(0)) < 1e-12);
}

TEST_CASE("observer: on the nominal plant with a constant disturbance, d̂ → d") {
  // M̄ q̈ + C̄ q̇ + Ḡ + d = τ with d constant: the observer's estimate converges to d.
  const ArmParams nom = scaled(ArmParams{}, 0.6);
  armctl::DisturbanceObserverParams op;
  op.enabled = true;
  op.bandwidth = 20.0;
  armctl::DisturbanceObserverState s, next;
  const Vec2 d(1.5, -0.8), tau(2.0, 0.5);
  Vec2 q(0.3, 0.7), qd(0.0, 0.0);
  const double dt = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    armctl::observer_update(op, s, nom, armctl::arm_trig(q), qd, dt, next);
    next.tau_prev = tau;
    s = next;
    // advance the nominal plant with fine explicit steps (the observer only sees samples)
    for (int i = 0; i < 20; ++i) {
      const Mat2 M = paper_M(nom, q);
      const Vec2 b = tau - d - paper_C(nom, q, qd) * qd - paper_G(nom, q);
      const double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
      const Vec2 qdd((M(1, 1) * b(0) - M(0, 1) * b(1)) / det, (M(0, 0) * b(1) - M(1, 0) * b(0)) / det);
      q += dt / 20 * qd;
      qd += dt / 20 * qdd;
    }
  }
  CHECK((s.d_hat - d).norm() < 0.02 * d.norm());
}

namespace {
// Torque limits for controller type C with parameters p: a limit just below |τ_j| (half of it)
// on joint j = which and well above on the other (which = 2: above on both), from a probe step
// at the fixed sample whose torque is returned in free_tau.
template <class C>
Vec2 saturating_limits(const typename C::Params& p, int which, Vec2& free_tau) {
  C probe(p);
  REQUIRE(probe.step(kT, kQ, kQd, kRef(), 1e-3, free_tau) == Status::ok);
  Vec2 lim = free_tau.cwiseAbs() * 2.0;
  if (which < 2) lim(which) = 0.5 * std::abs(free_tau(which));
  return lim;
}
}  // namespace

TEST_CASE("saturation: ANY joint at its limit freezes the adaptation; none does not") {
  for (int which = 0; which < 3; ++which) {  // 0: joint 1 only, 1: joint 2 only, 2: neither
    armctl::FVParams<7> p;
    Vec2 free_tau, tau;
    const Vec2 lim = saturating_limits<armctl::FVController<7>>(p, which, free_tau);
    p.safety.tau_max = lim;
    armctl::FVController<7> c(p);
    REQUIRE(c.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
    if (which < 2) {
      CHECK(c.output().saturated);
      CHECK(tau(which) == std::copysign(lim(which), free_tau(which)));
      CHECK(tau(1 - which) == free_tau(1 - which));
      CHECK(c.state().a_hat == 0.5);
      CHECK(c.state().theta_hat == 0.5);
    } else {
      CHECK_FALSE(c.output().saturated);
      CHECK(c.state().a_hat > 0.5);
    }
    // the same for backstepping
    armctl::BacksteppingParams<7> bp;
    bp.safety.tau_max = saturating_limits<armctl::BacksteppingController<7>>(bp, which, tau);
    armctl::BacksteppingController<7> bc(bp);
    REQUIRE(bc.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
    if (which < 2) {
      CHECK(bc.state().theta_hat == 0.0);
      CHECK(bc.state().W_hat.isZero());
    } else {
      CHECK(bc.state().theta_hat > 0.0);
    }
  }
  // freeze_on_saturation = false: saturated, but the laws run
  armctl::FVParams<7> p;
  p.safety.tau_max = Vec2(1e-3, 1e-3);
  p.safety.freeze_on_saturation = false;
  armctl::FVController<7> c(p);
  Vec2 tau;
  REQUIRE(c.step(kT, kQ, kQd, kRef(), 1e-3, tau) == Status::ok);
  CHECK(c.output().saturated);
  CHECK(c.state().a_hat > 0.5);
}

TEST_CASE("fault torque: zero, or the last good torque, on a bad sample") {
  for (int mode = 0; mode < 2; ++mode) {
    armctl::FVParams<7> p;
    p.safety.fault_torque = mode ? armctl::FaultTorque::last_good : armctl::FaultTorque::zero;
    armctl::FVController<7> c(p);
    Vec2 good, bad;
    REQUIRE(c.step(kT, kQ, kQd, kRef(), 1e-3, good) == Status::ok);
    REQUIRE(!good.isZero());
    const Vec2 nanq(std::nan(""), 0.7);
    CHECK(c.step(kT, nanq, kQd, kRef(), 1e-3, bad) == Status::non_finite_input);
    if (mode) {
      CHECK(bad == good);
    } else {
      CHECK(bad.isZero());
    }
    armctl::PDParams pp;
    pp.safety.fault_torque = p.safety.fault_torque;
    armctl::PDController pd(pp);
    REQUIRE(pd.step(kT, kQ, kQd, kRef(), 1e-3, good) == Status::ok);
    CHECK(pd.step(kT, kQ, kQd, kRef(), -1.0, bad) == Status::invalid_dt);
    CHECK(bad == (mode ? good : Vec2::Zero().eval()));
    CHECK(pd.state().last_tau == good);
  }
}

// ==========================================================================================
// Closed loops of the paper's scenario (sec. 4): bounds on both sides of what they measure.
// ==========================================================================================
namespace {
struct Loop {
  double e_max[2] = {0, 0};
  double est[2] = {0, 0};  // FV: â, θ̂ at the end; backstepping: θ̂, ‖Ŵ‖
  double est_min = 1e300;  // smallest estimate over the run
  Status status = Status::ok;
};
template <class Ctrl>
Loop run_paper(Ctrl& c, double dt, double duration) {
  Loop m;
  m.status = paper_loop::run(c, dt, duration, [&](double t, const Vec2& q,
                                                  const ReferenceSample& r, const Vec2&) {
    if (t >= 10.0 - 1e-9)
      for (int i = 0; i < 2; ++i) m.e_max[i] = std::max(m.e_max[i], std::abs(q(i) - r.xd(i)));
    if constexpr (std::is_same_v<typename Ctrl::State, armctl::FVState>) {
      m.est[0] = c.state().a_hat;
      m.est[1] = c.state().theta_hat;
    } else {
      m.est[0] = c.state().theta_hat;
      m.est[1] = c.state().W_hat.norm();
    }
    m.est_min = std::min({m.est_min, m.est[0], m.est[1]});
  });
  std::printf("[semantics] dt=%g: max|e| t>=10 s = %.5f, %.5f; estimates at end %.4f, %.4f; "
              "min estimate %.4f\n",
              dt, m.e_max[0], m.e_max[1], m.est[0], m.est[1], m.est_min);
  return m;
}

// Bounds [lo, hi] on both sides of what a closed loop measures, and a floor on every estimate.
struct LoopBounds {
  double e0[2], e1[2], est0[2], est1[2];  // max|e_1|, max|e_2| (t ≥ 10 s), estimates at the end
  double est_min;
};
void check_loop(const Loop& m, const LoopBounds& b) {
  REQUIRE(m.status == Status::ok);
  CHECK(m.e_max[0] >= b.e0[0]);
  CHECK(m.e_max[0] <= b.e0[1]);
  CHECK(m.e_max[1] >= b.e1[0]);
  CHECK(m.e_max[1] <= b.e1[1]);
  CHECK(m.est[0] >= b.est0[0]);
  CHECK(m.est[0] <= b.est0[1]);
  CHECK(m.est[1] >= b.est1[0]);
  CHECK(m.est[1] <= b.est1[1]);
  CHECK(m.est_min >= b.est_min);
}
}  // namespace

TEST_CASE("closed loop: FV as designed at 10 kHz, 20 s (measured values beside each bound)") {
  armctl::FVController<7> fv;
  // measured: max|e| 0.00228, 0.00170 rad; â = 9.09, θ̂ = 7.34 at 20 s; never below 0.5
  // (with θ̂̇ = −2‖s‖ the loop still tracks, but θ̂ falls below zero: the lower bounds catch it);
  // the floor 0.5: the laws only ever increase â, θ̂ from 0.5
  check_loop(run_paper(fv, 1e-4, 20.0),
             {{0.0015, 0.0034}, {0.0011, 0.0026}, {6.0, 13.7}, {4.9, 11.0}, 0.5});
}

TEST_CASE("closed loop: backstepping at 1 kHz, 20 s (measured values beside each bound)") {
  armctl::BacksteppingController<7> bs;
  // measured: max|e| 0.0230, 0.0060 rad; θ̂ = 1.59, ‖Ŵ‖ = 6.78 at 20 s
  check_loop(run_paper(bs, 1e-3, 20.0),
             {{0.015, 0.034}, {0.0040, 0.0090}, {1.06, 2.4}, {4.5, 10.2}, 0.0});
}
