// bind_controllers.cpp — every controller class, driven by ONE registry (kControllers below):
// for each entry and node count, its params class (from the field list, bind_fields), its state
// class, its controller class (bind_controller) and its simulate() implementation; the Name_
// dicts by node count are built from the same loop. A new controller is one entry here.
#include "bind_common.hpp"

namespace armctl_py {
namespace {

/// A field of a controller's State: settable (finite) on the state, read-only on the controller.
template <class S, class M>
struct StateField {
  const char* name;
  M S::*member;
  const char* doc;
};
template <class S, class M>
StateField<S, M> state_field(const char* name, M S::*member, const char* doc) {
  return {name, member, doc};
}

// --- the registry ----------------------------------------------------------------------------
// Each entry: the C++ controller (a template over the node count N when per_n), the Python
// prefix, the docs, the state fields and any params extras.

struct FVEntry {
  template <int N>
  using Ctrl = armctl::FVController<N>;
  static constexpr bool per_n = true;
  static constexpr const char* prefix = "FV";
  static constexpr const char* params_doc =
      "Constant parameters of the FV controller (sec. 3.2, defaults sec. 4.2).";
  static constexpr const char* state_doc = "Adaptive state of the FV controller.";
  static constexpr const char* ctrl_doc =
      "Filtered-variable adaptive robust controller (sec. 3.2, eq. 19).";
  template <class S, class V>
  static void state_fields(V&& v) {
    v(state_field("a_hat", &S::a_hat, "a_hat, the estimate of a in |mu_bar| <= a phi."));
    v(state_field("theta_hat", &S::theta_hat,
                  "theta_hat, the estimate of the disturbance bound theta."));
  }
  template <class P>
  static void params_extras(py::class_<P>& p) {
    static const std::string pname = py::str(p.attr("__name__"));
    p.def_static(
        "hardened",
        [](Real dt_obj, OptObj<P> base) {
          const double dt = to_scalar(dt_obj, "dt", false);
          if (!armctl::valid_dt(dt)) throw py::value_error(kDtRequirement);
          if (base.is_none()) return P::hardened(dt);
          const P& b = as_bound<P>(base, "base");
          check_or_throw(b, pname);
          return P::hardened(dt, b);
        },
        py::arg("dt"), py::arg("base") = py::none(),
        "The hardened preset for control period dt (docs/REALTIME.md): robust gain capped "
        "inside the one-period bound, o floored, a_hat and theta_hat projected onto [0, 10] "
        "with leakage 0.01, the disturbance observer on (50 rad/s). No torque limits (set "
        "params.safety). base: params whose gains, nominal model and network to keep (default "
        "FVParams()).");
  }
};

struct BacksteppingEntry {
  template <int N>
  using Ctrl = armctl::BacksteppingController<N>;
  static constexpr bool per_n = true;
  static constexpr const char* prefix = "Backstepping";
  static constexpr const char* params_doc =
      "Constant parameters of the backstepping controller (sec. 3.1, defaults sec. 4.1).";
  static constexpr const char* state_doc = "Adaptive state of the backstepping controller.";
  static constexpr const char* ctrl_doc =
      "NN-based adaptive backstepping controller (sec. 3.1, eqs. 7 and 9).";
  template <class S, class V>
  static void state_fields(V&& v) {
    v(state_field("W_hat", &S::W_hat, "NN weight estimate (N, 2), one column per joint."));
    v(state_field("theta_hat", &S::theta_hat, "Estimate of the disturbance bound."));
  }
  template <class P>
  static void params_extras(py::class_<P>&) {}
};

struct PDEntry {
  template <int>
  using Ctrl = armctl::PDController;
  static constexpr bool per_n = false;
  static constexpr const char* prefix = "PD";
  static constexpr const char* params_doc =
      "Constant parameters of the PD + nominal gravity compensation baseline "
      "tau = -kp e - kd e_dot + G_bar(q).";
  static constexpr const char* state_doc =
      "State of a baseline: nothing is adapted; the last good torque only.";
  static constexpr const char* ctrl_doc =
      "Baseline: PD feedback plus nominal gravity compensation, tau = -kp e - kd e_dot + "
      "G_bar(q) (not in the paper; docs/STUDIES.md).";
  template <class S, class V>
  static void state_fields(V&&) {}
  template <class P>
  static void params_extras(py::class_<P>&) {}
};

struct ComputedTorqueEntry {
  template <int>
  using Ctrl = armctl::ComputedTorqueController;
  static constexpr bool per_n = false;
  static constexpr const char* prefix = "ComputedTorque";
  static constexpr const char* params_doc =
      "Constant parameters of the computed-torque baseline "
      "tau = M_bar (xd_ddot - kd e_dot - kp e) + C_bar qd + G_bar.";
  static constexpr const char* state_doc = PDEntry::state_doc;
  static constexpr const char* ctrl_doc =
      "Baseline: computed torque on the nominal model, tau = M_bar (xd_ddot - kd e_dot - kp e) "
      "+ C_bar qd + G_bar (not in the paper; docs/STUDIES.md).";
  template <class S, class V>
  static void state_fields(V&&) {}
  template <class P>
  static void params_extras(py::class_<P>&) {}
};

template <class... E>
struct Registry {};
using kControllers = Registry<BacksteppingEntry, FVEntry, PDEntry, ComputedTorqueEntry>;

// --- the generic binders ---------------------------------------------------------------------

template <class T, class = void>
struct has_network : std::false_type {};
template <class T>
struct has_network<T, std::void_t<typename T::Network>> : std::true_type {};
template <class T, class = void>
struct has_observer_state : std::false_type {};
template <class T>
struct has_observer_state<T, std::void_t<decltype(std::declval<T>().observer.d_hat)>>
    : std::true_type {};

template <class M>
M to_state_value(py::handle v, const std::string& path) {
  if constexpr (std::is_same_v<M, double>) {
    return to_scalar(v, path.c_str());
  } else {
    return to_fixed<M::RowsAtCompileTime, (M::ColsAtCompileTime == 1 ? 0 : M::ColsAtCompileTime)>(
        v, path.c_str());
  }
}
template <class M>
py::object state_value(const M& v) {
  if constexpr (std::is_same_v<M, double>) return py::float_(v);
  else return to_numpy_ro(v, M::ColsAtCompileTime == 1);
}

/// The state class: its fields (settable, finite), last_tau, d_hat (when it has an observer),
/// __repr__ and copies.
template <class Entry, class S>
void bind_state(py::module_& m, const std::string& name) {
  py::class_<S> s(m, name.c_str(), Entry::state_doc);
  s.def(py::init<>());
  std::vector<std::string> names;
  Entry::template state_fields<S>([&](auto f) {
    using M = std::remove_reference_t<decltype(std::declval<S>().*(f.member))>;
    auto member = f.member;
    const std::string path = name + "." + f.name;
    names.emplace_back(f.name);
    s.def_property(
        f.name,
        [member](const S& v) {
          if constexpr (std::is_same_v<M, double>) return v.*member;
          else return to_numpy_ro(v.*member, M::ColsAtCompileTime == 1);
        },
        [member, path](S& v, py::handle x) {
          check_not_busy(&v, path.c_str());
          v.*member = to_state_value<M>(x, path);
        },
        f.doc);
  });
  s.def_property_readonly("last_tau", [](const S& v) { return vec_ro(v.last_tau); },
                          "The torque of the last successful step.");
  std::vector<std::string> shown = names;
  shown.emplace_back("last_tau");
  if constexpr (has_observer_state<S>::value) {
    s.def_property_readonly("d_hat", [](const S& v) { return vec_ro(v.observer.d_hat); },
                            "The observer's disturbance estimate (zeros when off).");
    shown.emplace_back("d_hat");
  }
  s.def("__repr__", [name, shown](py::object self) {
    std::string r = name + "(";
    for (std::size_t i = 0; i < shown.size(); ++i) {
      py::object v = self.attr(shown[i].c_str());
      if (py::isinstance<py::array>(v)) v = v.attr("tolist")();
      r += (i ? ", " : "") + shown[i] + "=" + std::string(py::repr(v));
    }
    return r + ")";
  });
  s.def("__copy__", [](const S& v) { return S(v); });
  s.def("__deepcopy__", [](const S& v, py::dict) { return S(v); }, py::arg("memo"));
}

struct Dicts {
  py::dict params, states, ctrls;
};

template <class Entry, int N>
void bind_entry(py::module_& m, Dicts& d, py::dict& nets) {
  using Ctrl = typename Entry::template Ctrl<N>;
  using P = typename Ctrl::Params;
  using S = typename Ctrl::State;
  const std::string sfx = Entry::per_n ? "_N" + std::to_string(N) : "";
  const std::string base = Entry::prefix;
  if constexpr (has_network<P>::value) bind_network<N, P::Network::kInputs>(m, nets);
  static const std::string pname = base + "Params" + sfx;
  py::class_<P> p(m, pname.c_str(), Entry::params_doc);
  bind_fields(p);
  if constexpr (Entry::per_n) {
    p.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  }
  Entry::template params_extras<P>(p);
  // A state that does not depend on N (FVState) is bound once, without a suffix.
  constexpr bool state_per_n =
      Entry::per_n && !std::is_same_v<S, typename Entry::template Ctrl<N + 1>::State>;
  if (py::detail::get_type_info(typeid(S)) == nullptr) {
    bind_state<Entry, S>(m, base + "State" + (state_per_n ? sfx : ""));
  }
  static const std::string cname = base + "Controller" + sfx;
  py::class_<Ctrl> c(m, cname.c_str(), Entry::ctrl_doc);
  bind_controller<Ctrl>(c, pname.c_str());
  Entry::template state_fields<S>([&](auto f) {
    auto member = f.member;
    const std::string what = f.name;
    c.def_property_readonly(
        f.name,
        [member, what](const Ctrl& v) {
          check_not_busy(&v, what.c_str());
          return state_value(v.state().*member);
        },
        f.doc);
  });
  def_simulate<Ctrl>(m);
  d.params[py::int_(N)] = p;
  d.ctrls[py::int_(N)] = c;
  if (state_per_n) d.states[py::int_(N)] = bound_type<S>();
}

template <class Entry, int... Ns>
void bind_entry_all(py::module_& m, py::dict& nets, std::integer_sequence<int, Ns...>) {
  const std::string base = Entry::prefix;
  Dicts d;
  if constexpr (Entry::per_n) {
    (bind_entry<Entry, Ns>(m, d, nets), ...);
    for (auto [key, dict] : {std::pair<const char*, py::dict*>{"Params", &d.params},
                             {"State", &d.states}, {"Controller", &d.ctrls}}) {
      if (py::len(*dict) == 0) continue;
      const std::string name = base + key;
      m.attr((name + "_").c_str()) = node_dict(*dict, (name + "_").c_str());
      m.attr(name.c_str()) = (*dict)[py::int_(7)];
    }
  } else {
    bind_entry<Entry, 7>(m, d, nets);
  }
}

template <class... E>
void bind_registry(py::module_& m, Registry<E...>) {
  py::dict nets;
  (bind_entry_all<E>(m, nets, kNodeCounts{}), ...);
  m.attr("RbfNetwork_") = node_dict(nets, "RbfNetwork_");
  py::list counts;
  for (int n : {ARMCTL_PY_NODE_COUNTS}) counts.append(n);
  m.attr("NODE_COUNTS") = py::tuple(counts);
}

}  // namespace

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
