// bind_bench.cpp — timing hooks for the benchmarks (bench/bench_python.py, bench/make_report.py).
//
//   armctl_core.time_step(controller, n_steps=100000, repeats=7, dt=1e-3)
//       Times `n_steps` calls of the controller's C++ step in a loop, with the GIL released, on
//       the fixed input sequence of armctl/bench_inputs.hpp (precomputed before timing). Each
//       repeat starts from a fresh copy of `controller` (which is left untouched), so every
//       repeat does the same work. Returns dict(median_ns, samples_ns, n_steps): ns per step.
//   armctl_core.bench_inputs(n, dt=1e-3)
//       The same input sequence as NumPy arrays, so Python-side timings use identical inputs.
//
// Method: one steady_clock read before and after a batch of n_steps steps (the clock's own cost,
// ~20-30 ns, is spread over the batch and is negligible); the median over repeats resists the
// noise of a shared machine. Per-call distributions (p99, p99.99) are the C++ bench's job.
#include <algorithm>
#include <chrono>
#include <vector>

#include "armctl/bench_inputs.hpp"
#include "bind_common.hpp"
#include "bind_per_node.hpp"

namespace armctl_py {
namespace {

template <class Ctrl>
py::dict time_step_impl(const Ctrl& original, long long n_steps, int repeats, double dt) {
  if (n_steps < 1) throw py::value_error("n_steps: must be >= 1");
  if (repeats < 1) throw py::value_error("repeats: must be >= 1");
  if (!(std::isfinite(dt) && dt > 0.0)) throw py::value_error("dt: must be finite and > 0");
  const std::vector<armctl_bench::StepInput> in =
      armctl_bench::make_inputs(armctl_bench::kRing, dt);
  std::vector<double> samples(static_cast<std::size_t>(repeats));
  armctl::Status bad = armctl::Status::ok;
  long long bad_step = -1;
  double sink = 0.0;
  {
    py::gil_scoped_release release;
    const std::size_t K = in.size();
    auto run = [&](Ctrl& c, long long n) {
      armctl::Vec2 tau;
      std::size_t j = 0;
      for (long long k = 0; k < n; ++k) {
        const armctl_bench::StepInput& x = in[j];
        const armctl::Status s = c.step(x.t, x.q, x.qd, x.ref, dt, tau);
        if (s != armctl::Status::ok && bad == armctl::Status::ok) {
          bad = s;
          bad_step = k;
        }
        sink += tau(0);
        if (++j == K) j = 0;
      }
    };
    {  // warm-up: caches, branch predictors, CPU frequency
      Ctrl warm = original;
      run(warm, std::min<long long>(n_steps, 20000));
    }
    for (int r = 0; r < repeats; ++r) {
      Ctrl c = original;
      const auto t0 = std::chrono::steady_clock::now();
      run(c, n_steps);
      const auto t1 = std::chrono::steady_clock::now();
      samples[std::size_t(r)] =
          double(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()) /
          double(n_steps);
    }
  }
  if (bad != armctl::Status::ok) {
    throw py::value_error(std::string("time_step: the step failed with status ") +
                          armctl::status_name(bad) + " at step " + std::to_string(bad_step));
  }
  std::vector<double> sorted = samples;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size();
  const double median = (m % 2) ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
  py::dict out;
  out["median_ns"] = median;
  out["samples_ns"] = py::cast(samples);
  out["n_steps"] = n_steps;
  out["repeats"] = repeats;
  out["nodes"] = Ctrl::kNodes;
  out["checksum"] = sink;  // keeps the loop observable; also handy to compare runs
  return out;
}

template <class Ctrl>
void def_time_step(py::module_& m) {
  m.def(
      "time_step",
      [](const Ctrl& c, long long n_steps, int repeats, double dt) {
        return time_step_impl(c, n_steps, repeats, dt);
      },
      py::arg("controller"), py::arg("n_steps") = 100000, py::arg("repeats") = 7,
      py::arg("dt") = 1e-3,
      "Median wall time of one C++ step (ns) over `repeats` batches of `n_steps` steps, GIL "
      "released, on the fixed inputs of bench_inputs(); each batch starts from a copy of the "
      "controller (left unchanged). Returns dict(median_ns, samples_ns, n_steps, ...).");
}

}  // namespace

void bind_bench_all(py::module_& m) {
  for_each_networked_controller(
      [&m](auto tag) { def_time_step<typename decltype(tag)::type>(m); });
  m.def("simd_path", [] { return armctl::simd_path_name(armctl::simd_path()); },
        "The RBF layer's exp kernel in use, 'avx2' or 'sse2' (env ARMCTL_SIMD; simd_exp.hpp).");
  m.def(
      "bench_inputs",
      [](long long n, double dt) {
        if (n < 1) throw py::value_error("n: must be >= 1");
        if (!(std::isfinite(dt) && dt > 0.0)) throw py::value_error("dt: must be finite and > 0");
        const auto in = armctl_bench::make_inputs(std::size_t(n), dt);
        const py::ssize_t rows = py::ssize_t(n);
        py::array_t<double> t({rows}), q({rows, py::ssize_t(2)}), qd({rows, py::ssize_t(2)}),
            xd({rows, py::ssize_t(2)}), xd_dot({rows, py::ssize_t(2)}),
            xd_ddot({rows, py::ssize_t(2)});
        double *pt = t.mutable_data(), *pq = q.mutable_data(), *pqd = qd.mutable_data(),
               *px = xd.mutable_data(), *pxd = xd_dot.mutable_data(),
               *pxdd = xd_ddot.mutable_data();
        for (std::size_t k = 0; k < in.size(); ++k) {
          pt[k] = in[k].t;
          for (int i = 0; i < 2; ++i) {
            pq[2 * k + i] = in[k].q(i);
            pqd[2 * k + i] = in[k].qd(i);
            px[2 * k + i] = in[k].ref.xd(i);
            pxd[2 * k + i] = in[k].ref.xd_dot(i);
            pxdd[2 * k + i] = in[k].ref.xd_ddot(i);
          }
        }
        py::dict d;
        d["t"] = t;
        d["q"] = q;
        d["qd"] = qd;
        d["xd"] = xd;
        d["xd_dot"] = xd_dot;
        d["xd_ddot"] = xd_ddot;
        return d;
      },
      py::arg("n"), py::arg("dt") = 1e-3,
      "The benchmark input sequence (armctl/bench_inputs.hpp): dict of float64 arrays t (n,), "
      "q, qd, xd, xd_dot, xd_ddot (n, 2). time_step cycles through its first 1000 samples.");
  m.attr("BENCH_RING") = armctl_bench::kRing;
}

}  // namespace armctl_py
