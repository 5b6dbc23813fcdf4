// test_n_joint_panda.cpp — doctest tests of the generic core on a real robot: the Panda (7
// joints, fingers locked, armature 0.1 kg m² per joint) as PinocchioModel<7>, built from the
// URDF of the installed example-robot-data (path from CMake: ARMCTL_PANDA_URDF). FV and
// backstepping steps and the simulator loop allocate nothing after construction (a counting
// global operator new), the laws give finite torques within the Panda's limits near its mid
// configuration, and the one-period gain bound names the gain and a joint.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <string>

#include "armctl/armctl.hpp"
#include "armctl/pinocchio_urdf.hpp"
#include "panda.hpp"
#include "counting_new.hpp"
#include "observed_loop.hpp"

namespace {

using armctl_test::load_panda;
using armctl_test::Panda;
using V7 = armctl::Vec<7>;

/// The mid configuration of the joint limits and a sinusoid of 0.2 rad around it.
armctl::SinusoidReferenceT<7> panda_reference(const Panda& m) {
  const auto& pm = m.pinocchio_model();
  armctl::SinusoidReferenceT<7> r;
  r.offset = 0.5 * (pm.lowerPositionLimit + pm.upperPositionLimit);
  r.amplitude = V7::Constant(0.2);
  return r;
}

}  // namespace

TEST_CASE("FV and backstepping on the Panda: steps and the simulator loop allocate nothing") {
  const Panda panda = load_panda();
  const armctl::SinusoidReferenceT<7> ref = panda_reference(panda);
  ObservedControllers<7, 7, Panda> observed(panda);
  auto& fv = observed.fv;
  auto& bs = observed.bs;
  armctl::SimSettingsT<7> set;
  set.duration = 0.05;
  set.q0 = ref.offset;
  armctl::DisturbanceParamsT<7> dist;
  dist.F.setZero();  // the Panda's wrist joints carry 12 N m at most: no exosystem part here
  auto storage = armctl::simulate(panda, dist, ref, bs, set);  // allocates the output (here)
  REQUIRE(storage.status.status == armctl::Status::ok);
  bs.reset();
  const int rows = int(armctl::n_periods(set)) + 1;
  armctl::SimOutputViewT<7> view;
  map_q_tau_mu(view, storage, rows);
  V7 tau;
  armctl::Status s_fv = armctl::Status::ok, s_bs = armctl::Status::ok;
  const long before = g_allocations.load();
  for (int k = 0; k < 100; ++k) {
    const double t = k * 1e-3;
    const armctl::ReferenceSampleT<7> r = armctl::sample(ref, t);
    const V7 q = r.xd + V7::Constant(0.01), qd = r.xd_dot;
    s_fv = fv.step(t, q, qd, r, 1e-3, tau);
    s_bs = bs.step(t, q, qd, r, 1e-3, tau);
  }
  const armctl::SimStatus st = armctl::simulate_into(panda, dist, ref, bs, set, view);
  const long allocations = g_allocations.load() - before;
  CHECK(allocations == 0);
  CHECK(s_fv == armctl::Status::ok);
  CHECK(s_bs == armctl::Status::ok);
  REQUIRE(st.status == armctl::Status::ok);
  CHECK(armctl::all_finite(storage.tau));
}

TEST_CASE("the Panda's torques near the reference stay finite and within its limits") {
  const Panda panda = load_panda();
  const armctl::SinusoidReferenceT<7> ref = panda_reference(panda);
  armctl::BacksteppingController<7, Panda> bs{armctl::BacksteppingParams<7, Panda>(panda)};
  const armctl::ReferenceSampleT<7> r = ref.sample(0.0);
  V7 tau;
  REQUIRE(bs.step(0.0, r.xd, r.xd_dot, r, 1e-3, tau) == armctl::Status::ok);
  // On the reference (z1 = 0, z2 = 0, Ŵ = 0) the law (9) is C̄ α + Ḡ: gravity compensation.
  const V7 G = gravity(panda, r.xd);
  const V7 C_alpha = coriolis(panda, r.xd, r.xd_dot) * r.xd_dot;
  CHECK((tau - (G + C_alpha)).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + G.cwiseAbs().maxCoeff()));
  CHECK(tau.head<4>().cwiseAbs().maxCoeff() < 87.0);
  CHECK(tau.tail<3>().cwiseAbs().maxCoeff() < 12.0);
}

TEST_CASE("the one-period gain bound on the Panda names the gain and a joint") {
  const Panda panda = load_panda();
  armctl::FVParams<7, Panda> p(panda);
  const double dt = 1e-3;
  CHECK(!armctl::gain_bound_problem(p, dt));  // r1 = 10 << 2 · λmin(M̄) / dt
  p.r1 = 1e5;
  const armctl::GainBoundProblem prob = armctl::gain_bound_problem(p, dt);
  REQUIRE(prob);
  CHECK(std::string(prob.gain) == "r1");
  CHECK(prob.joint >= 0);
  CHECK(prob.joint < 7);
  CHECK(prob.bound == doctest::Approx(2.0 * min_inertia_eigenvalue(panda) / dt));
}
