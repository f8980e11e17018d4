# tests/model_eval/: `./momenta model eval` end to end — tools/model_eval.sh with the built
# momenta-codegen, against the KDL reference (tests/reference/kdl-eval) on seeded random
# states, every field to 1e-9 * max(1, |kdl|); plus bad input lines and concurrent runs.
if(NOT TARGET momenta-codegen OR NOT TARGET kdl-eval)
  message(STATUS "tests/model_eval: needs momenta-codegen and kdl-eval, not added")
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)

add_executable(model-eval-states model_eval_states.cpp)
target_link_libraries(model-eval-states PRIVATE momenta_kdl_reference)
momenta_tool_flags(model-eval-states)
add_executable(model-eval-compare model_eval_compare.cpp)
target_link_libraries(model-eval-compare PRIVATE nlohmann_json::nlohmann_json)
momenta_tool_flags(model-eval-compare)

set(model_eval_sh ${PROJECT_SOURCE_DIR}/tools/model_eval.sh)
set(work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(branchy3 --urdf ${CMAKE_CURRENT_SOURCE_DIR}/data/branchy3.urdf --root base --tip tool --lock finger=0.01)

# model_eval_vs_kdl_<name>(<name> <n states> <seed> MODEL ARGS...)
function(model_eval_vs_kdl name n seed)
  add_test(NAME model_eval_vs_kdl_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/vs_kdl.sh ${model_eval_sh} $<TARGET_FILE:momenta-codegen>
            $<TARGET_FILE:kdl-eval> $<TARGET_FILE:model-eval-states> $<TARGET_FILE:model-eval-compare>
            ${work}/${name} ${n} ${seed} -- ${ARGN})
  set_tests_properties(model_eval_vs_kdl_${name} PROPERTIES LABELS "model_eval;kdl" TIMEOUT 600)
endfunction()

# The example-robot-data Panda (tests/codegen/fixtures/third_party/panda.urdf, its licence beside
# it): the issue's reference robot.
set(MOMENTA_SHARED_PANDA_URDF ${PROJECT_SOURCE_DIR}/tests/codegen/fixtures/third_party/panda.urdf)
if(EXISTS ${MOMENTA_SHARED_PANDA_URDF})
  model_eval_vs_kdl(shared_panda 200 1
    --urdf ${MOMENTA_SHARED_PANDA_URDF} --root panda_link0 --tip panda_hand
    --lock panda_finger_joint1=0.02 --lock panda_finger_joint2=0.02)
else()
  message(STATUS "tests/model_eval: ${MOMENTA_SHARED_PANDA_URDF} not found, panda test not added")
endif()
model_eval_vs_kdl(branchy3 200 2 ${branchy3})
model_eval_vs_kdl(branchy3_gravity 50 3 ${branchy3} --gravity 1.5,-2,-9.7)

add_test(NAME model_eval_bad_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.sh ${model_eval_sh} $<TARGET_FILE:momenta-codegen>
          ${work}/bad_input ${CMAKE_CURRENT_SOURCE_DIR}/data/branchy3.urdf base tool finger=0.01)
set_tests_properties(model_eval_bad_input PROPERTIES LABELS model_eval TIMEOUT 600 COST 15)

add_test(NAME model_eval_concurrent
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/concurrent.sh ${model_eval_sh} $<TARGET_FILE:momenta-codegen>
          ${work}/concurrent ${branchy3})
set_tests_properties(model_eval_concurrent PROPERTIES LABELS model_eval TIMEOUT 600 COST 20)
