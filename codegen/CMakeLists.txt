# Host tool: URDF -> generated robot header. Exceptions are allowed here (host only).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
find_package(nlohmann_json 3 REQUIRED)

# Strict JSON input (duplicate keys, NUL bytes, overflowing numbers -> errors with a
# position), header-only, shared by the host tools that read JSON (codegen, sim/runner).
add_library(momenta_strict_json INTERFACE)
target_include_directories(momenta_strict_json INTERFACE include)
target_link_libraries(momenta_strict_json INTERFACE nlohmann_json::nlohmann_json)

set(MOMENTA_CODEGEN_SOURCES "")
foreach(src urdf_chain.cpp robot_config.cpp symbolic.cpp sign_fold.cpp emit_header.cpp schedule.cpp text_safety.cpp fixed_point_bounds.cpp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${src})
    list(APPEND MOMENTA_CODEGEN_SOURCES src/${src})
  endif()
endforeach()
add_library(momenta_codegen_lib STATIC ${MOMENTA_CODEGEN_SOURCES})
target_include_directories(momenta_codegen_lib PUBLIC src)
target_link_libraries(momenta_codegen_lib PUBLIC Eigen3::Eigen PkgConfig::TINYXML2
                      nlohmann_json::nlohmann_json momenta_strict_json)
target_compile_definitions(momenta_codegen_lib PUBLIC
  MOMENTA_VERSION="${PROJECT_VERSION}")
momenta_tool_flags(momenta_codegen_lib)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(momenta-codegen src/main.cpp)
  target_link_libraries(momenta-codegen PRIVATE momenta_codegen_lib)
  momenta_tool_flags(momenta-codegen)
endif()

# momenta.dbc -> protocol/include/momenta/protocol/generated_codec.h (the CAN codec);
# reuses tools/dbc's reader (momenta_dbc), so only with the tools.
if(MOMENTA_BUILD_TOOLS AND EXISTS ${PROJECT_SOURCE_DIR}/tools/dbc/CMakeLists.txt)
  add_executable(momenta-can-codegen src/can_codec_main.cpp src/can_codec.cpp)
  target_link_libraries(momenta-can-codegen PRIVATE momenta_codegen_lib momenta_dbc)
  momenta_tool_flags(momenta-can-codegen)
endif()
