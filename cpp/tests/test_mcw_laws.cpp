// test_mcw_laws.cpp — doctest tests of the one-pass path of the laws (armctl/one_pass.hpp) on
// the Panda (7 joints, fingers locked, armature 0.1 kg m²; nominal model 60 %):
//   * PinocchioModel's mcw_g, M a + C w + G in one passivity-based Newton–Euler pass, against
//     Pinocchio's own matrices (crba + computeCoriolisMatrix + computeGeneralizedGravity, called
//     here directly) at 1,000 random states, and its observer outputs M q̇ and Cᵀ q̇ − G;
//   * the FV law (19) and the backstepping law (9) on the one pass against the same laws on the
//     matrix path (the Panda behind MatrixPath, matrix_path.hpp, so the laws fall back
//     to dynamics_terms), step by step over 1,000 random states, observer off and on, and the
//     hardened FV preset: τ, the estimates and the observer's d̂ agree to 1e-12 relative;
//   * the traits: ArmParams (closed form, must stay bit-identical) and the wrapper take the
//     matrix path, PinocchioModel the one pass;
//   * no step and no pass allocates (no_alloc_region.hpp, and every malloc counted).
#include "no_alloc_region.hpp"  // first: defines eigen_assert before any Eigen header

#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "armctl/armctl.hpp"
#include "armctl/matrix_path.hpp"
#include "armctl/pinocchio_urdf.hpp"
#include "panda.hpp"
#include "counting_malloc.hpp"  // g_mallocs: every malloc, Pinocchio's libraries included

namespace {

using armctl_test::load_panda;
using armctl_test::Panda;
using V7 = armctl::Vec<7>;
using M7 = armctl::Mat<7>;
using Ref = Eigen::Ref<const Eigen::VectorXd>;

/// The Panda with the matrix interface only (matrix_path.hpp): the laws take the matrix path.
using MatrixOnly = armctl::MatrixPath<Panda>;

/// |x − y|∞ / max(1, |y|∞): relative to the size of the truth, absolute below 1.
double rel(const V7& x, const V7& y) {
  return (x - y).cwiseAbs().maxCoeff() / std::max(1.0, y.cwiseAbs().maxCoeff());
}
double rel(double x, double y) { return std::abs(x - y) / std::max(1.0, std::abs(y)); }

struct Sampler {
  std::mt19937_64 rng{20261216};
  std::uniform_real_distribution<double> u{0.0, 1.0}, s{-2.0, 2.0};
  V7 lo, hi;
  explicit Sampler(const Panda& m) : lo(m.lower_position_limit()), hi(m.upper_position_limit()) {}
  V7 q() {
    V7 x;
    for (int i = 0; i < 7; ++i) x(i) = lo(i) + (hi(i) - lo(i)) * u(rng);
    return x;
  }
  V7 v(double scale = 1.0) {
    V7 x;
    for (int i = 0; i < 7; ++i) x(i) = scale * s(rng);
    return x;
  }
  /// A reference sample near q (within 0.2 rad), so the laws' errors stay moderate.
  armctl::ReferenceSampleT<7> ref(const V7& q) {
    armctl::ReferenceSampleT<7> r;
    r.xd = q + 0.1 * v();
    r.xd_dot = v();
    r.xd_ddot = v(2.0);
    return r;
  }
};

constexpr double kTol = 1e-12;
constexpr int kStates = 1000;

}  // namespace

TEST_CASE("the traits: the closed-form arm keeps the matrix path, the Panda takes the one pass") {
  static_assert(!armctl::has_mcw_g_v<armctl::ArmParams>);
  static_assert(!armctl::has_mcw_g_v<MatrixOnly>);
  static_assert(armctl::has_mcw_g_v<Panda>);
  static_assert(armctl::has_mcw_g_momentum_v<Panda>);
  static_assert(!armctl::FVLaw<7, armctl::ArmParams>::kOnePass);
  static_assert(!armctl::BacksteppingLaw<7, armctl::ArmParams>::kOnePass);
  static_assert(armctl::FVLaw<7, Panda>::kOnePass);
  static_assert(armctl::BacksteppingLaw<7, Panda>::kOnePass);
  static_assert(!armctl::FVLaw<7, MatrixOnly>::kOnePass);
  static_assert(std::is_same_v<armctl::ObserverTermsOf<armctl::ArmParams>,
                               armctl::DynamicsTerms<2>>);
  static_assert(std::is_same_v<armctl::ObserverTermsOf<Panda>, armctl::MomentumTerms<7>>);
  CHECK(true);
}

