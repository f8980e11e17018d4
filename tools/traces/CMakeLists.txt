# tools/traces: momenta-traces, the change-indication traces (./momenta traces [--update];
# tests/traces/README.md). Host tool. Compared with the committed tests/traces/*.trace by the
# ctest change_traces.
if(MOMENTA_TARGET_ONLY OR NOT TARGET momenta_sil_runner OR NOT TARGET momenta_sil_drives OR NOT TARGET momenta_can_loopback)
  return()
endif()
add_executable(momenta-traces traces_main.cpp)
target_link_libraries(momenta-traces PRIVATE momenta_sil_runner momenta_sil_drives momenta_can_loopback
                      momenta_robot_panda)
target_compile_definitions(momenta-traces PRIVATE MOMENTA_TRACES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
momenta_tool_flags(momenta-traces)
target_compile_options(momenta-traces PRIVATE -O2)  # same optimisation as the runner library

add_test(NAME change_traces
         COMMAND ${PROJECT_SOURCE_DIR}/tests/traces/check_traces.sh $<TARGET_FILE:momenta-traces>
                 ${PROJECT_SOURCE_DIR}/tests/traces ${CMAKE_CURRENT_BINARY_DIR}/traces-now)
set_tests_properties(change_traces PROPERTIES LABELS traces)
