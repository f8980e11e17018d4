# tests/: proof. CppUTest from Debian via pkg-config (its CMake config is broken in Debian 12).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)

add_library(momenta_test_main STATIC support/test_main.cpp)
target_include_directories(momenta_test_main PUBLIC support)
target_compile_options(momenta_test_main PUBLIC
  -include ${CMAKE_CURRENT_SOURCE_DIR}/support/momenta_test_eigen.h)
target_link_libraries(momenta_test_main PUBLIC PkgConfig::CPPUTEST Eigen3::Eigen)

# momenta_add_cpputest(<name> SOURCES ... [LIBS ...] [LABELS ...])
function(momenta_add_cpputest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE momenta_test_main ${T_LIBS})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  add_test(NAME ${name} COMMAND ${name} -c)
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# Each area of proof has its own folder; a folder is picked up once it has a CMakeLists.txt.
set(areas codegen reference closed_form dynamics kdl tools bench model_eval core core_bench
          sil_plant sil can_catalogue can_drivers platform_linux vm firmware controller_node can layers)
if(MOMENTA_CROSS_UNIT_TESTS)
  set(areas core)  # cross build (toolchains/check_cross.sh aarch64): the core/ suites only
endif()
if(MOMENTA_SANITIZER_SUBSET)
  set(areas sanitize)  # preset host-asan: the ASan + UBSan subset only (sanitize/README.md)
endif()
foreach(area ${areas})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The installable package: install this tree into a fresh prefix, build tests/consumer/
# against it only (host build + tests, Cortex-M7 cross build when arm-none-eabi-g++ exists).
if(NOT MOMENTA_CROSS_UNIT_TESTS AND TARGET momenta-codegen)
  find_program(MOMENTA_ARM_GXX arm-none-eabi-g++)
  set(consumer_args)
  if(NOT MOMENTA_ARM_GXX)
    set(consumer_args --no-cross)
  endif()
  add_test(NAME consumer_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_BINARY_DIR}/consumer ${consumer_args})
  # COST: it compiles a project of its own (host and Cortex-M7); ctest -j starts the costliest
  # tests first, and a clean clone has no timing data to tell it so
  set_tests_properties(consumer_package PROPERTIES TIMEOUT 900 COST 60)
endif()
