# tests/can_catalogue/: proof of the CAN message catalogue (protocol) and the DBC
# tools (tools/dbc).
#   momenta_can_catalogue_tests   CppUTest: codec round trips, boundaries, one LSB, rejection
#                                 with reasons; C++ codec vs momenta.dbc through the generic
#                                 DBC reader, both directions; DBC reader and candump parser
#                                 on hand-made inputs; the momenta-dbc-decode CLI on a log
#   momenta_can_catalogue_flags   compile-only: every encode/decode under product flags +
#                                 -Wconversion -Wsign-conversion -Wdouble-promotion -Wold-style-cast
find_package(nlohmann_json 3 REQUIRED)  # the CLI test reads its JSON lines
momenta_add_cpputest(momenta_can_catalogue_tests
  SOURCES test_codec_roundtrip.cpp test_codec_rejects.cpp test_codec_vs_dbc.cpp test_dbc_reader.cpp
          test_decode_cli.cpp test_config_protocol.cpp test_bus_timing.cpp
  LIBS momenta_can_catalogue momenta_dbc nlohmann_json::nlohmann_json momenta_robot_panda
  LABELS can catalogue)
target_compile_definitions(momenta_can_catalogue_tests PRIVATE
  MOMENTA_CAN_DBC="${MOMENTA_CAN_DBC}"
  MOMENTA_DBC_DECODE="$<TARGET_FILE:momenta-dbc-decode>")
add_dependencies(momenta_can_catalogue_tests momenta-dbc-decode)

add_library(momenta_can_catalogue_flags OBJECT catalogue_product_flags.cpp)
target_link_libraries(momenta_can_catalogue_flags PRIVATE momenta_can_catalogue)
momenta_product_flags(momenta_can_catalogue_flags)
target_compile_options(momenta_can_catalogue_flags PRIVATE -Wconversion -Wsign-conversion
                       -Wdouble-promotion -Wold-style-cast -Wpedantic)
add_dependencies(momenta_can_catalogue_tests momenta_can_catalogue_flags)

# momenta.dbc through a third-party reader (Debian's python3-canmatrix) vs momenta-dbc-decode;
# reported as Skipped (not passed) when python3-canmatrix is not installed. Debian's python:
# the python3 on PATH may not be Debian's (testing-on-this-machine.md).
add_test(NAME momenta_can_dbc_vs_canmatrix
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_dbc_with_canmatrix.py
                 ${MOMENTA_CAN_DBC} $<TARGET_FILE:momenta-dbc-decode>)
set_tests_properties(momenta_can_dbc_vs_canmatrix PROPERTIES SKIP_RETURN_CODE 77 LABELS "can;catalogue")

# ./momenta can-budget: verdicts and exit codes (tools/dbc momenta-can-budget).
add_test(NAME can_budget_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_can_budget.sh $<TARGET_FILE:momenta-can-budget>)
set_tests_properties(can_budget_cli PROPERTIES LABELS "can;catalogue")

# The checked-in generated codec is what momenta-can-codegen makes of momenta.dbc, byte for byte
# (protocol/regenerate.sh refreshes it).
if(TARGET momenta-can-codegen)
  set(work ${CMAKE_BINARY_DIR}/regen_diff/can_codec)
  add_test(NAME regen_diff_can_codec
    COMMAND ${CMAKE_COMMAND} -DWHAT=generated_codec.h -DFRESH=${work}/generated_codec.h
            -DCHECKED_IN=${PROJECT_SOURCE_DIR}/protocol/include/momenta/protocol/generated_codec.h
            -DWORK_DIR=${work} -DREFRESH=protocol/regenerate.sh
            -P ${PROJECT_SOURCE_DIR}/codegen/regen/regen_diff.cmake
            -- $<TARGET_FILE:momenta-can-codegen> --dbc ${MOMENTA_CAN_DBC} --out ${work}/generated_codec.h)
  set_tests_properties(regen_diff_can_codec PROPERTIES LABELS "regen;can")
  add_dependencies(momenta_can_catalogue_tests momenta-can-codegen)
endif()
