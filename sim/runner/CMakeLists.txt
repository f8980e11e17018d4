# sim/runner: the scenario runner library behind `momenta-sil` (CLI: tools/sil).
# momenta_sil_runner: loader + per-cycle loop + outputs as a library, so tests and demo
# tables can run scenarios in-process. Host code: exceptions and the standard library are
# allowed; built -O2 whatever the preset (an hour-long scenario must stay cheap in CI).
# Namespace momenta::sil_runner kept (the folder move did not rename namespaces).
find_package(nlohmann_json 3 REQUIRED)

# momenta_thresholds_file: the reader of calibrated thresholds files, on its own so that the
# controller program (tools/can) reads the same files without the whole SIL runner.
add_library(momenta_thresholds_file STATIC src/thresholds_file.cpp)
target_include_directories(momenta_thresholds_file PUBLIC include)
target_link_libraries(momenta_thresholds_file PUBLIC nlohmann_json::nlohmann_json momenta_strict_json)
momenta_tool_flags(momenta_thresholds_file)

include(runner_sources.cmake)
add_library(momenta_sil_runner STATIC ${MOMENTA_SIL_RUNNER_SOURCES})
target_include_directories(momenta_sil_runner PUBLIC include)
target_link_libraries(momenta_sil_runner PUBLIC momenta_core momenta_robot_panda momenta_robot_ur5
                      momenta_robot_planar2r nlohmann_json::nlohmann_json momenta_strict_json
                      momenta_thresholds_file momenta_can_catalogue)
target_link_libraries(momenta_sil_runner PUBLIC momenta_sil_plant)
momenta_tool_flags(momenta_sil_runner)
target_compile_options(momenta_sil_runner PRIVATE -O2)
# The CAN sensor path's codec round trips (can_path.h says why): -O3, after the target's -O2.
set_source_files_properties(src/can_path.cpp PROPERTIES COMPILE_OPTIONS -O3)

# Scenarios naming a URDF robot (robot_variant.h): this runner re-execs tools/sil/robot_variant.sh,
# which builds a variant of this project's tree with MOMENTA_EXTRA_ROBOT (robots/CMakeLists.txt)
# and MOMENTA_SIL_EXTRA_ROBOT_KEY set: then run.cpp, robots.cpp and quality.cpp also
# instantiate the runner for that robot.
set(MOMENTA_SIL_EXTRA_ROBOT_KEY "" CACHE STRING
    "Runner variant for a URDF robot: its description key (set by tools/sil/robot_variant.sh)")
# Default: the folder of this build tree (build/), so a variant's tree build/sil-robot-<id>-<key>
# has the depth of build/host and ccache's relative paths match (robot_variant.sh).
get_filename_component(_momenta_build_parent ${CMAKE_BINARY_DIR} DIRECTORY)
set(MOMENTA_SIL_ROBOT_CACHE "${_momenta_build_parent}" CACHE PATH
    "Folder of the runner variants built for URDF robots (robot_variant.h)")
set(MOMENTA_SIL_CODEGEN "" CACHE FILEPATH "momenta-codegen used for URDF robots (default: this tree's)")
set(codegen_path ${MOMENTA_SIL_CODEGEN})
if(NOT codegen_path)
  set(codegen_path $<TARGET_FILE:momenta-codegen>)
endif()
set_source_files_properties(src/robot_variant.cpp PROPERTIES COMPILE_DEFINITIONS
  "MOMENTA_SIL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";MOMENTA_SIL_CODEGEN=\"${codegen_path}\";MOMENTA_SIL_ROBOT_CACHE=\"${MOMENTA_SIL_ROBOT_CACHE}\"")
if(MOMENTA_SIL_EXTRA_ROBOT_KEY)
  if(NOT MOMENTA_EXTRA_ROBOT)
    message(FATAL_ERROR "MOMENTA_SIL_EXTRA_ROBOT_KEY needs MOMENTA_EXTRA_ROBOT (robots/CMakeLists.txt)")
  endif()
  # Only these three files see the robot (include folder and definitions): the other files
  # keep the ordinary runner's command lines, so ccache serves them from its build.
  set_source_files_properties(src/run.cpp src/robots.cpp src/quality.cpp PROPERTIES
    INCLUDE_DIRECTORIES ${MOMENTA_EXTRA_ROBOT_INCLUDE_DIR} COMPILE_DEFINITIONS
    "MOMENTA_SIL_EXTRA_ROBOT=${MOMENTA_EXTRA_ROBOT};MOMENTA_SIL_EXTRA_ROBOT_HEADER=<momenta/robots/${MOMENTA_EXTRA_ROBOT}.h>;MOMENTA_SIL_EXTRA_ROBOT_KEY=\"${MOMENTA_SIL_EXTRA_ROBOT_KEY}\"")
endif()

