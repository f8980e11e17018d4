/* Momenta Cortex-M — stack high-water mark. The reset handler (src/startup.c) fills the
 * unused part of the stack reserve with a pattern before main(); the deepest word no
 * longer holding the pattern is the peak stack use so far. Measured, not estimated: it
 * includes every call path actually taken (the -fstack-usage frames only bound single
 * functions). The reserve's size is __momenta_stack_size in the linker script. */
#ifndef MOMENTA_PLATFORM_CORTEX_M_STACK_H
#define MOMENTA_PLATFORM_CORTEX_M_STACK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bytes of the stack reserve used so far (peak). Cannot fail; O(unused reserve). */
uint32_t momenta_stack_peak_bytes(void);
/* Size of the stack reserve in bytes. */
uint32_t momenta_stack_reserve_bytes(void);

#ifdef __cplusplus
}
#endif

#endif
