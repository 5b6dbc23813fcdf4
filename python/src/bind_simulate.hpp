// bind_simulate.hpp — private to armctl_core: the memory budget of a run, its NumPy outputs
// (SimArrays) and simulate() for every controller type (the n-joint ones also with a quintic or
// spline reference).
#pragma once

#include <array>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unordered_map>
#include <utility>

#include "bind_busy.hpp"
#include "bind_convert.hpp"
#include "bind_fields.hpp"
#include "armctl/quintic_trajectory.hpp"
#include "armctl/spline_trajectory.hpp"

namespace armctl_py {

/// The Python name of the bound class of C++ type T, or `fallback` when it is not bound.
template <class T>
std::string bound_name_or(const char* fallback) {
  if (py::detail::get_type_info(typeid(T)) == nullptr) return fallback;
  return py::str(bound_type<T>().attr("__name__"));
}


/// Default memory budget for a run's outputs (bytes): 2 GiB.
inline constexpr double kDefaultMemoryBudget = 2.0 * 1024 * 1024 * 1024;

/// Parses a memory budget: a positive number of bytes, optionally followed by a unit (B, kB, MB,
/// GB, TB decimal; KiB, MiB, GiB, TiB binary), e.g. "2GiB", "500MB", "2e9". The same grammar as
/// armctl._limits.parse_bytes. Returns a negative value when the text is not one.
inline double parse_bytes(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  std::size_t i = 0;
  while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  text = text.substr(i);
  if (text.empty()) return -1.0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str()) return -1.0;
  std::string unit(end);
  while (!unit.empty() && unit.front() == ' ') unit.erase(unit.begin());
  static const std::pair<const char*, double> units[] = {
      {"", 1.0},          {"B", 1.0},           {"kB", 1e3},          {"KB", 1e3},
      {"MB", 1e6},        {"GB", 1e9},          {"TB", 1e12},         {"KiB", 1024.0},
      {"MiB", 1048576.0}, {"GiB", 1073741824.0}, {"TiB", 1099511627776.0}};
  for (const auto& u : units) {
    if (unit == u.first) {
      const double b = v * u.second;
      return (std::isfinite(b) && b > 0.0) ? b : -1.0;
    }
  }
  return -1.0;
}

/// The memory budget (bytes) for a run's outputs: `arg` when not None (a number of bytes or a
/// string parse_bytes accepts), else the environment variable ARMCTL_MEMORY_BUDGET, else
/// kDefaultMemoryBudget.
inline double memory_budget(py::handle arg) {
  if (!arg.is_none()) {
    double b = -1.0;
    if (PyUnicode_Check(arg.ptr())) {
      b = parse_bytes(arg.cast<std::string>());
    } else {
      b = to_scalar(arg, "memory_budget", false);
      if (!(std::isfinite(b) && b > 0.0)) b = -1.0;
    }
    if (b < 0.0) {
      throw py::value_error("memory_budget: expected a positive number of bytes or a size such "
                            "as '2GiB' or '500MB', got " + std::string(py::repr(arg)));
    }
    return b;
  }
  const char* env = std::getenv("ARMCTL_MEMORY_BUDGET");
  if (env == nullptr || *env == '\0') return kDefaultMemoryBudget;
  const double b = parse_bytes(env);
  if (b < 0.0) {
    throw py::value_error(std::string("ARMCTL_MEMORY_BUDGET: expected a positive number of bytes "
                                      "or a size such as '2GiB' or '500MB', got '") + env + "'");
  }
  return b;
}

/// A byte count for messages: "168.0 GB (156.5 GiB)"-style, one decimal.
inline std::string human_bytes(double b) {
  char buf[64];
  if (b >= 1073741824.0) std::snprintf(buf, sizeof buf, "%.1f GiB", b / 1073741824.0);
  else if (b >= 1048576.0) std::snprintf(buf, sizeof buf, "%.1f MiB", b / 1048576.0);
  else std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  return buf;
}

/// Checks the settings and the memory budget (`columns` doubles a sample) before anything is
/// allocated: ValueError naming the SimSettings field, or MemoryError stating the memory the
/// outputs would need.
template <int NJ = 2>
inline void check_run(const armctl::SimSettingsT<NJ>& set, int columns, py::handle budget_arg,
                      const std::string& sname = "SimSettings") {
  check_or_throw(set, sname);
  const double need = armctl::output_bytes_columns(set, columns);
  const double budget = memory_budget(budget_arg);
  if (need > budget) {
    const std::string msg =
        sname + ".duration: " + std::to_string(armctl::n_periods(set) + 1) +
        " samples (duration/dt + 1) would need " + human_bytes(need) +
        " of output, above the memory budget of " + human_bytes(budget) +
        " (raise it with memory_budget= or ARMCTL_MEMORY_BUDGET); nothing was allocated";
    PyErr_SetString(PyExc_MemoryError, msg.c_str());
    throw py::error_already_set();
  }
}

