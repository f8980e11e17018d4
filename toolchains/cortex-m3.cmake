# Cortex-M3 without any FPU (e.g. STM32F2, LPC17xx; joint-drive boards): the collision cycle
# runs in Q31.32 fixed point (core/include/momenta/fixed_point.h), no floating point at all
# in the per-cycle path (the image's ELF check forbids software float and double helpers).
# Preset: cmake --preset cortex-m3; the firmware image runs on qemu-system-arm -M mps2-an385
# (tools/firmware/run_firmware.sh --target cortex-m3).
set(MOMENTA_TARGET_NAME cortex-m3)
set(MOMENTA_TARGET_CPU_FLAGS "-mcpu=cortex-m3 -mfloat-abi=soft -mthumb")
set(MOMENTA_TARGET_SCALAR momenta::Q31_32)
# Memory budget of a typical part (STM32F207-class): the link fails if an ELF does not fit.
set(MOMENTA_TARGET_FLASH_ORIGIN 0x08000000)
set(MOMENTA_TARGET_FLASH_SIZE 1024K)
set(MOMENTA_TARGET_RAM_ORIGIN 0x20000000)
set(MOMENTA_TARGET_RAM_SIZE 128K)
set(MOMENTA_TARGET_STACK_SIZE 16K)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi.cmake)
