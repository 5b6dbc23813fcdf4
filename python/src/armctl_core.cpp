// armctl_core — Python bindings of the armctl C++ core (pybind11).
//
// Python names equal the C++ names. Templates over the node count N are bound once per N in
// kNodeCounts as `Name_N<N>` and gathered in a dict `Name_` (Drake-style: `FVController_[7]`);
// `Name` is the N = 7 default. Arrays go in and out as float64 NumPy arrays: inputs of the wrong
// shape or dtype raise TypeError/ValueError naming the argument; non-finite values raise
// ValueError; arrays returned for fields and state are read-only copies, so a write to them
// fails loudly instead of being silently lost. The simulation loop runs with the GIL released,
// writing straight into NumPy arrays allocated before the loop.
//
// Every params/settings struct is bound from its field list (bind_fields.hpp), every
// controller by one binder (bind_controller.hpp); one call per concept below, in dependency
// order (a struct is bound before the structs and controllers that hold it).
#include "bind_common.hpp"

#ifdef ARMCTL_WITH_PINOCCHIO
namespace armctl_py { void bind_pinocchio(pybind11::module_& m); }  // bind_pinocchio.cpp
namespace armctl_py { void bind_arm_n(pybind11::module_& m); }      // bind_arm_n.cpp
namespace armctl_py { void bind_arm_6(pybind11::module_& m); }      // bind_arm_6.cpp
#endif

PYBIND11_MODULE(armctl_core, m) {
  namespace ap = armctl_py;
  m.doc() =
      "armctl_core: the armctl C++ real-time core (2-link arm, RBF network, backstepping and FV "
      "adaptive controllers, closed-loop simulator) bound to Python. See docs/DESIGN.md.";
#ifdef ARMCTL_VERSION
  m.attr("__version__") = ARMCTL_VERSION;
#endif
  ap::bind_enums(m);         // Status, AdaptiveLaw, FaultTorque, WeightProjection
  ap::bind_arm(m);           // ArmParams and the model functions
  ap::bind_disturbance(m);   // DisturbanceParams, disturbance(), exo_rate()
  ap::bind_reference(m);     // ReferenceSample, SinusoidReference
  ap::bind_settings(m);      // SimSettings, SafetyParams, DisturbanceObserverParams
  ap::bind_controllers(m);   // every controller from one registry (and the networks)
  ap::bind_simulate(m);
  ap::bind_bench_all(m);
  ap::bind_longrun_all(m);   // after every controller class is bound
  ap::bind_trajectories(m);  // QuinticTrajectory{2,6,7}, SplineTrajectory{2,6,7}, SplineBoundary
#ifdef ARMCTL_WITH_PINOCCHIO
  ap::bind_pinocchio(m);     // PinocchioModel2/6/7: models from URDF
  ap::bind_arm_n(m);         // the controllers on PinocchioModel7 (FVController7, ...)
  ap::bind_arm_6(m);         // the controllers on PinocchioModel6 (FVController6, ...)
#endif
  ap::refuse_uninitialised_objects(m);
}
