// pinocchio_urdf.cpp — the URDF loader of armctl::pinocchio (declared in
// armctl/pinocchio_urdf.hpp): the one translation unit that compiles Pinocchio's URDF parser.
#include "armctl/pinocchio_urdf.hpp"

#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

namespace armctl {
namespace {

bool looks_like_xml(const std::string& s) {
  for (char c : s) {
    if (!std::isspace(static_cast<unsigned char>(c))) return c == '<';
  }
  return false;
}

std::string fmt(double x) {
  std::ostringstream o;
  o.precision(6);
  o << x;
  return o.str();
}

// Every link's inertial: mass finite and ≥ 0, the inertia tensor about the COM finite and
// positive definite (massless link: positive semi-definite).
void check_link_inertias(const urdf::ModelInterface& tree, const std::string& src) {
  for (const auto& [name, link] : tree.links_) {
    if (!link || !link->inertial) continue;
    const auto& in = *link->inertial;
    const std::string joint = link->parent_joint ? link->parent_joint->name : "(root link)";
    const std::string where = src + ": link '" + name + "' (child of joint '" + joint + "')";
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!std::isfinite(in.mass) || in.mass < 0.0) {
      throw std::invalid_argument(where + ": mass must be finite and >= 0, got " + fmt(in.mass));
    }
    if (!all_finite(I)) throw std::invalid_argument(where + ": inertia is not finite");
    const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly)
                            .eigenvalues()(0);
    if (in.mass > 0.0 ? !(lmin > 0.0) : lmin < 0.0) {
      throw std::invalid_argument(where + ": inertia tensor is not positive definite " +
                                  "(smallest eigenvalue " + fmt(lmin) + " kg m^2)");
    }
  }
}

pinocchio::JointIndex joint_id(const pinocchio::Model& model, const std::string& name,
                               const std::string& src, const char* what) {
  if (!model.existJointName(name)) {
    std::string known;
    for (pinocchio::JointIndex j = 1; j < model.njoints; ++j)
      known += (known.empty() ? "" : ", ") + model.names[j];
    throw std::invalid_argument(src + ": " + what + " joint '" + name +
                                "' is not a movable joint of the URDF (joints: " + known + ")");
  }
  return model.getJointId(name);
}

}  // namespace

std::string urdf_source_name(const UrdfSpec& spec) {
  if (!looks_like_xml(spec.urdf)) return spec.urdf;
  const auto pos = spec.urdf.find("<robot");
  if (pos != std::string::npos) {
    const auto n = spec.urdf.find("name=", pos);
    if (n != std::string::npos && n + 6 < spec.urdf.size()) {
      const char quote = spec.urdf[n + 5];
      const auto end = spec.urdf.find(quote, n + 6);
      if (end != std::string::npos) return "URDF string '" + spec.urdf.substr(n + 6, end - n - 6) + "'";
    }
  }
  return "URDF string";
}

pinocchio::Model build_urdf_model(const UrdfSpec& spec) {
  const std::string src = urdf_source_name(spec);
  std::string xml;
  if (looks_like_xml(spec.urdf)) {
    xml = spec.urdf;
  } else {
    std::ifstream file(spec.urdf, std::ios::binary);
    if (spec.urdf.empty() || !file) {
      throw std::invalid_argument(src + ": URDF file not found or not readable");
    }
    std::ostringstream buf;
    buf << file.rdbuf();
    xml = buf.str();
  }
  if (!all_finite(spec.gravity)) throw std::invalid_argument(src + ": gravity must be finite");

  const urdf::ModelInterfaceSharedPtr tree = urdf::parseURDF(xml);
  if (!tree) throw std::invalid_argument(src + ": does not parse as URDF");
  check_link_inertias(*tree, src);

  pinocchio::Model full;
  try {
    pinocchio::urdf::buildModel(tree, full);
  } catch (const std::exception& e) {
    throw std::invalid_argument(src + ": Pinocchio could not build the model: " + e.what());
  }

  std::vector<pinocchio::JointIndex> lock;
  for (const auto& name : spec.locked_joints) lock.push_back(joint_id(full, name, src, "locked"));
  if (!spec.joints.empty()) {
    std::vector<pinocchio::JointIndex> keep;
    for (const auto& name : spec.joints) keep.push_back(joint_id(full, name, src, "chosen"));
    for (pinocchio::JointIndex j = 1; j < full.njoints; ++j) {
      if (std::find(keep.begin(), keep.end(), j) == keep.end()) lock.push_back(j);
    }
  }
  std::sort(lock.begin(), lock.end());
  lock.erase(std::unique(lock.begin(), lock.end()), lock.end());

  pinocchio::Model model;
  if (lock.empty()) {
    model = full;
  } else {
    const Eigen::VectorXd q_ref = pinocchio::neutral(full);
    pinocchio::buildReducedModel(full, lock, q_ref, model);
  }
  model.gravity.linear(spec.gravity);
  return model;
}

}  // namespace armctl
