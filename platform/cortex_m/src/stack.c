/* Stack painting and high-water mark (include/momenta/platform/cortex_m/stack.h). */
#include <momenta/platform/cortex_m/stack.h>

extern uint32_t __stack_bottom;
extern uint32_t __stack_top;

/* Not a plausible stack value (odd, not a Thumb return address into flash or RAM). */
static const uint32_t kStackPaint = 0xC5AC5AC5u;

/* Called by Reset_Handler before main(): paints from the bottom of the reserve up to
 * 64 bytes below the current stack pointer (the words in use by the caller are kept). */
void momenta_stack_paint(void);
void momenta_stack_paint(void) {
  uint32_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  volatile uint32_t* word = &__stack_bottom;
  volatile uint32_t* const limit = (volatile uint32_t*)(uintptr_t)(sp - 64u);
  while (word < limit) *word++ = kStackPaint;
}

uint32_t momenta_stack_peak_bytes(void) {
  const volatile uint32_t* word = &__stack_bottom;
  const volatile uint32_t* const top = &__stack_top;
  while (word < top && *word == kStackPaint) ++word;
  return (uint32_t)((uintptr_t)top - (uintptr_t)word);
}

uint32_t momenta_stack_reserve_bytes(void) {
  return (uint32_t)((uintptr_t)&__stack_top - (uintptr_t)&__stack_bottom);
}
