# tools/sil: the scenario runner program `momenta-sil` (./momenta sil SCENARIO --out DIR,
# calibrate, quality). The runner library it drives is sim/runner (momenta_sil_runner).
add_executable(momenta-sil src/main.cpp)
if(NOT MOMENTA_SIL_CODEGEN)
  add_dependencies(momenta-sil momenta-codegen)  # run_in_robot_variant() runs it
endif()
target_link_libraries(momenta-sil PRIVATE momenta_sil_runner)
momenta_tool_flags(momenta-sil)
