# tests/dynamics/: physics by identities on generated robot models (README.md).
#   momenta-random-urdf            seeded generator of valid, awkward URDFs (random_urdf/)
#   dynamics_identities_random     16 random robots (1..9 DoF): identities, URDF
#                                  expectations, and agreement with KDL when available
#   dynamics_identities_shipped    the shipped robots (robots/shipped.txt): identities
# One ctest per robot (dynamics_<id>, runs that robot's CppUTest group), plus
# dynamics_random_urdf_deterministic and dynamics_codegen_accepts_random_urdfs.

add_executable(momenta-random-urdf random_urdf/random_urdf.cpp)
target_link_libraries(momenta-random-urdf PRIVATE Eigen3::Eigen)
momenta_tool_flags(momenta-random-urdf)

add_test(NAME dynamics_random_urdf_deterministic
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:momenta-random-urdf>
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/deterministic
          -P ${CMAKE_CURRENT_SOURCE_DIR}/random_urdf/check_deterministic.cmake)
set_tests_properties(dynamics_random_urdf_deterministic PROPERTIES LABELS dynamics)

if(NOT TARGET momenta-codegen)
  message(STATUS "tests/dynamics: no momenta-codegen target, identity tests not added")
  return()
endif()

# Many more random URDFs than we compile: the generator's front end must accept them all.
add_test(NAME dynamics_codegen_accepts_random_urdfs
  COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:momenta-random-urdf>
          -DCODEGEN=$<TARGET_FILE:momenta-codegen> -DFIRST_SEED=1 -DCOUNT=120
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/accepts
          -P ${CMAKE_CURRENT_SOURCE_DIR}/random_urdf/codegen_accepts.cmake)
set_tests_properties(dynamics_codegen_accepts_random_urdfs PROPERTIES LABELS dynamics)

set(MOMENTA_IDENTITY_STATES 20 CACHE STRING "Random states per identity check and robot")
set(MOMENTA_IDENTITY_KDL_STATES 100 CACHE STRING "Random states per random robot in the KDL comparison")

if(TARGET momenta_kdl_reference AND EXISTS ${PROJECT_SOURCE_DIR}/tests/kdl/kdl_agreement.h)
  set(have_kdl 1)
else()
  set(have_kdl 0)
  message(STATUS "tests/dynamics: no KDL reference, random robots are not compared with KDL")
endif()

set(random_sources "")
set(random_libs "")
# momenta_random_robot(<id> SEED s DOF n [LOCK finger_joint_k=value ...] [GRAVITY gx,gy,gz])
# The URDF (and the expectations header) are made at build time by momenta-random-urdf;
# LOCK also says how many fingers the robot gets (finger_joint_1, finger_joint_2).
macro(momenta_random_robot id)
  cmake_parse_arguments(RR "" "SEED;DOF;GRAVITY" "LOCK" ${ARGN})
  set(_dir ${CMAKE_CURRENT_BINARY_DIR}/random_urdf)
  set(_urdf ${_dir}/${id}.urdf)
  set(_expect ${_dir}/${id}_expected.h)
  list(LENGTH RR_LOCK _fingers)
  set(_gen_args --seed ${RR_SEED} --dof ${RR_DOF} --name ${id} --out ${_urdf} --expect ${_expect}
                --fingers ${_fingers})
  set(_robot_args URDF ${_urdf} ROOT base_link TIP tool)
  set(KDL_LOCKS "")
  foreach(_lock IN LISTS RR_LOCK)
    list(APPEND _gen_args --lock ${_lock})
    string(REPLACE "=" ";" _pair ${_lock})
    list(GET _pair 0 _joint)
    list(GET _pair 1 _value)
    string(APPEND KDL_LOCKS "{\"${_joint}\", ${_value}}, ")
  endforeach()
  if(RR_LOCK)
    list(APPEND _robot_args LOCK ${RR_LOCK})
  endif()
  if(RR_GRAVITY)
    list(APPEND _gen_args --gravity ${RR_GRAVITY})
    list(APPEND _robot_args GRAVITY ${RR_GRAVITY})
  endif()
  add_custom_command(OUTPUT ${_urdf} ${_expect}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_dir}
    COMMAND momenta-random-urdf ${_gen_args}
    DEPENDS momenta-random-urdf
    COMMENT "random URDF ${id}: seed ${RR_SEED}, ${RR_DOF} DoF"
    VERBATIM)
  momenta_add_robot(${id} ${_robot_args})
  set(ID ${id})
  set(SEED ${RR_SEED})
  set(DOF ${RR_DOF})
  set(STATES ${MOMENTA_IDENTITY_STATES})
  set(KDL_STATES ${MOMENTA_IDENTITY_KDL_STATES})
  configure_file(random_robot_identities.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${id}_identities.cpp @ONLY)
  list(APPEND random_sources ${CMAKE_CURRENT_BINARY_DIR}/${id}_identities.cpp ${_expect})
  list(APPEND random_libs momenta_robot_${id})
  add_test(NAME dynamics_${id} COMMAND dynamics_identities_random -c -sg ${id})
  set_tests_properties(dynamics_${id} PROPERTIES LABELS dynamics)
