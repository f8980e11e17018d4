# ctest regen_diff_*: run a code generator into a scratch directory and fail on any byte
# difference between what it wrote and the checked-in file, printing the diff. One script
# for every generated file the repository checks in (the shipped robots' headers,
# robots/CMakeLists.txt; the CAN codec, tests/can_catalogue/CMakeLists.txt): each test
# passes the generator's whole command line after `--`.
#   cmake -DWHAT=<name in messages> -DFRESH=<file the command writes>
#         -DCHECKED_IN=<checked-in file> -DWORK_DIR=<scratch dir, emptied first>
#         -DREFRESH=<the script that refreshes the checked-in file>
#         -P regen_diff.cmake -- <generator> <arguments...>
cmake_minimum_required(VERSION 3.25)
foreach(var WHAT FRESH CHECKED_IN WORK_DIR REFRESH)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "regen_diff.cmake: -D${var}= is required")
  endif()
endforeach()

# The generator's command line: every argument after `--` (script mode keeps them in
# CMAKE_ARGV<n> and parses none of them).
set(command "")
set(after_dashes FALSE)
math(EXPR last "${CMAKE_ARGC} - 1")
foreach(i RANGE ${last})
  if(after_dashes)
    list(APPEND command "${CMAKE_ARGV${i}}")
  elseif("${CMAKE_ARGV${i}}" STREQUAL "--")
    set(after_dashes TRUE)
  endif()
endforeach()
if(NOT command)
  message(FATAL_ERROR "regen_diff.cmake: no generator command after --")
endif()
list(GET command 0 generator)
get_filename_component(generator ${generator} NAME)

file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
execute_process(COMMAND ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${generator} failed (exit ${rc}) for ${WHAT}:\n${out}${err}")
endif()
if(NOT EXISTS ${FRESH})
  message(FATAL_ERROR "${generator} exited 0 for ${WHAT} but did not write ${FRESH}")
endif()
if(NOT EXISTS ${CHECKED_IN})
  message(FATAL_ERROR "${CHECKED_IN} is missing: run ${REFRESH} and check it in")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${CHECKED_IN} ${FRESH} RESULT_VARIABLE same)
if(same EQUAL 0)
  message(STATUS "${WHAT}: the checked-in file is byte-identical to a fresh generation")
  return()
endif()

# The diff goes to the test log as is (message() would re-wrap it); first 400 lines.
find_program(DIFF diff)
find_program(HEAD head)
if(DIFF AND HEAD)
  execute_process(COMMAND ${DIFF} -u ${CHECKED_IN} ${FRESH} COMMAND ${HEAD} -n 400)
else()
  message(NOTICE "(no diff/head program; compare ${CHECKED_IN} with ${FRESH})")
endif()
message(FATAL_ERROR
  "${WHAT}: the checked-in file (---) differs from what ${generator} generates now "
  "(+++, kept at ${FRESH}). If the change is intended, run ${REFRESH}, review the diff "
  "and commit the new file.")
