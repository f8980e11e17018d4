# tests/sil_plant/: proof of the SIL plant (sim/plant) on panda (7R), ur5 (6R), planar2r.
#   test_sil_plant            CppUTest: energy balance, agreement with KDL and closed forms,
#                             contacts, payload, sensors, bad input, no heap in advance(),
#                             truth RigidBodyModel vs the generated model, truth errors, time
#   sil_plant_product_flags   compile-only: the plant headers under product flags
#                             (-fno-exceptions -fno-rtti -Wshadow -Werror) for every robot
#   sil-plant-bench           µs per advance(1 ms) at 10 kHz (built -O2; not a ctest)
#   momenta-sil-bench         Google Benchmark (`./momenta bench`): the truth plant's simulated
#                             seconds per wall second, truth vs generated forward dynamics
if(NOT TARGET momenta_sil_plant)
  return()
endif()

set(sil_robots momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r)
if(NOT TARGET momenta_kdl_reference)
  message(STATUS "tests/sil_plant: no momenta_kdl_reference, skipped")
  return()
endif()

momenta_add_cpputest(test_sil_plant
  SOURCES test_energy.cpp test_reference.cpp test_contacts.cpp test_human.cpp test_sensors.cpp test_bad_input.cpp
          test_rigid_body_model.cpp test_truth.cpp
          test_exact_gravity.cpp test_unsigned_currents.cpp test_variable_stiffness.cpp
  LIBS momenta_core momenta_sil_plant momenta_kdl_reference ${sil_robots}
  LABELS sil sil_plant)
# The truth model is also checked on random URDFs (prismatic joints, odd frames) that
# tests/dynamics generates, when that folder made them.
set(sil_random_robots momenta_robot_rand_03 momenta_robot_rand_07 momenta_robot_rand_08
                      momenta_robot_rand_16)
set(have_random 1)
foreach(r ${sil_random_robots})
  if(NOT TARGET ${r})
    set(have_random 0)
  endif()
endforeach()
if(have_random)
  target_link_libraries(test_sil_plant PRIVATE ${sil_random_robots})
endif()
target_compile_definitions(test_sil_plant PRIVATE MOMENTA_SIL_RANDOM_ROBOTS=${have_random})
# The KDL reference reads the same URDFs the models were generated from.
foreach(id panda ur5 planar2r)
  get_target_property(urdf momenta_robot_${id} MOMENTA_URDF)
  target_compile_definitions(test_sil_plant PRIVATE MOMENTA_URDF_${id}="${urdf}")
endforeach()

add_library(sil_plant_product_flags OBJECT product_flags.cpp)
target_link_libraries(sil_plant_product_flags PRIVATE momenta_sil_plant ${sil_robots})
momenta_product_flags(sil_plant_product_flags)
add_dependencies(test_sil_plant sil_plant_product_flags)

add_executable(sil-plant-bench sil_plant_bench.cpp)
target_link_libraries(sil-plant-bench PRIVATE momenta_sil_plant momenta_robot_panda)
momenta_tool_flags(sil-plant-bench)
target_compile_options(sil-plant-bench PRIVATE -O2)  # after the build type's -O1: wins

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(momenta-sil-bench sil_plant_gbench.cpp)
  target_link_libraries(momenta-sil-bench PRIVATE momenta_sil_plant momenta_robot_panda benchmark::benchmark)
  momenta_tool_flags(momenta-sil-bench)
  target_compile_options(momenta-sil-bench PRIVATE -O2)  # as the SIL runner (sim/runner), whatever the preset
endif()
