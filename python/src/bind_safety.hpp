// bind_safety.hpp — private to armctl_core: bindings of the real-time options shared by both
// controllers (SafetyParams, DisturbanceObserverParams, enums) and the step/try_step pair.
//
// Python contract (docs/REALTIME.md, "Python"): `step` raises ValueError naming the field
// ("q", "qd", "t", "reference.xd", ..., "dt") when a measurement is non-finite or out of the
// SafetyParams ranges, and leaves the state unchanged; `try_step` never raises for bad values:
// it returns (Status, tau) with the fault torque on failure, exactly what the C++ step does.
// Both raise TypeError/ValueError for arguments of the wrong type or shape (programming errors).
#pragma once

#include <limits>

#include "bind_common.hpp"

namespace armctl_py {

// A Vec2 field that may hold ±inf (limits) but never NaN; validated with the whole struct.
template <class T, class Cls>
void limit_field(Cls& cls, const char* cname, const char* name, Vec2 T::*m, const char* req,
                 const char* doc) {
  set_requirement<T>(name, req);
  add_field(cname, name, "numpy.ndarray");
  cls.def_property(
      name, [m](const T& s) { return to_numpy_ro(s.*m, true); },
      [m, cname, name](T& s, Vec v) {
        check_not_busy(&s, cname);
        T copy = s;
        copy.*m = to_fixed<2, 0>(v, (std::string(cname) + "." + name).c_str(), false);
        check_or_throw(copy, cname);
        s = copy;
      },
      (std::string(doc) + " (read-only copy; assign the whole array)").c_str());
}

// A scalar that may be ±inf (e.g. a bound), validated with the whole struct.
template <class T, class Cls>
void bound_field(Cls& cls, const char* cname, const char* name, double T::*m, const char* req,
                 const char* doc) {
  scalar_field<T>(cls, cname, name, m, req, doc);  // scalar_field does not require finiteness
}

inline void bind_safety_types(py::module_& m) {
  py::enum_<armctl::FaultTorque> ft(m, "FaultTorque", "Torque a failed step returns.");
  ft.value("zero", armctl::FaultTorque::zero, "tau = 0 on a failed step (default).")
      .value("last_good", armctl::FaultTorque::last_good,
             "The torque of the last successful step.");
  strict_enum<armctl::FaultTorque>(ft, "FaultTorque");
  py::enum_<armctl::WeightProjection> wp(m, "WeightProjection",
                                         "How the backstepping weights W_hat are kept bounded.");
  wp.value("none", armctl::WeightProjection::none, "No projection (the paper's law).")
      .value("box", armctl::WeightProjection::box, "|W_ij| <= W_bound.")
      .value("ball", armctl::WeightProjection::ball, "|W|_F <= W_bound (radial scaling).");
  strict_enum<armctl::WeightProjection>(wp, "WeightProjection");

  using S = armctl::SafetyParams;
  py::class_<S> s(m, "SafetyParams",
                  "Torque limits and accepted measurement ranges of the safety layer "
                  "(safety.hpp). Defaults: no limits (inf), finiteness always checked.");
  limit_field<S>(s, "SafetyParams", "tau_max", &S::tau_max, "every entry must be > 0 (inf allowed)",
                 "Per-joint torque limit |tau_i| <= tau_max_i (N m), > 0; inf");
  bool_field<S>(s, "SafetyParams", "freeze_on_saturation", &S::freeze_on_saturation,
                "Freeze the adaptive laws while any joint saturates; True.");
  enum_field<S, armctl::FaultTorque>(
      s, "SafetyParams", "fault_torque", &S::fault_torque, "FaultTorque",
      "FaultTorque.zero (default) or FaultTorque.last_good: the torque of a failed step.");
  limit_field<S>(s, "SafetyParams", "q_min", &S::q_min, "no entry may be NaN or +inf",
                 "Accepted q_i >= q_min_i (rad); -inf");
  limit_field<S>(s, "SafetyParams", "q_max", &S::q_max,
                 "every entry must be >= q_min and not -inf (no NaN)",
                 "Accepted q_i <= q_max_i (rad); inf");
  limit_field<S>(s, "SafetyParams", "qd_max", &S::qd_max, "every entry must be >= 0 (inf allowed)",
                 "Accepted |qd_i| <= qd_max_i; inf");
  bound_field<S>(s, "SafetyParams", "t_min", &S::t_min, "must not be NaN or +inf",
                 "Accepted t >= t_min; -inf.");
  bound_field<S>(s, "SafetyParams", "t_max", &S::t_max, "must be >= t_min and not -inf",
                 "Accepted t <= t_max; inf.");
  limit_field<S>(s, "SafetyParams", "xd_max", &S::xd_max, "every entry must be >= 0 (inf allowed)",
                 "Accepted |xd_i| <= xd_max_i; inf");
  limit_field<S>(s, "SafetyParams", "xd_dot_max", &S::xd_dot_max,
                 "every entry must be >= 0 (inf allowed)",
                 "Accepted |xd_dot_i| <= xd_dot_max_i; inf");
  limit_field<S>(s, "SafetyParams", "xd_ddot_max", &S::xd_ddot_max,
                 "every entry must be >= 0 (inf allowed)",
                 "Accepted |xd_ddot_i| <= xd_ddot_max_i; inf");
  finish_struct<S>(s, "SafetyParams");

  using O = armctl::DisturbanceObserverParams;
  py::class_<O> o(m, "DisturbanceObserverParams",
                  "Generalized-momentum observer of the lumped disturbance "
                  "(disturbance_observer.hpp); off by default.");
  bool_field<O>(o, "DisturbanceObserverParams", "enabled", &O::enabled,
                "Add the estimate d_hat to tau; False.");
  bound_field<O>(o, "DisturbanceObserverParams", "bandwidth", &O::bandwidth,
                 "must be finite and > 0", "First-order bandwidth of d_hat (rad/s); 50.");
  bound_field<O>(o, "DisturbanceObserverParams", "d_max", &O::d_max, "must be > 0 (inf allowed)",
                 "Clamp |d_hat_i| <= d_max (N m); inf.");
  finish_struct<O>(o, "DisturbanceObserverParams");

  m.def("min_inertia_eigenvalue",
        [](Obj<armctl::ArmParams> a) {
          const auto& arm = as_bound<armctl::ArmParams>(a, "arm");
          check_or_throw(arm, "ArmParams");
          return armctl::min_inertia_eigenvalue(arm);
        },
        py::arg("arm"), "Smallest eigenvalue of M(q) over all q (kg m^2).");
  m.def(
      "max_loop_gain",
      [](Obj<armctl::ArmParams> a, Real dt_obj, Real factor_obj) {
        const auto& arm = as_bound<armctl::ArmParams>(a, "nominal");
        check_or_throw(arm, "ArmParams");
        const double dt = to_scalar(dt_obj, "dt", false);
        if (!armctl::valid_dt(dt)) throw py::value_error(kDtRequirement);
        const double factor = to_scalar(factor_obj, "factor");
        return armctl::max_loop_gain(arm, dt, factor);
      },
      py::arg("nominal"), py::arg("dt"), py::arg("factor") = py::float_(1.0),
      "factor * min_inertia_eigenvalue(nominal) / dt: the largest total gain on s one control "
      "period allows (stability for factor < 2; docs/REALTIME.md).");
}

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

// Replaces the common `step` by one that names the bad field, and adds `try_step`,
// `saturated` and `d_hat`.
template <class Ctrl, class Cls>
void bind_realtime_controller(Cls& cls) {
  py::delattr(cls, "step");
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
}

}  // namespace armctl_py
