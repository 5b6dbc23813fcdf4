// bind_arm_n.cpp — the n-joint controllers on the Pinocchio-backed model (bind_model.hpp):
// FVController7_N7 (FVController7), BacksteppingController7_N7 (BacksteppingController7),
// PDController7, ComputedTorqueController7 with their params and states, the value types of 7
// joints (SafetyParams7, ReferenceSample7, SinusoidReference7, DisturbanceParams7,
// SimSettings7) and simulate() for them with a PinocchioModel7 as the plant. Built when
// Pinocchio is found (armctl::pinocchio); after bind_pinocchio (the model classes).
#include "armctl/pinocchio_model.hpp"
#include "bind_model.hpp"

namespace armctl_py {

namespace {

/// A valid 7-joint model for the params' starting object only (bind_model.hpp): a chain of
/// revolute joints about z with unit inertias and limits ±π; never used for control (the
/// params' constructor requires the nominal model).
std::unique_ptr<armctl::PinocchioModel<7>> prototype7() {
  pinocchio::Model pm;
  pinocchio::JointIndex parent = 0;
  const Eigen::VectorXd effort = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::VectorXd velocity = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(1, -3.14159265358979323846);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(1, 3.14159265358979323846);
  pinocchio::SE3 offset = pinocchio::SE3::Identity();
  for (int i = 0; i < 7; ++i) {
    parent = pm.addJoint(parent, pinocchio::JointModelRZ(), offset,
                         "prototype_joint" + std::to_string(i + 1), effort, velocity, lo, hi);
    pm.appendBodyToJoint(parent, pinocchio::Inertia::Identity(), pinocchio::SE3::Identity());
    offset.translation() = Eigen::Vector3d(0.1, 0.0, 0.0);
  }
  return std::make_unique<armctl::PinocchioModel<7>>(
      std::move(pm), armctl::Vec<7>::Constant(0.1), "armctl_core prototype", 1);
}

}  // namespace

void bind_arm_n(py::module_& m) {
  bind_model_controllers<armctl::PinocchioModel<7>>(m, "7", prototype7());
}

}  // namespace armctl_py
