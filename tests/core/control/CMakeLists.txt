# tests/core/control/: proof of core/include/momenta/control on the shipped panda (7R), ur5 (6R), planar2r.
#   momenta_core_control_tests   CppUTest, one executable, one ctest
#   momenta_core_control_flags   compile-only: every control class for every shipped robot in double
#                             and float under product flags + the cross build's -Wconversion
#                             -Wsign-conversion -Wdouble-promotion -Wold-style-cast
momenta_add_cpputest(momenta_core_control_tests
  SOURCES test_trajectory.cpp test_controllers.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r
  LABELS core control)

add_library(momenta_core_control_flags OBJECT control_product_flags.cpp)
target_link_libraries(momenta_core_control_flags PRIVATE momenta_core momenta_robot_panda
                      momenta_robot_ur5 momenta_robot_planar2r)
momenta_product_flags(momenta_core_control_flags)
target_compile_options(momenta_core_control_flags PRIVATE -Wconversion -Wsign-conversion
                       -Wdouble-promotion -Wold-style-cast)
add_dependencies(momenta_core_control_tests momenta_core_control_flags)
