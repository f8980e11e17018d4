# platform/: the implementations of hal/ (Linux, bare-metal Cortex-M) and the controller
# node above hal/ + protocol/ + core/ (platform/README.md). The HAL interfaces are in hal/.

# Each implementation folder decides itself whether it applies to this build
# (host: linux; bare-metal cross builds: cortex_m; every build: controller).
foreach(part linux cortex_m controller)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