TEST_CASE("mcw_g against Pinocchio's matrices at 1,000 random states (plant and 60 % nominal)") {
  const Panda plant = load_panda();
  const Panda nominal = plant.scaled(0.6);
  Sampler smp(plant);
  for (const Panda* m : {&plant, &nominal}) {
    const pinocchio::Model& pm = m->pinocchio_model();
    pinocchio::Data pd(pm);
    double worst = 0.0, worst_obs = 0.0;
    for (int k = 0; k < kStates; ++k) {
      const V7 q = smp.q(), qd = smp.v(), a = smp.v(5.0), w = smp.v();
      // Pinocchio's own algorithms, independent of PinocchioModel's evaluations
      pinocchio::crba(pm, pd, Ref(q));
      const M7 M = pd.M.selfadjointView<Eigen::Upper>();
      const M7 C = pinocchio::computeCoriolisMatrix(pm, pd, Ref(q), Ref(qd));
      const V7 G = pinocchio::computeGeneralizedGravity(pm, pd, Ref(q));
      const V7 truth = M * a + C * w + G;
      V7 p, g;
      const V7 one = mcw_g(*m, q, qd, a, w);
      const V7 two = mcw_g(*m, q, qd, a, w, p, g);
      CHECK(one == two);  // the momentum outputs do not change the torque pass
      worst = std::max(worst, rel(one, truth));
      worst_obs = std::max({worst_obs, rel(p, (M * qd).eval()),
                            rel(g, (C.transpose() * qd - G).eval())});
    }
    MESSAGE("mcw_g worst ", worst, ", observer terms worst ", worst_obs);
    CHECK(worst <= kTol);
    CHECK(worst_obs <= kTol);
  }
}

namespace {

/// Steps the one-pass and the matrix-path controller of one law on the same kStates random
/// inputs (states carried on: the estimates and the observer evolve) and returns the worst
/// relative difference of τ, the estimates and d̂ over all steps; every step must return ok.
template <class Fast, class Slow, class Compare>
double compare_laws(Fast& fast, Slow& slow, Sampler& smp, Compare&& compare_state) {
  double worst = 0.0;
  double t = 0.0;
  for (int k = 0; k < kStates; ++k) {
    const V7 q = smp.q(), qd = smp.v();
    const armctl::ReferenceSampleT<7> r = smp.ref(q);
    const double dt = (k % 2) ? 1e-3 : 5e-4;
    t += dt;
    V7 tf, ts;
    const armctl::Status sf = fast.step(t, q, qd, r, dt, tf);
    const armctl::Status ss = slow.step(t, q, qd, r, dt, ts);
    REQUIRE(sf == armctl::Status::ok);
    REQUIRE(ss == armctl::Status::ok);
    worst = std::max({worst, rel(tf, ts), rel(fast.output().d_hat, slow.output().d_hat),
                      compare_state(fast.state(), slow.state())});
  }
  return worst;
}

/// The Panda plant, its 60 % nominal model, and the same nominal seen through its matrices only.
struct Models {
  Panda plant = load_panda();
  Panda nominal = plant.scaled(0.6);
  MatrixOnly nominal_m{nominal};
};

}  // namespace

TEST_CASE("FV (19) on the one pass equals the matrix path: observer off, on, hardened") {
  const Models models;
  const Panda& plant = models.plant;
  const Panda& nominal = models.nominal;
  const MatrixOnly& nominal_m = models.nominal_m;
  for (int variant = 0; variant < 3; ++variant) {
    armctl::FVParams<7, Panda> pf(nominal);
    armctl::FVParams<7, MatrixOnly> ps(nominal_m);
    if (variant == 1) pf.observer.enabled = ps.observer.enabled = true;
    if (variant == 2) {
      pf = armctl::FVParams<7, Panda>::hardened(1e-3, pf);
      ps = armctl::FVParams<7, MatrixOnly>::hardened(1e-3, ps);
      REQUIRE(pf.observer.enabled);
      CHECK(pf.robust_gain_max == ps.robust_gain_max);
    }
    armctl::FVController<7, Panda> fast(pf);
    armctl::FVController<7, MatrixOnly> slow(ps);
    Sampler smp(plant);
    const double worst = compare_laws(fast, slow, smp, [](const auto& a, const auto& b) {
      return std::max({rel(a.a_hat, b.a_hat), rel(a.theta_hat, b.theta_hat),
                       rel(a.observer.p_prev, b.observer.p_prev),
                       rel(a.observer.g_prev, b.observer.g_prev)});
    });
    MESSAGE("FV variant ", variant, " worst ", worst);
    CHECK(worst <= kTol);
    if (variant > 0) CHECK(fast.output().d_hat.cwiseAbs().maxCoeff() > 0.0);  // observer acted
  }
}

