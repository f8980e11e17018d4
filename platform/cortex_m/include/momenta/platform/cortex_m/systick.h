/* Momenta Cortex-M — the tick source: SysTick as a free-running 24-bit down counter on
 * the processor clock (no interrupt). QEMU models no DWT cycle counter, so SysTick is the
 * only architectural timer on both boards; under `qemu-system-arm -icount shift=N` virtual
 * time advances 2^N ns per executed instruction, so SysTick ticks become a deterministic
 * function of the instruction count (QEMU clocks SysTick from the board's 25 MHz SYSCLK on
 * mps2-an386/an500). Elapsed ticks are exact for intervals shorter than 2^24 ticks. */
#ifndef MOMENTA_PLATFORM_CORTEX_M_SYSTICK_H
#define MOMENTA_PLATFORM_CORTEX_M_SYSTICK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Starts SysTick counting down from 0xFFFFFF on the processor clock, interrupt off. */
void momenta_systick_start(void);
/* The current counter value (counts DOWN). */
uint32_t momenta_systick_now(void);
/* Ticks from `earlier` to `later` (two momenta_systick_now() readings), modulo 2^24. */
uint32_t momenta_systick_elapsed(uint32_t earlier, uint32_t later);

#ifdef __cplusplus
}
#endif

#endif
