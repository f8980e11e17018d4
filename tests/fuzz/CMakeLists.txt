# tests/fuzz/: libFuzzer harnesses (README.md). A separate small CMake project, built with
# Debian's clang (libFuzzer ships only with clang), so the GCC host build is untouched:
#   cmake -S tests/fuzz -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
# `./momenta fuzz` does this, replays every corpus and fuzzes each harness.
cmake_minimum_required(VERSION 3.25)
project(momenta_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang++ (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
endif()

get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)

# -O1 -g: fast enough to fuzz, exact stack traces. Every sanitizer report aborts
# (-fno-sanitize-recover=all) so libFuzzer counts it as a crash.
set(FUZZ_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined
               -fno-sanitize-recover=all)
add_compile_definitions(MOMENTA_ROOT="${ROOT}")

function(momenta_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} harnesses/${name}.cpp ${F_SOURCES})
  target_compile_options(${name} PRIVATE ${FUZZ_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${name} PRIVATE
    ${ROOT}/core/include ${ROOT}/hal/include ${ROOT}/protocol/include
    ${ROOT}/drivers/fake/include ${ROOT}/platform/controller/include
    ${ROOT}/robots/panda/generated ${ROOT}/robots/ur5/generated ${ROOT}/robots/planar2r/generated
    ${ROOT}/codegen/src ${ROOT}/codegen/include ${ROOT}/tools/dbc/include ${ROOT}/sim/runner/include
    ${ROOT}/sim/plant/include)
  target_link_libraries(${name} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json ${F_LIBS})
  list(APPEND MOMENTA_FUZZERS ${name})
  set(MOMENTA_FUZZERS ${MOMENTA_FUZZERS} PARENT_SCOPE)
endfunction()

# Sources shared by several harnesses: compiled once, instrumented (fuzzer-no-link).
set(FUZZ_INCLUDES ${ROOT}/codegen/src ${ROOT}/codegen/include ${ROOT}/tools/dbc/include)
add_library(fuzz_codegen STATIC ${ROOT}/codegen/src/urdf_chain.cpp ${ROOT}/codegen/src/robot_config.cpp
  ${ROOT}/codegen/src/text_safety.cpp)
add_library(fuzz_dbc STATIC ${ROOT}/tools/dbc/src/dbc.cpp)
foreach(lib fuzz_codegen fuzz_dbc)
  target_compile_options(${lib} PRIVATE -O1 -g -fno-omit-frame-pointer
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  target_include_directories(${lib} PRIVATE ${FUZZ_INCLUDES})
  target_link_libraries(${lib} PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json PkgConfig::TINYXML2)
endforeach()
target_link_libraries(fuzz_codegen PUBLIC PkgConfig::TINYXML2)

momenta_fuzzer(fuzz_urdf_chain LIBS fuzz_codegen)
momenta_fuzzer(fuzz_robot_config LIBS fuzz_codegen)
momenta_fuzzer(fuzz_scenario_loader SOURCES ${ROOT}/sim/runner/src/scenario_loader.cpp
  ${ROOT}/sim/runner/src/robots.cpp ${ROOT}/sim/runner/src/calibrate.cpp ${ROOT}/sim/runner/src/suite.cpp
  ${ROOT}/sim/runner/src/thresholds_file.cpp)
# The loader needs the thresholds file reader (thresholds_file.cpp, instrumented: the harness
# reaches it through detector.thresholds_file) and small helpers from calibrate.cpp and
# suite.cpp (strategy names), and those files reference the rest of the SIL runner: the rest is
# linked from a plain -O1 library (no fuzzer instrumentation: never called by the harness).
# The rest = the runner's one source list (sim/runner/runner_sources.cmake) minus the four
# instrumented files above, so a file added to the runner reaches this harness too.
include(${ROOT}/sim/runner/runner_sources.cmake)
set(FUZZ_SIL_REST ${MOMENTA_SIL_RUNNER_SOURCES})
foreach(instrumented scenario_loader robots calibrate suite)
  list(REMOVE_ITEM FUZZ_SIL_REST ${ROOT}/sim/runner/src/${instrumented}.cpp)
endforeach()
add_library(fuzz_sil_rest STATIC ${FUZZ_SIL_REST})
# Never run by the harness, only linked: -O0, and the loop and the quality draws (run.cpp,
# quality.cpp) instantiated for planar2r alone (MOMENTA_SIL_PLANAR2R_ONLY, as in the sanitizer
# subset) instead of for three robots at -O1, the fuzz build's two costliest files.
target_compile_options(fuzz_sil_rest PRIVATE -O0)
# robot_variant.cpp (in the shared list) needs the build's paths; the harness never builds a
# variant, so no code generator (as in the sanitizer subset, tests/sanitize/CMakeLists.txt).
target_compile_definitions(fuzz_sil_rest PRIVATE MOMENTA_SIL_SOURCE_DIR="${ROOT}" MOMENTA_SIL_CODEGEN=""
                           MOMENTA_SIL_ROBOT_CACHE="${CMAKE_CURRENT_BINARY_DIR}" MOMENTA_SIL_PLANAR2R_ONLY)
target_include_directories(fuzz_sil_rest PRIVATE
  ${ROOT}/core/include ${ROOT}/hal/include ${ROOT}/robots/panda/generated
  ${ROOT}/robots/ur5/generated ${ROOT}/robots/planar2r/generated ${ROOT}/sim/runner/include
  ${ROOT}/sim/plant/include ${ROOT}/codegen/include ${ROOT}/protocol/include)
target_link_libraries(fuzz_sil_rest PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
target_link_libraries(fuzz_scenario_loader PRIVATE fuzz_sil_rest)
momenta_fuzzer(fuzz_can_catalogue)
momenta_fuzzer(fuzz_dbc_reader LIBS fuzz_dbc)
momenta_fuzzer(fuzz_candump_decoder SOURCES ${ROOT}/tools/dbc/src/decode_main.cpp LIBS fuzz_dbc)
set_source_files_properties(${ROOT}/tools/dbc/src/decode_main.cpp PROPERTIES
  COMPILE_DEFINITIONS main=momenta_dbc_decode_main)
momenta_fuzzer(fuzz_controller_intake)

# `fuzzers.txt`: the list ./momenta fuzz iterates over.
string(REPLACE ";" "\n" _list "${MOMENTA_FUZZERS}")
file(WRITE ${CMAKE_BINARY_DIR}/fuzzers.txt "${_list}\n")

# Seed generator for the frame-based corpora (not a fuzzer; tools/make_seeds.cpp).
add_executable(make_seeds tools/make_seeds.cpp)
target_include_directories(make_seeds PRIVATE ${ROOT}/core/include ${ROOT}/hal/include
                           ${ROOT}/protocol/include)
