// bind_arm_6.cpp — the 6-joint controllers on the Pinocchio-backed model (bind_model.hpp), for
// the 6-joint robots (UR3/UR5/UR10 of armctl.robots.ROBOTS): FVController6_N<N>
// (FVController6 = N 7), BacksteppingController6_N<N>, PDController6,
// ComputedTorqueController6 with their params and states for every N of kArmNodeCounts, the
// value types of 6 joints (SafetyParams6, ReferenceSample6, SinusoidReference6,
// DisturbanceParams6, SimSettings6) and simulate() for them with a PinocchioModel6 as the plant
// (sinusoid, QuinticTrajectory6 or SplineTrajectory6 as the reference). Built when Pinocchio is
// found; after bind_pinocchio (the model classes). A translation unit of its own, apart from the
// 7-joint one (bind_arm_n.cpp), so that each compile stays well under 4 GB.
#include "bind_model.hpp"
#include "bind_prototype.hpp"

namespace armctl_py {

void bind_arm_6(py::module_& m) {
  bind_model_controllers<armctl::PinocchioModel<6>>(m, "6", prototype_model<6>());
}

}  // namespace armctl_py