/// Signal poll of the GIL-free loop: reacquires the GIL and runs Python's signal handlers;
/// false (stop) when one raised (KeyboardInterrupt for Ctrl-C), the exception left set.
struct SignalPoll {
  bool operator()() const noexcept {
    const PyGILState_STATE g = PyGILState_Ensure();
    const bool ok = PyErr_CheckSignals() == 0;
    PyGILState_Release(g);
    return ok;
  }
};

/// The signals a closed-loop run can record, in the order of the result dict (record= of
/// simulate() names a subset; "internals" stands for all of the controller's internals).
inline constexpr const char* kSignalNames[] = {"t",   "q",  "qd", "omega", "xd",       "xd_dot",
                                               "xd_ddot", "tau", "f", "mu", "internals"};
inline constexpr int kSignals = 11;

/// record= of simulate(): None records everything (the default); otherwise a list or tuple of
/// names from kSignalNames. Anything else raises TypeError/ValueError naming `record`.
inline std::array<bool, kSignals> parse_record(py::handle record) {
  std::array<bool, kSignals> on{};
  if (record.is_none()) {
    on.fill(true);
    return on;
  }
  if (!(PyList_Check(record.ptr()) || PyTuple_Check(record.ptr())))
    throw py::type_error("record: expected None or a list of signal names, got " +
                         std::string(Py_TYPE(record.ptr())->tp_name));
  for (py::handle item : record) {
    if (!PyUnicode_Check(item.ptr()))
      throw py::type_error("record: expected signal names (str), got " +
                           std::string(Py_TYPE(item.ptr())->tp_name));
    const std::string name = item.cast<std::string>();
    int i = 0;
    while (i < kSignals && name != kSignalNames[i]) ++i;
    if (i == kSignals) {
      std::string known;
      for (const char* k : kSignalNames) known += std::string(known.empty() ? "" : ", ") + k;
      throw py::value_error("record: unknown signal '" + name + "' (known: " + known + ")");
    }
    on[i] = true;
  }
  return on;
}

/// The NumPy outputs of a closed-loop run of `rows` samples, allocated here (GIL held, before
/// the loop), the SimOutputView the loop writes through, and the result dict of simulate() for
/// the rows a run wrote: t (rows,), q … mu (rows, 2), the controller's internals by name,
/// 'status' and 'failed_step'. Signals not in `on` get no storage (an empty map: the loop
/// skips them) and no key. Used by simulate() and simulate_segment().
template <class Ctrl>
struct SimArrays {
  static constexpr int K = Ctrl::Output::kInternals;
  static constexpr int NJ = Ctrl::kDof;  ///< joint count: the signals are (rows, NJ)
  using View = armctl::SimOutputViewT<NJ>;
  std::array<bool, kSignals> on;
  py::array_t<double> t, q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu, internals;
  View view;

  explicit SimArrays(std::int64_t rows, const std::array<bool, kSignals>& record = all())
      : on(record), t({py::ssize_t(on[0] ? rows : 0)}), q(pair(rows, on[1])),
        qd(pair(rows, on[2])), omega(pair(rows, on[3])), xd(pair(rows, on[4])),
        xd_dot(pair(rows, on[5])), xd_ddot(pair(rows, on[6])), tau(pair(rows, on[7])),
        f(pair(rows, on[8])), mu(pair(rows, on[9])),
        internals({py::ssize_t(on[10] ? rows : 0), py::ssize_t(K)}) {
    using M2 = typename View::MapN;
    new (&view.t) typename View::MapV(t.mutable_data(), t.shape(0));
    py::array_t<double>* const pairs[] = {&q, &qd, &omega, &xd, &xd_dot, &xd_ddot, &tau, &f, &mu};
    M2* const maps[] = {&view.q,      &view.qd,  &view.omega, &view.xd, &view.xd_dot,
                        &view.xd_ddot, &view.tau, &view.f,     &view.mu};
    for (int i = 0; i < 9; ++i) new (maps[i]) M2(pairs[i]->mutable_data(), pairs[i]->shape(0), NJ);
    new (&view.internals) typename View::MapX(internals.mutable_data(), internals.shape(0), K);
  }

