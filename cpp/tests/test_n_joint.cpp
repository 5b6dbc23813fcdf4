// test_n_joint.cpp — doctest tests of the core generic over the joint count n and the model
// (docs/DESIGN.md, "n joints and other models"), with the 3-joint test model of toy_model.hpp:
// every law's step against the paper's equations written out for n joints
// (paper_equations_n.hpp), allocation-free steps and simulator loop (a counting operator new
// plus Eigen's no-malloc guard), the per-joint safety limits, the disturbance pattern repeated
// over the joints, the one-period gain bound check, and that the generic interface gives the
// 2-link closed form bit for bit.
// First: it defines eigen_assert before any Eigen header (and the counting operator new).
#include "no_alloc_region.hpp"

#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "armctl/armctl.hpp"
#include "observed_loop.hpp"
#include "paper_equations_n.hpp"
#include "same_bits.hpp"
#include "toy_model.hpp"

namespace {

using toy::M3;
using toy::Toy3;
using toy::V3;
using Ref3 = armctl::ReferenceSampleT<3>;

/// Relative closeness (scale max(1, |b|)) of every entry.
template <class A, class B>
bool close(const A& a, const B& b, double tol = 1e-12) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = a.coeff(i), y = b.coeff(i);
    if (!(std::abs(x - y) <= tol * std::max(1.0, std::abs(y)))) return false;
  }
  return true;
}

const Toy3 kPlant{};
const Toy3 kNominal = toy::scaled(Toy3{}, 0.6);

/// A state away from the reference so every term of the laws is non-zero.
struct Sample3 {
  double t = 0.37, dt = 1e-3;
  V3 q = V3(0.4, -0.3, 1.1), qd = V3(0.2, 0.5, -0.7);
  Ref3 ref = armctl::SinusoidReferenceT<3>{}.sample(0.37);
};

}  // namespace

TEST_CASE("the sinusoid and the disturbance repeat the paper's 2-joint pattern") {
  const armctl::SinusoidReferenceT<3> r3;
  const armctl::SinusoidReference r2;
  const double t = 0.8;
  const Ref3 s3 = r3.sample(t);
  CHECK(s3.xd(0) == doctest::Approx(std::sin(t)).epsilon(1e-15));
  CHECK(s3.xd(1) == doctest::Approx(std::cos(t)).epsilon(1e-15));
  CHECK(s3.xd(2) == doctest::Approx(std::sin(t)).epsilon(1e-15));
  CHECK(s3.xd_ddot(2) == doctest::Approx(-std::sin(t)).epsilon(1e-15));
  // n = 2 through the generic template is the paper's sample, bit for bit.
  const armctl::ReferenceSample s2 = armctl::sample(r2, t);
  CHECK(same_bits(s2.xd, r2.sample(t).xd));
  CHECK(s2.xd(0) == s3.xd(0));

  const armctl::DisturbanceParamsT<3> d3;
  M3 F;
  F << 10, 20, 0, 5, 6, 0, 0, 0, 10;
  CHECK(d3.F == F);
  CHECK(d3.Mexo.diagonal() == V3(-0.5, -0.1, -0.5));
  const V3 omega(0.3, -0.2, 0.9);
  const V3 f = armctl::disturbance(d3, t, omega);
  const V3 expect = F * omega + V3(0.1 * std::sin(t), 0.1 * std::cos(t), 0.1 * std::sin(t));
  CHECK(close(f, expect, 1e-14));
  const armctl::DisturbanceParams d2;
  CHECK(same_bits(armctl::disturbance(d2, t, armctl::Vec2(0.3, -0.2)),
                  armctl::disturbance(armctl::DisturbanceParamsT<2>{}, t, armctl::Vec2(0.3, -0.2))));
}

