# platform/controller/: the controller node (ControllerNode, MCU-usable, header-only), above
# hal/ + protocol/ + core/; include prefix momenta/platform/controller/. README.md. The
# simulated joint drives (SilDrivesNode, host only) are in sim/drives.
add_library(momenta_controller_node INTERFACE)
target_include_directories(momenta_controller_node INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(momenta_controller_node INTERFACE momenta_core momenta_platform_hal momenta_can_catalogue)

# Compile-only: the node for every shipped robot under the product flags (no exceptions,
# no RTTI, -Wshadow -Werror), so the MCU build cannot be broken by a host-only habit.
add_library(momenta_controller_node_product_check OBJECT src/product_check.cpp)
target_link_libraries(momenta_controller_node_product_check PRIVATE momenta_controller_node
                      momenta_robot_panda momenta_robot_ur5 momenta_robot_planar2r)
momenta_product_flags(momenta_controller_node_product_check)
target_compile_options(momenta_controller_node_product_check PRIVATE -Wconversion)

