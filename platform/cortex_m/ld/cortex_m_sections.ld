/* Output sections shared by every Momenta Cortex-M linker script (the board scripts
 * mps2_an500.ld, mps2_an386.ld and toolchains/target_check/target.ld.in INCLUDE this after
 * their MEMORY block, FLASH and RAM regions and __momenta_stack_size defined).
 * Symbols for src/startup.c: _sidata/_sdata/_edata (.data copy), _sbss/_ebss (.bss clear),
 * __preinit_array_*, __init_array_* (__libc_init_array), __stack_top (initial SP) and
 * __stack_bottom (stack painting, include/momenta/platform/cortex_m/stack.h).
 * No heap section: nothing on the target may allocate (toolchains/target_check/
 * check_elf.cmake). `end` is still provided so that a heap user links -- and is then named
 * by the heap check instead of failing with an obscure undefined symbol. */
ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { . = ALIGN(4); KEEP(*(.isr_vector)) } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .preinit_array :
  {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array))
    PROVIDE_HIDDEN(__preinit_array_end = .);
  } > FLASH
  .init_array :
  {
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
  } > FLASH
  .fini_array :
  {
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > FLASH

  _sidata = LOADADDR(.data);
  .data : { . = ALIGN(4); _sdata = .; *(.data .data.*) . = ALIGN(4); _edata = .; } > RAM AT > FLASH

  .bss (NOLOAD) : { . = ALIGN(4); _sbss = .; *(.bss .bss.*) *(COMMON) . = ALIGN(4); _ebss = .; } > RAM
  PROVIDE(end = _ebss);
  PROVIDE(_end = _ebss);

  .stack (NOLOAD) : { . = ALIGN(8); __stack_bottom = .; . = . + __momenta_stack_size; . = ALIGN(8); __stack_top = .; } > RAM
}
