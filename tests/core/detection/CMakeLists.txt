# tests/core/detection: decision logic (thresholds, hysteresis, debounce, dual residual,
# severity), isolation, contact wrench and payload identification on the shipped robots.
momenta_add_cpputest(test_core_detection
  SOURCES test_collision_detector.cpp test_detector_boundaries.cpp test_isolation.cpp test_contact_wrench.cpp test_payload_identify.cpp test_payload_checks.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r
  LABELS core)
target_compile_options(test_core_detection PRIVATE -Wconversion -Wshadow)

# Contact point estimation (its own executable: a small translation unit to rebuild).
momenta_add_cpputest(test_core_contact_point
  SOURCES test_contact_point.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_planar2r
  LABELS core)
target_compile_options(test_core_contact_point PRIVATE -Wconversion -Wshadow)

# Residual-based VSA stiffness estimation (identification/stiffness_estimator.h).
momenta_add_cpputest(test_core_stiffness_estimator
  SOURCES test_stiffness_estimator.cpp
  LIBS momenta_core momenta_robot_planar2r
  LABELS core)
target_compile_options(test_core_stiffness_estimator PRIVATE -Wconversion -Wshadow)

# Payload identification with inertia from small motions (identification/payload_dynamic.h),
# against the SIL truth plant's independent RNEA/CRBA (its own executable: small TU).
# The reference plant is host-only (sim/plant is skipped when MOMENTA_TARGET_ONLY), so this
# test is too: the aarch64 cross run of the core tests does not build it.
if(TARGET momenta_sil_plant)
  momenta_add_cpputest(test_core_payload_dynamic
    SOURCES test_payload_dynamic.cpp
    LIBS momenta_core momenta_robot_panda momenta_sil_plant
    LABELS core)
  target_compile_options(test_core_payload_dynamic PRIVATE -Wconversion -Wshadow)
endif()
