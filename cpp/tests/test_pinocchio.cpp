// test_pinocchio.cpp — doctest tests of PinocchioModel<NJ> (armctl/pinocchio_model.hpp) and its
// URDF loader (armctl/pinocchio_urdf.hpp):
//   * the paper's 2-link arm written as a URDF in this test equals model.hpp's closed form
//     (M, C, G, q̈ to 1e-12 at random states, Table 1 and random arms);
//   * the Panda (example-robot-data, fingers locked): M symmetric positive definite with the
//     armature on its diagonal, C q̇ + G = rnea(q, q̇, 0), Ṁ − 2C skew (Lemma 2), the forward
//     dynamics solving (1), the URDF's torque limits;
//   * no evaluation allocates: every malloc of the program (Pinocchio's libraries included) and
//     every operator new is counted;
//   * bad input: missing file, unparsable URDF, wrong joint count, unknown joint, a link inertia
//     that is not positive definite → std::invalid_argument naming the file and the joint.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "armctl/pinocchio_urdf.hpp"
#include "counting_malloc.hpp"  // g_mallocs: every malloc, Pinocchio's libraries included
#include "counting_new.hpp"


namespace {

using armctl::PinocchioModel;
using armctl::UrdfSpec;
using V2 = Eigen::Matrix<double, 2, 1>;
using V7 = Eigen::Matrix<double, 7, 1>;
using M7 = Eigen::Matrix<double, 7, 7>;

long heap_events() { return g_allocations.load() + g_mallocs.load(); }

std::string num(double x) {
  std::ostringstream o;
  o.precision(17);
  o << x;
  return o.str();
}

// The paper's arm (model.hpp) as a URDF: joint axes z, link i along its x axis, COM at
// (lc_i, 0, 0), inertia I_i about z at the COM (the other principal moments do not enter planar
// motion); joint 2 at (l1, 0, 0). With gravity (0, −g, 0), q = 0 is horizontal as in model.hpp.
std::string arm_urdf(const armctl::ArmParams& p, double ixx1 = -1.0) {
  auto link = [](const char* name, double m, double lc, double I, double ixx) {
    return std::string("<link name=\"") + name + "\"><inertial><origin xyz=\"" + num(lc) +
           " 0 0\"/><mass value=\"" + num(m) + "\"/><inertia ixx=\"" + num(ixx < 0 ? I : ixx) +
           "\" ixy=\"0\" ixz=\"0\" iyy=\"" + num(I) + "\" iyz=\"0\" izz=\"" + num(I) +
           "\"/></inertial></link>";
  };
  auto joint = [](const char* name, const char* parent, const char* child, double x) {
    return std::string("<joint name=\"") + name + "\" type=\"revolute\"><parent link=\"" +
           parent + "\"/><child link=\"" + child + "\"/><origin xyz=\"" + num(x) +
           " 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3.14159\" upper=\"3.14159\" "
           "effort=\"1000\" velocity=\"100\"/></joint>";
  };
  return "<?xml version=\"1.0\"?><robot name=\"paper2\"><link name=\"base\"/>" +
         joint("joint1", "base", "link1", 0.0) + link("link1", p.m1, p.lc1, p.I1, ixx1) +
         joint("joint2", "link1", "link2", p.l1) + link("link2", p.m2, p.lc2, p.I2, -1.0) +
         "</robot>";
}

PinocchioModel<2> arm_model(const armctl::ArmParams& p) {
  UrdfSpec spec;
  spec.urdf = arm_urdf(p);
  spec.gravity = Eigen::Vector3d(0.0, -p.g, 0.0);
  return armctl::load_pinocchio_model<2>(spec);
}

UrdfSpec panda_spec() {
  UrdfSpec spec;
  spec.urdf = ARMCTL_PANDA_URDF;
  spec.locked_joints = {"panda_finger_joint1", "panda_finger_joint2"};
  return spec;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("the paper's arm from URDF equals the closed form of model.hpp") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159), speed(-5.0, 5.0),
      u(0.0, 1.0);
  for (int arm_i = 0; arm_i < 4; ++arm_i) {
    armctl::ArmParams p;
    if (arm_i > 0) {
      p.m1 = 0.1 + 5 * u(rng), p.m2 = 0.1 + 5 * u(rng), p.l1 = 0.1 + u(rng), p.l2 = 0.1 + u(rng);
      p.lc1 = p.l1 * u(rng), p.lc2 = p.l2 * u(rng), p.I1 = 1e-3 + 0.2 * u(rng);
      p.I2 = 1e-3 + 0.2 * u(rng), p.g = 1.0 + 9.0 * u(rng);
    }
    const PinocchioModel<2> m = arm_model(p);
    CHECK(m.joint_names() == std::vector<std::string>{"joint1", "joint2"});
    for (int k = 0; k < 250; ++k) {
      const V2 q(angle(rng), angle(rng)), qd(speed(rng), speed(rng));
      const V2 tau(speed(rng), speed(rng)), f(speed(rng), speed(rng));
      CHECK((inertia(m, q) - armctl::inertia(p, q)).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((coriolis(m, q, qd) - armctl::coriolis(p, q, qd)).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((gravity(m, q) - armctl::gravity(p, q)).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((forward_dynamics(m, q, qd, tau, f) - armctl::forward_dynamics(p, q, qd, tau, f))
                .cwiseAbs()
                .maxCoeff() < 1e-10);
    }
  }
}

TEST_CASE("the Panda: structure, limits, armature, mechanics identities") {
  const V7 armature = V7::Constant(0.1);
  const PinocchioModel<7> m = armctl::load_pinocchio_model<7>(panda_spec(), armature);
  const PinocchioModel<7> bare = armctl::load_pinocchio_model<7>(panda_spec());
  REQUIRE(m.joint_names().size() == 7);
  CHECK(m.joint_names()[0] == "panda_joint1");
  CHECK(m.joint_names()[6] == "panda_joint7");
  for (int i = 0; i < 7; ++i) CHECK(m.effort_limit()(i) == doctest::Approx(i < 4 ? 87.0 : 12.0));
  CHECK(m.gravity_vector()(2) == doctest::Approx(-9.81));
  // the URDF has no rotor inertia: a small λmin, raised by (about) the armature
  CHECK(bare.lambda_min() > 0.0);
  CHECK(bare.lambda_min() < 0.05);
  CHECK(m.lambda_min() >= bare.lambda_min() + 0.1 - 1e-9);

  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0), speed(-2.0, 2.0);
  const V7 lo = m.lower_position_limit(), hi = m.upper_position_limit();
  for (int k = 0; k < 100; ++k) {
    V7 q, qd, tau, f;
    for (int i = 0; i < 7; ++i) {
      q(i) = lo(i) + (hi(i) - lo(i)) * u(rng), qd(i) = speed(rng);
      tau(i) = 10 * speed(rng), f(i) = speed(rng);
    }
    const M7 M = inertia(m, q);
    CHECK(M == M.transpose());
    CHECK(((M - inertia(bare, q)) - M7(armature.asDiagonal())).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(Eigen::SelfAdjointEigenSolver<M7>(M).eigenvalues()(0) >= m.lambda_min() * 0.5);
    const M7 C = coriolis(m, q, qd);
    const V7 G = gravity(m, q);
    CHECK((C * qd + G - m.bias(q, qd)).cwiseAbs().maxCoeff() < 1e-12);
    // Lemma 2: Ṁ (central difference along q̇) − 2C is skew
    const double eps = 1e-6;
    const M7 Mdot = (inertia(m, q + eps * qd) - inertia(m, q - eps * qd)) / (2 * eps);
    const M7 N = Mdot - 2 * C;
    CHECK((N + N.transpose()).cwiseAbs().maxCoeff() < 1e-7);
    // (1) solved by the articulated-body algorithm
    const V7 qdd = forward_dynamics(m, q, qd, tau, f);
    CHECK((M * qdd + C * qd + G - (tau - f)).cwiseAbs().maxCoeff() < 1e-9);
    // the one-pass M a + C w + G (Niemeyer–Slotine) equals the matrix form
    V7 a, w;
    for (int i = 0; i < 7; ++i) a(i) = speed(rng), w(i) = speed(rng);
    CHECK((mcw_g(m, q, qd, a, w) - (M * a + C * w + G)).cwiseAbs().maxCoeff() < 1e-12);
    const auto t = dynamics_terms(m, q, qd);
    CHECK(t.M == M);
    CHECK(t.C == C);
    CHECK(t.G == G);
  }
}

TEST_CASE("no evaluation allocates (malloc and operator new counted)") {
  const PinocchioModel<7> m = armctl::load_pinocchio_model<7>(panda_spec(), V7::Constant(0.1));
  V7 q = m.q_mid(), qd = V7::Constant(0.3), tau = V7::Constant(1.0), f = V7::Zero();
  double sink = 0.0;
  const long before = heap_events();
  for (int k = 0; k < 100; ++k) {
    q(k % 7) += 1e-3;
    sink += inertia(m, q)(0, 0) + coriolis(m, q, qd)(1, 2) + gravity(m, q)(3);
    sink += forward_dynamics(m, q, qd, tau, f)(4) + m.bias(q, qd)(5);
    sink += dynamics_terms(m, q, qd).M(6, 6) + min_inertia_eigenvalue(m);
    sink += mcw_g(m, q, qd, tau, qd)(2);
  }
  CHECK(heap_events() - before == 0);
  CHECK(std::isfinite(sink));
#if !defined(__SANITIZE_ADDRESS__)
  // the counters see allocations: a fresh Data allocates
  const long b2 = heap_events();
  pinocchio::Data scratch(m.pinocchio_model());
  CHECK(heap_events() - b2 > 0);
#endif
}

TEST_CASE("bad input names the file and the joint; nothing is built") {
  const std::string missing = "/nonexistent/robot.urdf";
  UrdfSpec spec;
  spec.urdf = missing;
  std::string e = error_of([&] { armctl::load_pinocchio_model<2>(spec); });
  CHECK(contains(e, missing));
  CHECK(contains(e, "not found"));

  spec.urdf = "<robot name=\"broken\"><link name=\"a\"></robot>";
  e = error_of([&] { armctl::load_pinocchio_model<2>(spec); });
  CHECK(contains(e, "URDF string 'broken'"));
  CHECK(contains(e, "does not parse"));

  // the Panda with its fingers: 9 joints, not 7 — the message lists them
  UrdfSpec panda = panda_spec();
  panda.locked_joints.clear();
  e = error_of([&] { armctl::load_pinocchio_model<7>(panda); });
  CHECK(contains(e, "panda.urdf"));
  CHECK(contains(e, "nq = 9"));
  CHECK(contains(e, "panda_finger_joint1"));

  panda.locked_joints = {"panda_finger_joint1", "no_such_joint"};
  e = error_of([&] { armctl::load_pinocchio_model<7>(panda); });
  CHECK(contains(e, "'no_such_joint'"));

  // chosen joints: the first two of the Panda's arm, every other joint locked
  UrdfSpec two = panda_spec();
  two.joints = {"panda_joint1", "panda_joint2"};
  CHECK(armctl::load_pinocchio_model<2>(two).joint_names()[1] == "panda_joint2");

  // link 1 with a rotational inertia that is not positive definite
  spec.urdf = arm_urdf(armctl::ArmParams{}, 0.0);  // ixx = 0 while the mass is > 0
  e = error_of([&] { armctl::load_pinocchio_model<2>(spec); });
  CHECK(contains(e, "link 'link1'"));
  CHECK(contains(e, "joint 'joint1'"));
  CHECK(contains(e, "positive definite"));

  const auto r = armctl::try_load_pinocchio_model<2>(spec);
  CHECK_FALSE(r.ok());
  CHECK(contains(r.error, "link 'link1'"));
  spec.urdf = arm_urdf(armctl::ArmParams{});
  CHECK(armctl::try_load_pinocchio_model<2>(spec).ok());

  // a negative armature names the joint
  e = error_of([&] { armctl::load_pinocchio_model<2>(spec, V2(0.1, -1.0)); });
  CHECK(contains(e, "joint 'joint2'"));
}