  /// Doubles a sample of the recorded signals takes (the memory budget's unit).
  static int columns(const std::array<bool, kSignals>& record) {
    int c = record[0] ? 1 : 0;
    for (int i = 1; i < 10; ++i) c += record[i] ? NJ : 0;
    return c + (record[10] ? K : 0);
  }

  py::dict result(const armctl::SimStatus& st) const {
    py::dict out;
    const py::slice keep(0, st.rows, 1);
    const py::array_t<double>* const signals[] = {&t,  &q,       &qd,  &omega, &xd,
                                                   &xd_dot, &xd_ddot, &tau, &f,     &mu};
    for (int i = 0; i < 10; ++i)
      if (on[i]) out[kSignalNames[i]] = (*signals[i])[keep];
    if (on[10]) {
      py::object inter = internals[keep];
      const py::slice all{py::none(), py::none(), py::none()};
      int col = 0;
      for (int g = 0; g < Ctrl::kInternalGroups; ++g) {
        const int w = Ctrl::internal_width(g);
        if (w == 1) {
          out[Ctrl::internal_name(g)] = inter[py::make_tuple(all, col)];
        } else {
          out[Ctrl::internal_name(g)] = inter[py::make_tuple(all, py::slice(col, col + w, 1))];
        }
        col += w;
      }
    }
    out["status"] = armctl::status_name(st.status);
    out["failed_step"] = st.failed_step;
    return out;
  }

 private:
  static std::array<bool, kSignals> all() {
    std::array<bool, kSignals> a{};
    a.fill(true);
    return a;
  }
  static py::array_t<double> pair(std::int64_t rows, bool on) {
    return py::array_t<double>({py::ssize_t(on ? rows : 0), py::ssize_t(NJ)});
  }
};

/// True when the one-period gain bound check (gain_bound.hpp) exists for params type P.
template <class P, class = void>
struct has_gain_bound : std::false_type {};
template <class P>
struct has_gain_bound<
    P, std::void_t<decltype(armctl::gain_bound_problem(std::declval<const P&>(), 1.0))>>
    : std::true_type {};

/// One closed-loop run of `ctrl` on `arm` following `ref`: the sinusoid (SinusoidReferenceT,
/// checked field by field here) or, for the n-joint controllers, a QuinticTrajectory or
/// SplineTrajectory of the same joint count (checked when it was constructed). simulate_into is
/// generic over the reference type, so every reference runs the same loop.
template <class Ctrl, class Plant = armctl::ArmParams,
          class Ref = armctl::SinusoidReferenceT<Ctrl::kDof>>
py::dict simulate_py(Ctrl& ctrl, Plant arm, armctl::DisturbanceParamsT<Ctrl::kDof> dist, Ref ref,
                     armctl::SimSettingsT<Ctrl::kDof> set, py::handle budget_arg,
                     py::handle record_arg) {
  // The arguments are copies (taken with the GIL held): another thread changing the Python
  // objects during the loop cannot change this run.
  if constexpr (armctl::fields::has_fields<Plant>::value) check_or_throw(arm, "ArmParams");
  check_or_throw(dist, bound_name_or<decltype(dist)>("DisturbanceParams"));
  if constexpr (armctl::fields::has_fields<Ref>::value) {
    check_or_throw(ref, bound_name_or<decltype(ref)>("SinusoidReference"));
  }
  const std::array<bool, kSignals> record = parse_record(record_arg);
  check_run(set, SimArrays<Ctrl>::columns(record), budget_arg,
            bound_name_or<decltype(set)>("SimSettings"));
  if constexpr (has_params_fn<Ctrl>::value) check_or_throw(ctrl.params(), "controller.params");
  if constexpr (!std::is_same_v<Plant, armctl::ArmParams>) {
    // The n-joint controllers: a gain beyond the one-period bound at this dt (gain_bound.hpp)
    // is refused before anything runs (the 2-link API keeps accepting it, unchanged).
    if constexpr (has_gain_bound<typename Ctrl::Params>::value) {
      const armctl::GainBoundProblem prob = armctl::gain_bound_problem(ctrl.params(), set.dt);
      if (prob) {
        char buf[512];
        armctl::describe(prob, "controller.params", buf, sizeof buf);
        throw py::value_error(buf);
      }
    }
  }
  BusyGuard busy(&ctrl, sizeof(Ctrl), "simulate");
  const std::int64_t rows = armctl::n_periods(set) + 1;
  SimArrays<Ctrl> a(rows, record);
  // Python runs signal handlers in the main thread only: poll there, and nowhere else (a poll
  // waits for the GIL, which a busy Python thread may hold for a switch interval).
  static const unsigned long main_ident = py::module_::import("threading")
                                               .attr("main_thread")()
                                               .attr("ident")
                                               .cast<unsigned long>();
  const bool in_main = PyThread_get_thread_ident() == main_ident;
  armctl::SimStatus st;
  {
    py::gil_scoped_release release;
    st = in_main ? armctl::simulate_into(arm, dist, ref, ctrl, set, a.view, SignalPoll{})
                 : armctl::simulate_into(arm, dist, ref, ctrl, set, a.view);
  }
  if (st.status == armctl::Status::interrupted && PyErr_Occurred()) throw py::error_already_set();
  return a.result(st);
}

