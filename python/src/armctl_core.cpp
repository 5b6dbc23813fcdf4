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

  py::enum_<armctl::Status>(m, "Status", "What a step or a simulation did.")
      .value("ok", armctl::Status::ok)
      .value("non_finite_input", armctl::Status::non_finite_input)
      .value("invalid_dt", armctl::Status::invalid_dt)
      .value("non_finite_output", armctl::Status::non_finite_output)
      .value("diverged", armctl::Status::diverged)
      .value("invalid_parameter", armctl::Status::invalid_parameter)
      .value("out_of_range_input", armctl::Status::out_of_range_input);
  py::enum_<armctl::AdaptiveLaw>(m, "AdaptiveLaw", "Form of the FV adaptive laws (19).")
      .value("consistent", armctl::AdaptiveLaw::consistent)
      .value("printed", armctl::AdaptiveLaw::printed);

  // ArmParams ------------------------------------------------------------------------------
  using armctl::ArmParams;
  py::class_<ArmParams> arm(m, "ArmParams",
                            "Physical parameters of the 2-link arm (Table 1; lc_i = l_i/2).");
  kwargs_init<ArmParams>(arm, "ArmParams");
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
  arm.def("__repr__", [](const ArmParams& a) {
    return "ArmParams(m1=" + std::to_string(a.m1) + ", m2=" + std::to_string(a.m2) +
           ", l1=" + std::to_string(a.l1) + ", l2=" + std::to_string(a.l2) +
           ", lc1=" + std::to_string(a.lc1) + ", lc2=" + std::to_string(a.lc2) +
           ", I1=" + std::to_string(a.I1) + ", I2=" + std::to_string(a.I2) +
           ", g=" + std::to_string(a.g) + ")";
  });

  auto checked_arm = [](const ArmParams& a) { check_or_throw(a, "ArmParams", "", ""); };
  m.def("nominal",
        [checked_arm](const ArmParams& a, py::handle fraction) {
          checked_arm(a);
          const double f = to_scalar(fraction, "fraction");
          if (!(f > 0.0)) throw py::value_error("fraction: must be > 0");
          return armctl::nominal(a, f);
        },
        py::arg("arm"), py::arg("fraction"),
        "The known model: m1, m2, I1, I2 scaled by fraction, i.e. exactly fraction*M, C, G.");
  m.def("inertia", [](const ArmParams& a, py::handle q) {
          return to_numpy_ro(armctl::inertia(a, to_vec2(q, "q")), false);
        }, py::arg("arm"), py::arg("q"), "M(q) (2, 2).");
  m.def("coriolis", [](const ArmParams& a, py::handle q, py::handle qd) {
          return to_numpy_ro(armctl::coriolis(a, to_vec2(q, "q"), to_vec2(qd, "qd")), false);
        }, py::arg("arm"), py::arg("q"), py::arg("qd"), "C(q, qd) (2, 2).");
  m.def("gravity", [](const ArmParams& a, py::handle q) {
          return vec_rw(armctl::gravity(a, to_vec2(q, "q")));
        }, py::arg("arm"), py::arg("q"), "G(q) (2,), G1 corrected (m1 lc1).");
  m.def("potential_energy", [](const ArmParams& a, py::handle q) {
          return armctl::potential_energy(a, to_vec2(q, "q"));
        }, py::arg("arm"), py::arg("q"));
  m.def("kinetic_energy", [](const ArmParams& a, py::handle q, py::handle qd) {
          return armctl::kinetic_energy(a, to_vec2(q, "q"), to_vec2(qd, "qd"));
        }, py::arg("arm"), py::arg("q"), py::arg("qd"));
  m.def("forward_dynamics",
        [checked_arm](const ArmParams& a, py::handle q, py::handle qd, py::handle tau,
                      py::handle f) {
          checked_arm(a);
          return vec_rw(armctl::forward_dynamics(a, to_vec2(q, "q"), to_vec2(qd, "qd"),
                                                 to_vec2(tau, "tau"), to_vec2(f, "f")));
        },
        py::arg("arm"), py::arg("q"), py::arg("qd"), py::arg("tau"), py::arg("f"),
        "qdd = M^-1 (tau - f - C qd - G) (1).");

  // Disturbance ----------------------------------------------------------------------------
  using armctl::DisturbanceParams;
  py::class_<DisturbanceParams> dist(m, "DisturbanceParams",
                                     "f = F omega + f_d(t), omega_dot = Mexo omega (sec. 4).");
  kwargs_init<DisturbanceParams>(dist, "DisturbanceParams");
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
  m.def("disturbance", [](const DisturbanceParams& d, py::handle t, py::handle omega) {
          return vec_rw(armctl::disturbance(d, to_scalar(t, "t"), to_vec2(omega, "omega")));
        }, py::arg("disturbance"), py::arg("t"), py::arg("omega"), "f(t, omega) (2,).");
  m.def("exo_rate", [](const DisturbanceParams& d, py::handle omega) {
          return vec_rw(armctl::exo_rate(d, to_vec2(omega, "omega")));
        }, py::arg("disturbance"), py::arg("omega"), "omega_dot = Mexo omega (2,).");

  // Reference ------------------------------------------------------------------------------
  using armctl::ReferenceSample;
  py::class_<ReferenceSample> rs(m, "ReferenceSample",
                                 "One sample (xd, xd_dot, xd_ddot) of a desired trajectory.");
  rs.def(py::init([](py::handle xd, py::handle xdd, py::handle xddd) {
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

  using armctl::SinusoidReference;
  py::class_<SinusoidReference> sr(
      m, "SinusoidReference",
      "x_d,i = amplitude_i sin(frequency_i t + phase_i) + offset_i; defaults give "
      "x_d = [sin t, cos t] (sec. 4).");
  kwargs_init<SinusoidReference>(sr, "SinusoidReference");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "amplitude",
                                  &SinusoidReference::amplitude, "Amplitudes (2,); [1, 1]");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "frequency",
                                  &SinusoidReference::frequency, "Frequencies (rad/s) (2,); [1, 1]");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "phase", &SinusoidReference::phase,
                                  "Phases (rad) (2,); [0, pi/2]");
  matrix_field<SinusoidReference>(sr, "SinusoidReference", "offset", &SinusoidReference::offset,
                                  "Offsets (rad) (2,); [0, 0]");
  sr.def("sample", [](const SinusoidReference& r, py::handle t) {
          return r.sample(to_scalar(t, "t"));
        }, py::arg("t"), "The ReferenceSample at time t.");

  // Simulator settings ---------------------------------------------------------------------
  using armctl::SimSettings;
  py::class_<SimSettings> ss(m, "SimSettings", "Settings of one closed-loop run.");
  kwargs_init<SimSettings>(ss, "SimSettings");
  scalar_field<SimSettings>(ss, "SimSettings", "dt", &SimSettings::dt, kPos,
                            "Control period (s); 1e-3.");
  ss.def_property(
      "substeps", [](const SimSettings& s) { return s.substeps; },
      [](SimSettings& s, py::handle v) {
        if (PyBool_Check(v.ptr()) || !PyLong_Check(v.ptr()))
          throw py::type_error("SimSettings.substeps: expected an int");
        const long n = v.cast<long>();
        if (n < 1 || n > 1000000) throw py::value_error("SimSettings.substeps: must be >= 1");
        s.substeps = int(n);
      },
      "RK4 steps per control period; 4.");
  scalar_field<SimSettings>(ss, "SimSettings", "duration", &SimSettings::duration,
                            "finite and >= dt", "Simulated time (s); 20.");
  matrix_field<SimSettings>(ss, "SimSettings", "q0", &SimSettings::q0, "q(0) (2,); [0.3, 0.7]");
  matrix_field<SimSettings>(ss, "SimSettings", "qd0", &SimSettings::qd0, "qd(0) (2,); [0, 0]");

  // Controllers ----------------------------------------------------------------------------
  py::class_<armctl::FVState> fs(m, "FVState", "Adaptive state of the FV controller.");
  fs.def(py::init<>());
  fs.def_property("a_hat", [](const armctl::FVState& s) { return s.a_hat; },
                  [](armctl::FVState& s, py::handle v) { s.a_hat = to_scalar(v, "a_hat"); });
  fs.def_property("theta_hat", [](const armctl::FVState& s) { return s.theta_hat; },
                  [](armctl::FVState& s, py::handle v) { s.theta_hat = to_scalar(v, "theta_hat"); });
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
  m.attr("RbfNetwork_") = nets;

  py::class_<armctl::ZeroController> zc(m, "ZeroController",
                                        "tau = 0 always: the unforced plant (open loop).");
  zc.def(py::init<>());
  zc.def("step", [](armctl::ZeroController& c, py::handle t, py::handle q, py::handle qd,
                    py::handle ref, py::handle dt) {
    Vec2 tau;
    const double tt = to_scalar(t, "t");
    raise_for_status(c.step(tt, to_vec2(q, "q"), to_vec2(qd, "qd"), to_reference(ref),
                            to_scalar(dt, "dt", false), tau), tt);
    return vec_rw(tau);
  }, py::arg("t"), py::arg("q"), py::arg("qd"), py::arg("reference"), py::arg("dt"));
  zc.def("reset", &armctl::ZeroController::reset);
  def_simulate<armctl::ZeroController>(
      m,
      "Runs the closed loop (controller used as it is: reset() it for a fresh run) with the GIL "
      "released. Returns a dict of float64 arrays: t (n+1,), q, qd, omega, xd, xd_dot, xd_ddot, "
      "tau, f, mu (n+1, 2), the controller's internals by name, 'status' and 'failed_step'.");
  m.def("status_name", [](armctl::Status s) { return armctl::status_name(s); });
  bind_longrun_all(m);  // after every controller class is bound
}