TEST_CASE("backstepping (9) on the one pass equals the matrix path: observer off and on") {
  const Models m;
  for (int variant = 0; variant < 2; ++variant) {
    armctl::BacksteppingParams<7, Panda> pf(m.nominal);
    armctl::BacksteppingParams<7, MatrixOnly> ps(m.nominal_m);
    pf.observer.enabled = ps.observer.enabled = (variant == 1);
    armctl::BacksteppingController<7, Panda> fast(pf);
    armctl::BacksteppingController<7, MatrixOnly> slow(ps);
    Sampler smp(m.plant);
    const double worst = compare_laws(fast, slow, smp, [](const auto& a, const auto& b) {
      const double dW = (a.W_hat - b.W_hat).cwiseAbs().maxCoeff() /
                        std::max(1.0, b.W_hat.cwiseAbs().maxCoeff());
      return std::max({dW, rel(a.theta_hat, b.theta_hat),
                       rel(a.observer.p_prev, b.observer.p_prev),
                       rel(a.observer.g_prev, b.observer.g_prev)});
    });
    MESSAGE("backstepping variant ", variant, " worst ", worst);
    CHECK(worst <= kTol);
  }
}

TEST_CASE("a law on the one pass is the law: (9) on the reference is C̄ α + Ḡ from the matrices") {
  // Independent of both code paths' sharing: z1 = z2 = 0 and Ŵ = 0 leave τ = C̄(q, q̇) α + Ḡ,
  // here from Pinocchio's computeCoriolisMatrix and computeGeneralizedGravity directly.
  const Panda plant = load_panda();
  const Panda nominal = plant.scaled(0.6);
  const pinocchio::Model& pm = nominal.pinocchio_model();
  pinocchio::Data pd(pm);
  Sampler smp(plant);
  armctl::BacksteppingController<7, Panda> bs{armctl::BacksteppingParams<7, Panda>(nominal)};
  for (int k = 0; k < 100; ++k) {
    armctl::ReferenceSampleT<7> r;
    r.xd = smp.q(), r.xd_dot = smp.v(), r.xd_ddot = smp.v();
    bs.reset();
    V7 tau;
    REQUIRE(bs.step(0.0, r.xd, r.xd_dot, r, 1e-3, tau) == armctl::Status::ok);
    const M7 C = pinocchio::computeCoriolisMatrix(pm, pd, Ref(r.xd), Ref(r.xd_dot));
    const V7 G = pinocchio::computeGeneralizedGravity(pm, pd, Ref(r.xd));
    // θ̂ = 0 and z2 = 0: the robust term vanishes
    CHECK(rel(tau, (C * r.xd_dot + G).eval()) <= kTol);
  }
}

TEST_CASE("no one-pass step allocates (observer off and on, hardened FV)") {
  const Panda plant = load_panda();
  const Panda nominal = plant.scaled(0.6);
  armctl::FVParams<7, Panda> p_off(nominal);
  armctl::FVParams<7, Panda> p_hard = armctl::FVParams<7, Panda>::hardened(1e-3, p_off);
  armctl::BacksteppingParams<7, Panda> b_off(nominal), b_on(nominal);
  b_on.observer.enabled = true;
  armctl::FVController<7, Panda> f1(p_off), f2(p_hard);
  armctl::BacksteppingController<7, Panda> b1(b_off), b2(b_on);
  Sampler smp(plant);
  std::vector<V7> qs, qds;
  std::vector<armctl::ReferenceSampleT<7>> refs;
  for (int k = 0; k < 64; ++k) {
    qs.push_back(smp.q()), qds.push_back(smp.v());
    refs.push_back(smp.ref(qs.back()));
  }
  int not_ok = 0;
  double sink = 0.0;
  const long mallocs = g_mallocs.load();
  {
    NoAllocRegion region;
    V7 tau, pm, dr;
    for (int k = 0; k < 256; ++k) {
      const int i = k % 64;
      const double t = 1e-3 * k;
      not_ok += f1.step(t, qs[i], qds[i], refs[i], 1e-3, tau) != armctl::Status::ok;
      not_ok += f2.step(t, qs[i], qds[i], refs[i], 1e-3, tau) != armctl::Status::ok;
      not_ok += b1.step(t, qs[i], qds[i], refs[i], 1e-3, tau) != armctl::Status::ok;
      not_ok += b2.step(t, qs[i], qds[i], refs[i], 1e-3, tau) != armctl::Status::ok;
      sink += tau(0) + mcw_g(nominal, qs[i], qds[i], tau, qds[i], pm, dr)(1) + pm(2) + dr(3);
    }
    CHECK(region.count() == 0);
  }
  CHECK(g_mallocs.load() - mallocs == 0);
  CHECK(not_ok == 0);
  CHECK(std::isfinite(sink));
}
