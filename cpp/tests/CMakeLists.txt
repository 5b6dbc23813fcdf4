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

# test_simd (doctest): the run-time dispatched exp kernels (simd_exp.hpp) agree bit for bit.
add_executable(test_simd test_simd.cpp)
target_link_libraries(test_simd PRIVATE armctl::armctl)
add_test(NAME test_simd COMMAND test_simd)
