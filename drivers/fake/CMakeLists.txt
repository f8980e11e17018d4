# drivers/fake: scriptable fake CanPort (header-only; host and MCU builds).
add_library(momenta_can_fake INTERFACE)
target_include_directories(momenta_can_fake INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(momenta_can_fake INTERFACE momenta_platform_hal)

