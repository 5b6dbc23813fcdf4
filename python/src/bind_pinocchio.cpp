// bind_pinocchio.cpp — armctl_core.PinocchioModel: the Pinocchio-backed model
// (armctl/pinocchio_model.hpp) of a robot read from URDF (armctl/pinocchio_urdf.hpp).
//
// One class per joint count in kPinocchioDofs, named after the C++ template:
// PinocchioModel<2> -> `PinocchioModel2`, <6> -> `PinocchioModel6`, <7> -> `PinocchioModel7`,
// gathered in the dict `PinocchioModel_` ({2: PinocchioModel2, ...}). The function
// `PinocchioModel(urdf, ...)` parses the URDF once and returns the class of its joint count.
// Arrays go in as anything NumPy converts to float64 of shape (n,) (else ValueError naming the
// argument and the shape) and come out as new float64 arrays. Every URDF problem (missing file,
// does not parse, wrong joint count, a link inertia that is not positive definite) is one
// ValueError naming the file and the link or joint.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "armctl/pinocchio_urdf.hpp"

namespace armctl_py {

namespace py = pybind11;

namespace {

using kPinocchioDofs = std::integer_sequence<int, 2, 6, 7>;

// A float64 vector of shape (n,), finite; else ValueError naming the argument.
template <int NJ>
Eigen::Matrix<double, NJ, 1> vec_arg(const py::object& x, const char* name) {
  py::array_t<double> a;
  try {
    a = py::array_t<double, py::array::forcecast>::ensure(x);
  } catch (const py::error_already_set&) {
    a = py::array_t<double>();
  }
  if (!a) throw py::value_error(std::string(name) + ": expected an array of " + std::to_string(NJ) + " floats");
  if (a.ndim() != 1 || a.shape(0) != NJ) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(std::string(name) + ": expected shape (" + std::to_string(NJ) +
                          ",), got " + shape);
  }
  Eigen::Matrix<double, NJ, 1> v;
  for (int i = 0; i < NJ; ++i) {
    v(i) = a.at(i);
    if (!std::isfinite(v(i))) {
      throw py::value_error(std::string(name) + "[" + std::to_string(i) + "] is not finite");
    }
  }
  return v;
}

/// The type of the I-th vector argument of a bound method (a Python object; I only counts).
template <std::size_t I>
using VecObject = const py::object&;

/// Binds the const method `method` of Model, taking (n,) vectors named `names` (the Python
/// argument names, converted by vec_arg<NJ>, which names the argument in its ValueError), as
/// `name` with the doc `doc`: one definition for the dynamics terms M, C, G, bias, mcw_g and
/// the forward dynamics, which differ only in their arguments.
template <int NJ, class Model, class Class, class R, class... A, std::size_t... I>
void def_vector_method(Class& cls, const char* name, R (Model::*method)(A...) const noexcept,
                       const std::array<const char*, sizeof...(I)>& names, const char* doc,
                       std::index_sequence<I...>) {
  cls.def(
      name,
      [method, names](const Model& self, VecObject<I>... args) {
        return (self.*method)(vec_arg<NJ>(args, names[I])...);
      },
      py::arg(names[I])..., doc);
}
template <int NJ, class Model, class Class, class R, class... A>
void def_vector_method(Class& cls, const char* name, R (Model::*method)(A...) const noexcept,
                       const std::array<const char*, sizeof...(A)>& names, const char* doc) {
  def_vector_method<NJ>(cls, name, method, names, doc, std::index_sequence_for<A...>{});
}

armctl::UrdfSpec make_spec(const std::string& urdf, std::vector<std::string> locked,
                           std::vector<std::string> joints, const py::object& gravity) {
  armctl::UrdfSpec spec;
  spec.urdf = urdf;
  spec.locked_joints = std::move(locked);
  spec.joints = std::move(joints);
  if (!gravity.is_none()) spec.gravity = vec_arg<3>(gravity, "gravity");
  return spec;
}

constexpr const char* kClassDoc =
    "The Pinocchio model of a robot of {n} one-coordinate joints read from URDF: the model "
    "interface of the closed-form arm (inertia, coriolis, gravity, forward_dynamics) for any "
    "serial arm, M by crba (symmetrised) plus the armature, C by computeCoriolisMatrix "
    "(Mdot - 2C skew), G by computeGeneralizedGravity, qdd by aba. Arrays of shape ({n},).\n\n"
    "PinocchioModel{n}(urdf, *, locked_joints=(), joints=(), armature=None, gravity=None, "
    "eigen_samples=512): urdf is a file path or the URDF XML itself; locked_joints are fixed at "
    "0 and removed (e.g. gripper fingers); joints, if given, are the joints kept (every other "
    "one locked); armature ({n},) kg m^2 is added to M's diagonal and to ABA (default 0); "
    "gravity (3,) m/s^2 in the world frame (default (0, 0, -9.81)). ValueError names the file "
    "and the link or joint of any problem.";

template <int NJ>
void bind_model(py::module_& m, py::dict& registry) {
  using Model = armctl::PinocchioModel<NJ>;
  using Vec = Eigen::Matrix<double, NJ, 1>;
  const std::string name = "PinocchioModel" + std::to_string(NJ);
  std::string doc = kClassDoc;
  for (std::string::size_type p; (p = doc.find("{n}")) != std::string::npos;)
    doc.replace(p, 3, std::to_string(NJ));
  py::class_<Model> cls(m, name.c_str(), doc.c_str());
  cls.def(py::init([](const std::string& urdf, std::vector<std::string> locked,
                      std::vector<std::string> joints, const py::object& armature,
                      const py::object& gravity, int eigen_samples) {
            const Vec arm = armature.is_none() ? Vec::Zero() : vec_arg<NJ>(armature, "armature");
            return armctl::load_pinocchio_model<NJ>(
                make_spec(urdf, std::move(locked), std::move(joints), gravity), arm,
                eigen_samples);
          }),
          py::arg("urdf"), py::kw_only(), py::arg("locked_joints") = std::vector<std::string>{},
          py::arg("joints") = std::vector<std::string>{}, py::arg("armature") = py::none(),
          py::arg("gravity") = py::none(),
          py::arg("eigen_samples") = static_cast<int>(Model::kDefaultEigenSamples))
      .def_property_readonly_static("dof", [](py::object) { return NJ; },
                                    "Joint count n (compile time in C++).")
      .def_property_readonly("joint_names", &Model::joint_names, "Joint names in the order of q.")
      .def_property_readonly("source", &Model::source, "The file (or 'URDF string ...') loaded.")
      .def_property_readonly("armature", &Model::armature, "Armature per joint (n,), kg m^2.")
      .def("set_armature",
           [](Model& self, const py::object& a) { self.set_armature(vec_arg<NJ>(a, "armature")); },
           py::arg("armature"),
           "Sets the armature (n,) (finite, >= 0) and recomputes min_inertia_eigenvalue().")
      .def("scaled", &Model::scaled, py::arg("fraction"),
           "The nominal model: every link's mass and inertia and the armature times `fraction` "
           "(> 0), so M, C and G are `fraction` times this model's (sec. 4: 0.6).")
      .def_property_readonly("gravity_vector", &Model::gravity_vector,
                             "Gravitational acceleration (3,) in the world frame, m/s^2.")
      .def_property_readonly("lower_position_limit", &Model::lower_position_limit,
                             "Lower joint position limits (n,) from the URDF.")
      .def_property_readonly("upper_position_limit", &Model::upper_position_limit,
                             "Upper joint position limits (n,) from the URDF.")
      .def_property_readonly("velocity_limit", &Model::velocity_limit,
                             "Joint velocity limits (n,) from the URDF.")
      .def_property_readonly("effort_limit", &Model::effort_limit,
                             "Joint torque limits (n,) from the URDF's effort limits, N m.")
      .def_property_readonly("q_mid", &Model::q_mid, "Middle of the position limits (n,).")
      .def("min_inertia_eigenvalue", &Model::lambda_min,
           "Smallest eigenvalue of M over the sampled joint range (armature included).")
      .def("__repr__", [name](const Model& s) {
        return name + "(source=" + s.source() + ", joints=" + std::to_string(NJ) + ")";
      });
  def_vector_method<NJ>(cls, "inertia", &Model::inertia, {"q"},
                        "M(q) (n, n): symmetric positive definite, armature included.");
  def_vector_method<NJ>(cls, "coriolis", &Model::coriolis, {"q", "qd"},
                        "C(q, qd) (n, n), Christoffel form: Mdot - 2C skew.");
  def_vector_method<NJ>(cls, "gravity", &Model::gravity, {"q"}, "G(q) (n,).");
  def_vector_method<NJ>(cls, "bias", &Model::bias, {"q", "qd"},
                        "C(q, qd) qd + G(q) (n,) by one RNEA pass (zero qdd).");
  def_vector_method<NJ>(cls, "mcw_g", &Model::mcw_g, {"q", "qd", "a", "w"},
                        "M(q) a + C(q, qd) w + G(q) (n,) in one passivity-based Newton-Euler "
                        "pass.");
  def_vector_method<NJ>(cls, "forward_dynamics", &Model::forward_dynamics,
                        {"q", "qd", "tau", "f"},
                        "(1): qdd = M^-1 (tau - f - C qd - G) (n,) by the articulated-body "
                        "algorithm.");
  registry[py::int_(NJ)] = cls;
}

template <int... Ns>
void bind_all(py::module_& m, py::dict& registry, std::integer_sequence<int, Ns...>) {
  (bind_model<Ns>(m, registry), ...);
}

template <int NJ>
py::object make_if(int nv, const pinocchio::Model& model, const py::object& armature,
                   const std::string& source, int samples) {
  if (nv != NJ) return py::none();
  using Vec = Eigen::Matrix<double, NJ, 1>;
  const Vec arm = armature.is_none() ? Vec::Zero() : vec_arg<NJ>(armature, "armature");
  return py::cast(armctl::PinocchioModel<NJ>(model, arm, source, samples));
}

template <int... Ns>
py::object make_any(const pinocchio::Model& model, const py::object& armature,
                    const std::string& source, int samples, std::integer_sequence<int, Ns...>) {
  py::object out = py::none();
  ((out = out.is_none() ? make_if<Ns>(model.nv, model, armature, source, samples) : out), ...);
  return out;
}

}  // namespace

