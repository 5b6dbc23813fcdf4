// bind_registry.hpp — private to armctl_core: the controller registry and its generic
// binders. Each entry (FV, backstepping, PD, computed torque) is a template over the model
// type; for each entry and node count: its params class (from the field list, bind_fields),
// its state class, its controller class (bind_controller) and its simulate() implementation;
// the Name_ dicts by node count are built from the same loop. bind_controllers.cpp binds the
// entries for the 2-link arm (all node counts); bind_model.hpp for another model (N = 7).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "bind_common.hpp"

namespace armctl_py {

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
// Each entry: the C++ controller (a template over the node count N when per_n), its Python
// names and docs, its state fields and any params extras (the defaults below: none).

/// The Python prefix of an entry's classes (Params, State, Controller) and their docstrings.
struct Docs {
  const char* prefix;
  const char* params;
  const char* state;
  const char* controller;
};

// --- models without a default constructor (a model from a URDF) ---------------------------

/// A prototype of model type Model, registered by bind_model_entries for a model that has no
/// default constructor: the object the params binder starts from (its gains' defaults); every
/// params object built from Python gets its own nominal model (the constructor requires it).
template <class Model>
std::unique_ptr<Model>& model_prototype() {
  static std::unique_ptr<Model> p;
  return p;
}
/// True when the params P can be default-constructed (its nominal model type can).
template <class P>
inline constexpr bool params_default_constructible =
    std::is_default_constructible_v<typename plant_of<P>::type>;

template <class P>
struct DefaultOf<P, std::enable_if_t<!params_default_constructible<P>>> {
  static P make() {
    using Model = typename plant_of<P>::type;
    const std::unique_ptr<Model>& proto = model_prototype<Model>();
    if (!proto) throw std::logic_error("armctl_core: no prototype model registered");
    return P(*proto);
  }
};

/// The constructor of params whose nominal model must be given: P(nominal, **fields), the
/// fields assigned through their checked setters and the whole object validated at the end.
template <class P>
void bind_init_with_nominal(py::class_<P>& cls) {
  using Model = typename plant_of<P>::type;
  const std::string cname = py::str(cls.attr("__name__"));
  cls.def(py::init([cname](Obj<Model> nominal, py::kwargs kw) {
            P value(as_bound<Model>(nominal, cname + ".nominal"));
            assign_keywords_and_check(value, cname, kw);
            return value;
          }),
          py::arg("nominal"),
          "Construct with the known (nominal) model and the defaults; any other field can be "
          "given by keyword; the whole object is validated at the end.");
}

/// The message of a one-period gain bound problem (gain_bound.hpp), or None when there is none.
inline py::object gain_bound_message(const armctl::GainBoundProblem& prob,
                                     const std::string& pname) {
  if (!prob) return py::none();
  char buf[512];
  armctl::describe(prob, pname.c_str(), buf, sizeof buf);
  return py::str(buf);
}
inline constexpr const char* kGainBoundDoc =
    "The one-period gain bound at control period dt (gain_bound.hpp, docs/REALTIME.md): None "
    "when every linear gain on the filtered variable is below 2 lambda_min(M_bar)/dt, else the "
    "message naming the gain and the joint of the limiting mode.";

/// `params.gain_bound_problem(dt)` on a params class of a networked law (FV, backstepping).
template <class P>
void def_gain_bound_problem(py::class_<P>& p) {
  const std::string pname = py::str(p.attr("__name__"));
  p.def(
      "gain_bound_problem",
      [pname](const P& self, Real dt_obj) -> py::object {
        const double dt = to_scalar(dt_obj, "dt", false);
        if (!armctl::valid_dt(dt)) throw py::value_error(kDtRequirement);
        return gain_bound_message(armctl::gain_bound_problem(self, dt), pname);
      },
      py::arg("dt"), kGainBoundDoc);
}

struct NoExtras {
  static constexpr bool per_n = false;
  template <class S, class V>
  static void state_fields(V&&) {}
  template <class P>
  static void params_extras(py::class_<P>&) {}
};

template <class Model = armctl::ArmParams>
struct FVEntryT : NoExtras {
  template <int N>
  using Ctrl = armctl::FVController<N, Model>;
  static constexpr bool per_n = true;
  static constexpr Docs docs{"FV", "Constant parameters of the FV controller (sec. 3.2, defaults "
                             "sec. 4.2).", "Adaptive state of the FV controller.",
                             "Filtered-variable adaptive robust controller (sec. 3.2, eq. 19)."};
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
          if (base.is_none()) {
            if constexpr (!params_default_constructible<P>) {
              // no default nominal model to harden: the caller's params are required
              throw py::type_error(pname + ".hardened: base is required (params with the "
                                           "nominal model, e.g. " + pname + "(model))");
            } else {
              return P::hardened(dt, DefaultOf<P>::make());
            }
          }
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
    def_gain_bound_problem(p);
  }
};

template <class Model = armctl::ArmParams>
struct BacksteppingEntryT : NoExtras {
  template <int N>
  using Ctrl = armctl::BacksteppingController<N, Model>;
  static constexpr bool per_n = true;
  static constexpr Docs docs{
      "Backstepping",
      "Constant parameters of the backstepping controller (sec. 3.1, defaults sec. 4.1).",
      "Adaptive state of the backstepping controller.",
      "NN-based adaptive backstepping controller (sec. 3.1, eqs. 7 and 9)."};
  template <class S, class V>
  static void state_fields(V&& v) {
    v(state_field("W_hat", &S::W_hat, "NN weight estimate (N, 2), one column per joint."));
    v(state_field("theta_hat", &S::theta_hat, "Estimate of the disturbance bound."));
  }
  template <class P>
  static void params_extras(py::class_<P>& p) {
    def_gain_bound_problem(p);
  }
};

