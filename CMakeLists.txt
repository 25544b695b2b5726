cmake_minimum_required(VERSION 3.25)
project(TextR3Mesh VERSION 0.1.0 LANGUAGES C CXX)

option(R3M_BUILD_APP "Build textr3mesh-cli (and the viewer)" ON)
option(R3M_BUILD_TESTS "Build the GoogleTest suites" ON)
option(R3M_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(R3M_WERROR "Treat compiler warnings as errors in project targets" OFF)
set(R3M_SANITIZE "" CACHE STRING "Sanitizers for project targets, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/third_party/cmake")

include(R3MTargetDefaults)
include(R3MDependencies)

add_subdirectory(engine)
if(R3M_BUILD_APP)
  add_subdirectory(app)
  include(app/packaging.cmake)
endif()
if(R3M_BUILD_TESTS)  # benchmarks live beside the tests and need them on
  enable_testing()
  add_subdirectory(tests)
endif()
