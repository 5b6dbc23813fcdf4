// bind_params.cpp — the enums and the parameter/settings structs shared by every controller
// (ArmParams, DisturbanceParams, ReferenceSample, SinusoidReference, SimSettings,
// SafetyParams, DisturbanceObserverParams), each bound from its field list by bind_fields,
// and the model functions that take them.
#include "bind_common.hpp"

namespace armctl_py {

void bind_enums(py::module_& m) {
  py::enum_<armctl::Status> status(
      m, "Status",
      "What a step or a simulation did (types.hpp); one entry per code, see docs/REALTIME.md.");
  status
      .value("ok", armctl::Status::ok,
             "The step (or every step of the run) succeeded; tau and the estimates were updated.")
      .value("non_finite_input", armctl::Status::non_finite_input,
             "step: t, q, qd or the reference holds NaN or Inf (state kept, fault torque).")
      .value("invalid_dt", armctl::Status::invalid_dt,
             "step: dt is not finite, not > 0 or above kMaxDt = 3600 s (state kept).")
      .value("non_finite_output", armctl::Status::non_finite_output,
             "step: tau or the updated estimates would be non-finite (state kept).")
      .value("diverged", armctl::Status::diverged,
             "simulate: the plant state became non-finite at failed_step (earlier rows kept).")
      .value("invalid_parameter", armctl::Status::invalid_parameter,
             "simulate (C++): a settings/parameter field is invalid or the output storage too "
             "small; nothing ran (Python raises ValueError naming the field instead).")
      .value("out_of_range_input", armctl::Status::out_of_range_input,
             "step: a measurement is finite but outside the ranges of params.safety (state "
             "kept, fault torque).")
      .value("interrupted", armctl::Status::interrupted,
             "simulate (C++ poll hook): the run was asked to stop; Python raises the signal's "
             "exception (KeyboardInterrupt for Ctrl-C) instead.");
  strict_enum<armctl::Status>(status, "Status");
  py::enum_<armctl::AdaptiveLaw> law(m, "AdaptiveLaw", "Form of the FV adaptive laws (19).");
  law.value("consistent", armctl::AdaptiveLaw::consistent,
            "theta_hat_dot = 2|s|, a_hat_dot = |s| phi (consistent with the proof of Theorem 2)")
      .value("printed", armctl::AdaptiveLaw::printed,
             "a_hat_dot = 2|s|, theta_hat_dot = |s| phi (as printed in (19))");
  strict_enum<armctl::AdaptiveLaw>(law, "AdaptiveLaw");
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
}

void bind_arm(py::module_& m) {
  using armctl::ArmParams;
  py::class_<ArmParams> arm(m, "ArmParams",
                            "Physical parameters of the 2-link arm (Table 1; lc_i = l_i/2).");
  bind_fields(arm);
  auto checked_arm = [](py::handle a) -> const ArmParams& {
    const ArmParams& v = as_bound<ArmParams>(a, "arm");
    check_or_throw(v, "ArmParams");
    return v;
  };
  m.def("nominal",
        [checked_arm](Obj<ArmParams> a, Real fraction) {
          const ArmParams& arm = checked_arm(a);
          const double f = to_scalar(fraction, "fraction");
          if (!(f > 0.0)) throw py::value_error("fraction: must be finite and > 0");
          return armctl::nominal(arm, f);
        },
        py::arg("arm"), py::arg("fraction"),
        "The known model: m1, m2, I1, I2 scaled by fraction, i.e. exactly fraction*M, C, G.");
  m.def("inertia", [checked_arm](Obj<ArmParams> arm_obj, Vec q) {
          const ArmParams& a = checked_arm(arm_obj);
          return to_numpy_ro(armctl::inertia(a, to_vec2(q, "q")), false);
        }, py::arg("arm"), py::arg("q"), "M(q) (2, 2).");
  m.def("coriolis", [checked_arm](Obj<ArmParams> arm_obj, Vec q, Vec qd) {
          const ArmParams& a = checked_arm(arm_obj);
          return to_numpy_ro(armctl::coriolis(a, to_vec2(q, "q"), to_vec2(qd, "qd")), false);
        }, py::arg("arm"), py::arg("q"), py::arg("qd"), "C(q, qd) (2, 2).");
  m.def("gravity", [checked_arm](Obj<ArmParams> arm_obj, Vec q) {
          const ArmParams& a = checked_arm(arm_obj);
          return vec_rw(armctl::gravity(a, to_vec2(q, "q")));
        }, py::arg("arm"), py::arg("q"), "G(q) (2,), G1 corrected (m1 lc1).");
  m.def("potential_energy", [checked_arm](Obj<ArmParams> arm_obj, Vec q) {
          const ArmParams& a = checked_arm(arm_obj);
          return armctl::potential_energy(a, to_vec2(q, "q"));
        }, py::arg("arm"), py::arg("q"));
  m.def("kinetic_energy", [checked_arm](Obj<ArmParams> arm_obj, Vec q, Vec qd) {
          const ArmParams& a = checked_arm(arm_obj);
          return armctl::kinetic_energy(a, to_vec2(q, "q"), to_vec2(qd, "qd"));
        }, py::arg("arm"), py::arg("q"), py::arg("qd"));
  m.def("forward_dynamics",
        [checked_arm](Obj<ArmParams> arm_obj, Vec q, Vec qd, Vec tau, Vec f) {
          const ArmParams& a = checked_arm(arm_obj);
          return vec_rw(armctl::forward_dynamics(a, to_vec2(q, "q"), to_vec2(qd, "qd"),
                                                 to_vec2(tau, "tau"), to_vec2(f, "f")));
        },
        py::arg("arm"), py::arg("q"), py::arg("qd"), py::arg("tau"), py::arg("f"),
        "qdd = M^-1 (tau - f - C qd - G) (1).");
  m.def("min_inertia_eigenvalue",
        [checked_arm](Obj<ArmParams> a) {
          return armctl::min_inertia_eigenvalue(checked_arm(a));
        },
        py::arg("arm"), "Smallest eigenvalue of M(q) over all q (kg m^2).");
  m.def(
      "max_loop_gain",
      [](Obj<ArmParams> a, Real dt_obj, Real factor_obj) {
        const auto& arm = as_bound<ArmParams>(a, "nominal");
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

void bind_disturbance(py::module_& m) {
  using armctl::DisturbanceParams;
  py::class_<DisturbanceParams> dist(m, "DisturbanceParams",
                                     "f = F omega + f_d(t), omega_dot = Mexo omega (sec. 4).");
  bind_fields(dist);
  m.def("disturbance", [](Obj<DisturbanceParams> d_obj, Real t, Vec omega) {
          const auto& d = as_bound<DisturbanceParams>(d_obj, "disturbance");
          return vec_rw(armctl::disturbance(d, to_scalar(t, "t"), to_vec2(omega, "omega")));
        }, py::arg("disturbance"), py::arg("t"), py::arg("omega"), "f(t, omega) (2,).");
  m.def("exo_rate", [](Obj<DisturbanceParams> d_obj, Vec omega) {
          const auto& d = as_bound<DisturbanceParams>(d_obj, "disturbance");
          return vec_rw(armctl::exo_rate(d, to_vec2(omega, "omega")));
        }, py::arg("disturbance"), py::arg("omega"), "omega_dot = Mexo omega (2,).");
}

void bind_reference(py::module_& m) {
  using armctl::ReferenceSample;
  py::class_<ReferenceSample> rs(m, "ReferenceSample",
                                 "One sample (xd, xd_dot, xd_ddot) of a desired trajectory.");
  rs.def(py::init([](Vec xd, Vec xdd, Vec xddd) {
           ReferenceSample r;
           r.xd = to_vec2(xd, "xd");
           r.xd_dot = to_vec2(xdd, "xd_dot");
           r.xd_ddot = to_vec2(xddd, "xd_ddot");
           return r;
         }),
         py::arg("xd"), py::arg("xd_dot"), py::arg("xd_ddot"));
  bind_fields(rs, /*keyword_init=*/false);

  using armctl::SinusoidReference;
  py::class_<SinusoidReference> sr(
      m, "SinusoidReference",
      "x_d,i = amplitude_i sin(frequency_i t + phase_i) + offset_i; defaults give "
      "x_d = [sin t, cos t] (sec. 4).");
  bind_fields(sr);
  sr.def("sample", [](const SinusoidReference& r, Real t) {
          return r.sample(to_scalar(t, "t"));
        }, py::arg("t"), "The ReferenceSample at time t.");
}

void bind_settings(py::module_& m) {
  py::class_<armctl::SimSettings> ss(m, "SimSettings", "Settings of one closed-loop run.");
  bind_fields(ss);
  py::class_<armctl::SafetyParams> s(m, "SafetyParams",
                                     "Torque limits and accepted measurement ranges of the safety "
                                     "layer (safety.hpp). Defaults: no limits (inf), finiteness "
                                     "always checked.");
  bind_fields(s);
  py::class_<armctl::DisturbanceObserverParams> o(
      m, "DisturbanceObserverParams",
      "Generalized-momentum observer of the lumped disturbance (disturbance_observer.hpp); off "
      "by default.");
  bind_fields(o);
}

}  // namespace armctl_py
