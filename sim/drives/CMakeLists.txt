# sim/drives: SilDrivesNode<Robot>, the SIL plant behind simulated joint drives that speak the
# CAN catalogue (the other end of the controller node's bus). Host only, header-only.
add_library(momenta_sil_drives INTERFACE)
target_include_directories(momenta_sil_drives INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(momenta_sil_drives INTERFACE momenta_controller_node momenta_sil_plant)
