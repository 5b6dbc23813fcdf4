# bench/ — the C++ benchmark of the armctl core. Not part of the Python wheel
# (pyproject sets ARMCTL_BUILD_BENCH=OFF). Run: <build>/bench/armctl_bench [--quick] [--json P]
add_executable(armctl_bench armctl_bench.cpp)
target_link_libraries(armctl_bench PRIVATE armctl::armctl)
target_compile_options(armctl_bench PRIVATE ${ARMCTL_OPT_FLAGS})
# Recorded in the JSON so BENCHMARKS.md states what was measured.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _armctl_bt)
set(_armctl_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_armctl_bt}} ${ARMCTL_OPT_FLAGS}")
string(STRIP "${_armctl_flags}" _armctl_flags)
target_compile_definitions(armctl_bench PRIVATE
  ARMCTL_BENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  ARMCTL_BENCH_FLAGS="${_armctl_flags}")
