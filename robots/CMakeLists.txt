# robots/: the shipped robots (robots/README.md). Included by host AND cross builds.
#
# Their generated headers are checked in (robots/<id>/generated/momenta/robots/<id>.h):
# cross builds have no host code generator, and generated code should be reviewable in
# diffs. On host builds a ctest regen_diff_<id> regenerates each one and fails on any byte
# difference; robots/regenerate.sh refreshes them. Both read the one list, shipped.txt.
#
# For every robot this defines the INTERFACE target momenta_robot_<id>
#   target_link_libraries(my_target PRIVATE momenta_robot_panda)
#   // #include <momenta/robots/panda.h>   ->   momenta::robots::panda
# and momenta_robot_default (the default robot, MOMENTA_DEFAULT_ROBOT), which also defines
# MOMENTA_DEFAULT_ROBOT=<id> and MOMENTA_DEFAULT_ROBOT_HEADER=<momenta/robots/<id>.h>.
# The global property MOMENTA_SHIPPED_ROBOTS lists the ids; each target carries
# MOMENTA_URDF, MOMENTA_ROOT, MOMENTA_TIP and MOMENTA_CONFIG (absolute paths / link names)
# for tests that need the robot's source description (e.g. the KDL comparison).

set(MOMENTA_DEFAULT_ROBOT panda CACHE STRING "Shipped robot used by the demo and momenta_robot_default")

