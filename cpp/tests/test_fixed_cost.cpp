// test_fixed_cost.cpp (doctest) — the paths that make a step's fixed cost smaller give the answer
// of the checks they stand in for, in every case those checks distinguish.
//
// The cheaper step (docs/DESIGN.md, "Where a step's instructions go") added three fast paths
// whose other side is taken only on rare input, so a benchmark run never exercises it:
//   * safety.hpp's packed measurement check (detail::measurement_ok): true exactly when every
//     number of the sample is finite and inside the SafetyParams ranges (the predicates are
//     written out here, independently of safety.hpp), for each input entry made NaN, ±Inf, or
//     put just inside / just outside its limit, with and without limits, n = 2 and n = 3 (the
//     odd joint takes the scalar tail); measurement_fault's status and name for the same inputs;
//   * the AVX2 sin/cos kernel's own range test: a lane with |x| > kFastTrigMax or non-finite x
//     makes every lane std::sin / std::cos (the rule of the portable path), K = 2, 3, 4, on both
//     SIMD paths, through sincos_pad4 and sincos_n;
//   * the AVX2 exp kernels' out-of-line std::exp: a Gaussian exponent below −708 (an input far
//     from every centre) gives std::exp of that exponent in every node, on both paths;
// and the nominal model's terms formed ahead (configuration_terms, dynamics_terms from ArmTrig)
// are dynamics_terms(p, q, q̇) and inertia / coriolis / gravity bit for bit.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "armctl/armctl.hpp"
#include "same_bits.hpp"

