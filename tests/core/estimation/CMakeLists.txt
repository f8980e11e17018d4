# tests/core/estimation/: proof of the velocity estimators (reduced-order observer,
# numerical differentiation) and of the detectors that sit next to them (industrial
# baselines, motor-current detector, wrist F/T fusion), on panda / ur5 / planar2r with
# momenta_test::RigidArmSim as the plant. One CppUTest executable, core_estimation:
#   test_velocity_observer.cpp       convergence rates, switching gain, friction, ND, bad input
#   test_seed_comparison.cpp         THE seed comparison: 6 link collisions, ND vs observer
#   test_industrial_baselines.cpp    the four industrial detectors and their weaknesses
#   test_contact_classification.cpp  motor-current detector, wrist F/T fusion
#   strict_flags_check.cpp           compile check with the cross build's warnings
#   test_estimator_gate.cpp          the observer's folded input gate against the table-order gate
set(estimation_sources
  test_velocity_observer.cpp
  test_estimator_gate.cpp
  test_seed_comparison.cpp
  test_industrial_baselines.cpp
  test_contact_classification.cpp
  strict_flags_check.cpp)
momenta_add_cpputest(core_estimation
  SOURCES ${estimation_sources}
  LIBS momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r
  LABELS core)
# Product code is held to the cross build's warnings (toolchains/target_check).
set_source_files_properties(strict_flags_check.cpp PROPERTIES COMPILE_OPTIONS
  "-Wconversion;-Wsign-conversion;-Wdouble-promotion;-Wold-style-cast;-Wshadow;-fno-exceptions;-fno-rtti")
# Theorem 1's gain condition (estimation/observer_gain_bound.h) against the planar 2R by
# hand: its own small executable, so it does not rebuild the heavy core_estimation TUs.
momenta_add_cpputest(core_observer_gain
  SOURCES test_observer_gain_bound.cpp
  LIBS momenta_robot_planar2r
  LABELS core)