inline constexpr const char* kBaselineState =
    "State of a baseline: nothing is adapted; the last good torque only.";

template <class Model = armctl::ArmParams>
struct PDEntryT : NoExtras {
  template <int>
  using Ctrl = armctl::PDControllerT<Model>;
  static constexpr Docs docs{"PD", "Constant parameters of the PD + nominal gravity "
                             "compensation baseline tau = -kp e - kd e_dot + G_bar(q).",
                             kBaselineState, "Baseline: PD feedback plus nominal gravity "
                             "compensation, tau = -kp e - kd e_dot + G_bar(q) (not in the paper; "
                             "docs/STUDIES.md)."};
};

template <class Model = armctl::ArmParams>
struct ComputedTorqueEntryT : NoExtras {
  template <int>
  using Ctrl = armctl::ComputedTorqueControllerT<Model>;
  static constexpr Docs docs{
      "ComputedTorque",
      "Constant parameters of the computed-torque baseline tau = M_bar (xd_ddot - kd e_dot - kp "
      "e) + C_bar qd + G_bar.", kBaselineState,
      "Baseline: computed torque on the nominal model, tau = M_bar (xd_ddot - kd e_dot - kp e) "
      "+ C_bar qd + G_bar (not in the paper; docs/STUDIES.md)."};
};

template <class... E>
struct Registry {};
using kControllers = Registry<BacksteppingEntryT<>, FVEntryT<>, PDEntryT<>,
                              ComputedTorqueEntryT<>>;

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
  py::class_<S> s(m, name.c_str(), Entry::docs.state);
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
  s.def_property_readonly("last_tau", [](const S& v) { return to_numpy_ro(v.last_tau, true); },
                          "The torque of the last successful step.");
  std::vector<std::string> shown = names;
  shown.emplace_back("last_tau");
  if constexpr (has_observer_state<S>::value) {
    s.def_property_readonly("d_hat",
                            [](const S& v) { return to_numpy_ro(v.observer.d_hat, true); },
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

/// Binds one entry for node count N. `tag` names the model for the n-joint bindings ("" for
/// the 2-link arm: FVParams_N7; "7" for a 7-joint model: FVParams7_N7).
template <class Entry, int N>
void bind_entry(py::module_& m, Dicts& d, py::dict& nets, const std::string& tag = "") {
  using Ctrl = typename Entry::template Ctrl<N>;
  using P = typename Ctrl::Params;
  using S = typename Ctrl::State;
  const std::string sfx = tag + (Entry::per_n ? "_N" + std::to_string(N) : "");
  const std::string base = Entry::docs.prefix;
  if constexpr (has_network<P>::value) {
    if (py::detail::get_type_info(typeid(typename P::Network)) == nullptr)
      bind_network<N, P::Network::kInputs>(m, nets);
  }
  static const std::string pname = base + "Params" + sfx;
  py::class_<P> p(m, pname.c_str(), Entry::docs.params);
  bind_fields(p, params_default_constructible<P>);
  if constexpr (!params_default_constructible<P>) bind_init_with_nominal(p);
  if constexpr (Entry::per_n) {
    p.def_property_readonly_static("n_nodes", [](py::object) { return N; });
  }
  Entry::template params_extras<P>(p);
  // A state that does not depend on N (FVState) is bound once, without a suffix.
  constexpr bool state_per_n =
      Entry::per_n && !std::is_same_v<S, typename Entry::template Ctrl<N + 1>::State>;
  const std::string sname = base + "State" + (state_per_n ? sfx : tag);
  if (py::detail::get_type_info(typeid(S)) == nullptr) {
    bind_state<Entry, S>(m, sname);
  } else if (!py::hasattr(m, sname.c_str())) {
    // One State shared by several laws (the baselines, controller.hpp): the same class under
    // each law's name (ComputedTorqueState is PDState).
    m.attr(sname.c_str()) = bound_type<S>();
  }
  static const std::string cname = base + "Controller" + sfx;
  py::class_<Ctrl> c(m, cname.c_str(), Entry::docs.controller);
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
  def_simulate<Ctrl, typename plant_of<P>::type>(m);
  d.params[py::int_(N)] = p;
  d.ctrls[py::int_(N)] = c;
  if (state_per_n) d.states[py::int_(N)] = bound_type<S>();
}

template <class Entry, int... Ns>
void bind_entry_all(py::module_& m, py::dict& nets, std::integer_sequence<int, Ns...>,
                    const std::string& tag = "") {
  const std::string base = Entry::docs.prefix;
  Dicts d;
  if constexpr (Entry::per_n) {
    (bind_entry<Entry, Ns>(m, d, nets, tag), ...);
    for (auto [key, dict] : {std::pair<const char*, py::dict*>{"Params", &d.params},
                             {"State", &d.states}, {"Controller", &d.ctrls}}) {
      if (py::len(*dict) == 0) continue;
      const std::string name = base + key + tag;
      m.attr((name + "_").c_str()) = node_dict(*dict, (name + "_").c_str());
      m.attr(name.c_str()) = (*dict)[py::int_(7)];
    }
  } else {
    bind_entry<Entry, 7>(m, d, nets, tag);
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


}  // namespace armctl_py
