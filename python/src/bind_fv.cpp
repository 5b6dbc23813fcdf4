// bind_fv.cpp — FVParams/Controller for each N, and simulate().
#include "bind_common.hpp"
#include "bind_safety.hpp"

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
  scalar_field<P>(p, pname.c_str(), "r1", &P::r1, kPos,
                  "Gain on s in (19); 10. On hardened params (hardened_dt > 0) a change "
                  "recomputes robust_gain_max for the new r1.");
  scalar_field<P>(p, pname.c_str(), "beta", &P::beta, kPos, "beta1 of s = beta e + e_dot; 10.");
  scalar_field<P>(p, pname.c_str(), "o0", &P::o0, kPos, "o(0) of o(t) = o0 exp(-o_rate t); 1.");
  scalar_field<P>(p, pname.c_str(), "o_rate", &P::o_rate, kNonNeg, "Decay rate of o(t); 0.2.");
  scalar_field<P>(p, pname.c_str(), "a_hat0", &P::a_hat0, "finite", "Initial a_hat; 0.5.");
  scalar_field<P>(p, pname.c_str(), "theta_hat0", &P::theta_hat0, "finite",
                  "Initial theta_hat; 0.5.");
  enum_field<P, armctl::AdaptiveLaw>(
      p, pname.c_str(), "adaptive_law", &P::adaptive_law, "AdaptiveLaw",
      "AdaptiveLaw.consistent (default, as the proof needs) or AdaptiveLaw.printed.");
  add_field(pname.c_str(), "nominal", "ArmParams");
  p.def_property(
      "nominal", py::cpp_function([](P& v) -> armctl::ArmParams& { return v.nominal; },
                                  py::return_value_policy::reference_internal),
      [](P& v, py::handle a) {
        check_not_busy(&v, pname.c_str());
        P copy = v;
        copy.nominal = as_bound<armctl::ArmParams>(a, pname + ".nominal");
        check_or_throw(copy.nominal, (pname + ".nominal").c_str());
        if (copy.hardened_dt > 0.0)
          copy.robust_gain_max = armctl::hardened_robust_gain_max(copy, copy.hardened_dt);
        check_or_throw(copy, pname.c_str());
        v = copy;
      },
      "The known (nominal) model used for M_bar, C_bar, G_bar: the true arm at 60 % (sec. 4). "
      "Assigning it on hardened params (hardened_dt > 0) recomputes robust_gain_max; a change "
      "made in place through this view is not recomputed and is refused when the controller "
      "is built or simulated (robust_gain_max above the preset's cap).");
  add_field(pname.c_str(), "network", (new std::string("RbfNetwork_N" + std::to_string(N) + "_In4"))->c_str());
  p.def_property(
      "network",
      py::cpp_function([](P& v) -> typename P::Network& { return v.network; },
                       py::return_value_policy::reference_internal),
      [](P& v, py::handle n) {
        check_not_busy(&v, pname.c_str());
        v.network = as_bound<typename P::Network>(n, pname + ".network");
      },
      "The RBF network on x = [q, qd] (4 inputs).");
  p.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  // Real-time options (docs/REALTIME.md); all off by default.
  scalar_field<P>(p, pname.c_str(), "a_min", &P::a_min, "not NaN", "Projection of a_hat: lower end; -inf.");
  scalar_field<P>(p, pname.c_str(), "a_max", &P::a_max, ">= a_min", "Projection of a_hat: upper end; inf.");
  scalar_field<P>(p, pname.c_str(), "theta_min", &P::theta_min, "not NaN",
                  "Projection of theta_hat: lower end; -inf.");
  scalar_field<P>(p, pname.c_str(), "theta_max", &P::theta_max, ">= theta_min",
                  "Projection of theta_hat: upper end; inf.");
  scalar_field<P>(p, pname.c_str(), "sigma_a", &P::sigma_a, kNonNeg,
                  "Leakage of a_hat: a_hat_dot = |s| phi - sigma_a a_hat; 0.");
  scalar_field<P>(p, pname.c_str(), "sigma_theta", &P::sigma_theta, kNonNeg,
                  "Leakage of theta_hat: theta_hat_dot = 2|s| - sigma_theta theta_hat; 0.");
  scalar_field<P>(p, pname.c_str(), "o_min", &P::o_min, kNonNeg, "Floor on o(t); 0.");
  scalar_field<P>(p, pname.c_str(), "robust_gain_max", &P::robust_gain_max, "> 0 (inf allowed)",
                  "Cap on (2 theta_hat^2 + a_hat^2 phi^2)/o, enforced by raising o; inf (off).");
  nested_field<P>(p, pname.c_str(), "observer", &P::observer,
                  "DisturbanceObserverParams of the lumped-disturbance observer (off).");
  nested_field<P>(p, pname.c_str(), "safety", &P::safety,
                  "SafetyParams: torque limits and accepted measurement ranges (off).");
  scalar_field<P>(p, pname.c_str(), "hardened_dt", &P::hardened_dt,
                  "must be finite, >= 0 and <= 3600 s (0: not the hardened preset)",
                  "The control period (s) the hardened preset computed robust_gain_max for; 0 "
                  "(not the preset). While > 0, a robust_gain_max above the preset's cap for "
                  "the current nominal and r1 is refused; set 0 to lift the check.");
  set_requirement<P>("robust_gain_max",
                     "must be > 0 (inf allowed) and, on hardened params (hardened_dt > 0), at "
                     "most the preset's cap max(lambda_min(M_bar)/hardened_dt - r1, 0.1) for "
                     "the current nominal and r1 (call hardened(dt, params) again after "
                     "changing them in place)");
  set_requirement<P>("a_min", "must not be NaN or +inf");
  set_requirement<P>("a_max", "must be >= a_min and not -inf");
  set_requirement<P>("theta_min", "must not be NaN or +inf");
  set_requirement<P>("theta_max", "must be >= theta_min and not -inf");
  // r1 and nominal changes on hardened params recompute the cap (wrap the r1 setter).
  {
    py::object prop = p.attr("r1");
    py::object fset = prop.attr("fset");
    p.def_property(
        "r1", [](const P& v) { return v.r1; },
        [](P& v, py::handle x) {
          check_not_busy(&v, pname.c_str());
          P copy = v;
          copy.r1 = to_scalar(x, (pname + ".r1").c_str(), false);
          if (copy.hardened_dt > 0.0 && std::isfinite(copy.r1) && copy.r1 > 0.0)
            copy.robust_gain_max = armctl::hardened_robust_gain_max(copy, copy.hardened_dt);
          check_or_throw(copy, pname.c_str());
          v = copy;
        },
        "Gain on s in (19); 10. On hardened params (hardened_dt > 0) a change recomputes "
        "robust_gain_max for the new r1.");
    (void)fset;
  }
  finish_struct<P>(p, pname.c_str());
  p.def_static(
      "hardened",
      [](Real dt_obj, OptObj<P> base) {
        const double dt = to_scalar(dt_obj, "dt", false);
        if (!armctl::valid_dt(dt)) throw py::value_error(kDtRequirement);
        if (base.is_none()) return P::hardened(dt);
        const P& b = as_bound<P>(base, "base");
        check_or_throw(b, pname.c_str());
        return P::hardened(dt, b);
      },
      py::arg("dt"), py::arg("base") = py::none(),
      "The hardened preset for control period dt (docs/REALTIME.md): robust gain capped inside "
      "the one-period bound, o floored, a_hat and theta_hat projected onto [0, 10] with leakage "
      "0.01, the disturbance observer on (50 rad/s). No torque limits (set params.safety). "
      "base: params whose gains, nominal model and network to keep (default FVParams()).");

  static const std::string cname = "FVController" + sfx;
  py::class_<Ctrl> c(m, cname.c_str(), "Filtered-variable adaptive robust controller (sec. 3.2, eq. 19).");
  bind_common_controller<Ctrl>(c, pname.c_str());
  bind_realtime_controller<Ctrl>(c);
  c.def_property_readonly("a_hat", [](const Ctrl& v) {
    check_not_busy(&v, "a_hat");
    return v.state().a_hat;
  }, "Current a_hat.");
  c.def_property_readonly("theta_hat", [](const Ctrl& v) {
    check_not_busy(&v, "theta_hat");
    return v.state().theta_hat;
  }, "Current theta_hat.");
  def_simulate<Ctrl>(m);
  preg[py::int_(N)] = p;
  creg[py::int_(N)] = c;
}