# momenta_shipped_robot(<id> URDF <file> ROOT <link> TIP <link> [CONFIG <file>])
# Paths relative to robots/ or absolute.
function(momenta_shipped_robot id)
  cmake_parse_arguments(R "" "URDF;ROOT;TIP;CONFIG" "" ${ARGN})
  foreach(required URDF ROOT TIP)
    if(NOT R_${required})
      message(FATAL_ERROR "momenta_shipped_robot(${id}): ${required} is required")
    endif()
  endforeach()
  if(R_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "momenta_shipped_robot(${id}): unexpected arguments ${R_UNPARSED_ARGUMENTS}")
  endif()
  get_filename_component(urdf ${R_URDF} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  set(config "")
  if(R_CONFIG)
    get_filename_component(config ${R_CONFIG} ABSOLUTE BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
  endif()
  set(include_dir ${CMAKE_CURRENT_SOURCE_DIR}/${id}/generated)
  set(header ${include_dir}/momenta/robots/${id}.h)
  if(NOT EXISTS ${header})
    message(WARNING "shipped robot '${id}': ${header} is not generated yet; "
                    "run robots/regenerate.sh (targets using momenta_robot_${id} will not compile)")
  endif()

  add_library(momenta_robot_${id} INTERFACE)
  target_include_directories(momenta_robot_${id} INTERFACE ${include_dir})
  target_link_libraries(momenta_robot_${id} INTERFACE momenta_core)
  set_target_properties(momenta_robot_${id} PROPERTIES
    MOMENTA_URDF "${urdf}" MOMENTA_ROOT "${R_ROOT}" MOMENTA_TIP "${R_TIP}"
    MOMENTA_CONFIG "${config}" MOMENTA_HEADER "${header}")
  set_property(GLOBAL APPEND PROPERTY MOMENTA_SHIPPED_ROBOTS ${id})

  if(MOMENTA_HOST_TOOLS AND MOMENTA_BUILD_TESTS)
    # momenta-codegen is defined after robots/ (top-level order), so the test is added at
    # the end of the top-level directory, once it is known whether the generator exists.
    # (EVAL bakes the values in: deferred arguments are expanded when the call runs.)
    cmake_language(EVAL CODE "
      cmake_language(DEFER DIRECTORY [[${CMAKE_SOURCE_DIR}]] CALL _momenta_add_regen_diff_test
        [[${id}]] [[${urdf}]] [[${R_ROOT}]] [[${R_TIP}]] [[${config}]] [[${header}]])")
  endif()
endfunction()

function(_momenta_add_regen_diff_test id urdf root tip config header)
  if(NOT TARGET momenta-codegen)
    message(STATUS "regen_diff_${id}: no momenta-codegen target, test not added")
    return()
  endif()
  set(work ${CMAKE_BINARY_DIR}/robots/regen_diff/${id})
  set(generate $<TARGET_FILE:momenta-codegen> --urdf ${urdf} --root ${root} --tip ${tip} --name ${id} --out ${work})
  if(config)
    list(APPEND generate --config ${config})
  endif()
  add_test(NAME regen_diff_${id}
    COMMAND ${CMAKE_COMMAND} -DWHAT=${id} -DFRESH=${work}/${id}.h -DCHECKED_IN=${header} -DWORK_DIR=${work}
      -DREFRESH=robots/regenerate.sh -P ${CMAKE_SOURCE_DIR}/codegen/regen/regen_diff.cmake -- ${generate}
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(regen_diff_${id} PROPERTIES LABELS "regen")
endfunction()


# The one list of shipped robots.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shipped.txt)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/shipped.txt shipped_rows REGEX "^[ \t]*[^# \t]")
foreach(row IN LISTS shipped_rows)
  string(STRIP "${row}" row)
  string(REGEX REPLACE "[ \t]+" ";" fields "${row}")
  list(LENGTH fields n)
  if(NOT n EQUAL 5)
    message(FATAL_ERROR "robots/shipped.txt: expected 5 columns (id urdf root tip config), got: ${row}")
  endif()
  list(GET fields 0 id)
  list(GET fields 1 urdf)
  list(GET fields 2 root)
  list(GET fields 3 tip)
  list(GET fields 4 config)
  if(config STREQUAL "-")
    momenta_shipped_robot(${id} URDF ${urdf} ROOT ${root} TIP ${tip})
  else()
    momenta_shipped_robot(${id} URDF ${urdf} ROOT ${root} TIP ${tip} CONFIG ${config})
  endif()
endforeach()

# A robot generated outside robots/ (any URDF: tools/sil/robot_variant.sh for SIL scenarios,
# tools/firmware/run_firmware.sh --urdf for the firmware image): its header is
# MOMENTA_EXTRA_ROBOT_INCLUDE_DIR/momenta/robots/<MOMENTA_EXTRA_ROBOT>.h, generated by
# momenta-codegen before configuring (cross builds have no generator). It gets the same
# INTERFACE target momenta_robot_<id>, and may be made the default robot.
set(MOMENTA_EXTRA_ROBOT "" CACHE STRING "Id of a robot generated outside robots/ (its header in MOMENTA_EXTRA_ROBOT_INCLUDE_DIR)")
set(MOMENTA_EXTRA_ROBOT_INCLUDE_DIR "" CACHE PATH "Include folder holding momenta/robots/<MOMENTA_EXTRA_ROBOT>.h")
if(MOMENTA_EXTRA_ROBOT)
  if(TARGET momenta_robot_${MOMENTA_EXTRA_ROBOT})
    message(FATAL_ERROR "MOMENTA_EXTRA_ROBOT=${MOMENTA_EXTRA_ROBOT} is a shipped robot's id: choose another name")
  endif()
  if(NOT EXISTS ${MOMENTA_EXTRA_ROBOT_INCLUDE_DIR}/momenta/robots/${MOMENTA_EXTRA_ROBOT}.h)
    message(FATAL_ERROR "MOMENTA_EXTRA_ROBOT=${MOMENTA_EXTRA_ROBOT}: "
                        "${MOMENTA_EXTRA_ROBOT_INCLUDE_DIR}/momenta/robots/${MOMENTA_EXTRA_ROBOT}.h does not exist")
  endif()
  add_library(momenta_robot_${MOMENTA_EXTRA_ROBOT} INTERFACE)
  target_include_directories(momenta_robot_${MOMENTA_EXTRA_ROBOT} INTERFACE ${MOMENTA_EXTRA_ROBOT_INCLUDE_DIR})
  target_link_libraries(momenta_robot_${MOMENTA_EXTRA_ROBOT} INTERFACE momenta_core)
endif()

if(NOT TARGET momenta_robot_${MOMENTA_DEFAULT_ROBOT})
  message(FATAL_ERROR "MOMENTA_DEFAULT_ROBOT=${MOMENTA_DEFAULT_ROBOT} is not in robots/shipped.txt")
endif()
add_library(momenta_robot_default INTERFACE)
target_link_libraries(momenta_robot_default INTERFACE momenta_robot_${MOMENTA_DEFAULT_ROBOT})
target_compile_definitions(momenta_robot_default INTERFACE
  MOMENTA_DEFAULT_ROBOT=${MOMENTA_DEFAULT_ROBOT}
  "MOMENTA_DEFAULT_ROBOT_HEADER=<momenta/robots/${MOMENTA_DEFAULT_ROBOT}.h>")
