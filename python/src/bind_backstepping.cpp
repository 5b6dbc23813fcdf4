// bind_backstepping.cpp — BacksteppingParams/State/Controller for each N, and simulate().
#include "bind_common.hpp"
#include "bind_safety.hpp"

namespace armctl_py {
namespace {

template <int N>
void bind_backstepping(py::module_& m, py::dict& preg, py::dict& sreg, py::dict& creg,
                       py::dict& nreg) {
  using P = armctl::BacksteppingParams<N>;
  using S = armctl::BacksteppingState<N>;
  using Ctrl = armctl::BacksteppingController<N>;
  bind_network<N, 8>(m, nreg);
  const std::string sfx = "_N" + std::to_string(N);
  static const std::string pname = "BacksteppingParams" + sfx;
  py::class_<P> p(m, pname.c_str(),
                  "Constant parameters of the backstepping controller (sec. 3.1, defaults sec. 4.1).");
  scalar_field<P>(p, pname.c_str(), "r1", &P::r1, kPos, "Gain of the virtual control (7); 10.");
  scalar_field<P>(p, pname.c_str(), "r2", &P::r2, kPos, "Gain on z2 in (9); 10.");
  scalar_field<P>(p, pname.c_str(), "kappa", &P::kappa, kPos,
                  "Robust gain, the paper's l1 in (9) (renamed: not a link length); 0.3.");
  scalar_field<P>(p, pname.c_str(), "sigma1", &P::sigma1, kNonNeg,
                  "sigma-modification of W_hat (9); 0.002.");
  scalar_field<P>(p, pname.c_str(), "sigma2", &P::sigma2, kNonNeg,
                  "sigma-modification of theta_hat (9); 0.1.");
  scalar_field<P>(p, pname.c_str(), "theta_hat0", &P::theta_hat0, "finite",
                  "Initial theta_hat; 0 (sec. 4.1).");
  add_field(pname.c_str(), "W_hat0", "numpy.ndarray");
  set_requirement<P>("W_hat0", "finite, shape (N, 2)");
  p.def_property(
      "W_hat0", [](const P& v) { return to_numpy_ro(v.W_hat0, false); },
      [](P& v, py::handle a) {
        check_not_busy(&v, pname.c_str());
        v.W_hat0 = to_fixed<N, 2>(a, (pname + ".W_hat0").c_str());
      },
      "Initial W_hat (N, 2); zeros (sec. 4.1). Read-only copy; assign the whole array.");
  add_field(pname.c_str(), "nominal", "ArmParams");
  p.def_property(
      "nominal", py::cpp_function([](P& v) -> armctl::ArmParams& { return v.nominal; },
                                  py::return_value_policy::reference_internal),
      [](P& v, py::handle a) {
        check_not_busy(&v, pname.c_str());
        const auto& arm = as_bound<armctl::ArmParams>(a, pname + ".nominal");
        check_or_throw(arm, (pname + ".nominal").c_str());
        v.nominal = arm;
      },
      "The known (nominal) model used for C_bar, G_bar: the true arm at 60 % (sec. 4).");
  add_field(pname.c_str(), "network", (new std::string("RbfNetwork_N" + std::to_string(N) + "_In8"))->c_str());
  p.def_property(
      "network",
      py::cpp_function([](P& v) -> typename P::Network& { return v.network; },
                       py::return_value_policy::reference_internal),
      [](P& v, py::handle n) {
        check_not_busy(&v, pname.c_str());
        v.network = as_bound<typename P::Network>(n, pname + ".network");
      },
      "The RBF network on Z = [q, qd, alpha, alpha_dot] (8 inputs).");
  p.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  // Real-time options (docs/REALTIME.md); all off by default.
  scalar_field<P>(p, pname.c_str(), "theta_min", &P::theta_min, "not NaN",
                  "Projection of theta_hat: lower end; -inf.");
  scalar_field<P>(p, pname.c_str(), "theta_max", &P::theta_max, ">= theta_min",
                  "Projection of theta_hat: upper end; inf.");
  enum_field<P, armctl::WeightProjection>(
      p, pname.c_str(), "W_projection", &P::W_projection, "WeightProjection",
      "WeightProjection.none (default), .box (|W_ij| <= W_bound) or .ball "
      "(|W|_F <= W_bound, radial scaling).");
  scalar_field<P>(p, pname.c_str(), "W_bound", &P::W_bound, "> 0 (inf allowed)",
                  "Half-width of the box or radius of the ball for W_hat; inf.");
  nested_field<P>(p, pname.c_str(), "observer", &P::observer,
                  "DisturbanceObserverParams of the lumped-disturbance observer (off).");
  nested_field<P>(p, pname.c_str(), "safety", &P::safety,
                  "SafetyParams: torque limits and accepted measurement ranges (off).");
  set_requirement<P>("theta_min", "must not be NaN or +inf");
  set_requirement<P>("theta_max", "must be >= theta_min and not -inf");
  finish_struct<P>(p, pname.c_str());

  static const std::string stname = "BacksteppingState" + sfx;
  py::class_<S> s(m, stname.c_str(), "Adaptive state of the backstepping controller.");
  s.def(py::init<>());
  s.def_property(
      "W_hat", [](const S& v) { return to_numpy_ro(v.W_hat, false); },
      [](S& v, py::handle a) {
        check_not_busy(&v, "W_hat");
        v.W_hat = to_fixed<N, 2>(a, (stname + ".W_hat").c_str());
      },
      "NN weight estimate (N, 2), one column per joint (read-only copy).");
  s.def_property(
      "theta_hat", [](const S& v) { return v.theta_hat; },
      [](S& v, py::handle a) {
        check_not_busy(&v, "theta_hat");
        v.theta_hat = to_scalar(a, (stname + ".theta_hat").c_str());
      },
      "Estimate of the disturbance bound.");
  s.def_property_readonly("last_tau", [](const S& v) { return vec_ro(v.last_tau); },
                          "The torque of the last successful step.");
  s.def_property_readonly("d_hat", [](const S& v) { return vec_ro(v.observer.d_hat); },
                          "The observer's disturbance estimate (zeros when off).");
  s.def("__repr__", [](py::object self) {
    return stname + "(W_hat=" + std::string(py::repr(self.attr("W_hat").attr("tolist")())) +
           ", theta_hat=" + std::string(py::repr(self.attr("theta_hat"))) +
           ", last_tau=" + std::string(py::repr(self.attr("last_tau").attr("tolist")())) +
           ", d_hat=" + std::string(py::repr(self.attr("d_hat").attr("tolist")())) + ")";
  });
  s.def("__copy__", [](const S& v) { return S(v); });
  s.def("__deepcopy__", [](const S& v, py::dict) { return S(v); }, py::arg("memo"));

  static const std::string cname = "BacksteppingController" + sfx;
  py::class_<Ctrl> c(m, cname.c_str(),
                     "NN-based adaptive backstepping controller (sec. 3.1, eqs. 7 and 9).");
  bind_common_controller<Ctrl>(c, pname.c_str());
  bind_realtime_controller<Ctrl>(c);
  c.def_property_readonly("W_hat", [](const Ctrl& v) { return to_numpy_ro(v.state().W_hat, false); },
                          "Current W_hat (N, 2) (read-only copy).");
  c.def_property_readonly("theta_hat", [](const Ctrl& v) { return v.state().theta_hat; });
  def_simulate<Ctrl>(m);
  preg[py::int_(N)] = p;
  sreg[py::int_(N)] = s;
  creg[py::int_(N)] = c;
}

template <int... Ns>
void bind_bs(py::module_& m, std::integer_sequence<int, Ns...>) {
  py::dict bp, bs, bc, nets;
  (bind_backstepping<Ns>(m, bp, bs, bc, nets), ...);
  m.attr("BacksteppingParams_") = node_dict(bp, "BacksteppingParams_");
  m.attr("BacksteppingState_") = node_dict(bs, "BacksteppingState_");
  m.attr("BacksteppingController_") = node_dict(bc, "BacksteppingController_");
  m.attr("BacksteppingParams") = bp[py::int_(7)];
  m.attr("BacksteppingState") = bs[py::int_(7)];
  m.attr("BacksteppingController") = bc[py::int_(7)];
  m.attr("RbfNetwork8_") = nets;
  py::list counts;
  (counts.append(Ns), ...);
  m.attr("NODE_COUNTS") = py::tuple(counts);
}

}  // namespace

void bind_backstepping_all(py::module_& m) {
  bind_safety_types(m);  // shared by both controllers; bound first
  bind_bs(m, kNodeCounts{});
}

}  // namespace armctl_py
