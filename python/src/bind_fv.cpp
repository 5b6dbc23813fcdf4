// bind_fv.cpp — FVParams/Controller for each N, and simulate().
#include "bind_common.hpp"

namespace armctl_py {
namespace {

template <int N>
void bind_fv(py::module_& m, py::dict& preg, py::dict& creg, py::dict& nreg) {
  using P = armctl::FVParams<N>;
  using Ctrl = armctl::FVController<N>;
  bind_network<N, 4>(m, nreg);
  const std::string sfx = "_N" + std::to_string(N);
  static const std::string pname = "FVParams" + sfx;
  py::class_<P> p(m, pname.c_str(),
                  "Constant parameters of the FV controller (sec. 3.2, defaults sec. 4.2).");
  kwargs_init<P>(p, pname.c_str());
  scalar_field<P>(p, pname.c_str(), "r1", &P::r1, kPos, "Gain on s in (19); 10.");
  scalar_field<P>(p, pname.c_str(), "beta", &P::beta, kPos, "beta1 of s = beta e + e_dot; 10.");
  scalar_field<P>(p, pname.c_str(), "o0", &P::o0, kPos, "o(0) of o(t) = o0 exp(-o_rate t); 1.");
  scalar_field<P>(p, pname.c_str(), "o_rate", &P::o_rate, kNonNeg, "Decay rate of o(t); 0.2.");
  scalar_field<P>(p, pname.c_str(), "a_hat0", &P::a_hat0, "finite", "Initial a_hat; 0.5.");
  scalar_field<P>(p, pname.c_str(), "theta_hat0", &P::theta_hat0, "finite",
                  "Initial theta_hat; 0.5.");
  p.def_readwrite("adaptive_law", &P::adaptive_law,
                  "AdaptiveLaw.consistent (default, as the proof needs) or AdaptiveLaw.printed.");
  p.def_property(
      "nominal", py::cpp_function([](P& v) -> armctl::ArmParams& { return v.nominal; },
                                  py::return_value_policy::reference_internal),
      [](P& v, const armctl::ArmParams& a) {
        check_or_throw(a, "ArmParams", "", "");
        v.nominal = a;
      },
      "The known (nominal) model used for M_bar, C_bar, G_bar: the true arm at 60 % (sec. 4).");
  p.def_property(
      "network",
      py::cpp_function([](P& v) -> typename P::Network& { return v.network; },
                       py::return_value_policy::reference_internal),
      [](P& v, const typename P::Network& n) { v.network = n; },
      "The RBF network on x = [q, qd] (4 inputs).");
  p.def_property_readonly_static("n_nodes", [](py::object) { return N; });

  static const std::string cname = "FVController" + sfx;
  py::class_<Ctrl> c(m, cname.c_str(), "Filtered-variable adaptive robust controller (sec. 3.2, eq. 19).");
  bind_common_controller<Ctrl>(c, pname.c_str());
  c.def_property_readonly("a_hat", [](const Ctrl& v) { return v.state().a_hat; });
  c.def_property_readonly("theta_hat", [](const Ctrl& v) { return v.state().theta_hat; });
  m.def(
      "simulate",
      [](Ctrl& ctrl, const armctl::ArmParams& arm, const armctl::DisturbanceParams& dist,
         const armctl::SinusoidReference& ref, const armctl::SimSettings& set) {
        return simulate_py(ctrl, arm, dist, ref, set);
      },
      py::arg("controller"), py::arg("arm") = armctl::ArmParams{},
      py::arg("disturbance") = armctl::DisturbanceParams{},
      py::arg("reference") = armctl::SinusoidReference{},
      py::arg("settings") = armctl::SimSettings{});
  preg[py::int_(N)] = p;
  creg[py::int_(N)] = c;
}

template <int... Ns>
void bind_fvs(py::module_& m, std::integer_sequence<int, Ns...>) {
  py::dict fp, fc, nets;
  (bind_fv<Ns>(m, fp, fc, nets), ...);
  m.attr("FVParams_") = fp;
  m.attr("FVController_") = fc;
  m.attr("FVParams") = fp[py::int_(7)];
  m.attr("FVController") = fc[py::int_(7)];
  m.attr("RbfNetwork4_") = nets;
}

}  // namespace

void bind_fv_all(py::module_& m) { bind_fvs(m, kNodeCounts{}); }

}  // namespace armctl_py
