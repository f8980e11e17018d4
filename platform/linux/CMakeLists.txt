# platform/linux: Linux implementations of the HAL (CLOCK_MONOTONIC clock, absolute-deadline
# sleeper, RT thread set-up, watchdog thread). Host/Linux builds only.
if(MOMENTA_TARGET_ONLY OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
find_package(Threads REQUIRED)
add_library(momenta_platform_linux STATIC src/linux_clock.cpp src/realtime.cpp src/threads.cpp)
target_include_directories(momenta_platform_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(momenta_platform_linux PUBLIC momenta_platform_hal Threads::Threads)
momenta_product_flags(momenta_platform_linux)

# Loop timing on this machine: ./momenta timing (tools/can, momenta-can-timing), the one timing tool.
