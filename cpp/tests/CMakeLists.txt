# armctl_add_test(<name> [NO_MALLOC] [LINK <target>] [DEFINES <def>...] [ARGS <arg>...]): the
# test program <name> from <name>.cpp, linked with <target> (default armctl::armctl), and its
# CTest entry <name> running it with ARGS. NO_MALLOC builds it with Eigen's run-time no-malloc
# guard (EIGEN_RUNTIME_NO_MALLOC, see no_alloc_region.hpp).
function(armctl_add_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_MALLOC" "LINK" "DEFINES;ARGS")
  if(NOT arg_LINK)
    set(arg_LINK armctl::armctl)
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${arg_LINK})
  if(arg_NO_MALLOC)
    target_compile_definitions(${name} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  endif()
  if(arg_DEFINES)
    target_compile_definitions(${name} PRIVATE ${arg_DEFINES})
  endif()
  add_test(NAME ${name} COMMAND ${name} ${arg_ARGS})
endfunction()

# test_core (doctest): no allocation in the steps and the simulator loop (Eigen's runtime
# no-malloc guard plus a counting operator new), non-finite inputs, model values.
armctl_add_test(test_core NO_MALLOC)

# test_safety (real-time layer; doctest). The "scenario" suite (~10 s) is its own CTest entry.
armctl_add_test(test_safety ARGS --test-suite-exclude=scenario)
add_test(NAME test_safety_scenario COMMAND test_safety --test-suite=scenario)

# test_semantics (doctest): every law and option checked against the paper's equations written
# out in the test (no second implementation), properties of the theory, closed-loop bounds.
armctl_add_test(test_semantics)

# test_semantics_options (doctest): the real-time options, properties of the theory and the
# closed-loop bounds, against the same written-out equations (paper_equations.hpp).
armctl_add_test(test_semantics_options)

# test_fields (doctest): the field lists (fields.hpp) and the validator derived from them: one
# case per rule kind, dotted paths of nested fields, the message text.
armctl_add_test(test_fields)

# test_n_joint (doctest): the core generic over the joint count n and the model, with the
# 3-joint test model of toy_model.hpp: each law against the paper's equations for n joints,
# allocation-free steps and loop, per-joint safety, the disturbance pattern, the gain bound.
armctl_add_test(test_n_joint NO_MALLOC)

# test_step_bits (doctest): the cheaper step against the step of before (kept in the test),
# bit for bit, every preset, N = 7 and 64, both SIMD paths.
armctl_add_test(test_step_bits)

# test_fixed_cost (doctest): the fast paths of the cheaper step's fixed cost (the packed
# measurement check, the AVX2 sin/cos kernel's own range test, the exp kernels' out-of-line
# std::exp, the nominal model's terms formed ahead) against the checks they stand in for.
armctl_add_test(test_fixed_cost)

# test_per_joint_gains (doctest): the per-joint (diagonal) gains of joint_gains.hpp: equal
# entries are the scalar gain bit for bit, a joint's gain acts on that joint only, the field kind.
add_executable(test_per_joint_gains test_per_joint_gains.cpp)
target_link_libraries(test_per_joint_gains PRIVATE armctl::armctl)
add_test(NAME test_per_joint_gains COMMAND test_per_joint_gains)

# test_n_joint_panda (doctest): the generic core on the Panda as PinocchioModel<7> (fingers
# locked, armature 0.1): allocation-free FV/backstepping steps and simulator loop, the gain
# bound. Built when Pinocchio is found (armctl::pinocchio) with the installed Panda URDF.
if(TARGET armctl::pinocchio AND ARMCTL_PANDA_URDF)
  armctl_add_test(test_n_joint_panda LINK armctl::pinocchio
                  DEFINES "ARMCTL_PANDA_URDF=\"${ARMCTL_PANDA_URDF}\"")
endif()

# test_trajectories (doctest): the quintic and spline trajectories against closed forms, C² at
# the knots, allocation-free sampling, configure-time problems naming the waypoint.
armctl_add_test(test_trajectories)

# test_simd (doctest): the run-time dispatched exp kernels (simd_exp.hpp) agree bit for bit.
armctl_add_test(test_simd)

# test_exosystem (doctest): the exosystem advanced exactly (e^{𝓜 s} against closed forms) and
# the RK4 step built on it against the stages written out and against RK4 on the whole state.
armctl_add_test(test_exosystem NO_MALLOC)

# test_substep_rule (doctest): the default substep count from the rate (h <= 0.25 ms).
armctl_add_test(test_substep_rule)

# test_arm_constants (doctest): the arm's forward dynamics from its constants (ArmConstants) is
# the matrix form's bits, and so is a whole closed loop on it.
armctl_add_test(test_arm_constants)

# test_mcw_laws (doctest): the laws on the one-pass M a + C w + G (one_pass.hpp) on the Panda:
# mcw_g against Pinocchio's matrices at 1,000 random states, FV (observer off/on, hardened) and
# backstepping (observer off/on) against the matrix path to 1e-12 per step, allocation-free.
if(TARGET armctl::pinocchio AND ARMCTL_PANDA_URDF)
  armctl_add_test(test_mcw_laws NO_MALLOC LINK armctl::pinocchio
                  DEFINES "ARMCTL_PANDA_URDF=\"${ARMCTL_PANDA_URDF}\"")
endif()

# test_warm_up (doctest): armctl::warm_up (warm_up.hpp) leaves the live controller bit for bit
# untouched, really steps the scratch, and allocates nothing (every malloc counted).
armctl_add_test(test_warm_up)
