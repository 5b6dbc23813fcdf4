// armctl_codegen_probe — why the -DARMCTL_NATIVE=ON build's step is slower at N = 7.
//
//   armctl_codegen_probe            (prints JSON: ns per call, medians of 31 rounds)
//
// Times the RBF layer S(x) of the FV step (In = 4, N = 7, default centres) in three code
// contexts, compiled with whatever flags the build uses (bench/CMakeLists.txt builds it with the
// default flags, with -march=native in an ARMCTL_NATIVE=ON build, and there also with
// -march=native -mno-avx512f):
//   inlined_stored    evaluate() inlined into the timing loop, result forced to memory (the
//                     benchmark's do_not_optimize; in a step the result feeds φ = ‖S‖ + 1);
//   inlined_consumed  evaluate() inlined, one element of the result summed;
//   exp8_call         detail::exp_n<8> (the padded exp loop of S(x)) in a function of its own.
// The numbers are read against the disassembly (objdump -d) of the same binary: see
// BENCHMARKS.md, "Why the native build is slower at N = 7".
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "armctl/rbf_network.hpp"

namespace {

template <class T>
inline void do_not_optimize(const T& v) {
  asm volatile("" : : "r,m"(v) : "memory");
}

template <class F>
__attribute__((noinline)) double median_ns(F&& f) {
  std::vector<double> t;
  for (int r = 0; r < 31; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 100000; ++k) f(k % 1000);
    const auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / 1e5);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

__attribute__((noinline)) void exp8(const double* x, double* y) {
  armctl::detail::exp_n<8>(x, y);
}

}  // namespace

int main() {
  const armctl::RbfNetwork<7, 4> net{};
  std::vector<Eigen::Matrix<double, 4, 1>> xs(1000);
  for (int i = 0; i < 1000; ++i)
    xs[std::size_t(i)] << std::sin(i * 0.01), std::cos(i * 0.01), 0.1 * std::cos(i * 0.02),
        -0.1 * std::sin(i * 0.03);
  std::vector<double> x8(8000);
  for (int i = 0; i < 1000; ++i)
    for (int j = 0; j < 8; ++j) x8[std::size_t(8 * i + j)] = -0.5 * j - 0.001 * i;
  double acc = 0.0, y[8];
  const double stored = median_ns([&](int i) {
    const auto s = net.evaluate(xs[std::size_t(i)]);
    do_not_optimize(s);
  });
  const double consumed = median_ns([&](int i) { acc += net.evaluate(xs[std::size_t(i)])(3); });
  const double call = median_ns([&](int i) {
    exp8(&x8[std::size_t(8 * i)], y);
    acc += y[3];
  });
  std::printf("{\"tool\": \"armctl_codegen_probe\", \"flags\": \"%s\", \"inlined_stored_ns\": %.2f, "
              "\"inlined_consumed_ns\": %.2f, \"exp8_call_ns\": %.2f, \"checksum\": %.17g}\n",
#ifdef ARMCTL_PROBE_FLAGS
              ARMCTL_PROBE_FLAGS,
#else
              "?",
#endif
              stored, consumed, call, acc);
  return 0;
}
