# tests/core/reaction/: proof of core/include/momenta/reaction on the shipped panda (7R), ur5 (6R), planar2r.
#   momenta_core_reaction_tests   CppUTest, one executable, one ctest
#   momenta_core_reaction_flags   compile-only: every reaction class for every shipped robot in double
#                             and float under product flags + the cross build's -Wconversion
#                             -Wsign-conversion -Wdouble-promotion -Wold-style-cast
momenta_add_cpputest(momenta_core_reaction_tests
  SOURCES test_reaction.cpp test_task_preservation.cpp test_sequence_impedance.cpp
  LIBS momenta_core momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r
  LABELS core reaction)

add_library(momenta_core_reaction_flags OBJECT reaction_product_flags.cpp)
target_link_libraries(momenta_core_reaction_flags PRIVATE momenta_core momenta_robot_panda
                      momenta_robot_ur5 momenta_robot_planar2r)
momenta_product_flags(momenta_core_reaction_flags)
target_compile_options(momenta_core_reaction_flags PRIVATE -Wconversion -Wsign-conversion
                       -Wdouble-promotion -Wold-style-cast)
add_dependencies(momenta_core_reaction_tests momenta_core_reaction_flags)
