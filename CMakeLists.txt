cmake_minimum_required(VERSION 3.18)
project(armctl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ARMCTL_NATIVE "Compile for this machine's CPU (-march=native); off by default" OFF)
if(SKBUILD)
  set(_armctl_in_wheel ON)
  set(_armctl_default_tests OFF)
else()
  set(_armctl_in_wheel OFF)
  set(_armctl_default_tests ON)
endif()
option(ARMCTL_BUILD_PYTHON "Build the armctl_core Python module" ${_armctl_in_wheel})
option(ARMCTL_BUILD_TESTS "Build the C++ tests (CTest)" ${_armctl_default_tests})
option(ARMCTL_BUILD_BENCH "Build the C++ benchmark" ${_armctl_default_tests})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The header-only core: usable from C++ without Python.
add_library(armctl INTERFACE)
add_library(armctl::armctl ALIAS armctl)
target_include_directories(armctl INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(armctl INTERFACE Eigen3::Eigen)
target_compile_features(armctl INTERFACE cxx_std_17)

# Optional: the Pinocchio-backed model armctl::pinocchio (models from URDF; docs/ROBOTS.md).
include(cmake/ArmctlPinocchio.cmake)

set(ARMCTL_OPT_FLAGS "")
if(ARMCTL_NATIVE)
  set(ARMCTL_OPT_FLAGS -march=native)
endif()

if(ARMCTL_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(armctl_core python/src/armctl_core.cpp python/src/bind_params.cpp
    python/src/bind_controllers.cpp python/src/bind_simulate.cpp python/src/bind_bench.cpp
    python/src/bind_longrun.cpp python/src/bind_trajectory.cpp)
  target_link_libraries(armctl_core PRIVATE armctl::armctl)
  if(ARMCTL_HAVE_PINOCCHIO)  # armctl_core.PinocchioModel; the pin wheel's libraries at run time
    target_sources(armctl_core PRIVATE python/src/bind_pinocchio.cpp python/src/bind_arm_n.cpp
      python/src/bind_arm_6.cpp)
    target_link_libraries(armctl_core PRIVATE armctl::pinocchio)
    set_target_properties(armctl_core PROPERTIES INSTALL_RPATH "$ORIGIN/cmeel.prefix/lib")
  endif()
  target_compile_options(armctl_core PRIVATE ${ARMCTL_OPT_FLAGS})
  target_compile_definitions(armctl_core PRIVATE ARMCTL_VERSION="${PROJECT_VERSION}")
  set(ARMCTL_PY_NODE_COUNTS "3,5,7,9,11,16,32,64,128" CACHE STRING
    "RBF node counts N bound to Python (comma-separated; must include 7)")
  target_compile_definitions(armctl_core PRIVATE "ARMCTL_PY_NODE_COUNTS=${ARMCTL_PY_NODE_COUNTS}")
  # The node counts of the n-joint networked laws (FVController7_, FVController6_, ...): 7 (the
  # paper's) and 28 (= 4 n at n = 7, as many Gaussians as backstepping has network inputs there,
  # for the Panda study's centre placement). Each count adds two laws per joint count to
  # bind_arm_6.cpp and bind_arm_n.cpp (build time, memory and module size: docs/ROBOTS.md).
  set(ARMCTL_PY_ARM_NODE_COUNTS "7,28" CACHE STRING
    "RBF node counts N of the n-joint (Pinocchio) controllers bound to Python (comma-separated; must include 7)")
  target_compile_definitions(armctl_core PRIVATE
    "ARMCTL_PY_ARM_NODE_COUNTS=${ARMCTL_PY_ARM_NODE_COUNTS}")
  install(TARGETS armctl_core LIBRARY DESTINATION .)
  # armctl_mujoco (python/src/bind_mujoco.cpp): the closed loop around MuJoCo in C++, a module
  # of its own so that armctl_core never needs libmujoco. Built when the mujoco wheel (its C
  # headers and libmujoco) is importable by the build's Python; it loads libmujoco from the
  # installed wheel ($ORIGIN/mujoco). With Pinocchio it also runs the n-joint controllers on
  # PinocchioModel<n>; without it the 2-link ones only. Not in sanitizer builds (like the
  # stubs); off with -DARMCTL_MUJOCO=OFF.
  option(ARMCTL_MUJOCO "Build armctl_mujoco when the mujoco wheel is importable" ON)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
                  "import mujoco, os; print(os.path.dirname(mujoco.__file__))"
                  OUTPUT_VARIABLE _armctl_mj_dir OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE _armctl_mj_rc ERROR_QUIET)
  set(_armctl_mj_lib "")
  if(_armctl_mj_rc EQUAL 0 AND EXISTS "${_armctl_mj_dir}/include/mujoco/mujoco.h")
    file(GLOB _armctl_mj_lib "${_armctl_mj_dir}/libmujoco.so*")
  endif()
  if(_armctl_mj_lib AND ARMCTL_MUJOCO AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    list(GET _armctl_mj_lib 0 _armctl_mj_lib)
    message(STATUS "armctl_mujoco: building against ${_armctl_mj_lib}")
    pybind11_add_module(armctl_mujoco python/src/bind_mujoco.cpp)
    target_include_directories(armctl_mujoco SYSTEM PRIVATE ${_armctl_mj_dir}/include)
    target_link_libraries(armctl_mujoco PRIVATE armctl::armctl ${_armctl_mj_lib})
    target_compile_definitions(armctl_mujoco PRIVATE
      "ARMCTL_PY_ARM_NODE_COUNTS=${ARMCTL_PY_ARM_NODE_COUNTS}")
    target_compile_options(armctl_mujoco PRIVATE ${ARMCTL_OPT_FLAGS})
    set(_armctl_mj_rpath "$ORIGIN/mujoco")
    if(ARMCTL_HAVE_PINOCCHIO)  # the n-joint loops of the controllers on PinocchioModel<n>
      target_link_libraries(armctl_mujoco PRIVATE armctl::pinocchio)
      list(APPEND _armctl_mj_rpath "$ORIGIN/cmeel.prefix/lib")
    endif()
    set_target_properties(armctl_mujoco PROPERTIES INSTALL_RPATH "${_armctl_mj_rpath}"
                          BUILD_RPATH "${_armctl_mj_dir}")
    install(TARGETS armctl_mujoco LIBRARY DESTINATION .)
  else()
    message(STATUS "armctl_mujoco: not built (ARMCTL_MUJOCO off, a sanitizer build, or the "
                   "mujoco wheel not importable)")
  endif()
  # Type stubs (PEP 561 stub-only package armctl_core-stubs), generated from the built module by
  # pybind11-stubgen and installed beside it, so IDEs and mypy see every bound signature.
  option(ARMCTL_STUBS "Generate and install .pyi stubs for armctl_core (pybind11-stubgen)" ON)
  # An instrumented (sanitizer) module cannot be imported by a plain interpreter: no stubs there.
  if(ARMCTL_STUBS AND NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    set(ARMCTL_STUB_DIR ${CMAKE_CURRENT_BINARY_DIR}/stubs)
    add_custom_command(TARGET armctl_core POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E rm -rf ${ARMCTL_STUB_DIR}
      COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=$<TARGET_FILE_DIR:armctl_core>
              ${Python_EXECUTABLE} -m pybind11_stubgen armctl_core --numpy-array-remove-parameters
              -o ${ARMCTL_STUB_DIR}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${ARMCTL_STUB_DIR}/armctl_core-stubs
      COMMAND ${CMAKE_COMMAND} -E rename ${ARMCTL_STUB_DIR}/armctl_core.pyi
              ${ARMCTL_STUB_DIR}/armctl_core-stubs/__init__.pyi
      COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/stubs/py.typed
              ${ARMCTL_STUB_DIR}/armctl_core-stubs/py.typed
      COMMENT "Generating armctl_core type stubs (pybind11-stubgen)"
      VERBATIM)
    install(DIRECTORY ${ARMCTL_STUB_DIR}/armctl_core-stubs DESTINATION .)
  endif()
endif()

if(ARMCTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(cpp/tests)
  armctl_add_pinocchio_tests()
endif()

if(ARMCTL_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(NOT SKBUILD)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY cpp/include/armctl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS armctl EXPORT armctlTargets)
  install(EXPORT armctlTargets NAMESPACE armctl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armctl)
  configure_package_config_file(cmake/armctlConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/armctlConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armctl)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/armctlConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/armctlConfig.cmake
    ${CMAKE_CURRENT_BINARY_DIR}/armctlConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armctl)
endif()