template <int... Ns>
void bind_fvs(py::module_& m, std::integer_sequence<int, Ns...>) {
  py::dict fp, fc, nets;
  (bind_fv<Ns>(m, fp, fc, nets), ...);
  m.attr("FVParams_") = node_dict(fp, "FVParams_");
  m.attr("FVController_") = node_dict(fc, "FVController_");
  m.attr("FVParams") = fp[py::int_(7)];
  m.attr("FVController") = fc[py::int_(7)];
  m.attr("RbfNetwork4_") = nets;
}

}  // namespace

void bind_fv_all(py::module_& m) {
  // FVState is bound in armctl_core.cpp; add the real-time parts of the state here.
  auto fs = py::reinterpret_borrow<py::class_<armctl::FVState>>(m.attr("FVState"));
  fs.def_property_readonly("last_tau", [](const armctl::FVState& s) { return vec_ro(s.last_tau); },
                           "The torque of the last successful step.");
  fs.def_property_readonly("d_hat", [](const armctl::FVState& s) { return vec_ro(s.observer.d_hat); },
                           "The observer's disturbance estimate (zeros when off).");
  fs.def("__repr__", [](py::object self) {
    return "FVState(a_hat=" + std::string(py::repr(self.attr("a_hat"))) +
           ", theta_hat=" + std::string(py::repr(self.attr("theta_hat"))) +
           ", last_tau=" + std::string(py::repr(self.attr("last_tau").attr("tolist")())) +
           ", d_hat=" + std::string(py::repr(self.attr("d_hat").attr("tolist")())) + ")";
  });
  bind_fvs(m, kNodeCounts{});
}

}  // namespace armctl_py
