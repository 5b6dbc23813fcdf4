// bind_controllers.cpp — every 2-link controller class, driven by ONE registry (kControllers,
// bind_registry.hpp): for each entry and node count, its params class, state class, controller
// class and simulate() implementation. A new controller is one entry there.
#include "bind_registry.hpp"

namespace armctl_py {

void bind_controllers(py::module_& m) {
  bind_registry(m, kControllers{});
  // The open loop (tau = 0): no params, no state, so not a registry entry.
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

}

}  // namespace armctl_py
