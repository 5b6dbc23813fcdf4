// bind_baselines.cpp — the two baselines (PD + gravity compensation, computed torque on the
// nominal model): Params, State, Controller, and their simulate() overloads. The same Python
// contract as the adaptive controllers (bind_safety.hpp): `step` raises naming the bad field,
// `try_step` returns (Status, tau) with the fault torque, `params.safety` sets the limits.
// Must be called after bind_backstepping_all (which binds SafetyParams and FaultTorque).
#include "armctl/computed_torque_controller.hpp"
#include "armctl/pd_controller.hpp"
#include "bind_common.hpp"
#include "bind_safety.hpp"

namespace armctl_py {
namespace {

template <class P, class Ctrl>
void bind_baseline(py::module_& m, const char* pname, const char* sname, const char* cname,
                   const char* pdoc, const char* cdoc, const char* kp_doc, const char* kd_doc,
                   const char* nominal_doc) {
  py::class_<P> p(m, pname, pdoc);
  scalar_field<P>(p, pname, "kp", &P::kp, kPos, kp_doc);
  scalar_field<P>(p, pname, "kd", &P::kd, kNonNeg, kd_doc);
  p.def_property(
      "nominal", py::cpp_function([](P& v) -> armctl::ArmParams& { return v.nominal; },
                                  py::return_value_policy::reference_internal),
      [pname](P& v, py::handle a) {
        check_not_busy(&v, pname);
        const auto& arm = as_bound<armctl::ArmParams>(a, std::string(pname) + ".nominal");
        check_or_throw(arm, (std::string(pname) + ".nominal").c_str());
        v.nominal = arm;
      },
      nominal_doc);
  add_field(pname, "nominal", "ArmParams");
  // The safety layer of the adaptive controllers (safety.hpp; off by default).
  nested_field<P>(p, pname, "safety", &P::safety,
                  "SafetyParams: torque limits and accepted measurement ranges (off).");
  finish_struct<P>(p, pname);

  using State = typename Ctrl::State;
  py::class_<State> s(m, sname,
                      "State of a baseline: nothing is adapted; the last good torque only.");
  s.def(py::init<>());
  s.def_property_readonly("last_tau", [](const State& v) { return vec_ro(v.last_tau); },
                          "The torque of the last successful step.");
  s.def("__repr__", [sname](py::object self) {
    return std::string(sname) + "(last_tau=" +
           std::string(py::repr(self.attr("last_tau").attr("tolist")())) + ")";
  });
  s.def("__copy__", [](const State& v) { return State(v); });
  s.def("__deepcopy__", [](const State& v, py::dict) { return State(v); }, py::arg("memo"));

  py::class_<Ctrl> c(m, cname, cdoc);
  bind_common_controller<Ctrl>(c, pname);
  bind_realtime_controller<Ctrl>(c);  // step naming the bad field, try_step, saturated
  def_simulate<Ctrl>(m);
}

}  // namespace

void bind_baselines_all(py::module_& m) {
  bind_baseline<armctl::PDParams, armctl::PDController>(
      m, "PDParams", "PDState", "PDController",
      "Constant parameters of the PD + nominal gravity compensation baseline "
      "tau = -kp e - kd e_dot + G_bar(q).",
      "Baseline: PD feedback plus nominal gravity compensation, tau = -kp e - kd e_dot + "
      "G_bar(q) (not in the paper; docs/STUDIES.md).",
      "Proportional gain (N m/rad); 100.", "Derivative gain (N m s/rad); 20.",
      "The known (nominal) model used for G_bar: the true arm at 60 % (sec. 4).");
  bind_baseline<armctl::ComputedTorqueParams, armctl::ComputedTorqueController>(
      m, "ComputedTorqueParams", "ComputedTorqueState", "ComputedTorqueController",
      "Constant parameters of the computed-torque baseline "
      "tau = M_bar (xd_ddot - kd e_dot - kp e) + C_bar qd + G_bar.",
      "Baseline: computed torque on the nominal model, tau = M_bar (xd_ddot - kd e_dot - kp e) "
      "+ C_bar qd + G_bar (not in the paper; docs/STUDIES.md).",
      "Proportional gain on the acceleration (1/s^2); 400.",
      "Derivative gain on the acceleration (1/s); 40.",
      "The known (nominal) model used for M_bar, C_bar, G_bar: the true arm at 60 % (sec. 4).");
}

}  // namespace armctl_py
