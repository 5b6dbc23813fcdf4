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

# Why the ARMCTL_NATIVE=ON build is slower at N = 7 (BENCHMARKS.md): the RBF layer in three
# code contexts, with this build's flags, and in a native build also without AVX-512.
add_executable(armctl_codegen_probe codegen_probe.cpp)
target_link_libraries(armctl_codegen_probe PRIVATE armctl::armctl)
target_compile_options(armctl_codegen_probe PRIVATE ${ARMCTL_OPT_FLAGS})
target_compile_definitions(armctl_codegen_probe PRIVATE ARMCTL_PROBE_FLAGS="${_armctl_flags}")
if(ARMCTL_NATIVE)
  add_executable(armctl_codegen_probe_noavx512 codegen_probe.cpp)
  target_link_libraries(armctl_codegen_probe_noavx512 PRIVATE armctl::armctl)
  target_compile_options(armctl_codegen_probe_noavx512 PRIVATE ${ARMCTL_OPT_FLAGS} -mno-avx512f)
  target_compile_definitions(armctl_codegen_probe_noavx512 PRIVATE
    ARMCTL_PROBE_FLAGS="${_armctl_flags} -mno-avx512f")
endif()

# The exp kernels of simd_exp.hpp side by side, and SLEEF's AVX2 exp when the build finds the
# library (Debian libsleef-dev; optional: the core does not use it, BENCHMARKS.md says why).
add_executable(armctl_exp_kernels exp_kernels.cpp)
target_link_libraries(armctl_exp_kernels PRIVATE armctl::armctl)
target_compile_options(armctl_exp_kernels PRIVATE ${ARMCTL_OPT_FLAGS})
target_compile_definitions(armctl_exp_kernels PRIVATE ARMCTL_PROBE_FLAGS="${_armctl_flags}")
find_library(ARMCTL_SLEEF_LIBRARY sleef)
find_path(ARMCTL_SLEEF_INCLUDE sleef.h)
if(ARMCTL_SLEEF_LIBRARY AND ARMCTL_SLEEF_INCLUDE)
  target_link_libraries(armctl_exp_kernels PRIVATE ${ARMCTL_SLEEF_LIBRARY})
  target_compile_definitions(armctl_exp_kernels PRIVATE ARMCTL_HAVE_SLEEF)
endif()

# examples/rt_loop built from the source tree, so bench/make_report.py can run it beside the
# benchmark (examples/CMakeLists.txt builds the same file against an installed armctl).
add_executable(armctl_rt_loop ../examples/rt_loop.cpp)
target_link_libraries(armctl_rt_loop PRIVATE armctl::armctl)
target_compile_options(armctl_rt_loop PRIVATE ${ARMCTL_OPT_FLAGS})

# The Pinocchio model's per-step cost on the Panda (built when armctl::pinocchio is).
if(TARGET armctl::pinocchio)
  add_executable(armctl_bench_pinocchio bench_pinocchio.cpp)
  target_link_libraries(armctl_bench_pinocchio PRIVATE armctl::pinocchio)
  target_compile_options(armctl_bench_pinocchio PRIVATE ${ARMCTL_OPT_FLAGS})
  if(ARMCTL_PANDA_URDF)
    target_compile_definitions(armctl_bench_pinocchio PRIVATE
      "ARMCTL_PANDA_URDF=\"${ARMCTL_PANDA_URDF}\"")
  endif()
endif()
