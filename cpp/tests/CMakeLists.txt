# test_core (doctest): no allocation in the steps and the simulator loop (Eigen's runtime
# no-malloc guard plus a counting operator new), non-finite inputs, model values.
add_executable(test_core test_core.cpp)
target_link_libraries(test_core PRIVATE armctl::armctl)
target_compile_definitions(test_core PRIVATE EIGEN_RUNTIME_NO_MALLOC)
add_test(NAME test_core COMMAND test_core)

# test_safety (real-time layer; doctest). The "scenario" suite (~10 s) is its own CTest entry.
add_executable(test_safety test_safety.cpp)
target_link_libraries(test_safety PRIVATE armctl::armctl)
add_test(NAME test_safety COMMAND test_safety --test-suite-exclude=scenario)
add_test(NAME test_safety_scenario COMMAND test_safety --test-suite=scenario)

# test_semantics (doctest): every law and option checked against the paper's equations written
# out in the test (no second implementation), properties of the theory, closed-loop bounds.
add_executable(test_semantics test_semantics.cpp)
target_link_libraries(test_semantics PRIVATE armctl::armctl)
add_test(NAME test_semantics COMMAND test_semantics)

# test_semantics_options (doctest): the real-time options, properties of the theory and the
# closed-loop bounds, against the same written-out equations (paper_equations.hpp).
add_executable(test_semantics_options test_semantics_options.cpp)
target_link_libraries(test_semantics_options PRIVATE armctl::armctl)
add_test(NAME test_semantics_options COMMAND test_semantics_options)

# test_fields (doctest): the field lists (fields.hpp) and the validator derived from them: one
# case per rule kind, dotted paths of nested fields, the message text.
add_executable(test_fields test_fields.cpp)
target_link_libraries(test_fields PRIVATE armctl::armctl)
add_test(NAME test_fields COMMAND test_fields)

# test_n_joint (doctest): the core generic over the joint count n and the model, with the
# 3-joint test model of toy_model.hpp: each law against the paper's equations for n joints,
# allocation-free steps and loop, per-joint safety, the disturbance pattern, the gain bound.
add_executable(test_n_joint test_n_joint.cpp)
target_link_libraries(test_n_joint PRIVATE armctl::armctl)
target_compile_definitions(test_n_joint PRIVATE EIGEN_RUNTIME_NO_MALLOC)
add_test(NAME test_n_joint COMMAND test_n_joint)

# test_per_joint_gains (doctest): the per-joint (diagonal) gains of joint_gains.hpp: equal
# entries are the scalar gain bit for bit, a joint's gain acts on that joint only, the field kind.
add_executable(test_per_joint_gains test_per_joint_gains.cpp)
target_link_libraries(test_per_joint_gains PRIVATE armctl::armctl)
add_test(NAME test_per_joint_gains COMMAND test_per_joint_gains)

# test_n_joint_panda (doctest): the generic core on the Panda as PinocchioModel<7> (fingers
# locked, armature 0.1): allocation-free FV/backstepping steps and simulator loop, the gain
# bound. Built when Pinocchio is found (armctl::pinocchio) with the installed Panda URDF.
if(TARGET armctl::pinocchio AND ARMCTL_PANDA_URDF)
  add_executable(test_n_joint_panda test_n_joint_panda.cpp)
  target_link_libraries(test_n_joint_panda PRIVATE armctl::pinocchio)
  target_compile_definitions(test_n_joint_panda PRIVATE "ARMCTL_PANDA_URDF=\"${ARMCTL_PANDA_URDF}\"")
  add_test(NAME test_n_joint_panda COMMAND test_n_joint_panda)
endif()

# test_trajectories (doctest): the quintic and spline trajectories against closed forms, C² at
# the knots, allocation-free sampling, configure-time problems naming the waypoint.
add_executable(test_trajectories test_trajectories.cpp)
target_link_libraries(test_trajectories PRIVATE armctl::armctl)
add_test(NAME test_trajectories COMMAND test_trajectories)

# test_simd (doctest): the run-time dispatched exp kernels (simd_exp.hpp) agree bit for bit.
add_executable(test_simd test_simd.cpp)
target_link_libraries(test_simd PRIVATE armctl::armctl)
add_test(NAME test_simd COMMAND test_simd)