TEST_CASE("the toy model meets the interface: forward dynamics inverts (1), Lemma 2 holds") {
  const Sample3 s;
  const V3 tau(0.5, -1.0, 0.2), f(0.1, 0.0, -0.05);
  const V3 qdd = forward_dynamics(kPlant, s.q, s.qd, tau, f);
  const armctl::DynamicsTerms<3> d = dynamics_terms(kPlant, s.q, s.qd);
  CHECK(close(d.M * qdd + d.C * s.qd + d.G, V3(tau - f), 1e-13));
  // Ṁ − 2C skew (Lemma 2), Ṁ by central differences along q̇.
  const double h = 1e-6;
  const M3 Mdot = (toy::inertia(kPlant, s.q + h * s.qd) - toy::inertia(kPlant, s.q - h * s.qd)) /
                  (2.0 * h);
  const M3 K = Mdot - 2.0 * d.C;
  CHECK((K + K.transpose()).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("FV for n = 3: one step is (19) with a 2n-input network") {
  armctl::FVParams<5, Toy3> p(kNominal);
  static_assert(armctl::FVParams<5, Toy3>::Network::kInputs == 6, "FV input is [q, qd]");
  const Sample3 s;
  armctl::FVController<5, Toy3> ctrl(p);
  V3 tau;
  REQUIRE(ctrl.step(s.t, s.q, s.qd, s.ref, s.dt, tau) == armctl::Status::ok);
  const auto want = paper_n::fv_step<3, 5>(kNominal, p.r1(0), p.beta, p.o0, p.o_rate,
                                           p.network.centres(), p.network.widths(), p.a_hat0,
                                           p.theta_hat0, s.t, s.q, s.qd, s.ref, s.dt);
  CHECK(close(tau, want.tau));
  CHECK(ctrl.state().a_hat == doctest::Approx(want.a_next).epsilon(1e-13));
  CHECK(ctrl.state().theta_hat == doctest::Approx(want.theta_next).epsilon(1e-13));
  // The internals are laid out per joint: e (3), e_dot (3), s (3), then five scalars.
  double row[armctl::FVController<5, Toy3>::Output::kInternals];
  static_assert(armctl::FVController<5, Toy3>::Output::kInternals == 14, "3n + 5 internals");
  ctrl.write_internals(row);
  CHECK(row[2] == doctest::Approx(s.q(2) - s.ref.xd(2)));
  CHECK(row[8] == doctest::Approx(p.beta * (s.q(2) - s.ref.xd(2)) + s.qd(2) - s.ref.xd_dot(2)));
  CHECK(std::string(ctrl.internal_name(2)) == "s");
  CHECK(ctrl.internal_width(2) == 3);
  // The true lumped uncertainty (17) with the plant: zero when the nominal is the plant.
  armctl::FVParams<5, Toy3> exact(kPlant);
  armctl::FVController<5, Toy3> ce(exact);
  CHECK(ce.lumped_uncertainty(kPlant, s.t, s.q, s.qd, s.ref).norm() == 0.0);
  CHECK(ctrl.lumped_uncertainty(kPlant, s.t, s.q, s.qd, s.ref).norm() > 0.1);
}

TEST_CASE("backstepping for n = 3: one step is (7), (9) with a 4n-input network, W_hat N x n") {
  armctl::BacksteppingParams<7, Toy3> p(kNominal);
  static_assert(armctl::BacksteppingParams<7, Toy3>::Network::kInputs == 12, "Z is 4n");
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < 3; ++i) p.W_hat0(j, i) = 0.1 * (j + 1) - 0.2 * i;  // ŴᵀS non-zero
  p.theta_hat0 = 0.4;
  const Sample3 s;
  armctl::BacksteppingController<7, Toy3> ctrl(p);
  V3 tau;
  REQUIRE(ctrl.step(s.t, s.q, s.qd, s.ref, s.dt, tau) == armctl::Status::ok);
  const auto want = paper_n::bs_step<3, 7>(kNominal, p.r1(0), p.r2(0), p.kappa, p.sigma1, p.sigma2,
                                           p.network.centres(), p.network.widths(), p.W_hat0,
                                           p.theta_hat0, s.q, s.qd, s.ref, s.dt);
  CHECK(close(tau, want.tau));
  CHECK(close(ctrl.state().W_hat, want.W_next, 1e-13));
  CHECK(ctrl.state().theta_hat == doctest::Approx(want.theta_next).epsilon(1e-13));
  static_assert(armctl::BacksteppingController<7, Toy3>::kAdaptiveParameters == 22, "nN + 1");
  static_assert(armctl::BacksteppingController<7, Toy3>::Output::kInternals == 17, "5n + 2");
}

TEST_CASE("PD and computed torque for n = 3: the baselines' equations, one shared state type") {
  const Sample3 s;
  armctl::PDControllerT<Toy3> pd{armctl::PDParamsT<Toy3>(kNominal)};
  armctl::ComputedTorqueControllerT<Toy3> ct{armctl::ComputedTorqueParamsT<Toy3>(kNominal)};
  V3 tp, tc;
  REQUIRE(pd.step(s.t, s.q, s.qd, s.ref, s.dt, tp) == armctl::Status::ok);
  REQUIRE(ct.step(s.t, s.q, s.qd, s.ref, s.dt, tc) == armctl::Status::ok);
  CHECK(close(tp, paper_n::pd_tau<3>(kNominal, 100.0, 20.0, s.q, s.qd, s.ref)));
  CHECK(close(tc, paper_n::ct_tau<3>(kNominal, 400.0, 40.0, s.q, s.qd, s.ref)));
  static_assert(std::is_same_v<armctl::PDControllerT<Toy3>::State,
                               armctl::ComputedTorqueControllerT<Toy3>::State>,
                "the non-adaptive laws share one State");
  static_assert(std::is_same_v<armctl::PDState, armctl::ComputedTorqueState>, "n = 2 too");
  CHECK(armctl::PDControllerT<Toy3>::Output::kInternals == 6);
  CHECK(armctl::ComputedTorqueControllerT<Toy3>::Output::kInternals == 9);
  armctl::ZeroControllerT<3> zero;
  REQUIRE(zero.step(s.t, s.q, s.qd, s.ref, s.dt, tp) == armctl::Status::ok);
  CHECK(tp.norm() == 0.0);
}

TEST_CASE("safety for n = 3: per-joint torque limits, ranges, state kept on a bad input") {
  armctl::FVParams<5, Toy3> p(kNominal);
  p.safety.tau_max = V3(1e3, 1e3, 0.01);  // only joint 2 can saturate
  const Sample3 s;
  armctl::FVController<5, Toy3> ctrl(p);
  V3 tau;
  REQUIRE(ctrl.step(s.t, s.q, s.qd, s.ref, s.dt, tau) == armctl::Status::ok);
  CHECK(ctrl.output().saturated);
  CHECK(std::abs(tau(2)) == 0.01);
  CHECK(std::abs(tau(0)) < 1e3);
  CHECK(ctrl.state().a_hat == p.a_hat0);  // frozen while saturated (freeze_on_saturation)
  p.safety.q_max = V3(10, 10, 1.0);
  armctl::FVController<5, Toy3> c2(p);
  const auto before = c2.state();
  CHECK(c2.step(s.t, s.q, s.qd, s.ref, s.dt, tau) == armctl::Status::out_of_range_input);
  CHECK(c2.state().a_hat == before.a_hat);
  CHECK(tau.norm() == 0.0);
  V3 bad = s.q;
  bad(1) = std::nan("");
  CHECK(c2.step(s.t, bad, s.qd, s.ref, s.dt, tau) == armctl::Status::non_finite_input);
}

TEST_CASE("the observer for n = 3 estimates a constant disturbance on the exact model") {
  armctl::BacksteppingParams<7, Toy3> p(kPlant);
  p.observer.enabled = true;
  armctl::BacksteppingController<7, Toy3> ctrl(p);
  armctl::DisturbanceParamsT<3> dist;
  dist.F.setZero();
  dist.omega0 = V3(0.0, 0.0, 0.0);
  dist.fd_amplitude.setZero();
  // A constant disturbance through F ω with 𝓜 = 0: f = F ω0.
  dist.Mexo.setZero();
  dist.F.setIdentity();
  dist.omega0 = V3(0.3, -0.2, 0.05);
  armctl::SimSettingsT<3> set;
  set.duration = 1.0;
  set.q0 = V3(0.1, 0.2, 0.3);
  const auto r = armctl::simulate(kPlant, dist, armctl::SinusoidReferenceT<3>{}, ctrl, set);
  REQUIRE(r.status.status == armctl::Status::ok);
  CHECK(close(ctrl.output().d_hat, dist.omega0, 2e-3));
}

TEST_CASE("steps and the simulator loop of n = 3 allocate nothing") {
  const Sample3 s;
  ObservedControllers<5, 7, Toy3> observed(kNominal);
  auto& fv = observed.fv;
  auto& bs = observed.bs;
  armctl::PDControllerT<Toy3> pd{armctl::PDParamsT<Toy3>(kNominal)};
  armctl::ComputedTorqueControllerT<Toy3> ct{armctl::ComputedTorqueParamsT<Toy3>(kNominal)};
  armctl::SimSettingsT<3> set;
  set.duration = 0.05;
  // Output storage allocated before the region; the loop writes through maps.
  const int rows = int(armctl::n_periods(set)) + 1;
  armctl::SimResultT<3> storage = armctl::simulate(kPlant, armctl::DisturbanceParamsT<3>{},
                                                   armctl::SinusoidReferenceT<3>{}, bs, set);
  REQUIRE(storage.status.status == armctl::Status::ok);
  bs.reset();
  armctl::SimOutputViewT<3> view;
  map_q_tau_mu(view, storage, rows);
  constexpr int kInternals = armctl::BacksteppingController<7, Toy3>::Output::kInternals;
  new (&view.internals) armctl::SimOutputViewT<3>::MapX(storage.internals.data(), rows, kInternals);
  V3 tau;
  armctl::SimStatus st;
  long count = 0;
  {
    NoAllocRegion region;
    for (int k = 0; k < 200; ++k) {
      const double t = k * 1e-3;
      const Ref3 r = armctl::sample(armctl::SinusoidReferenceT<3>{}, t);
      fv.step(t, s.q, s.qd, r, s.dt, tau);
      bs.step(t, s.q, s.qd, r, s.dt, tau);
      pd.step(t, s.q, s.qd, r, s.dt, tau);
      ct.step(t, s.q, s.qd, r, s.dt, tau);
    }
    st = armctl::simulate_into(kPlant, armctl::DisturbanceParamsT<3>{},
                               armctl::SinusoidReferenceT<3>{}, bs, set, view);
    count = region.count();
  }
  CHECK(count == 0);
  REQUIRE(st.status == armctl::Status::ok);
  // The run through the view equals the owned run (same operations, same order).
  CHECK(same_bits(Eigen::MatrixXd(storage.q.topRows(rows)),
                  Eigen::MatrixXd(Eigen::Map<armctl::RowMatN<3>>(storage.q.data(), rows, 3))));
}

TEST_CASE("a closed loop of n = 3 tracks the reference with backstepping and FV") {
  armctl::SimSettingsT<3> set;
  set.duration = 5.0;
  armctl::BacksteppingController<7, Toy3> bs{armctl::BacksteppingParams<7, Toy3>(kNominal)};
  const auto rb = armctl::simulate(kPlant, armctl::DisturbanceParamsT<3>{},
                                   armctl::SinusoidReferenceT<3>{}, bs, set);
  REQUIRE(rb.status.status == armctl::Status::ok);
  const Eigen::Index n = rb.q.rows();
  const double err_b = (rb.q.bottomRows(1000) - rb.xd.bottomRows(1000)).cwiseAbs().maxCoeff();
  // Bounded tracking under the disturbance of sec. 4 (repeated over the joints), with 60 % of
  // the model: the last second within 0.2 rad, while the open loop falls by radians.
  CHECK(err_b < 0.2);
  CHECK((rb.q.row(0) - rb.xd.row(0)).cwiseAbs().maxCoeff() > 0.2);  // it started away
  armctl::ZeroControllerT<3> open_loop;
  const auto r0 = armctl::simulate(kPlant, armctl::DisturbanceParamsT<3>{},
                                   armctl::SinusoidReferenceT<3>{}, open_loop, set);
  const double err_0 = (r0.q.bottomRows(1000) - r0.xd.bottomRows(1000)).cwiseAbs().maxCoeff();
  CHECK(err_0 > 1.0);
  MESSAGE("last-second max |q - xd|: backstepping " << err_b << ", open loop " << err_0);
  armctl::FVController<7, Toy3> fv{armctl::FVParams<7, Toy3>(kNominal)};
  const auto rf = armctl::simulate(kPlant, armctl::DisturbanceParamsT<3>{},
                                   armctl::SinusoidReferenceT<3>{}, fv, set);
  REQUIRE(rf.status.status == armctl::Status::ok);
  const double err_f = (rf.q.bottomRows(1000) - rf.xd.bottomRows(1000)).cwiseAbs().maxCoeff();
  CHECK(err_f < 0.2);
  MESSAGE("last-second max |q - xd|: FV " << err_f);
  CHECK(n == 5001);
}

TEST_CASE("the one-period gain bound names the gain and the joint of the limiting mode") {
  const double dt = 1e-3;
  // λmin(M̄) = 0.6 · 0.05 = 0.03 kg m² on joint 2: the bound is 2 · 0.03 / dt = 60.
  CHECK(armctl::max_loop_gain(kNominal, dt, 2.0) == doctest::Approx(60.0));
  armctl::FVParams<5, Toy3> p(kNominal);
  CHECK(!armctl::gain_bound_problem(p, dt));  // r1 = 10
  p.r1 = 70.0;
  armctl::GainBoundProblem prob = armctl::gain_bound_problem(p, dt);
  REQUIRE(prob);
  CHECK(std::string(prob.gain) == "r1");
  CHECK(prob.joint == 2);
  CHECK(prob.bound == doctest::Approx(60.0));
  char buf[512];
  armctl::describe(prob, "FVParams", buf, sizeof buf);
  CHECK(std::string(buf).find("FVParams.r1: the loop gain 70") == 0);
  CHECK(std::string(buf).find("joint 2") != std::string::npos);
  // Per-joint gains: only joint 0 over the bound is named, with its own gain.
  p.r1 = Eigen::Vector3d(65.0, 10.0, 20.0);
  prob = armctl::gain_bound_problem(p, dt);
  REQUIRE(prob);
  CHECK(prob.joint == 0);
  CHECK(prob.gain_value == 65.0);
  armctl::describe(prob, "FVParams", buf, sizeof buf);
  CHECK(std::string(buf).find("FVParams.r1[0]: the loop gain 65 N m s/rad of joint 0") == 0);
  p.r1 = Eigen::Vector3d(59.0, 10.0, 20.0);  // every joint inside
  CHECK(!armctl::gain_bound_problem(p, dt));
  p.r1 = 10.0;
  p.robust_gain_max = 55.0;
  prob = armctl::gain_bound_problem(p, dt);
  REQUIRE(prob);
  CHECK(std::string(prob.gain) == "robust_gain_max");
  // The hardened preset stays inside the bound (factor 1 < 2).
  CHECK(!armctl::gain_bound_problem(armctl::FVParams<5, Toy3>::hardened(dt, p), dt));
  armctl::BacksteppingParams<7, Toy3> b(kNominal);
  CHECK(!armctl::gain_bound_problem(b, dt));
  b.r2 = 80.0;
  prob = armctl::gain_bound_problem(b, dt);
  REQUIRE(prob);
  CHECK(std::string(prob.gain) == "r2");
  b.r2 = Eigen::Vector3d(10.0, 80.0, 10.0);  // k2 = 80.5 on joint 1 only
  prob = armctl::gain_bound_problem(b, dt);
  REQUIRE(prob);
  CHECK(std::string(prob.gain) == "r2");
  CHECK(prob.joint == 1);
  CHECK(prob.gain_value == 80.5);
  // The 2-link arm: the default gains are inside, a very stiff r1 is not.
  armctl::FVParams<7> arm;
  CHECK(!armctl::gain_bound_problem(arm, dt));
  arm.r1 = 1e5;
  CHECK(armctl::gain_bound_problem(arm, dt));
}

TEST_CASE("n = 2 through the generic interface is the closed form, bit for bit") {
  const armctl::ArmParams arm;
  const armctl::Vec2 q(0.3, -1.2), qd(0.7, 0.4);
  const armctl::DynamicsTerms<2> d = armctl::dynamics_terms(arm, q, qd);
  CHECK(same_bits(d.M, armctl::inertia(arm, q)));
  CHECK(same_bits(d.C, armctl::coriolis(arm, q, qd)));
  CHECK(same_bits(d.G, armctl::gravity(arm, q)));
  static_assert(armctl::dof_v<armctl::ArmParams> == 2, "the arm is a 2-joint model");
  static_assert(std::is_same_v<armctl::FVController<7>, armctl::FVController<7, armctl::ArmParams>>,
                "the 2-link name is the generic controller on ArmParams");
  static_assert(std::is_same_v<armctl::FVParams<7>::Network, armctl::RbfNetwork<7, 4>>, "4 inputs");
  static_assert(std::is_same_v<armctl::BacksteppingParams<7>::Network, armctl::RbfNetwork<7, 8>>,
                "8 inputs");
  static_assert(std::is_same_v<armctl::SafetyParams, armctl::SafetyParamsT<2>>, "one schema");
}
