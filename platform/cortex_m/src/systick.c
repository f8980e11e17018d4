/* SysTick tick source (include/momenta/platform/cortex_m/systick.h). Registers: Armv7-M
 * ARM B3.3 (SYST_CSR 0xE000E010, SYST_RVR 0xE000E014, SYST_CVR 0xE000E018). */
#include <momenta/platform/cortex_m/systick.h>

#define MOMENTA_SYST_CSR (*(volatile uint32_t*)0xE000E010u)
#define MOMENTA_SYST_RVR (*(volatile uint32_t*)0xE000E014u)
#define MOMENTA_SYST_CVR (*(volatile uint32_t*)0xE000E018u)

enum {
  kSysTickEnable = 1u << 0,
  kSysTickProcessorClock = 1u << 2, /* CLKSOURCE = processor clock; TICKINT (bit 1) off */
  kSysTickMask = 0x00FFFFFFu,
};

void momenta_systick_start(void) {
  MOMENTA_SYST_CSR = 0u;
  MOMENTA_SYST_RVR = kSysTickMask;
  MOMENTA_SYST_CVR = 0u; /* any write clears the counter; it reloads on the next tick */
  MOMENTA_SYST_CSR = kSysTickEnable | kSysTickProcessorClock;
}

uint32_t momenta_systick_now(void) { return MOMENTA_SYST_CVR & kSysTickMask; }

uint32_t momenta_systick_elapsed(uint32_t earlier, uint32_t later) {
  return (earlier - later) & kSysTickMask; /* a down counter */
}
