# tests/layers: the include arrows of README.md "Layout" (tools/check_layers.sh).
#   layering_check                         the tree as it is: no upward include (exit 0)
#   layering_check_catches_upward_include  a copy of the product folders with planted upward
#                                          includes and a misplaced header: exit 1, each
#                                          planted file:line named (so the check cannot pass
#                                          by scanning nothing)
add_test(NAME layering_check COMMAND ${PROJECT_SOURCE_DIR}/tools/check_layers.sh --root ${PROJECT_SOURCE_DIR})
add_test(NAME layering_check_catches_upward_include
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/catches_upward_include.sh ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/planted)
set_tests_properties(layering_check layering_check_catches_upward_include PROPERTIES LABELS layers TIMEOUT 300)
