# tests/sanitize/: the ASan + UBSan unit-test subset (preset host-asan, MOMENTA_SANITIZER_SUBSET;
# ./momenta test runs it, README.md says what it covers and what it leaves out).
#
# Each executable is built from the product folders' own unit-test sources (no copies): the
# ones whose cost under the sanitizers is the product code under test, not the instantiation
# of a 7-DoF generated model. A 7-DoF model's straight-line dynamics take minutes per
# translation unit under -fsanitize=address,undefined; the suites that are mostly such
# arithmetic (identities, KDL, estimation on the Panda, payload) stay in the normal build.
set(T ${PROJECT_SOURCE_DIR}/tests)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# momenta_sanitize_test(<name> SOURCES ... [LIBS ...] [UNITY]): a CppUTest executable and its
# ctest, labelled "sanitize". UNITY: one translation unit for all sources, so a generated model
# used by several files is instantiated and instrumented once (CppUTest's `new` macro is undone
# between files: a later file's Eigen placement-new must see the real operator).
function(momenta_sanitize_test name)
  cmake_parse_arguments(S "UNITY" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${S_SOURCES})
  target_link_libraries(${name} PRIVATE momenta_test_main ${S_LIBS})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  # The shared suites leave their 6/7-DoF cases out under this definition (planar2r stays).
  target_compile_definitions(${name} PRIVATE MOMENTA_SANITIZER_SUBSET)
  if(S_UNITY)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0
      UNITY_BUILD_CODE_BEFORE_INCLUDE "#ifdef new\n#undef new\n#endif")
  endif()
  add_test(NAME ${name} COMMAND ${name} -c)
  set_tests_properties(${name} PROPERTIES LABELS sanitize)
  add_dependencies(momenta_sanitize_tests ${name})
endfunction()
# What ./momenta test builds in this tree: every executable below (not the tools' own targets).
add_custom_target(momenta_sanitize_tests)

# core/: trig, the residuals (no generated model), fixed-point arithmetic, trajectory and
# reaction on planar2r / ur5, the detector's decision logic.
momenta_sanitize_test(asan_core_trig SOURCES ${T}/core/trig/test_trig.cpp LIBS momenta_core)
momenta_sanitize_test(asan_core_residuals
  SOURCES ${T}/core/residuals/test_momentum_residual.cpp ${T}/core/residuals/test_discretisation.cpp
          ${T}/core/residuals/test_energy_residual.cpp ${T}/core/residuals/test_elastic_joint_residual.cpp
          ${T}/core/residuals/test_friction_residual.cpp ${T}/core/residuals/test_residual_bad_inputs.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r)
momenta_sanitize_test(asan_core_fixed_point SOURCES ${T}/core/fixed_point/test_fixed_point_arithmetic.cpp
  LIBS momenta_core)
momenta_sanitize_test(asan_core_control SOURCES ${T}/core/control/test_trajectory.cpp
  LIBS momenta_core momenta_robot_ur5 momenta_robot_planar2r)
momenta_sanitize_test(asan_core_reaction SOURCES ${T}/core/reaction/test_reaction.cpp
  LIBS momenta_core momenta_robot_ur5 momenta_robot_planar2r)
momenta_sanitize_test(asan_core_detection SOURCES ${T}/core/detection/test_collision_detector.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_planar2r)

# protocol: codec, rejects, DBC reader, the decoder CLI (itself built with the
# sanitizers), configuration protocol, bus timing.
momenta_sanitize_test(asan_can_catalogue
  SOURCES ${T}/can_catalogue/test_codec_roundtrip.cpp ${T}/can_catalogue/test_codec_rejects.cpp
          ${T}/can_catalogue/test_codec_vs_dbc.cpp ${T}/can_catalogue/test_dbc_reader.cpp
          ${T}/can_catalogue/test_decode_cli.cpp ${T}/can_catalogue/test_config_protocol.cpp
          ${T}/can_catalogue/test_bus_timing.cpp
  LIBS momenta_can_catalogue momenta_dbc nlohmann_json::nlohmann_json momenta_robot_panda)
target_compile_definitions(asan_can_catalogue PRIVATE
  MOMENTA_CAN_DBC="${MOMENTA_CAN_DBC}" MOMENTA_DBC_DECODE="$<TARGET_FILE:momenta-dbc-decode>")
add_dependencies(asan_can_catalogue momenta-dbc-decode)

# drivers/: the CAN HALs (fake, loopback, SocketCAN frame conversion; the contract suite).
momenta_sanitize_test(asan_can_contract_host SOURCES ${T}/can_drivers/test_contract_host.cpp
  LIBS momenta_can_fake momenta_can_loopback)
