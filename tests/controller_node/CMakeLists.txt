# tests/controller_node/: ControllerNode on the fake and loopback drivers (README.md).
if(NOT TARGET momenta_sil_drives)
  return()
endif()
momenta_add_cpputest(test_controller_node
  SOURCES test_node_faults.cpp test_node_config.cpp test_closed_loop.cpp test_node_thresholds.cpp test_node_hostile.cpp
          test_fault_supervisor.cpp test_node_parts.cpp
  LIBS momenta_controller_node momenta_sil_drives momenta_can_fake momenta_can_loopback momenta_robot_panda
       momenta_thresholds_file
  LABELS controller_node)
# momenta-controller --thresholds (tools/can/src/node_thresholds.h), tested in-process
target_include_directories(test_controller_node PRIVATE ${PROJECT_SOURCE_DIR}/tools/can/src)
