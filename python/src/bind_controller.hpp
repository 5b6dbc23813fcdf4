// bind_controller.hpp — private to armctl_core: ONE binder for every controller class (the
// adaptive controllers and the baselines alike): construction from validated params, step and
// try_step, reset, the live params/state views, internals, the last torque, copies.
//
// Python contract (docs/REALTIME.md, "Python"): `step` raises ValueError naming the field
// ("q", "qd", "t", "reference.xd", ..., "dt") when a measurement is non-finite or out of the
// SafetyParams ranges, and leaves the state unchanged; `try_step` never raises for bad values:
// it returns (Status, tau) with the fault torque on failure, exactly what the C++ step does.
// Both raise TypeError/ValueError for arguments of the wrong type or shape (programming errors).
#pragma once

#include <string>

#include "bind_busy.hpp"
#include "bind_convert.hpp"
#include "bind_fields.hpp"
#include "bind_simulate.hpp"

namespace armctl_py {

// Reads a measurement of NJ joints without rejecting NaN/Inf (the core checks it).
template <int NJ>
struct RawSampleT {
  double t;
  armctl::Vec<NJ> q, qd;
  armctl::ReferenceSampleT<NJ> ref;
  double dt;
};
using RawSample = RawSampleT<2>;

/// A reference sample of NJ joints: the bound ReferenceSampleT<NJ> or a tuple of three
/// NJ-vectors (NaN/Inf kept: the core checks them).
template <int NJ>
armctl::ReferenceSampleT<NJ> read_reference_raw(py::handle ref) {
  using R = armctl::ReferenceSampleT<NJ>;
  if (py::detail::get_type_info(typeid(R)) != nullptr && py::isinstance<R>(ref)) {
    return ref.cast<const R&>();
  }
  if (!py::isinstance<py::sequence>(ref) || py::len(ref) != 3) {
    throw py::type_error("reference: expected a " + bound_name_or<R>("ReferenceSample") +
                         " or a tuple (xd, xd_dot, xd_ddot) of " + std::to_string(NJ) +
                         "-vectors");
  }
  py::sequence s = py::reinterpret_borrow<py::sequence>(ref);
  R r;
  r.xd = to_fixed<NJ, 0>(s[0], "reference.xd", false);
  r.xd_dot = to_fixed<NJ, 0>(s[1], "reference.xd_dot", false);
  r.xd_ddot = to_fixed<NJ, 0>(s[2], "reference.xd_ddot", false);
  return r;
}

template <int NJ = 2>
inline RawSampleT<NJ> read_raw(py::handle t, py::handle q, py::handle qd, py::handle ref,
                               py::handle dt) {
  RawSampleT<NJ> r;
  r.t = to_scalar(t, "t", false);
  r.q = to_fixed<NJ, 0>(q, "q", false);
  r.qd = to_fixed<NJ, 0>(qd, "qd", false);
  r.ref = read_reference_raw<NJ>(ref);
  r.dt = to_scalar(dt, "dt", false);
  return r;
}

/// A new writable float64 array (NJ,) holding v (the 2-link fast path for NJ = 2).
template <int NJ>
py::array vec_rw_n(const armctl::Vec<NJ>& v) {
  if constexpr (NJ == 2) {
    return vec_rw(v);
  } else {
    return py::array_t<double>(py::ssize_t(NJ), v.data());
  }
}

/// The true model type a controller's lumped_uncertainty takes: its nominal model's type.
template <class Params>
using PlantOf = std::remove_cv_t<std::remove_reference_t<decltype(std::declval<Params>().nominal)>>;
template <class T, class = void>
struct plant_of {
  using type = armctl::ArmParams;  // the zero controller: the 2-link arm
};
template <class T>
struct plant_of<T, std::void_t<decltype(std::declval<T>().nominal)>> {
  using type = PlantOf<T>;
};

template <class Ctrl, class Cls>
void bind_controller(Cls& cls, const char* pname) {
  using Params = typename Ctrl::Params;
  constexpr int NJ = Ctrl::kDof;
  using VecN = armctl::Vec<NJ>;
  using Plant = typename plant_of<Params>::type;
  static const std::string cname = py::str(cls.attr("__name__"));
  auto make = [pname](Obj<Params> p) {
    const Params& params = as_bound<Params>(p, cname + ".params");
    check_or_throw(params, pname);
    return Ctrl(params);
  };
  if constexpr (std::is_default_constructible_v<Plant>) {
    cls.def(py::init(make), py::arg("params") = Params{},
            "A controller with these (constant) parameters.");
  } else {  // a model from a URDF: the params (with their nominal model) must be given
    cls.def(py::init(make), py::arg("params"), "A controller with these (constant) parameters.");
  }
  cls.def(
      "step",
      [](Ctrl& c, Real t, Vec q, Vec qd, RefArg ref, Real dt) {
        const RawSampleT<NJ> r = read_raw<NJ>(t, q, qd, ref, dt);
        if (!armctl::valid_dt(r.dt)) {
          throw py::value_error(kDtRequirement + " (state left unchanged)");
        }
        armctl::Status st = armctl::Status::ok;
        if (const char* bad = armctl::measurement_fault(c.params().safety, r.t, r.q, r.qd, r.ref, st)) {
          throw py::value_error(std::string(bad) +
                                (st == armctl::Status::non_finite_input
                                     ? ": contains NaN or Inf"
                                     : ": outside the accepted range of params.safety") +
                                " (non-finite or out-of-range input; state left unchanged)");
        }
        check_not_busy(&c, "step");
        VecN tau;
        raise_for_status(c.step(r.t, r.q, r.qd, r.ref, r.dt, tau), r.t);
        return vec_rw_n<NJ>(tau);
      },
      py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
      NJ == 2 ? "One control step: tau (2,) from time t (s), q, qd (2,), the reference sample and the "
      "control period dt (s). tau uses the current estimates; then the adaptive laws advance by "
      "one forward-Euler step of dt. A non-finite or out-of-range measurement (see "
      "params.safety) or a bad dt raises ValueError naming the field and leaves the state "
      "unchanged; use try_step in loops that must not raise."
      : "One control step: tau (n,) from time t (s), q, qd (n,), the reference sample and the "
      "control period dt (s). tau uses the current estimates; then the adaptive laws advance by "
      "one forward-Euler step of dt. A non-finite or out-of-range measurement (see "
      "params.safety) or a bad dt raises ValueError naming the field and leaves the state "
      "unchanged; use try_step in loops that must not raise.");
  cls.def(
      "try_step",
      [](Ctrl& c, Real t, Vec q, Vec qd, RefArg ref, Real dt) {
        const RawSampleT<NJ> r = read_raw<NJ>(t, q, qd, ref, dt);
        check_not_busy(&c, "try_step");
        VecN tau;
        const armctl::Status st = c.step(r.t, r.q, r.qd, r.ref, r.dt, tau);
        return py::make_tuple(st, vec_rw_n<NJ>(tau));
      },
      py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
      "As step, but never raises for bad values: returns (Status, tau). On any status other "
      "than Status.ok, tau is the fault torque (params.safety.fault_torque: zero or the last "
      "good torque) and the state is exactly as it was. Wrong types or shapes still raise.");
  cls.def_property_readonly("saturated", [](const Ctrl& c) { return c.output().saturated; },
                            "Whether the last step clamped some joint to its torque limit.");
  cls.def_property_readonly(
      "d_hat", [](const Ctrl& c) { return to_numpy_ro(c.output().d_hat, true); },
      "The observer's disturbance estimate added to tau at the last step (zeros when off).");
  cls.def_property_readonly(
      "last_tau", [](const Ctrl& c) { return to_numpy_ro(c.state().last_tau, true); },
      "The torque of the last successful step (the last_good fault torque).");
  cls.def(
      "reset",
      [](Ctrl& c) {
        check_not_busy(&c, "reset");
        c.reset();
      },
      "Back to the initial estimates of the parameters.");
  // Live views, not copies: a write through them (every field setter validates) takes effect at
  // the next step, so no write is ever silently lost. Snapshot with copy.copy(ctrl.state).
  cls.def_property(
      "params",
      py::cpp_function(
          [](Ctrl& c) -> Params& {
            check_not_busy(&c, "params");
            return c.mutable_params();
          },
          py::return_value_policy::reference_internal),
      [pname](Ctrl& c, py::handle p) {
        check_not_busy(&c, "params");
        const Params& params = as_bound<Params>(p, cname + ".params");
        check_or_throw(params, pname);
        c.mutable_params() = params;
      },
      "The controller's parameters (a live view: validated writes take effect at the next "
      "step; assign a whole params object to replace them).");
  cls.def_property(
      "state",
      py::cpp_function(
          [](Ctrl& c) -> typename Ctrl::State& {
            check_not_busy(&c, "state");
            return c.mutable_state();
          },
          py::return_value_policy::reference_internal),
      [](Ctrl& c, py::handle s) {
        check_not_busy(&c, "state");
        c.mutable_state() = as_bound<typename Ctrl::State>(s, cname + ".state");
      },
      "The adaptive state (a live view; copy.copy(ctrl.state) takes a snapshot, and assigning a "
      "state object restores one).");
  cls.def(
      "lumped_uncertainty",
      [](const Ctrl& c, Obj<Plant> arm_obj, Real t, Vec q, Vec qd, RefArg ref) {
        check_not_busy(&c, "lumped_uncertainty");
        const auto& arm = as_bound<Plant>(arm_obj, "arm");
        if constexpr (NJ == 2 && std::is_same_v<Plant, armctl::ArmParams>) {
          check_or_throw(arm, "ArmParams");
          return vec_rw(c.lumped_uncertainty(arm, to_scalar(t, "t"), to_vec2(q, "q"),
                                             to_vec2(qd, "qd"), to_reference(ref)));
        } else {
          const armctl::ReferenceSampleT<NJ> r = read_reference_raw<NJ>(ref);
          if (!armctl::all_finite(r)) throw py::value_error("reference: contains NaN or Inf");
          return vec_rw_n<NJ>(c.lumped_uncertainty(arm, to_scalar(t, "t"),
                                                   to_fixed<NJ, 0>(q, "q"),
                                                   to_fixed<NJ, 0>(qd, "qd"), r));
        }
      },
      py::arg("arm"), py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"),
      "The true lumped uncertainty the controller compensates, computed with the true arm.");
  cls.def_property_readonly("internals", [](const Ctrl& c) {
    check_not_busy(&c, "internals");
    double row[Ctrl::Output::kInternals > 0 ? Ctrl::Output::kInternals : 1];
    c.write_internals(row);
    py::dict d;
    int col = 0;
    for (int g = 0; g < Ctrl::kInternalGroups; ++g) {
      const int w = Ctrl::internal_width(g);
      if (w == 1) {
        d[Ctrl::internal_name(g)] = row[col];
      } else {
        d[Ctrl::internal_name(g)] =
            to_numpy_ro(Eigen::Map<const Eigen::VectorXd>(row + col, w), true);
      }
      col += w;
    }
    return d;
  }, "The quantities of the last step the paper plots, by name.");
  cls.def_property_readonly("tau", [](const Ctrl& c) {
    check_not_busy(&c, "tau");
    return to_numpy_ro(c.output().tau, true);
  }, "The torque of the last step.");
  cls.def_property_readonly_static("n_adaptive_parameters",
                                   [](py::object) { return Ctrl::kAdaptiveParameters; });
  cls.def_property_readonly_static("n_nodes", [](py::object) { return Ctrl::kNodes; });
  cls.def("__repr__", [](py::object self) {
    return cname + "(params=" + std::string(py::repr(self.attr("params"))) + ")";
  });
  cls.def("__copy__", [](const Ctrl& v) {
    check_not_busy(&v, "copy");
    return Ctrl(v);
  });
  cls.def("__deepcopy__", [](const Ctrl& v, py::dict) {
    check_not_busy(&v, "copy");
    return Ctrl(v);
  }, py::arg("memo"));
}


}  // namespace armctl_py
