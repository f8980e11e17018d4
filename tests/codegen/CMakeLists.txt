# Code generator front end: URDF reader (urdf_chain.cpp) and robot config (robot_config.cpp).
# Fixtures live in fixtures/; bad-input URDFs are written by the tests to scratch/ in the
# build tree so each one sits next to the assertion about it.
momenta_add_cpputest(codegen_frontend_tests
  SOURCES test_urdf_chain.cpp test_urdf_bad_input.cpp test_robot_config.cpp test_text_safety.cpp
          test_strict_json.cpp
  LIBS momenta_codegen_lib
  LABELS codegen)
target_compile_definitions(codegen_frontend_tests PRIVATE
  MOMENTA_FRONTEND_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  MOMENTA_FRONTEND_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/scratch")

# The command-line contract: exit codes, messages, nothing written on failure, reproducible.
add_test(NAME codegen_cli_bad_input
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh $<TARGET_FILE:momenta-codegen>
          ${CMAKE_CURRENT_SOURCE_DIR}/fixtures ${CMAKE_CURRENT_BINARY_DIR}/cli_scratch)
set_tests_properties(codegen_cli_bad_input PROPERTIES LABELS codegen)

# The generator's fixed-point proof (codegen/src/fixed_point_bounds.h): enclosures checked by
# sampling the Panda's residual-term graph at and within its limits, Q31.32 rounding bounds
# checked against an evaluation in core's Fixed.
momenta_add_cpputest(codegen_fixed_point_bounds
  SOURCES test_fixed_point_bounds.cpp
  LIBS momenta_codegen_lib momenta_core
  LABELS codegen)
target_compile_definitions(codegen_fixed_point_bounds PRIVATE
  MOMENTA_PANDA_URDF="${PROJECT_SOURCE_DIR}/robots/panda/panda.urdf")

# The emission order of the generated functions (codegen/src/schedule.h): a complete,
# deterministic topological order on the Panda's cycle terms; the spill estimate by hand.
momenta_add_cpputest(codegen_schedule
  SOURCES test_schedule.cpp
  LIBS momenta_codegen_lib
  LABELS codegen)
target_compile_definitions(codegen_schedule PRIVATE
  MOMENTA_PANDA_URDF="${PROJECT_SOURCE_DIR}/robots/panda/panda.urdf")

# Regrouped inertial parameters (codegen/src/dynamics_algorithms.h regrouped_parameters):
# the same dynamics as the bodies' own parameters, and the zeros the grouping promises.
momenta_add_cpputest(codegen_inertia_regrouping
  SOURCES test_inertia_regrouping.cpp
  LIBS momenta_codegen_lib
  LABELS codegen)
target_compile_definitions(codegen_inertia_regrouping PRIVATE
  MOMENTA_PANDA_URDF="${PROJECT_SOURCE_DIR}/robots/panda/panda.urdf"
  MOMENTA_UR5_URDF="${PROJECT_SOURCE_DIR}/robots/ur5/ur5.urdf"
  MOMENTA_PLANAR2R_URDF="${PROJECT_SOURCE_DIR}/robots/planar2r/planar2r.urdf")

# Sign sharing in the expression graph (codegen/src/symbolic.cpp): x - y and y - x, c x and
# (-c) x as one node and a negation the consumer absorbs; the Panda's cycle terms against the
# same algorithm in plain double.
momenta_add_cpputest(codegen_sign_sharing
  SOURCES test_sign_sharing.cpp
  LIBS momenta_codegen_lib
  LABELS codegen)
target_compile_definitions(codegen_sign_sharing PRIVATE
  MOMENTA_PANDA_URDF="${PROJECT_SOURCE_DIR}/robots/panda/panda.urdf")
