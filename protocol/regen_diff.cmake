# ctest regen_diff_can_codec: regenerate the CAN codec from momenta.dbc into a scratch
# directory and fail on any byte difference from the checked-in generated_codec.h.
#   cmake -DCODEGEN=... -DDBC=... -DCHECKED_IN=<header> -DWORK_DIR=<scratch dir> -P regen_diff.cmake
cmake_minimum_required(VERSION 3.25)
foreach(var CODEGEN DBC CHECKED_IN WORK_DIR)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "regen_diff.cmake: -D${var}= is required")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(fresh ${WORK_DIR}/generated_codec.h)
execute_process(COMMAND ${CODEGEN} --dbc ${DBC} --out ${fresh}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "momenta-can-codegen failed (exit ${rc}):\n${out}${err}")
endif()
if(NOT EXISTS ${CHECKED_IN})
  message(FATAL_ERROR "${CHECKED_IN} is missing: run protocol/regenerate.sh and check it in")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${CHECKED_IN} ${fresh} RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  execute_process(COMMAND diff -u ${CHECKED_IN} ${fresh} OUTPUT_VARIABLE d)
  string(SUBSTRING "${d}" 0 6000 d)
  message(FATAL_ERROR "generated_codec.h differs from a fresh generation of ${DBC}; "
                      "run protocol/regenerate.sh and commit it:\n${d}")
endif()
message(STATUS "generated_codec.h: identical to a fresh generation")
