# hal/: the hardware abstraction every other layer is written against (hal/README.md):
# interfaces (clock, CAN port, loop timer, report sink, watchdog), the CAN frame and error
# types, and the dependency-free building blocks every platform shares (loop runner, SPSC
# mailbox, duration histogram). Header-only, standard library only, every build.
# The target keeps its name (momenta_platform_hal, exported as momenta::platform_hal) so
# installed consumers are not broken by the folder move.
add_library(momenta_platform_hal INTERFACE)
target_include_directories(momenta_platform_hal INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
