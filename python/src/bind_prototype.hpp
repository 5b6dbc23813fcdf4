// bind_prototype.hpp — private to armctl_core: the prototype model of NJ joints that the
// n-joint params' binder starts from (bind_model.hpp, model_prototype in bind_registry.hpp).
// Shared by bind_arm_6.cpp and bind_arm_n.cpp (one translation unit per joint count).
#pragma once

#include <memory>
#include <string>
#include <utility>

#include "armctl/pinocchio_model.hpp"

namespace armctl_py {

/// A valid NJ-joint model for the params' starting object only: a chain of NJ revolute joints
/// about z, 0.1 m apart along x, with unit inertias, unit effort and velocity limits and
/// position limits ±π, armature 0.1. Never used for control (the params' Python constructor
/// requires the nominal model).
template <int NJ>
std::unique_ptr<armctl::PinocchioModel<NJ>> prototype_model() {
  pinocchio::Model pm;
  pinocchio::JointIndex parent = 0;
  const Eigen::VectorXd effort = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::VectorXd velocity = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(1, -3.14159265358979323846);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(1, 3.14159265358979323846);
  pinocchio::SE3 offset = pinocchio::SE3::Identity();
  for (int i = 0; i < NJ; ++i) {
    parent = pm.addJoint(parent, pinocchio::JointModelRZ(), offset,
                         "prototype_joint" + std::to_string(i + 1), effort, velocity, lo, hi);
    pm.appendBodyToJoint(parent, pinocchio::Inertia::Identity(), pinocchio::SE3::Identity());
    offset.translation() = Eigen::Vector3d(0.1, 0.0, 0.0);
  }
  return std::make_unique<armctl::PinocchioModel<NJ>>(
      std::move(pm), armctl::Vec<NJ>::Constant(0.1), "armctl_core prototype", 1);
}

}  // namespace armctl_py
