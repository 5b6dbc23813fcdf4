// armctl_core — Python bindings of the armctl C++ core (pybind11).
//
// Python names equal the C++ names. Templates over the node count N are bound once per N in
// kNodeCounts as `Name_N<N>` and gathered in a dict `Name_` (Drake-style: `FVController_[7]`);
// `Name` is the N = 7 default. Arrays go in and out as float64 NumPy arrays: inputs of the wrong
// shape or dtype raise TypeError/ValueError naming the argument; non-finite values raise
// ValueError; arrays returned for fields and state are read-only copies, so a write to them
// fails loudly instead of being silently lost. The simulation loop runs with the GIL released,
// writing straight into NumPy arrays allocated before the loop.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>
#include <utility>

#include "armctl/armctl.hpp"
#include "bind_common.hpp"

namespace armctl_py {
void bind_baselines_all(py::module_& m);  // bind_baselines.cpp
void bind_longrun_all(py::module_& m);    // bind_longrun.cpp: SimCursor, simulate_segment
}  // namespace armctl_py

using namespace armctl_py;  // NOLINT: this translation unit only

PYBIND11_MODULE(armctl_core, m) {
  m.doc() =
      "armctl_core: the armctl C++ real-time core (2-link arm, RBF network, backstepping and FV "
      "adaptive controllers, closed-loop simulator) bound to Python. See docs/DESIGN.md.";
#ifdef ARMCTL_VERSION
  m.attr("__version__") = ARMCTL_VERSION;
#endif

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
      .value("printed", armctl::AdaptiveLaw::printed, "a_hat_dot = 2|s|, theta_hat_dot = |s| phi (as printed in (19))");
  strict_enum<armctl::AdaptiveLaw>(law, "AdaptiveLaw");

  // ArmParams ------------------------------------------------------------------------------
  using armctl::ArmParams;
  py::class_<ArmParams> arm(m, "ArmParams",
                            "Physical parameters of the 2-link arm (Table 1; lc_i = l_i/2).");
  scalar_field<ArmParams>(arm, "ArmParams", "m1", &ArmParams::m1, kPos, "Mass of link 1 (kg); 2.0.");
  scalar_field<ArmParams>(arm, "ArmParams", "m2", &ArmParams::m2, kPos, "Mass of link 2 (kg); 0.85.");
  scalar_field<ArmParams>(arm, "ArmParams", "l1", &ArmParams::l1, kPos, "Length of link 1 (m); 0.35.");
  scalar_field<ArmParams>(arm, "ArmParams", "l2", &ArmParams::l2, kPos, "Length of link 2 (m); 0.31.");
  scalar_field<ArmParams>(arm, "ArmParams", "lc1", &ArmParams::lc1, kNonNeg,
                          "Joint 1 to COM of link 1 (m); l1/2.");
  scalar_field<ArmParams>(arm, "ArmParams", "lc2", &ArmParams::lc2, kNonNeg,
                          "Joint 2 to COM of link 2 (m); l2/2.");
  scalar_field<ArmParams>(arm, "ArmParams", "I1", &ArmParams::I1, kPos,
                          "Inertia of link 1 about its COM (kg m^2); 61.25e-3.");
  scalar_field<ArmParams>(arm, "ArmParams", "I2", &ArmParams::I2, kPos,
                          "Inertia of link 2 about its COM (kg m^2); 20.42e-3.");
  scalar_field<ArmParams>(arm, "ArmParams", "g", &ArmParams::g, kNonNeg, "Gravity (m/s^2); 9.8.");
  finish_struct<ArmParams>(arm, "ArmParams");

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

  // Disturbance ----------------------------------------------------------------------------
  using armctl::DisturbanceParams;
  py::class_<DisturbanceParams> dist(m, "DisturbanceParams",
                                     "f = F omega + f_d(t), omega_dot = Mexo omega (sec. 4).");
  matrix_field<DisturbanceParams>(dist, "DisturbanceParams", "F", &DisturbanceParams::F,
                                  "Exosystem output matrix F (2, 2); [[10, 20], [5, 6]]");
  matrix_field<DisturbanceParams>(dist, "DisturbanceParams", "Mexo", &DisturbanceParams::Mexo,
                                  "Exosystem matrix (the paper's script M) (2, 2); diag(-0.5, -0.1)");
  matrix_field<DisturbanceParams>(dist, "DisturbanceParams", "omega0", &DisturbanceParams::omega0,
                                  "omega(0) (2,); [1, 1] (docs/DESIGN.md, paper silent)");
  matrix_field<DisturbanceParams>(dist, "DisturbanceParams", "fd_amplitude",
                                  &DisturbanceParams::fd_amplitude,
                                  "Amplitudes of f_d = [A1 sin(w t), A2 cos(w t)] (2,); [0.1, 0.1]");
  scalar_field<DisturbanceParams>(dist, "DisturbanceParams", "fd_frequency",
                                  &DisturbanceParams::fd_frequency, "finite",
                                  "Frequency w of f_d (rad/s); 1.");
  finish_struct<DisturbanceParams>(dist, "DisturbanceParams");
  m.def("disturbance", [](Obj<DisturbanceParams> d_obj, Real t, Vec omega) {
          const auto& d = as_bound<DisturbanceParams>(d_obj, "disturbance");
          return vec_rw(armctl::disturbance(d, to_scalar(t, "t"), to_vec2(omega, "omega")));
        }, py::arg("disturbance"), py::arg("t"), py::arg("omega"), "f(t, omega) (2,).");
  m.def("exo_rate", [](Obj<DisturbanceParams> d_obj, Vec omega) {
          const auto& d = as_bound<DisturbanceParams>(d_obj, "disturbance");
          return vec_rw(armctl::exo_rate(d, to_vec2(omega, "omega")));
        }, py::arg("disturbance"), py::arg("omega"), "omega_dot = Mexo omega (2,).");

  // Reference ------------------------------------------------------------------------------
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
  matrix_field<ReferenceSample>(rs, "ReferenceSample", "xd", &ReferenceSample::xd, "x_d (2,)");
  matrix_field<ReferenceSample>(rs, "ReferenceSample", "xd_dot", &ReferenceSample::xd_dot,
                                "x_d velocity (2,)");
  matrix_field<ReferenceSample>(rs, "ReferenceSample", "xd_ddot", &ReferenceSample::xd_ddot,
                                "x_d acceleration (2,)");
  rs.def("__repr__", [](py::object self) {
    return "ReferenceSample(xd=" + std::string(py::repr(self.attr("xd").attr("tolist")())) +
           ", xd_dot=" + std::string(py::repr(self.attr("xd_dot").attr("tolist")())) +
           ", xd_ddot=" + std::string(py::repr(self.attr("xd_ddot").attr("tolist")())) + ")";
  });
  rs.def(py::pickle(
      [](const ReferenceSample& r) {
        return py::make_tuple(vec_ro(r.xd), vec_ro(r.xd_dot), vec_ro(r.xd_ddot));
      },
      [](py::tuple t) {
        if (t.size() != 3) throw py::value_error("ReferenceSample: bad pickle state");
        ReferenceSample r;
        r.xd = to_vec2(t[0], "xd");
        r.xd_dot = to_vec2(t[1], "xd_dot");
        r.xd_ddot = to_vec2(t[2], "xd_ddot");
        return r;
      }));

  using armctl::SinusoidReference;
  py::class_<SinusoidReference> sr(
      m, "SinusoidReference",
      "x_d,i = amplitude_i sin(frequency_i t + phase_i) + offset_i; defaults give "
      "x_d = [sin t, cos t] (sec. 4).");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "amplitude",
                                  &SinusoidReference::amplitude, "Amplitudes (2,); [1, 1]");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "frequency",
                                  &SinusoidReference::frequency, "Frequencies (rad/s) (2,); [1, 1]");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "phase", &SinusoidReference::phase,
                                  "Phases (rad) (2,); [0, pi/2]");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "offset", &SinusoidReference::offset,
                                  "Offsets (rad) (2,); [0, 0]");
  finish_struct<SinusoidReference>(sr, "SinusoidReference");
  sr.def("sample", [](const SinusoidReference& r, Real t) {
          return r.sample(to_scalar(t, "t"));
        }, py::arg("t"), "The ReferenceSample at time t.");

  // Simulator settings ---------------------------------------------------------------------
  using armctl::SimSettings;
  py::class_<SimSettings> ss(m, "SimSettings", "Settings of one closed-loop run.");
  scalar_field<SimSettings>(ss, "SimSettings", "dt", &SimSettings::dt,
                            "must be finite, > 0 and <= 3600 s (kMaxDt)",
                            "Control period (s); 1e-3.");
  int_field<SimSettings>(ss, "SimSettings", "substeps", &SimSettings::substeps, 1,
                         armctl::kMaxSubsteps, "RK4 steps per control period; 4.");
  scalar_field<SimSettings>(
      ss, "SimSettings", "duration", &SimSettings::duration,
      "must be finite, >= dt and at most 1e9 control periods (duration/dt <= 1e9)",
      "Simulated time (s); 20.");
  matrix_field<SimSettings>(ss, "SimSettings", "q0", &SimSettings::q0, "q(0) (2,); [0.3, 0.7]");
  matrix_field<SimSettings>(ss, "SimSettings", "qd0", &SimSettings::qd0, "qd(0) (2,); [0, 0]");
  finish_struct<SimSettings>(ss, "SimSettings");

  // Controllers ----------------------------------------------------------------------------
  py::class_<armctl::FVState> fs(m, "FVState", "Adaptive state of the FV controller.");
  fs.def(py::init<>());
  fs.def_property("a_hat", [](const armctl::FVState& s) { return s.a_hat; },
                  [](armctl::FVState& s, py::handle v) {
                    check_not_busy(&s, "FVState.a_hat");
                    s.a_hat = to_scalar(v, "FVState.a_hat");
                  }, "a_hat, the estimate of a in |mu_bar| <= a phi.");
  fs.def_property("theta_hat", [](const armctl::FVState& s) { return s.theta_hat; },
                  [](armctl::FVState& s, py::handle v) {
                    check_not_busy(&s, "FVState.theta_hat");
                    s.theta_hat = to_scalar(v, "FVState.theta_hat");
                  }, "theta_hat, the estimate of the disturbance bound theta.");
  fs.def("__copy__", [](const armctl::FVState& v) { return armctl::FVState(v); });
  fs.def("__deepcopy__", [](const armctl::FVState& v, py::dict) { return armctl::FVState(v); },
         py::arg("memo"));

  bind_backstepping_all(m);
  bind_fv_all(m);
  bind_baselines_all(m);  // bind_baselines.cpp: PD and computed-torque baselines
  bind_bench_all(m);
  py::dict nets;
  for (const char* key : {"RbfNetwork8_", "RbfNetwork4_"}) {
    for (auto item : m.attr(key).cast<py::dict>()) nets[item.first] = item.second;
    py::delattr(m, key);
  }
  m.attr("RbfNetwork_") = node_dict(nets, "RbfNetwork_");

  py::class_<armctl::ZeroController> zc(m, "ZeroController",
                                        "tau = 0 always: the unforced plant (open loop).");
  zc.def(py::init<>());
  zc.def("step", [](armctl::ZeroController& c, Real t, Vec q, Vec qd,
                    RefArg ref, Real dt) {
    Vec2 tau;
    const double tt = to_scalar(t, "t");
    raise_for_status(c.step(tt, to_vec2(q, "q"), to_vec2(qd, "qd"), to_reference(ref),
                            to_scalar(dt, "dt", false), tau), tt);
    return vec_rw(tau);
  }, py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"),
  "tau = 0 (2,); the arguments are checked as for the other controllers.");
  zc.def("reset", &armctl::ZeroController::reset, "Nothing to reset.");
  zc.def("__repr__", [](const armctl::ZeroController&) { return std::string("ZeroController()"); });
  def_simulate<armctl::ZeroController>(m);

  m.def(
      "simulate",
      [](py::object controller, Obj<ArmParams> arm, Obj<DisturbanceParams> disturbance,
         Obj<SinusoidReference> reference, Obj<SimSettings> settings, Budget memory_budget,
         py::object record) {
        auto& impls = simulate_impls();
        auto it = impls.find(Py_TYPE(controller.ptr()));
        if (it == impls.end()) {
          throw py::type_error("simulate.controller: expected an armctl_core controller "
                               "(FVController_N*, BacksteppingController_N*, PDController, "
                               "ComputedTorqueController, ZeroController), got " +
                               type_name(controller));
        }
        return it->second(controller, arm, disturbance, reference, settings, memory_budget,
                          record);
      },
      py::arg("controller"), py::arg("arm") = ArmParams{},
      py::arg("disturbance") = DisturbanceParams{},
      py::arg("reference") = SinusoidReference{}, py::arg("settings") = SimSettings{},
      py::kw_only(), py::arg("memory_budget") = py::none(), py::arg("record") = py::none(),
      "Runs the closed loop of sec. 4 (controller used as it is: reset() it for a fresh run) "
      "with the GIL released.\n\n"
      "Returns a dict of float64 arrays: t (n+1,), q, qd, omega, xd, xd_dot, xd_ddot, tau, f, "
      "mu (n+1, 2), the controller's internals by name, 'status' (a Status name) and "
      "'failed_step' (-1 when ok). record (None: every signal) names the signals to keep, "
      "from t, q, qd, omega, xd, xd_dot, xd_ddot, tau, f, mu, internals: the others are "
      "neither stored nor returned, and f and mu are not even computed (the trajectories are "
      "the same bit for bit).\n\n"
      "Before anything is allocated the settings are validated (ValueError naming the "
      "SimSettings field) and the outputs' size is checked against the memory budget: "
      "memory_budget (bytes, or a size such as '2GiB'), else the environment variable "
      "ARMCTL_MEMORY_BUDGET, else 2 GiB; a run above it raises MemoryError stating what it "
      "would need. arm, disturbance, reference and settings are copied at the start; the "
      "controller is in use until the run ends (any use from another thread raises "
      "RuntimeError). Ctrl-C (any Python signal handler that raises) stops a run in the main "
      "thread within a few milliseconds of work and raises that exception.");
  m.def("status_name", [](Obj<armctl::Status> s) {
    return armctl::status_name(as_bound<armctl::Status>(s, "status"));
  }, py::arg("status"), "The name of a Status (e.g. 'ok').");
  m.attr("DEFAULT_MEMORY_BUDGET") = kDefaultMemoryBudget;
  m.attr("MAX_DT") = armctl::kMaxDt;
  m.attr("MAX_SUBSTEPS") = armctl::kMaxSubsteps;
  m.attr("MAX_PERIODS") = armctl::kMaxPeriods;
  m.attr("MIN_WIDTH") = armctl::kMinWidth;
  bind_longrun_all(m);  // after every controller class is bound
  refuse_uninitialised_objects(m);
}
