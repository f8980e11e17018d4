# tools/firmware (host): what ./momenta firmware needs besides the cross build
# (README.md): the input generator, the host reference build of the firmware source, the
# output comparer and the QEMU instruction-counting plugin.
set(fw_src ${PROJECT_SOURCE_DIR}/platform/cortex_m/firmware)

add_executable(momenta-firmware-inputs generate_inputs.cpp)
target_link_libraries(momenta-firmware-inputs PRIVATE momenta_core momenta_robot_default Eigen3::Eigen)
momenta_tool_flags(momenta-firmware-inputs)

# The scripted inputs, generated at build time; the cross build of the image reads the
# same file (run_firmware.sh passes its path as MOMENTA_FIRMWARE_INPUTS).
set(inputs_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(inputs ${inputs_dir}/momenta_firmware_inputs.h)
# A robot from any URDF (MOMENTA_EXTRA_ROBOT as the default robot: run_firmware.sh --urdf): the
# contact force is chosen for that robot (generate_inputs.cpp --force auto); the shipped
# default keeps its fixed force.
set(inputs_force)
if(MOMENTA_EXTRA_ROBOT AND MOMENTA_DEFAULT_ROBOT STREQUAL MOMENTA_EXTRA_ROBOT)
  set(inputs_force --force auto)
endif()
add_custom_command(OUTPUT ${inputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${inputs_dir}
  COMMAND momenta-firmware-inputs --out ${inputs} ${inputs_force}
  DEPENDS momenta-firmware-inputs
  COMMENT "firmware: generating the scripted inputs"
  VERBATIM)
add_custom_target(momenta_firmware_inputs ALL DEPENDS ${inputs})

# The host reference: the firmware's own main and cycle, console on stdout. Built like the
# image for bit-exact comparison: no FMA contraction, and no Eigen SIMD (the Cortex-M
# builds have none; vectorised reductions would sum in another order).
# momenta-firmware-host-<scalar>[-velocity]: -velocity is the velocity-given image's
# reference (MOMENTA_FIRMWARE_VELOCITY_GIVEN=1, platform/cortex_m/firmware/momenta_cycle.h).
# q31_32: the Cortex-M3 image's cycle in Q31.32 (momenta::Q31_32): integer arithmetic, so the
# target must equal it bit for bit.
foreach(variant double float q31_32 double-velocity float-velocity)
  string(REPLACE "-velocity" "" scalar ${variant})
  if(scalar STREQUAL "q31_32")
    set(scalar momenta::Q31_32)
  endif()
  if(variant MATCHES "-velocity$")
    set(velocity_given 1)
  else()
    set(velocity_given 0)
  endif()
  set(name momenta-firmware-host-${variant})
  add_executable(${name} ${fw_src}/firmware_main.cpp host_board.cpp ${inputs})
  target_include_directories(${name} PRIVATE ${fw_src} ${inputs_dir})
  target_link_libraries(${name} PRIVATE momenta_core momenta_robot_default)
  target_compile_definitions(${name} PRIVATE MOMENTA_ROBOT=${MOMENTA_DEFAULT_ROBOT}
    "MOMENTA_ROBOT_HEADER=<momenta/robots/${MOMENTA_DEFAULT_ROBOT}.h>" MOMENTA_SCALAR=${scalar}
    MOMENTA_FIRMWARE_VELOCITY_GIVEN=${velocity_given} EIGEN_DONT_VECTORIZE)
  target_compile_options(${name} PRIVATE -ffp-contract=off)
  momenta_product_flags(${name})
endforeach()

# The comparer reads the same inputs header: its tracking reference (generate_inputs.cpp)
# and the scenario's identity, which each run's M and X records must match.
add_executable(momenta-firmware-compare compare.cpp ${inputs})
target_include_directories(momenta-firmware-compare PRIVATE ${inputs_dir} ${fw_src})
target_link_libraries(momenta-firmware-compare PRIVATE momenta_core)  # faults.h (scripted_rejects.h)
momenta_tool_flags(momenta-firmware-compare)

# The Q31.32 image's error budget against the double run (fixed_point_budget.cpp): the
# generator's expression graph rebuilt from the URDF, a running error analysis per cycle.
add_executable(momenta-firmware-budget fixed_point_budget.cpp ${inputs})
target_include_directories(momenta-firmware-budget PRIVATE ${inputs_dir})
target_link_libraries(momenta-firmware-budget PRIVATE momenta_codegen_lib)
momenta_tool_flags(momenta-firmware-budget)

# QEMU TCG plugin (C, no QEMU or glib headers needed).
add_library(momenta-qemu-insn MODULE insn_count_plugin.c)
target_compile_options(momenta-qemu-insn PRIVATE -Wall -Wextra -Werror -fvisibility=hidden)

# The same count per vCPU, for the dual-core image (insn_count_percpu_plugin.c).
add_library(momenta-qemu-insn-percpu MODULE insn_count_percpu_plugin.c)
target_compile_options(momenta-qemu-insn-percpu PRIVATE -Wall -Wextra -Werror -fvisibility=hidden)
