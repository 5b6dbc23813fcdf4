// bind_arm_n.cpp — the 7-joint controllers on the Pinocchio-backed model (bind_model.hpp):
// FVController7_N<N> (FVController7 = N 7), BacksteppingController7_N<N>, PDController7,
// ComputedTorqueController7 with their params and states for every N of kArmNodeCounts, the
// value types of 7 joints (SafetyParams7, ReferenceSample7, SinusoidReference7,
// DisturbanceParams7, SimSettings7) and simulate() for them with a PinocchioModel7 as the plant
// (sinusoid, QuinticTrajectory7 or SplineTrajectory7 as the reference). Built when Pinocchio is
// found (armctl::pinocchio); after bind_pinocchio (the model classes). The 6-joint ones are in
// bind_arm_6.cpp: one translation unit per joint count keeps each compile's memory bounded.
#include "bind_model.hpp"
#include "bind_prototype.hpp"

namespace armctl_py {

void bind_arm_n(py::module_& m) {
  bind_model_controllers<armctl::PinocchioModel<7>>(m, "7", prototype_model<7>());
}

}  // namespace armctl_py
