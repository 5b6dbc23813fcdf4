// test_simd (doctest): the run-time dispatched kernels (simd_path.hpp): exp (simd_exp.hpp) and
// sin/cos (fast_math.hpp). The AVX2 and portable kernels give the same bits for every input
// (the n = 2 runs stay bit-identical whichever the CPU selects); exp stays within 1 ulp of
// std::exp and takes std::exp for a whole block with any lane outside [−708, 709] or NaN;
// set_simd_path / simd_path select and report the kernels.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "armctl/rbf_network.hpp"
#include "armctl/simd_exp.hpp"

namespace {

std::int64_t ulps(double a, double b) {
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  return ia > ib ? ia - ib : ib - ia;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, 8) == 0; }

using ExpFn = void (*)(const double*, double*, int) noexcept;

// The kernel of path p, or nullptr when this build or CPU cannot run it.
ExpFn exp_kernel(armctl::SimdPath p) {
#if ARMCTL_SIMD_DISPATCH
  if (p == armctl::SimdPath::avx2)
    return armctl::detail::cpu_has_avx2() ? &armctl::detail::exp_block_avx2 : nullptr;
#else
  if (p == armctl::SimdPath::avx2) return nullptr;
#endif
  return &armctl::detail::exp_block_sse2;
}

std::vector<double> arguments() {
  std::vector<double> x;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> gauss(-40.0, 0.0), wide(-708.0, 709.0);
  for (int i = 0; i < 40000; ++i) x.push_back(i % 2 ? gauss(rng) : wide(rng));
  for (double v : {0.0, -0.0, 1e-300, -1e-300, -708.0, 709.0, -707.9999, 708.9999, 0.5 * M_LN2,
                   -0.5 * M_LN2, M_LN2 / 128.0, -M_LN2 / 128.0})
    x.push_back(v);
  while (x.size() % 8) x.push_back(-1.0);
  return x;
}

}  // namespace

TEST_CASE("sse2 kernel: within 1 ulp of std::exp") {
  const std::vector<double> x = arguments();
  std::vector<double> y(x.size());
  armctl::detail::exp_block_sse2(x.data(), y.data(), int(x.size()));
  std::int64_t worst = 0;
  for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, ulps(y[i], std::exp(x[i])));
  CHECK(worst <= 1);
}

TEST_CASE("avx2 kernel: the same bits as the sse2 kernel, blocks of 4, 8 and 64") {
  if (exp_kernel(armctl::SimdPath::avx2) == nullptr) {
    // No AVX2 here: then set_simd_path must refuse it and nothing else is testable.
    CHECK_FALSE(armctl::set_simd_path(armctl::SimdPath::avx2));
    return;
  }
  const ExpFn avx2 = exp_kernel(armctl::SimdPath::avx2);
  const std::vector<double> x = arguments();
  for (int n : {4, 8, 64}) {
    std::vector<double> a(x.size()), b(x.size());
    long long differ = 0;
    for (std::size_t i = 0; i + std::size_t(n) <= x.size(); i += std::size_t(n)) {
      armctl::detail::exp_block_sse2(&x[i], &a[i], n);
      avx2(&x[i], &b[i], n);
      for (int k = 0; k < n; ++k) differ += !same_bits(a[i + k], b[i + k]);
    }
    CHECK_MESSAGE(differ == 0, "n = " << n);
  }
}

TEST_CASE("both kernels: a block with a lane out of range or NaN is std::exp in every lane") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {-708.5, -1000.0, 709.5, 800.0, nan, inf, -inf}) {
    double x[8] = {-0.1, -1.0, -2.5, -3.75, -5.0, -7.25, -9.0, -11.5};
    x[5] = bad;
    for (armctl::SimdPath p : {armctl::SimdPath::sse2, armctl::SimdPath::avx2}) {
      const ExpFn f = exp_kernel(p);
      if (f == nullptr) continue;
      double y[8];
      f(x, y, 8);
      for (int k = 0; k < 8; ++k) {
        const double want = std::exp(x[k]);
        if (std::isnan(want)) {
          CHECK(std::isnan(y[k]));
        } else {
          CHECK_MESSAGE(same_bits(y[k], want), armctl::simd_path_name(p) << " lane " << k);
        }
      }
    }
  }
}

TEST_CASE("set_simd_path selects the kernel RbfNetwork uses; results do not depend on it") {
  armctl::RbfNetwork<7, 4> net{};
  const Eigen::Vector4d x(0.3, -0.7, 1.1, 0.05);
  REQUIRE(armctl::set_simd_path(armctl::SimdPath::sse2));
  CHECK(armctl::simd_path() == armctl::SimdPath::sse2);
  const Eigen::Matrix<double, 7, 1> s_sse2 = net.evaluate(x);
  if (armctl::set_simd_path(armctl::SimdPath::avx2)) {
    CHECK(armctl::simd_path() == armctl::SimdPath::avx2);
    const Eigen::Matrix<double, 7, 1> s_avx2 = net.evaluate(x);
    for (int j = 0; j < 7; ++j) CHECK(same_bits(s_sse2(j), s_avx2(j)));
  }
  // Against sec. 2.2's Gaussian written out: S_j = exp(−‖x − c_j‖² / (2 b_j²)).
  for (int j = 0; j < 7; ++j) {
    const double d2 = (x - net.centres().col(j)).squaredNorm();
    const double want = std::exp(-d2 / (2.0 * 2.0 * 2.0));
    CHECK(std::fabs(s_sse2(j) - want) <= 1e-14 * want);
  }
}

TEST_CASE("sin/cos: the AVX2 kernel gives the portable kernel's bits, K = 1..4, both paths") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> near(-30.0, 30.0), far(-1e5, 1e5);
  long long differ = 0;
  for (int it = 0; it < 20000; ++it) {
    double x[4] = {near(rng), near(rng), it % 3 ? near(rng) : far(rng), near(rng)};
    if (it == 0) {
      x[0] = 0.0;
      x[1] = M_PI / 2;
      x[2] = -M_PI;
      x[3] = 1e-300;
    }
    double s0[4], c0[4];
    armctl::detail::sincos_lanes<4>(x, s0, c0);  // the portable kernel, lane by lane
    for (armctl::SimdPath p : {armctl::SimdPath::sse2, armctl::SimdPath::avx2}) {
      if (!armctl::set_simd_path(p)) continue;
      double s3[3], c3[3], s4[4], c4[4], s1, c1;
      armctl::detail::sincos_n<3>(x, s3, c3);
      armctl::detail::sincos_n<4>(x, s4, c4);
      armctl::detail::sincos1(x[0], s1, c1);
      for (int i = 0; i < 4; ++i) differ += !same_bits(s4[i], s0[i]) + !same_bits(c4[i], c0[i]);
      for (int i = 0; i < 3; ++i) differ += !same_bits(s3[i], s0[i]) + !same_bits(c3[i], c0[i]);
      differ += !same_bits(s1, s0[0]) + !same_bits(c1, c0[0]);
    }
  }
  CHECK(differ == 0);
  // and sin/cos themselves, against libm within the documented ~2 ulp (|x| ≤ 1e5)
  const double x[3] = {0.7, -2.9, 12345.678};
  double s[3], c[3];
  armctl::detail::sincos_n<3>(x, s, c);
  for (int i = 0; i < 3; ++i) {
    CHECK(ulps(s[i], std::sin(x[i])) <= 2);
    CHECK(ulps(c[i], std::cos(x[i])) <= 2);
  }
}