namespace {

using armctl::Status;

bool same_double(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The measurement of NJ joints as one flat list: t, then q, q̇, x_d, ẋ_d, ẍ_d (NJ each).
template <int NJ>
struct Sample {
  double t = 0.25;
  armctl::Vec<NJ> q, qd;
  armctl::ReferenceSampleT<NJ> ref;
  Sample() {
    for (int i = 0; i < NJ; ++i) {
      q(i) = 0.1 * (i + 1);
      qd(i) = -0.2 * (i + 1);
      ref.xd(i) = 0.3 - 0.1 * i;
      ref.xd_dot(i) = 0.05 * i;
      ref.xd_ddot(i) = -0.5 + i;
    }
  }
  double& entry(int k) {
    if (k == 0) return t;
    --k;
    armctl::Vec<NJ>* v[5] = {&q, &qd, &ref.xd, &ref.xd_dot, &ref.xd_ddot};
    return (*v[k / NJ])(k % NJ);
  }
  static constexpr int kEntries = 1 + 5 * NJ;
};

/// The documented acceptance rule (safety.hpp, docs/REALTIME.md) written out: every entry
/// finite, t_min ≤ t ≤ t_max, q_min ≤ q ≤ q_max, |v| ≤ its limit for q̇ and the reference.
template <int NJ>
bool accepted(const armctl::SafetyParamsT<NJ>& p, const Sample<NJ>& x) {
  Sample<NJ> y = x;
  for (int k = 0; k < Sample<NJ>::kEntries; ++k)
    if (!std::isfinite(y.entry(k))) return false;
  if (x.t < p.t_min || x.t > p.t_max) return false;
  for (int i = 0; i < NJ; ++i) {
    if (x.q(i) < p.q_min(i) || x.q(i) > p.q_max(i)) return false;
    if (std::fabs(x.qd(i)) > p.qd_max(i)) return false;
    if (std::fabs(x.ref.xd(i)) > p.xd_max(i)) return false;
    if (std::fabs(x.ref.xd_dot(i)) > p.xd_dot_max(i)) return false;
    if (std::fabs(x.ref.xd_ddot(i)) > p.xd_ddot_max(i)) return false;
  }
  return true;
}

/// Limits on every field (each entry's limit 1.0 above its value in Sample, or the range
/// [value − 1, value + 1] for t and q).
template <int NJ>
armctl::SafetyParamsT<NJ> limited() {
  armctl::SafetyParamsT<NJ> p;
  const Sample<NJ> x;
  p.t_min = x.t - 1.0;
  p.t_max = x.t + 1.0;
  for (int i = 0; i < NJ; ++i) {
    p.q_min(i) = x.q(i) - 1.0;
    p.q_max(i) = x.q(i) + 1.0;
    p.qd_max(i) = std::fabs(x.qd(i)) + 1.0;
    p.xd_max(i) = std::fabs(x.ref.xd(i)) + 1.0;
    p.xd_dot_max(i) = std::fabs(x.ref.xd_dot(i)) + 1.0;
    p.xd_ddot_max(i) = std::fabs(x.ref.xd_ddot(i)) + 1.0;
  }
  return p;
}

/// For each entry and each bad or borderline value: measurement_ok against the written-out rule,
/// and measurement_fault's status (ok, non_finite_input or out_of_range_input) against it.
template <int NJ>
void check_measurement(const armctl::SafetyParamsT<NJ>& p) {
  const double values[] = {kNaN, kInf, -kInf, 1e6, -1e6, 0.999999, 1.000001, -0.999999,
                           -1.000001};
  int cases = 0, rejected = 0;
  for (int k = 0; k < Sample<NJ>::kEntries; ++k) {
    for (double v : values) {
      for (bool offset : {false, true}) {  // v itself, or v added to the entry's value
        Sample<NJ> x;
        x.entry(k) = offset ? x.entry(k) + v : v;
        const bool want = accepted(p, x);
        const bool got = armctl::detail::measurement_ok(p, x.t, x.q, x.qd, x.ref);
        CAPTURE(k);
        CAPTURE(v);
        CAPTURE(offset);
        CHECK(got == want);
        Status st = Status::ok;
        const char* name = armctl::measurement_fault(p, x.t, x.q, x.qd, x.ref, st);
        CHECK((name == nullptr) == want);
        const bool finite = std::isfinite(x.entry(k));
        CHECK(st == (want ? Status::ok
                          : finite ? Status::out_of_range_input : Status::non_finite_input));
        ++cases;
        rejected += !want;
      }
    }
  }
  // the unchanged sample passes
  const Sample<NJ> good;
  CHECK(armctl::detail::measurement_ok(p, good.t, good.q, good.qd, good.ref));
  CHECK(rejected > 0);
  CHECK(rejected < cases);
}

}  // namespace

TEST_CASE("packed measurement check: the documented rule, entry by entry, n = 2 and 3") {
  check_measurement(armctl::SafetyParamsT<2>{});
  check_measurement(limited<2>());
  check_measurement(armctl::SafetyParamsT<3>{});
  check_measurement(limited<3>());
}

TEST_CASE("packed measurement check: the field it names is the bad one") {
  const auto p = limited<2>();
  const char* names[] = {"t", "q", "qd", "reference.xd", "reference.xd_dot",
                         "reference.xd_ddot"};
  for (int k = 0; k < Sample<2>::kEntries; ++k) {
    for (double v : {kNaN, 10.0}) {
      Sample<2> x;
      x.entry(k) = v;
      Status st = Status::ok;
      const char* name = armctl::measurement_fault(p, x.t, x.q, x.qd, x.ref, st);
      REQUIRE(name != nullptr);
      CHECK(std::strcmp(name, names[k == 0 ? 0 : 1 + (k - 1) / 2]) == 0);
      CHECK(st == (std::isnan(v) ? Status::non_finite_input : Status::out_of_range_input));
    }
  }
}

namespace {

/// sincos_pad4<K> and sincos_n<K> of x against std::sin / std::cos, bit for bit, every lane.
template <int K>
void check_libm_lanes(const double* x) {
  double s4[4], c4[4], sn[K], cn[K];
  armctl::detail::sincos_pad4<K>(x, s4, c4);
  armctl::detail::sincos_n<K>(x, sn, cn);
  for (int i = 0; i < K; ++i) {
    CAPTURE(i);
    CHECK(same_double(s4[i], std::sin(x[i])));
    CHECK(same_double(c4[i], std::cos(x[i])));
    CHECK(same_double(sn[i], std::sin(x[i])));
    CHECK(same_double(cn[i], std::cos(x[i])));
  }
}

template <int K>
void check_out_of_range() {
  const double bad[] = {1e5 * (1.0 + 1e-15), -2e5, 1e300, kNaN, kInf, -kInf};
  for (int lane = 0; lane < K; ++lane) {
    for (double b : bad) {
      double x[4] = {0.3, -1.2, 2.5, 0.7};
      x[lane] = b;
      CAPTURE(K);
      CAPTURE(lane);
      CAPTURE(b);
      check_libm_lanes<K>(x);
    }
  }
}

}  // namespace

TEST_CASE("sin/cos: one lane out of the kernel's range makes every lane libm, both paths") {
  int paths = 0;
  for (armctl::SimdPath path : {armctl::SimdPath::sse2, armctl::SimdPath::avx2}) {
    if (!armctl::set_simd_path(path)) continue;
    ++paths;
    check_out_of_range<2>();
    check_out_of_range<3>();
    check_out_of_range<4>();
    // in range (|x| = kFastTrigMax is still the kernel's): the portable kernel's bits
    const double x[4] = {armctl::detail::kFastTrigMax, -armctl::detail::kFastTrigMax, 0.5, -3.0};
    double s[4], c[4], s0[4], c0[4];
    armctl::detail::sincos_pad4<4>(x, s, c);
    armctl::detail::sincos_lanes<4>(x, s0, c0);
    for (int i = 0; i < 4; ++i) {
      CHECK(same_double(s[i], s0[i]));
      CHECK(same_double(c[i], c0[i]));
    }
  }
  CHECK(paths >= 1);
}

TEST_CASE("exp: a Gaussian exponent below -708 makes every node std::exp, both paths") {
  armctl::RbfNetwork<7, 4> net;  // default: uniform centres on [-1.5, 1.5], widths 2
  // inputs far from every centre: the exponents of some or all nodes below −708 (x = 38·1: from
  // about −666 to −780, so in-range, subnormal and zero results in one block)
  const std::vector<Eigen::Vector4d> inputs = {
      Eigen::Vector4d::Constant(38.0), Eigen::Vector4d(60.0, 30.0, 60.0, -14.9),
      Eigen::Vector4d(-75.0, -37.5, -75.0, 18.85), Eigen::Vector4d::Constant(1e3)};
  int paths = 0;
  for (armctl::SimdPath path : {armctl::SimdPath::sse2, armctl::SimdPath::avx2}) {
    if (!armctl::set_simd_path(path)) continue;
    ++paths;
    for (const Eigen::Vector4d& x : inputs) {
      const Eigen::Matrix<double, 7, 1> s = net.evaluate(x);
      int below = 0;
      for (int j = 0; j < 7; ++j) {
        // S_j = exp(−‖x − c_j‖² / (2 b_j²)) of sec. 2.2, the exponent formed as the uniform
        // shortcut forms it (rbf_network.hpp): ‖x‖² + v_j (4 v_j − 2 Σ x_i), times −1/(2·2²)
        const double v = net.centres()(0, j);
        const double d2 = std::max(v * (4.0 * v - 2.0 * x.sum()) + x.squaredNorm(), 0.0);
        const double arg = d2 * (-0.5 / (2.0 * 2.0));
        below += arg < -708.0;
        CAPTURE(x.transpose());
        CAPTURE(j);
        CHECK(same_double(s(j), std::exp(arg)));
      }
      CHECK(below > 0);
    }
  }
  CHECK(paths >= 1);
}

TEST_CASE("nominal model terms formed ahead: dynamics_terms and inertia/coriolis/gravity bits") {
  const armctl::ArmParams p = armctl::nominal(armctl::ArmParams{}, 0.6);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> near(-4.0, 4.0), far(-3e5, 3e5);
  for (int it = 0; it < 2000; ++it) {
    const armctl::Vec2 q(it % 5 ? near(rng) : far(rng), near(rng)), qd(near(rng), near(rng));
    const auto cfg = armctl::configuration_terms(p, q);
    const armctl::DynamicsTerms<2> a = armctl::dynamics_terms(p, cfg, qd);
    const armctl::DynamicsTerms<2> b = armctl::dynamics_terms(p, q, qd);
    CHECK(same_bits(a.M, b.M));
    CHECK(same_bits(a.C, b.C));
    CHECK(same_bits(a.G, b.G));
    CHECK(same_bits(a.M, armctl::inertia(p, q)));
    CHECK(same_bits(a.C, armctl::coriolis(p, q, qd)));
    CHECK(same_bits(a.G, armctl::gravity(p, q)));
    // and the trig terms are sin/cos of the angles (within the kernel's documented ~2 ulp)
    CHECK(std::fabs(cfg.c1 - std::cos(q(0))) <= 1e-15);
    CHECK(std::fabs(cfg.c12 - std::cos(q(0) + q(1))) <= 1e-15);
    CHECK(std::fabs(cfg.s2 - std::sin(q(1))) <= 1e-15);
    CHECK(std::fabs(cfg.c2 - std::cos(q(1))) <= 1e-15);
  }
  // any other model: configuration_terms is q itself
  const armctl::Vec2 q(0.3, -0.4);
  CHECK(&armctl::configuration_terms(armctl::ArmConstants{}, q) == &q);
}
