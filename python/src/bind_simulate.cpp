// bind_simulate.cpp — simulate() for every controller (dispatched by the controller's Python
// type to the implementation def_simulate registered for it), status_name and the caps.
#include "bind_common.hpp"

namespace armctl_py {

void bind_simulate(py::module_& m) {
  using armctl::ArmParams;
  using armctl::DisturbanceParams;
  using armctl::SimSettings;
  using armctl::SinusoidReference;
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
}

}  // namespace armctl_py
