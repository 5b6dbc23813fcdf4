// panda.hpp — the Panda of the installed example-robot-data for the C++ tests (path from CMake:
// ARMCTL_PANDA_URDF): 7 joints, fingers locked, armature 0.1 kg m² on every joint (the reflected
// rotor inertia docs/ROBOTS.md explains), as the Python tests and the study load it.
#pragma once

#include "armctl/pinocchio_urdf.hpp"

#ifndef ARMCTL_PANDA_URDF
#error "this test needs ARMCTL_PANDA_URDF (the Panda URDF of example-robot-data)"
#endif

namespace armctl_test {

using Panda = armctl::PinocchioModel<7>;

/// The Panda model (see the top of this file).
inline Panda load_panda() {
  armctl::UrdfSpec spec;
  spec.urdf = ARMCTL_PANDA_URDF;
  spec.locked_joints = {"panda_finger_joint1", "panda_finger_joint2"};
  return armctl::load_pinocchio_model<7>(spec, armctl::Vec<7>::Constant(0.1));
}

}  // namespace armctl_test
