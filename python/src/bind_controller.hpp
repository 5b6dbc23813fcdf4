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

namespace armctl_py {

// Reads a measurement without rejecting NaN/Inf (the core checks it).
struct RawSample {
  double t;
  Vec2 q, qd;
  armctl::ReferenceSample ref;
  double dt;
};

inline RawSample read_raw(py::handle t, py::handle q, py::handle qd, py::handle ref,
                          py::handle dt) {
  RawSample r;
  r.t = to_scalar(t, "t", false);
  r.q = to_fixed<2, 0>(q, "q", false);
  r.qd = to_fixed<2, 0>(qd, "qd", false);
  if (py::isinstance<armctl::ReferenceSample>(ref)) {
    r.ref = ref.cast<const armctl::ReferenceSample&>();
  } else {
    if (!py::isinstance<py::sequence>(ref) || py::len(ref) != 3) {
      throw py::type_error(
          "reference: expected a ReferenceSample or a tuple (xd, xd_dot, xd_ddot) of 2-vectors");
    }
    py::sequence s = py::reinterpret_borrow<py::sequence>(ref);
    r.ref.xd = to_fixed<2, 0>(s[0], "reference.xd", false);
    r.ref.xd_dot = to_fixed<2, 0>(s[1], "reference.xd_dot", false);
    r.ref.xd_ddot = to_fixed<2, 0>(s[2], "reference.xd_ddot", false);
  }
  r.dt = to_scalar(dt, "dt", false);
  return r;
}

template <class Ctrl, class Cls>
void bind_controller(Cls& cls, const char* pname) {
  using Params = typename Ctrl::Params;
  static const std::string cname = py::str(cls.attr("__name__"));
  cls.def(py::init([pname](Obj<Params> p) {
            const Params& params = as_bound<Params>(p, cname + ".params");
            check_or_throw(params, pname);
            return Ctrl(params);
          }),
          py::arg("params") = Params{}, "A controller with these (constant) parameters.");
  cls.def(
      "step",
      [](Ctrl& c, Real t, Vec q, Vec qd, RefArg ref, Real dt) {
        const RawSample r = read_raw(t, q, qd, ref, dt);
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
        Vec2 tau;
        raise_for_status(c.step(r.t, r.q, r.qd, r.ref, r.dt, tau), r.t);
        return vec_rw(tau);
      },
      py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
      "One control step: tau (2,) from time t (s), q, qd (2,), the reference sample and the "
      "control period dt (s). tau uses the current estimates; then the adaptive laws advance by "
      "one forward-Euler step of dt. A non-finite or out-of-range measurement (see "
      "params.safety) or a bad dt raises ValueError naming the field and leaves the state "
      "unchanged; use try_step in loops that must not raise.");
  cls.def(
      "try_step",
      [](Ctrl& c, Real t, Vec q, Vec qd, RefArg ref, Real dt) {
        const RawSample r = read_raw(t, q, qd, ref, dt);
        check_not_busy(&c, "try_step");
        Vec2 tau;
        const armctl::Status st = c.step(r.t, r.q, r.qd, r.ref, r.dt, tau);
        return py::make_tuple(st, vec_rw(tau));
      },
      py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
      "As step, but never raises for bad values: returns (Status, tau). On any status other "
      "than Status.ok, tau is the fault torque (params.safety.fault_torque: zero or the last "
      "good torque) and the state is exactly as it was. Wrong types or shapes still raise.");
  cls.def_property_readonly("saturated", [](const Ctrl& c) { return c.output().saturated; },
                            "Whether the last step clamped some joint to its torque limit.");
  cls.def_property_readonly(
      "d_hat", [](const Ctrl& c) { return vec_ro(c.output().d_hat); },
      "The observer's disturbance estimate added to tau at the last step (zeros when off).");
  cls.def_property_readonly(
      "last_tau", [](const Ctrl& c) { return vec_ro(c.state().last_tau); },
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
      [](const Ctrl& c, Obj<armctl::ArmParams> arm_obj, Real t, Vec q, Vec qd,
         RefArg ref) {
        check_not_busy(&c, "lumped_uncertainty");
        const auto& arm = as_bound<armctl::ArmParams>(arm_obj, "arm");
        check_or_throw(arm, "ArmParams");
        return vec_rw(c.lumped_uncertainty(arm, to_scalar(t, "t"), to_vec2(q, "q"),
                                           to_vec2(qd, "qd"), to_reference(ref)));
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
        d[Ctrl::internal_name(g)] = vec_ro(Vec2(row[col], row[col + 1]));
      }
      col += w;
    }
    return d;
  }, "The quantities of the last step the paper plots, by name.");
  cls.def_property_readonly("tau", [](const Ctrl& c) {
    check_not_busy(&c, "tau");
    return vec_ro(c.output().tau);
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
