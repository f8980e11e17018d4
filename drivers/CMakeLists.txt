# drivers/: the CAN drivers (SocketCAN, fake, loopback), written against hal/ only (drivers/README.md).
# Each folder decides itself whether it applies to this build.
foreach(part fake loopback socketcan)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
