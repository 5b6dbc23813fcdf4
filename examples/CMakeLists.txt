# A C++ program built against the INSTALLED armctl package (not against the source tree):
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=<armctl install prefix>
#   cmake --build build/examples && build/examples/rt_loop --seconds 5
cmake_minimum_required(VERSION 3.18)
project(armctl_examples LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(armctl CONFIG REQUIRED)

add_executable(rt_loop rt_loop.cpp)
target_link_libraries(rt_loop PRIVATE armctl::armctl)
