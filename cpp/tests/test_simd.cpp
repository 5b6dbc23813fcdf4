// test_simd (doctest): the run-time dispatched exp kernels of simd_exp.hpp. Both kernels give
// the same bits for every input (the n = 2 runs stay bit-identical whichever the CPU selects),
// stay within 1 ulp of std::exp, take std::exp for a whole block with any lane outside
// [−708, 709] or NaN, and set_simd_path / simd_path select and report the kernel.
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
  if (armctl::detail::exp_block_kernel(armctl::SimdPath::avx2) == nullptr) {
    // No AVX2 here: then set_simd_path must refuse it and nothing else is testable.
    CHECK_FALSE(armctl::set_simd_path(armctl::SimdPath::avx2));
    return;
  }
  const armctl::detail::ExpBlockFn avx2 = armctl::detail::exp_block_kernel(armctl::SimdPath::avx2);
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
      const armctl::detail::ExpBlockFn f = armctl::detail::exp_block_kernel(p);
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
