# tests/sil: the scenario runner (sim/runner, CLI tools/sil) — library tests, the bad-scenario suite, and
# every shipped scenario as a regression test whose pass/fail is the file's own "expect".
# tools/ is added after tests/: the targets momenta-sil and momenta_sil_runner are resolved
# at generate time. nlohmann_json is found here too (imported targets are directory-scoped).
find_package(nlohmann_json 3 REQUIRED)

momenta_add_cpputest(sil_runner_unit SOURCES test_sil_runner.cpp LIBS momenta_sil_runner LABELS sil)
target_compile_definitions(sil_runner_unit PRIVATE
  MOMENTA_SIL_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
  MOMENTA_SIL_GOOD_DIR="${CMAKE_CURRENT_SOURCE_DIR}/good"
  MOMENTA_SIL_WRONG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/wrong")

# sensors.through_can: the catalogue codec on the SIL sample (test_can_path.cpp)
momenta_add_cpputest(sil_can_path SOURCES test_can_path.cpp LIBS momenta_sil_runner LABELS sil)

add_test(NAME sil_bad_scenarios
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_scenarios.sh $<TARGET_FILE:momenta-sil>
                 ${CMAKE_CURRENT_SOURCE_DIR}/bad ${CMAKE_CURRENT_SOURCE_DIR}/good/planar2r_step_force.json
                 ${CMAKE_CURRENT_BINARY_DIR}/bad_scenarios)
set_tests_properties(sil_bad_scenarios PROPERTIES LABELS sil)

# A run killed by SIGTERM / SIGINT / SIGHUP leaves no staging directory (staging_cleanup.h).
add_test(NAME sil_signal_cleanup
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/signal_cleanup.sh $<TARGET_FILE:momenta-sil>
                 ${CMAKE_CURRENT_SOURCE_DIR}/good/planar2r_step_force.json ${CMAKE_CURRENT_BINARY_DIR}/signal_cleanup)
set_tests_properties(sil_signal_cleanup PROPERTIES LABELS sil TIMEOUT 300)

# Physically wrong expectations (a link that cannot be isolated, an undetectable contact, a
# delay below the analytic minimum) must fail with exit 1 and name the physics.
add_test(NAME sil_wrong_expectations
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/wrong_expectations.sh $<TARGET_FILE:momenta-sil>
                 ${CMAKE_CURRENT_SOURCE_DIR}/wrong ${CMAKE_CURRENT_BINARY_DIR}/wrong_expectations)
set_tests_properties(sil_wrong_expectations PROPERTIES LABELS sil)

# One ctest per shipped scenario: exit 0 only when every expectation of the file holds.
file(GLOB scenario_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenarios/*.json)
foreach(f ${scenario_files})
  get_filename_component(stem ${f} NAME_WE)
  add_test(NAME sil_scenario_${stem}
           COMMAND momenta-sil ${f} --out ${CMAKE_CURRENT_BINARY_DIR}/runs/${stem} --quiet)
  set_tests_properties(sil_scenario_${stem} PROPERTIES LABELS "sil;sil_scenario" TIMEOUT 600)
  if(stem MATCHES "^10_")  # one simulated hour (~60-80 s): started early (COST: see sil_urdf_robots)
    set_tests_properties(sil_scenario_${stem} PROPERTIES COST 80)
  endif()
endforeach()

# Threshold calibration: the bound holds on fresh seeds (test_calibration.cpp; < 60 s).
momenta_add_cpputest(sil_calibration SOURCES test_calibration.cpp LIBS momenta_sil_runner LABELS sil)
target_compile_definitions(sil_calibration PRIVATE
  MOMENTA_SIL_CALIBRATION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/calibration")

# Quality report: aggregation on a hand-made shard pair (test_quality.cpp) and the command end
# to end on 8 draws as two shards + merge (quality_cli.sh).
momenta_add_cpputest(sil_quality_merge SOURCES test_quality.cpp LIBS momenta_sil_runner LABELS sil)
add_test(NAME sil_quality_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/quality_cli.sh $<TARGET_FILE:momenta-sil>
                 ${CMAKE_CURRENT_SOURCE_DIR}/quality/panda_base.json ${CMAKE_CURRENT_BINARY_DIR}/quality_cli)
set_tests_properties(sil_quality_cli PROPERTIES LABELS sil TIMEOUT 300)

# Scenarios whose robot is a URDF: the generator's errors, and the third-party arms
# (Kinova Gen3, UR5e; robots/thirdparty/) each in the runner variant built for it
# (robot_variant.h). The first run of each arm compiles its runner (ccache helps).
add_test(NAME sil_urdf_robots
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/urdf_robot.sh $<TARGET_FILE:momenta-sil> ${CMAKE_CURRENT_SOURCE_DIR}/thirdparty
                 ${CMAKE_CURRENT_BINARY_DIR}/urdf_robots
                 ${CMAKE_CURRENT_SOURCE_DIR}/thirdparty/gen3_forearm_push.json
                 ${CMAKE_CURRENT_SOURCE_DIR}/thirdparty/ur5e_forearm_push.json)
# COST: ctest -j starts the costliest tests first. A clean clone (CI) has no timing data
# (Testing/Temporary/CTestCostData.txt), so without a COST this test, which compiles two
# runner variants (minutes there), would start late and finish the run alone.
set_tests_properties(sil_urdf_robots PROPERTIES LABELS sil TIMEOUT 1800 COST 300)
