# tests/vm/: SocketCAN inside a QEMU VM (tools/vm/; README.md here). The host kernel has no
# CAN, so these tests boot Debian's stock kernel with vcan under TCG emulation.
#   vm_image    fixture: tools/vm/build_image.sh (cached: rebuilt only when the Debian
#               package versions or the scripts change)
#   vm_can      ONE boot: (a) smoke check of vcan0 (FD) / vcan1 (classic) with
#               candump/cansend, (b) the SocketCAN contract test of tests/can_drivers
#               (static binary) on vcan0 + vcan1, or an explicit SKIPPED line when that
#               target does not exist
#   vm_harness  tools/vm/run.sh's own failure paths: usage errors, the driver's code passed
#               out, a VM that ends without the marker, a timeout (three short boots)
# All carry the label vm (ctest -L vm).
find_program(MOMENTA_QEMU_SYSTEM_X86 qemu-system-x86_64)
if(NOT MOMENTA_QEMU_SYSTEM_X86)
  message(WARNING
    "\n*** tests/vm: qemu-system-x86_64 NOT FOUND: the VM tests (SocketCAN on vcan, label vm) "
    "are NOT configured. Install the Debian packages qemu-system-x86 and cpio, then "
    "reconfigure. ***\n")
  return()
endif()

set(MOMENTA_VM_IMAGE_DIR ${CMAKE_BINARY_DIR}/vm-image CACHE PATH
    "Where tools/vm/build_image.sh keeps the test VM's image (kernel, initrd, .deb cache)")
set(vm_tools ${PROJECT_SOURCE_DIR}/tools/vm)
set(guest ${CMAKE_CURRENT_SOURCE_DIR}/guest)

add_test(NAME vm_image COMMAND ${vm_tools}/build_image.sh ${MOMENTA_VM_IMAGE_DIR})
# COST: the setup of ~60 s of VM tests (vm_can, vm_harness, can_vm_loop) starts early
set_tests_properties(vm_image PROPERTIES FIXTURES_SETUP vm_image LABELS vm TIMEOUT 600 COST 90)

set(vm_can_files ${guest}/run.sh ${guest}/can_smoke.sh)
if(TARGET momenta-can-contract-socketcan-static)
  list(APPEND vm_can_files $<TARGET_FILE:momenta-can-contract-socketcan-static>)
  message(STATUS "tests/vm: vm_can runs the SocketCAN contract test in the VM")
else()
  message(STATUS "tests/vm: no target momenta-can-contract-socketcan-static (tests/can_drivers): "
                 "vm_can runs the smoke check only and says SKIPPED for the contract test")
endif()
add_test(NAME vm_can
  COMMAND ${vm_tools}/run.sh --image ${MOMENTA_VM_IMAGE_DIR} --timeout 240
          --log ${CMAKE_CURRENT_BINARY_DIR}/vm_can.console.log -- ${vm_can_files})
set_tests_properties(vm_can PROPERTIES FIXTURES_REQUIRED vm_image LABELS vm TIMEOUT 300)

add_test(NAME vm_harness
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/harness_selftest.sh ${vm_tools}/run.sh ${MOMENTA_VM_IMAGE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/harness)
set_tests_properties(vm_harness PROPERTIES FIXTURES_REQUIRED vm_image LABELS vm TIMEOUT 300)
