// armctl/pinocchio_urdf.hpp — builds a PinocchioModel<NJ> from a URDF file or string.
//
// The parsing lives in one translation unit (cpp/src/pinocchio_urdf.cpp, compiled into the
// armctl::pinocchio library), because Pinocchio's URDF parser is slow to compile; this header
// only declares it. Loading is configure-time work: it allocates and reports problems as
// std::invalid_argument (or, through try_load_pinocchio_model, as a message), and never builds
// a model from a file it could not check.
//
// Checks, each failing with a message that names the file and the link or joint:
//   the file exists and parses as URDF; every link's mass is finite and ≥ 0 and its inertia
//   tensor about the centre of mass is positive definite (positive semi-definite for a
//   massless link); every locked or chosen joint exists; what remains after locking has NJ
//   one-coordinate joints (revolute or prismatic); M(q) is positive definite over the sampled
//   configurations (PinocchioModel).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "armctl/pinocchio_model.hpp"

namespace armctl {

/// What to load and how to reduce it.
struct UrdfSpec {
  /// A URDF file path, or the URDF XML itself (a string whose first non-blank character is '<').
  std::string urdf;
  /// Joints fixed at their neutral position (0) and removed from q (e.g. gripper fingers).
  std::vector<std::string> locked_joints;
  /// Joints to keep, in any order (q follows the URDF's tree order); empty: every joint that
  /// is not locked. Every other joint is locked.
  std::vector<std::string> joints;
  /// Gravitational acceleration in the world frame (3, m/s²). URDF carries none.
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
};

/// "panda.urdf" style name of the source for messages: the path, or "URDF string 'robot'".
std::string urdf_source_name(const UrdfSpec& spec);

/// Parses, checks and reduces the URDF (see the checks above) into a pinocchio::Model whose
/// gravity is spec.gravity. Throws std::invalid_argument naming the file and the link/joint.
pinocchio::Model build_urdf_model(const UrdfSpec& spec);

/// The URDF of spec as a PinocchioModel<NJ> with the given armature (NJ, ≥ 0). Throws
/// std::invalid_argument naming the file and the joint (joint count ≠ NJ included).
template <int NJ>
PinocchioModel<NJ> load_pinocchio_model(
    const UrdfSpec& spec,
    const Eigen::Matrix<double, NJ, 1>& armature = Eigen::Matrix<double, NJ, 1>::Zero(),
    int eigen_samples = PinocchioModel<NJ>::kDefaultEigenSamples) {
  return PinocchioModel<NJ>(build_urdf_model(spec), armature, urdf_source_name(spec),
                            eigen_samples);
}

/// The result of try_load_pinocchio_model: a model, or the reason there is none.
template <int NJ>
struct PinocchioLoadResult {
  std::optional<PinocchioModel<NJ>> model;  ///< set when the load succeeded
  std::string error;                        ///< empty when the load succeeded
  bool ok() const noexcept { return model.has_value(); }
};

/// load_pinocchio_model without exceptions: every failure is returned as a message.
template <int NJ>
PinocchioLoadResult<NJ> try_load_pinocchio_model(
    const UrdfSpec& spec,
    const Eigen::Matrix<double, NJ, 1>& armature = Eigen::Matrix<double, NJ, 1>::Zero()) {
  PinocchioLoadResult<NJ> r;
  try {
    r.model.emplace(load_pinocchio_model<NJ>(spec, armature));
  } catch (const std::exception& e) {
    r.model.reset();
    r.error = e.what();
  }
  return r;
}

}  // namespace armctl