endmacro()

# DoF cycles 1..9; 0, 1 or 2 locked fingers (the second a <mimic>), lock values inside the
# finger limits (+-0.05 m or +-1 rad); a few robots with non-default gravity.
momenta_random_robot(rand_01 SEED 101 DOF 1 LOCK finger_joint_1=0.01)
momenta_random_robot(rand_02 SEED 102 DOF 2 LOCK finger_joint_1=-0.02 finger_joint_2=0.015)
momenta_random_robot(rand_03 SEED 103 DOF 3)
momenta_random_robot(rand_04 SEED 104 DOF 4 LOCK finger_joint_1=0.03 GRAVITY 0,-9.81,0)
momenta_random_robot(rand_05 SEED 105 DOF 5 LOCK finger_joint_1=0.0 finger_joint_2=-0.04)
momenta_random_robot(rand_06 SEED 106 DOF 6 LOCK finger_joint_1=-0.035)
momenta_random_robot(rand_07 SEED 107 DOF 7)
momenta_random_robot(rand_08 SEED 108 DOF 8 LOCK finger_joint_1=0.025 GRAVITY 1.5,-2.5,-9.3)
momenta_random_robot(rand_09 SEED 109 DOF 9 LOCK finger_joint_1=0.04 finger_joint_2=0.04)
momenta_random_robot(rand_10 SEED 110 DOF 1)
momenta_random_robot(rand_11 SEED 111 DOF 2 LOCK finger_joint_1=0.005 GRAVITY 0,0,9.81)
momenta_random_robot(rand_12 SEED 112 DOF 3 LOCK finger_joint_1=-0.01 finger_joint_2=0.02)
momenta_random_robot(rand_13 SEED 113 DOF 4 LOCK finger_joint_1=0.015)
momenta_random_robot(rand_14 SEED 114 DOF 5)
momenta_random_robot(rand_15 SEED 115 DOF 6 LOCK finger_joint_1=0.02 finger_joint_2=-0.03)
momenta_random_robot(rand_16 SEED 116 DOF 7 LOCK finger_joint_1=-0.045 GRAVITY -3.0,0.5,-9.0)

# Optimisation of the identity executables in the test build (preset host, MomentaTest): a
# random robot's TU instantiates every generated function and every check for one model, and
# -O1 about doubles its compile time (rand_09, 9 DoF: 41-50 CPU-s at -O1, 22-23 at -O0) for
# a run of 0.13 CPU-s at -O1 and 0.93 at -O0 (README.md "Build cost"). The results are the
# same: x86-64 SSE2 arithmetic is IEEE double/float at every level (no excess precision, no
# FMA contraction without -mfma). The generated code itself is still compiled optimised in
# every other TU that uses a shipped model and in the -O2 cross builds.
set(MOMENTA_IDENTITY_OPT "-O0" CACHE STRING
    "Optimisation flag of the dynamics identity executables in the MomentaTest build (empty: the preset's)")
function(momenta_identity_executable name)
  cmake_parse_arguments(E "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${E_SOURCES})
  target_link_libraries(${name} PRIVATE momenta_test_main ${E_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/random_urdf)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  if(MOMENTA_IDENTITY_OPT)
    target_compile_options(${name} PRIVATE $<$<CONFIG:MomentaTest>:${MOMENTA_IDENTITY_OPT}>)
  endif()
endfunction()

momenta_identity_executable(dynamics_identities_random SOURCES ${random_sources} LIBS ${random_libs})
if(have_kdl)
  target_link_libraries(dynamics_identities_random PRIVATE momenta_kdl_reference)
  target_include_directories(dynamics_identities_random PRIVATE ${PROJECT_SOURCE_DIR}/tests/kdl)
  target_compile_definitions(dynamics_identities_random PRIVATE MOMENTA_HAVE_KDL_REFERENCE=1)
endif()

# Shipped robots: whichever have a generated header.
set(shipped_sources "")
set(shipped_libs "")
get_property(shipped GLOBAL PROPERTY MOMENTA_SHIPPED_ROBOTS)
set(seed 7)
foreach(ID IN LISTS shipped)
  get_target_property(header momenta_robot_${ID} MOMENTA_HEADER)
  if(NOT EXISTS "${header}")
    message(STATUS "tests/dynamics: shipped robot ${ID} has no generated header yet, skipped")
    continue()
  endif()
  math(EXPR seed "${seed} + 1")
  set(SEED ${seed})
  set(STATES ${MOMENTA_IDENTITY_STATES})
  configure_file(shipped_robot_identities.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/${ID}_identities.cpp @ONLY)
  list(APPEND shipped_sources ${CMAKE_CURRENT_BINARY_DIR}/${ID}_identities.cpp)
  list(APPEND shipped_libs momenta_robot_${ID})
  add_test(NAME dynamics_${ID} COMMAND dynamics_identities_shipped -c -sg ${ID})
  set_tests_properties(dynamics_${ID} PROPERTIES LABELS dynamics)
endforeach()
if(shipped_sources)
  momenta_identity_executable(dynamics_identities_shipped SOURCES ${shipped_sources} LIBS ${shipped_libs})
endif()
