// armctl_exp_kernels — the Gaussian nodes' exp kernels side by side (simd_exp.hpp), and the
// library the project would rather use (SLEEF), when the build found it.
//
//   armctl_exp_kernels            (prints JSON)
//
// For n = 8 lanes (N = 7 padded, the paper's network) and n = 64 lanes: ns per block, median
// over 31 interleaved rounds (each round times every kernel once: the lowest of 50 samples of
// 100 blocks), of
//   inline_exp_n   detail::exp_n<n> inlined into the timing loop (the previous RbfNetwork path)
//   sse2           detail::exp_block_sse2 through a function pointer (the portable kernel)
//   avx2           detail::exp_block_avx2 through a function pointer (AVX2 lanes, one gather)
//   sleef_avx2     Sleef_expd4_u10avx2 over the block, with the same range fallback (only when
//                  built with SLEEF: ARMCTL_HAVE_SLEEF)
// and, over 2,000,000 arguments spread over [−40, 0] (the Gaussian exponents −‖x − c‖²/(2b²))
// plus [−708, 709], how many results differ in any bit from the portable kernel, and the
// largest distance in ulp from std::exp.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "armctl/simd_exp.hpp"

#ifdef ARMCTL_HAVE_SLEEF
// sleef.h declares its AVX2 functions only when the whole file is compiled with -mavx2; this
// file is compiled for the baseline (like the library), so the one function is declared here,
// with the signature sleef.h gives it.
extern "C" __m256d Sleef_expd4_u10avx2(__m256d);
#endif

namespace {

using Fn = void (*)(const double*, double*, int) noexcept;

template <int K>
void inline_exp_n(const double* x, double* y, int) noexcept {
  armctl::detail::exp_n<K>(x, y);
}

#ifdef ARMCTL_HAVE_SLEEF
__attribute__((target("avx2,fma"))) void sleef_block(const double* x, double* y, int n) noexcept {
  if (!armctl::detail::exp_all_in_range(x, n)) {
    for (int i = 0; i < n; ++i) y[i] = std::exp(x[i]);
    return;
  }
  for (int i = 0; i < n; i += 4)
    _mm256_storeu_pd(y + i, Sleef_expd4_u10avx2(_mm256_loadu_pd(x + i)));
}
#endif

struct Kernel {
  const char* name;
  Fn fn;         // through a pointer (dispatch) ...
  Fn inline_fn;  // ... or a template inlined into the loop (nullptr: not this one)
};

// ns per block of n: the lowest of 50 samples of 100 blocks each (the minimum resists the
// preemptions of a shared machine); the loop calls f through a `volatile` pointer (as the
// dispatch does) unless the kernel is the inlined template.
template <int n>
double time_block(const Kernel& k, const std::vector<double>& x, std::vector<double>& y) {
  const std::size_t blocks = x.size() / n;
  double best = 1e300;
  std::size_t b = 0;
  Fn volatile f = k.fn;
  for (int s = 0; s < 50; ++s) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < 100; ++r) {
      if (k.inline_fn) {
        armctl::detail::exp_n<n>(&x[b * n], &y[b * n]);
      } else {
        f(&x[b * n], &y[b * n], n);
      }
      asm volatile("" : : "r"(y.data()) : "memory");
      if (++b == blocks) b = 0;
    }
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / 100.0);
  }
  return best;
}

double ulp_distance(double a, double b) {
  if (a == b) return 0.0;
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, 8);
  std::memcpy(&ib, &b, 8);
  return std::fabs(double(ia - ib));
}

template <int n>
void report(const std::vector<Kernel>& ks, const std::vector<double>& x, bool last) {
  std::vector<double> y(x.size());
  std::vector<std::vector<double>> t(ks.size());
  for (int round = 0; round < 31; ++round)
    for (std::size_t i = 0; i < ks.size(); ++i) t[i].push_back(time_block<n>(ks[i], x, y));
  std::printf("    \"%d\": {", n);
  for (std::size_t i = 0; i < ks.size(); ++i) {
    std::sort(t[i].begin(), t[i].end());
    std::printf("%s\"%s\": %.2f", i ? ", " : "", ks[i].name, t[i][t[i].size() / 2]);
  }
  std::printf("}%s\n", last ? "" : ",");
}

}  // namespace

int main() {
  std::vector<Kernel> ks = {{"inline_exp_n", nullptr, &inline_exp_n<8>},
                            {"sse2", &armctl::detail::exp_block_sse2, nullptr}};
#if ARMCTL_SIMD_DISPATCH
  const bool avx2 = armctl::detail::cpu_has_avx2();
  if (avx2) ks.push_back({"avx2", &armctl::detail::exp_block_avx2, nullptr});
#else
  const bool avx2 = false;
#endif
#ifdef ARMCTL_HAVE_SLEEF
  if (avx2) ks.push_back({"sleef_avx2", &sleef_block, nullptr});
#endif
  // Timing inputs: Gaussian exponents of the FV network's nodes (−‖x − c_j‖²/8, N = 7).
  std::vector<double> xt(64 * 1000);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-12.0, 0.0);
  for (double& v : xt) v = u(rng);
  // Accuracy inputs.
  std::vector<double> xa(2000000);
  std::uniform_real_distribution<double> g(-40.0, 0.0), w(-708.0, 709.0);
  for (std::size_t i = 0; i < xa.size(); ++i) xa[i] = (i % 4 == 3) ? w(rng) : g(rng);
  std::vector<double> ref(xa.size()), out(xa.size());
  armctl::detail::exp_block_sse2(xa.data(), ref.data(), int(xa.size()));

  std::printf("{\n  \"tool\": \"armctl_exp_kernels\",\n  \"flags\": \"%s\",\n  \"kernels\": [",
#ifdef ARMCTL_PROBE_FLAGS
              ARMCTL_PROBE_FLAGS
#else
              "?"
#endif
  );
  for (std::size_t i = 0; i < ks.size(); ++i) std::printf("%s\"%s\"", i ? ", " : "", ks[i].name);
  std::printf("],\n  \"accuracy\": {\n");
  for (std::size_t i = 0; i < ks.size(); ++i) {
    if (ks[i].inline_fn) {
      for (std::size_t b = 0; b < xa.size(); b += 8) armctl::detail::exp_n<8>(&xa[b], &out[b]);
    } else {
      for (std::size_t b = 0; b < xa.size(); b += 8) ks[i].fn(&xa[b], &out[b], 8);
    }
    long long differ = 0;
    double worst = 0.0;
    for (std::size_t j = 0; j < xa.size(); ++j) {
      differ += std::memcmp(&out[j], &ref[j], 8) != 0;
      worst = std::max(worst, ulp_distance(out[j], std::exp(xa[j])));
    }
    std::printf("    \"%s\": {\"differ_from_sse2\": %lld, \"max_ulp_vs_libm\": %.0f}%s\n",
                ks[i].name, differ, worst, i + 1 < ks.size() ? "," : "");
  }
  std::printf("  },\n  \"arguments\": %zu,\n  \"ns_per_block\": {\n", xa.size());
  ks[0].inline_fn = &inline_exp_n<8>;
  report<8>(ks, xt, false);
  report<64>(ks, xt, true);
  std::printf("  }\n}\n");
  return 0;
}
