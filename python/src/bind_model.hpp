// bind_model.hpp — private to armctl_core: the n-joint bindings of the controllers for a model
// type (docs/DESIGN.md, "n joints and other models"), one line per model:
//
//   bind_model_controllers<armctl::PinocchioModel<7>>(m, "7", prototype);
//
// binds, for that model (its Python class must be bound before) and every node count N of
// kArmNodeCounts (the CMake cache list ARMCTL_PY_ARM_NODE_COUNTS, default 7 and 28):
//   FVParams<tag>_N<N>, FVController<tag>_N<N>, BacksteppingParams<tag>_N<N>,
//   BacksteppingController<tag>_N<N> (and the dicts FVController<tag>_ = {7: ..., 28: ...},
//   the names without _N<N> for N = 7), PDParams<tag>, PDController<tag>,
//   ComputedTorqueParams<tag>,
//   ComputedTorqueController<tag>, their states (FVState<n>, BacksteppingState<tag>_N7,
//   PDState<tag> = ComputedTorqueState<tag>), the n-joint value types when not bound yet
//   (SafetyParams<n>, ReferenceSample<n>, SinusoidReference<n>, DisturbanceParams<n>,
//   SimSettings<n>) and simulate() for these controllers with the model as the plant.
// The C++ names are the same templates with the model as argument (FVController<7, Model>):
// the Python name adds the tag where the 2-link name has nothing. Same Python contract as the
// 2-link controllers (bind_controller.hpp): step raises ValueError naming the field, try_step
// returns (Status, tau), params and state are live views; vectors have n entries.
#pragma once

#include <memory>
#include <string>
#include <utility>

#include "bind_registry.hpp"

#ifndef ARMCTL_PY_ARM_NODE_COUNTS
#define ARMCTL_PY_ARM_NODE_COUNTS 7, 28
#endif

namespace armctl_py {

/// The RBF node counts N bound for the n-joint networked laws (FV, backstepping) of every
/// model; declared once, by the CMake cache list ARMCTL_PY_ARM_NODE_COUNTS (must include 7,
/// the default of the names without _N<N>). Python: armctl_core.ARM_NODE_COUNTS.
using kArmNodeCounts = std::integer_sequence<int, ARMCTL_PY_ARM_NODE_COUNTS>;

namespace detail_model {

/// ReferenceSampleT<NJ> and SinusoidReferenceT<NJ> (named with the joint count).
template <int NJ>
void bind_reference_n(py::module_& m, const std::string& n) {
  using R = armctl::ReferenceSampleT<NJ>;
  static const std::string rname = "ReferenceSample" + n;
  py::class_<R> rs(m, rname.c_str(),
                   "One sample (xd, xd_dot, xd_ddot) of a desired trajectory of n joints.");
  rs.def(py::init([](Vec xd, Vec xdd, Vec xddd) {
           R r;
           r.xd = to_fixed<NJ, 0>(xd, "xd");
           r.xd_dot = to_fixed<NJ, 0>(xdd, "xd_dot");
           r.xd_ddot = to_fixed<NJ, 0>(xddd, "xd_ddot");
           return r;
         }),
         py::arg("xd"), py::arg("xd_dot"), py::arg("xd_ddot"));
  bind_fields(rs, /*keyword_init=*/false);
  using S = armctl::SinusoidReferenceT<NJ>;
  static const std::string sname = "SinusoidReference" + n;
  py::class_<S> sr(m, sname.c_str(),
                   "x_d,i = amplitude_i sin(frequency_i t + phase_i) + offset_i; the defaults "
                   "repeat x_d = [sin t, cos t] over the joints (phase pi/2 on odd joints).");
  bind_fields(sr);
  sr.def("sample", [](const S& r, Real t) { return r.sample(to_scalar(t, "t")); }, py::arg("t"),
         "The sample at time t.");
}

/// Binds T as the Python class `name` with the doc `doc` and its field list (bind_fields), unless
/// T is bound already (the 2-link types, or bound for another model of the same joint count).
/// The name is kept for the module's lifetime (one static copy per T).
template <class T>
void bind_fields_class_once(py::module_& m, const std::string& name, const char* doc) {
  if (py::detail::get_type_info(typeid(T)) != nullptr) return;
  static const std::string kept = name;
  py::class_<T> c(m, kept.c_str(), doc);
  bind_fields(c);
}

/// The value types of NJ joints, each once (NJ = 2: the 2-link classes, already bound).
template <int NJ>
void bind_value_types_n(py::module_& m) {
  const std::string n = std::to_string(NJ);
  bind_fields_class_once<armctl::SafetyParamsT<NJ>>(
      m, "SafetyParams" + n,
      "Per-joint torque limits and accepted measurement ranges of the safety layer for n "
      "joints (safety.hpp). Defaults: no limits (inf), finiteness always checked.");
  if (py::detail::get_type_info(typeid(armctl::ReferenceSampleT<NJ>)) == nullptr) {
    bind_reference_n<NJ>(m, n);
  }
  bind_fields_class_once<armctl::DisturbanceParamsT<NJ>>(
      m, "DisturbanceParams" + n,
      "f = F omega + f_d(t), omega_dot = Mexo omega (sec. 4) for n joints: the paper's "
      "2-joint pattern repeated (joint i uses the pattern of joint i mod 2).");
  bind_fields_class_once<armctl::SimSettingsT<NJ>>(
      m, "SimSettings" + n, "Settings of one closed-loop run of n joints.");
}

}  // namespace detail_model

/// The controllers of the registry entries `Entries` on the nominal/plant model type `Model`,
/// named with `tag`, for the node counts kArmNodeCounts; see the top of this file.
template <class Model, template <class> class... Entries>
void bind_model_entries(py::module_& m, const std::string& tag) {
  detail_model::bind_value_types_n<armctl::dof_v<Model>>(m);
  py::dict nets;
  (bind_entry_all<Entries<Model>>(m, nets, kArmNodeCounts{}, tag), ...);
  py::object all = m.attr("RbfNetwork_");
  for (auto item : nets) all[item.first] = item.second;
  if (!py::hasattr(m, "ARM_NODE_COUNTS")) {
    py::list counts;
    for (int n : {ARMCTL_PY_ARM_NODE_COUNTS}) counts.append(n);
    m.attr("ARM_NODE_COUNTS") = py::tuple(counts);
  }
}

/// The one line per model: FV, backstepping, PD and computed torque on `Model` (its Python
/// class bound before), named with `tag`. A model without a default constructor needs a
/// `prototype` (any valid instance; it only provides the params' starting object: their
/// Python constructor then requires the nominal model).
template <class Model>
void bind_model_controllers(py::module_& m, const std::string& tag,
                            std::unique_ptr<Model> prototype = nullptr) {
  if (prototype) model_prototype<Model>() = std::move(prototype);
  bind_model_entries<Model, BacksteppingEntryT, FVEntryT, PDEntryT, ComputedTorqueEntryT>(m, tag);
}

}  // namespace armctl_py
