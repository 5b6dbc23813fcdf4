# ArmctlPinocchio.cmake — the optional Pinocchio-backed model: target armctl::pinocchio
# (header cpp/include/armctl/pinocchio_model.hpp + the URDF loader cpp/src/pinocchio_urdf.cpp).
#
# Pinocchio is looked up by find_package(pinocchio CONFIG): first on CMAKE_PREFIX_PATH, then
# under the cmeel prefix of the Python environment (the PyPI `pin` wheel ships headers,
# libraries and this CMake config under site-packages/cmeel.prefix; its URDF parser also needs
# the `cmeel-urdfdom-headers` wheel). The core (armctl::armctl) never needs it.
#
#   ARMCTL_WITH_PINOCCHIO     look for Pinocchio at all (default ON)
#   ARMCTL_REQUIRE_PINOCCHIO  fail when it is not found (default ON for the Python package)
#   ARMCTL_PYTHON             interpreter whose cmeel prefix and example-robot-data are used
#                             (default: Python_EXECUTABLE, else python3 on PATH)
#
# Sets ARMCTL_HAVE_PINOCCHIO, and ARMCTL_PANDA_URDF (the Panda URDF of the installed
# example-robot-data, for the C++ tests) when that package is found.

get_filename_component(_ARMCTL_SOURCE_ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
option(ARMCTL_WITH_PINOCCHIO "Build the Pinocchio-backed model armctl::pinocchio when found" ON)
option(ARMCTL_REQUIRE_PINOCCHIO "Fail the configuration when Pinocchio is not found"
       ${_armctl_in_wheel})
set(ARMCTL_HAVE_PINOCCHIO OFF)

if(ARMCTL_WITH_PINOCCHIO OR ARMCTL_REQUIRE_PINOCCHIO)
  if(NOT ARMCTL_PYTHON)
    if(Python_EXECUTABLE)
      set(ARMCTL_PYTHON ${Python_EXECUTABLE})
    else()
      find_program(ARMCTL_PYTHON NAMES python3 python)
    endif()
  endif()
  # Eigen3 is already found (the system's): Pinocchio's config reuses that Eigen3_DIR.
  find_package(pinocchio CONFIG QUIET)
  if(NOT pinocchio_FOUND AND ARMCTL_PYTHON)
    execute_process(
      COMMAND ${ARMCTL_PYTHON} -c "import cmeel; print(cmeel.__path__[0] + '.prefix')"
      OUTPUT_VARIABLE _armctl_cmeel RESULT_VARIABLE _armctl_rc ERROR_QUIET
      OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_armctl_rc EQUAL 0 AND EXISTS "${_armctl_cmeel}")
      list(APPEND CMAKE_PREFIX_PATH "${_armctl_cmeel}")
      find_package(pinocchio CONFIG QUIET)
    endif()
  endif()
  if(pinocchio_FOUND)
    set(ARMCTL_HAVE_PINOCCHIO ON)
    message(STATUS "armctl: Pinocchio ${pinocchio_VERSION} found (${pinocchio_DIR})")
  elseif(ARMCTL_REQUIRE_PINOCCHIO)
    message(FATAL_ERROR "armctl: Pinocchio not found (pip install pin cmeel-urdfdom-headers in "
                        "the environment of ${ARMCTL_PYTHON}, or set CMAKE_PREFIX_PATH)")
  else()
    message(STATUS "armctl: Pinocchio not found; armctl::pinocchio is not built")
  endif()
endif()

if(ARMCTL_HAVE_PINOCCHIO)
  add_library(armctl_pinocchio STATIC ${_ARMCTL_SOURCE_ROOT}/cpp/src/pinocchio_urdf.cpp)
  add_library(armctl::pinocchio ALIAS armctl_pinocchio)
  set_target_properties(armctl_pinocchio PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(armctl_pinocchio PUBLIC armctl::armctl pinocchio::pinocchio_default
                        PRIVATE pinocchio::pinocchio_parsers)
  target_compile_definitions(armctl_pinocchio PUBLIC ARMCTL_WITH_PINOCCHIO=1)
  # the directory of the Pinocchio libraries, for the runtime search path of what links them
  get_target_property(_armctl_pin_lib pinocchio::pinocchio_default IMPORTED_LOCATION_RELEASE)
  if(_armctl_pin_lib)
    get_filename_component(ARMCTL_PINOCCHIO_LIBDIR "${_armctl_pin_lib}" DIRECTORY)
  endif()

  if(ARMCTL_PYTHON AND NOT ARMCTL_PANDA_URDF)
    execute_process(
      COMMAND ${ARMCTL_PYTHON} -c
        "import importlib.metadata as m; print(m.distribution('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf'))"
      OUTPUT_VARIABLE _armctl_panda RESULT_VARIABLE _armctl_rc ERROR_QUIET
      OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_armctl_rc EQUAL 0 AND EXISTS "${_armctl_panda}")
      set(ARMCTL_PANDA_URDF "${_armctl_panda}" CACHE FILEPATH "Panda URDF for the C++ tests")
    endif()
  endif()
endif()

# The C++ test of the Pinocchio model (CTest test_pinocchio); called from the tests section.
function(armctl_add_pinocchio_tests)
  if(NOT ARMCTL_HAVE_PINOCCHIO)
    return()
  endif()
  if(NOT ARMCTL_PANDA_URDF)
    message(FATAL_ERROR "armctl: test_pinocchio needs the Panda URDF of example-robot-data "
                        "(pip install example-robot-data, or set ARMCTL_PANDA_URDF)")
  endif()
  add_executable(test_pinocchio ${_ARMCTL_SOURCE_ROOT}/cpp/tests/test_pinocchio.cpp)
  target_link_libraries(test_pinocchio PRIVATE armctl::pinocchio)
  target_compile_definitions(test_pinocchio PRIVATE "ARMCTL_PANDA_URDF=\"${ARMCTL_PANDA_URDF}\"")
  add_test(NAME test_pinocchio COMMAND test_pinocchio)
endfunction()