target_include_directories(asan_can_contract_host PRIVATE ${T}/can_drivers)
momenta_sanitize_test(asan_can_fake_port SOURCES ${T}/can_drivers/test_fake_can_port.cpp
  ${T}/can_drivers/test_can_hal.cpp LIBS momenta_can_fake)
momenta_sanitize_test(asan_can_loopback_bus SOURCES ${T}/can_drivers/test_loopback_can_bus.cpp
  LIBS momenta_can_loopback Threads::Threads)
if(TARGET momenta_can_socketcan)
  momenta_sanitize_test(asan_can_socketcan_frames SOURCES ${T}/can_drivers/test_socketcan_frames.cpp
    LIBS momenta_can_socketcan)
  momenta_sanitize_test(asan_can_socketcan_open_failure SOURCES ${T}/can_drivers/test_socketcan_open_failure.cpp
    LIBS momenta_can_socketcan)
endif()

# platform/controller: the controller node on the fake and loopback drivers (faults, config
# protocol, thresholds file, hostile traffic, closed loop on the SIL plant) — Panda, one TU.
if(TARGET momenta_sil_drives)
  momenta_sanitize_test(asan_controller_node UNITY
    SOURCES ${T}/controller_node/test_node_faults.cpp ${T}/controller_node/test_node_config.cpp
            ${T}/controller_node/test_closed_loop.cpp ${T}/controller_node/test_node_thresholds.cpp
            ${T}/controller_node/test_node_hostile.cpp
    LIBS momenta_controller_node momenta_sil_drives momenta_can_fake momenta_can_loopback
         momenta_robot_panda momenta_thresholds_file)
  target_include_directories(asan_controller_node PRIVATE ${T}/controller_node ${PROJECT_SOURCE_DIR}/tools/can/src)
endif()

# codegen/: the URDF front end, robot config reader, text safety, strict JSON.
momenta_sanitize_test(asan_codegen_frontend
  SOURCES ${T}/codegen/test_urdf_chain.cpp ${T}/codegen/test_urdf_bad_input.cpp
          ${T}/codegen/test_robot_config.cpp ${T}/codegen/test_text_safety.cpp ${T}/codegen/test_strict_json.cpp
  LIBS momenta_codegen_lib)
target_compile_definitions(asan_codegen_frontend PRIVATE
  MOMENTA_FRONTEND_FIXTURES="${T}/codegen/fixtures"
  MOMENTA_FRONTEND_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/codegen_scratch")

# sim/runner: the scenario loader, expectations, outputs and the loop, with the runner's sources
# compiled for planar2r only (MOMENTA_SIL_PLANAR2R_ONLY in run.cpp) and at the preset's -O1.
set(sil ${PROJECT_SOURCE_DIR}/sim/runner/src)
include(${PROJECT_SOURCE_DIR}/sim/runner/runner_sources.cmake)
add_library(momenta_sil_runner_planar2r STATIC ${MOMENTA_SIL_RUNNER_SOURCES})
target_include_directories(momenta_sil_runner_planar2r PUBLIC ${PROJECT_SOURCE_DIR}/sim/runner/include)
target_link_libraries(momenta_sil_runner_planar2r PUBLIC momenta_core momenta_robot_panda momenta_robot_ur5
  momenta_robot_planar2r nlohmann_json::nlohmann_json momenta_strict_json momenta_thresholds_file
  momenta_can_catalogue momenta_sil_plant)
target_compile_definitions(momenta_sil_runner_planar2r PRIVATE MOMENTA_SIL_PLANAR2R_ONLY)
set_source_files_properties(${sil}/robot_variant.cpp
  PROPERTIES COMPILE_DEFINITIONS
  "MOMENTA_SIL_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";MOMENTA_SIL_CODEGEN=\"\";MOMENTA_SIL_ROBOT_CACHE=\"${CMAKE_CURRENT_BINARY_DIR}\"")
target_compile_options(momenta_sil_runner_planar2r PRIVATE -Wall -Wextra -Werror)
momenta_sanitize_test(asan_sil_runner SOURCES ${T}/sil/test_sil_runner.cpp LIBS momenta_sil_runner_planar2r)
target_compile_definitions(asan_sil_runner PRIVATE
  MOMENTA_SIL_SCENARIO_DIR="${T}/sil/scenarios" MOMENTA_SIL_GOOD_DIR="${T}/sil/good"
  MOMENTA_SIL_WRONG_DIR="${T}/sil/wrong")
