# The SIL runner's sources, listed once: sim/runner builds momenta_sil_runner from them and the
# sanitizer subset (tests/sanitize) builds its planar2r-only runner from the same list, so a
# file added here reaches both.
set(MOMENTA_SIL_RUNNER_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/scenario_loader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/robots.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/run.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/expectations.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/outputs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/suite.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/elastic.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/vsa.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/energy_phases.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/closed_arch.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/payload_id.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/calibrate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/quality.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/robot_variant.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/staging_cleanup.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/can_path.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/methods.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/reaction_checks.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/phase_thresholds.cpp)
