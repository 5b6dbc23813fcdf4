// bind_common.hpp — private to the armctl_core module: everything its translation units share,
// one header per concept, and the binders each translation unit defines.
#pragma once

#include "bind_busy.hpp"        // objects in use by a GIL-free loop
#include "bind_controller.hpp"  // one binder for every controller class
#include "bind_convert.hpp"     // argument conversions, typed hints, Status -> exceptions
#include "bind_fields.hpp"      // one binder for every params/settings struct (field lists)
#include "bind_network.hpp"     // the RBF network classes
#include "bind_simulate.hpp"    // simulate(): memory budget, outputs, dispatch by controller
#include "bind_util.hpp"        // strict enums, Name_ dicts, refusing unconstructed objects

namespace armctl_py {

void bind_enums(py::module_& m);         // bind_params.cpp
void bind_arm(py::module_& m);           // bind_params.cpp: ArmParams and the model functions
void bind_disturbance(py::module_& m);   // bind_params.cpp
void bind_reference(py::module_& m);     // bind_params.cpp: ReferenceSample, SinusoidReference
void bind_settings(py::module_& m);      // bind_params.cpp: SimSettings, Safety, Observer
void bind_controllers(py::module_& m);       // bind_controllers.cpp: the registry
void bind_simulate(py::module_& m);          // bind_simulate.cpp: simulate(), constants
void bind_bench_all(py::module_& m);         // bind_bench.cpp: time_step, bench_inputs
void bind_longrun_all(py::module_& m);       // bind_longrun.cpp: SimCursor, simulate_segment
void bind_trajectories(py::module_& m);      // bind_trajectory.cpp: Quintic/SplineTrajectory{2,6,7}

}  // namespace armctl_py