/// One simulate() for every controller: the implementation for each bound controller type,
/// looked up by the controller's Python type (armctl_core.cpp defines the dispatcher).
using SimulateImpl = py::dict (*)(py::handle ctrl, py::handle arm, py::handle dist,
                                  py::handle ref, py::handle set, py::handle budget,
                                  py::handle record);
inline std::unordered_map<PyTypeObject*, SimulateImpl>& simulate_impls() {
  static auto* m = new std::unordered_map<PyTypeObject*, SimulateImpl>();
  return *m;
}

/// Registers the simulate implementation for controller type Ctrl, whose plant is a `Plant`
/// (ArmParams for the 2-link controllers; the n-joint controllers' model type otherwise).
/// The reference of an n-joint run: a QuinticTrajectory<NJ> or SplineTrajectory<NJ> object
/// (bind_trajectory.cpp) runs with that type; anything else must be a SinusoidReferenceT<NJ>
/// (as_bound's TypeError names simulate.reference and the expected class otherwise).
template <class Ctrl, class Plant>
py::dict simulate_any_reference(Ctrl& ctrl, const Plant& arm,
                                const armctl::DisturbanceParamsT<Ctrl::kDof>& dist,
                                py::handle ref, const armctl::SimSettingsT<Ctrl::kDof>& set,
                                py::handle budget, py::handle record) {
  constexpr int NJ = Ctrl::kDof;
  using Q = armctl::QuinticTrajectory<NJ>;
  using S = armctl::SplineTrajectory<NJ>;
  auto is = [&](auto* tag) {
    using T = std::remove_pointer_t<decltype(tag)>;
    return py::detail::get_type_info(typeid(T)) != nullptr && py::isinstance<T>(ref);
  };
  if (is(static_cast<Q*>(nullptr))) {
    return simulate_py<Ctrl, Plant, Q>(ctrl, arm, dist, ref.cast<const Q&>(), set, budget,
                                       record);
  }
  if (is(static_cast<S*>(nullptr))) {
    return simulate_py<Ctrl, Plant, S>(ctrl, arm, dist, ref.cast<const S&>(), set, budget,
                                       record);
  }
  return simulate_py<Ctrl, Plant>(
      ctrl, arm, dist, as_bound<armctl::SinusoidReferenceT<NJ>>(ref, "simulate.reference"), set,
      budget, record);
}

/// Registers the simulate implementation for controller type Ctrl, whose plant is a `Plant`
/// (ArmParams for the 2-link controllers: the sinusoid only, unchanged; the n-joint
/// controllers' model type otherwise: the sinusoid, a quintic or a spline of n joints).
template <class Ctrl, class Plant = armctl::ArmParams>
void def_simulate(py::module_&, const char* = "") {
  constexpr int NJ = Ctrl::kDof;
  auto* type = reinterpret_cast<PyTypeObject*>(bound_type<Ctrl>().ptr());
  simulate_impls()[type] = [](py::handle c, py::handle arm, py::handle dist, py::handle ref,
                              py::handle set, py::handle budget, py::handle record) {
    Ctrl& ctrl = c.cast<Ctrl&>();
    if constexpr (std::is_same_v<Plant, armctl::ArmParams>) {
      return simulate_py<Ctrl, Plant>(
          ctrl, as_bound<Plant>(arm, "simulate.arm"),
          as_bound<armctl::DisturbanceParamsT<NJ>>(dist, "simulate.disturbance"),
          as_bound<armctl::SinusoidReferenceT<NJ>>(ref, "simulate.reference"),
          as_bound<armctl::SimSettingsT<NJ>>(set, "simulate.settings"), budget, record);
    } else {
      return simulate_any_reference<Ctrl, Plant>(
          ctrl, as_bound<Plant>(arm, "simulate.arm"),
          as_bound<armctl::DisturbanceParamsT<NJ>>(dist, "simulate.disturbance"), ref,
          as_bound<armctl::SimSettingsT<NJ>>(set, "simulate.settings"), budget, record);
    }
  };
}


}  // namespace armctl_py
