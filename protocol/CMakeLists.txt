# protocol/: the CAN message catalogue (momenta.dbc) and its header-only C++ codec
# (include/momenta/protocol/catalogue.h): messages, config protocol, sequence handling, platform
# fault bits. Above hal/ and core/, below the controller node. Namespace momenta::can kept.
# Product code: builds for host and cross targets alike.
add_library(momenta_can_catalogue INTERFACE)
target_include_directories(momenta_can_catalogue INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                 $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(momenta_can_catalogue INTERFACE momenta_core momenta_platform_hal)
# Where tools and tests find the catalogue file.
set(MOMENTA_CAN_DBC ${CMAKE_CURRENT_SOURCE_DIR}/momenta.dbc CACHE INTERNAL "the Momenta CAN catalogue (DBC)")
