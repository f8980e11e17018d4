# drivers/socketcan: Linux raw-socket CanPort (host/Linux builds only).
if(MOMENTA_TARGET_ONLY OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
add_library(momenta_can_socketcan STATIC src/socketcan_port.cpp)
target_include_directories(momenta_can_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(momenta_can_socketcan PUBLIC momenta_platform_hal)
momenta_product_flags(momenta_can_socketcan)