void bind_pinocchio(py::module_& m) {
  py::dict registry;
  bind_all(m, registry, kPinocchioDofs{});
  m.attr("PinocchioModel_") = registry;
  m.def(
      "PinocchioModel",
      [](const std::string& urdf, std::vector<std::string> locked, std::vector<std::string> joints,
         const py::object& armature, const py::object& gravity, int eigen_samples) {
        const armctl::UrdfSpec spec = make_spec(urdf, std::move(locked), std::move(joints), gravity);
        const pinocchio::Model model = armctl::build_urdf_model(spec);
        const std::string source = armctl::urdf_source_name(spec);
        py::object out = make_any(model, armature, source, eigen_samples, kPinocchioDofs{});
        if (out.is_none()) {
          std::string joints_found;
          for (pinocchio::JointIndex j = 1; j < model.njoints; ++j)
            joints_found += (joints_found.empty() ? "" : ", ") + model.names[j];
          throw py::value_error(source + ": " + std::to_string(model.nv) + " joints [" +
                                joints_found + "]; armctl_core.PinocchioModel is bound for n in "
                                "{2, 6, 7} (lock joints with locked_joints or choose joints)");
        }
        return out;
      },
      py::arg("urdf"), py::kw_only(), py::arg("locked_joints") = std::vector<std::string>{},
      py::arg("joints") = std::vector<std::string>{}, py::arg("armature") = py::none(),
      py::arg("gravity") = py::none(),
      py::arg("eigen_samples") = static_cast<int>(armctl::PinocchioModel<2>::kDefaultEigenSamples),
      "Loads a URDF (path or XML) into PinocchioModel2, 6 or 7 according to its joint count "
      "after locking (arguments as PinocchioModel7). ValueError names the file and the joint.");
}

}  // namespace armctl_py
