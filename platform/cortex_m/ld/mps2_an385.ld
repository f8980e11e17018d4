/* qemu-system-arm -M mps2-an385: Cortex-M3 (no FPU), the board of the cortex-m3 (Q31.32) firmware image.
 * Memory as QEMU 7.2 models it (hw/arm/mps2.c): 4 MiB at 0x0 (code; the vector table is
 * read from 0 at reset), 4 MiB RAM at 0x20000000. Section layout: cortex_m_sections.ld. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
__momenta_stack_size = 64K;
INCLUDE cortex_m_sections.ld
