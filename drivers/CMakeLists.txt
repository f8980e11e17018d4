# drivers/: the CAN message catalogue and the CAN drivers (drivers/README.md).
# Each folder decides itself whether it applies to this build.
foreach(part catalogue fake loopback socketcan)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
