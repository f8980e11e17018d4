cmake_minimum_required(VERSION 3.25)
project(momenta VERSION 0.1.0 LANGUAGES C CXX)

# Momenta: collision detection, isolation, identification and reaction for robot arms.
# Host builds: code generator, tests, benchmarks, tools. Cross builds (toolchains/):
# only what runs on the target (core/ + generated robots).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(MOMENTA_HOST_TOOLS "Build the code generator, tests and benchmarks (host only)" ON)
# Used from another project (add_subdirectory / FetchContent, README.md "Use from CMake"):
# only the libraries, the generator and momenta_add_robot, not this project's tests and tools.
if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.21 AND NOT PROJECT_IS_TOP_LEVEL)
  set(_momenta_top OFF)
else()
  set(_momenta_top ON)
endif()
option(MOMENTA_BUILD_TESTS "Build the tests" ${_momenta_top})
# The project's host programs (scenario runner, CAN programs, firmware runner tools); also
# alone, e.g. the SIL runner built for a URDF robot (tools/sil/robot_variant.sh).
option(MOMENTA_BUILD_TOOLS "Build the project's host programs (tools/)" ${MOMENTA_BUILD_TESTS})
if(CMAKE_CROSSCOMPILING AND NOT DEFINED MOMENTA_TARGET_ONLY)
  set(MOMENTA_TARGET_ONLY ON)
endif()
if(MOMENTA_TARGET_ONLY)
  set(MOMENTA_HOST_TOOLS OFF)
endif()
# Cross builds with an emulator (aarch64 + qemu-aarch64): also the core/ CppUTest suites,
# run by ctest through CMAKE_CROSSCOMPILING_EMULATOR; still no codegen/KDL/bench tools.
option(MOMENTA_CROSS_UNIT_TESTS "Target-only build: also build and ctest tests/core" OFF)
option(MOMENTA_SANITIZER_SUBSET "Host tests: only the ASan + UBSan subset (tests/sanitize; preset host-asan)" OFF)

include(MomentaWarnings)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Layers (README.md "Layout"; tools/check_layers.sh checks the include arrows):
# core, hal -> protocol -> drivers, platform (incl. the controller node) -> sim (host only).
add_subdirectory(core)
add_subdirectory(robots)
add_subdirectory(hal)
add_subdirectory(protocol)
add_subdirectory(platform)
add_subdirectory(drivers)
include(toolchains/target_check/hal_check.cmake)

if(MOMENTA_HOST_TOOLS)
  include(MomentaRobot)
  add_subdirectory(codegen)
  add_subdirectory(sim)  # host only: plant, SIL drives, scenario runner (after codegen: strict_json, momenta-codegen)
  include(MomentaInstall)  # cmake --install: headers, generator, DBC, find_package(momenta)
  if(MOMENTA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  if(MOMENTA_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
    add_subdirectory(tools)
  endif()
else()
  add_subdirectory(toolchains/target_check)
  if(MOMENTA_CROSS_UNIT_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()
