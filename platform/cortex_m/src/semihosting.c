/* Semihosting calls (include/momenta/platform/cortex_m/semihosting.h). */
#include <momenta/platform/cortex_m/semihosting.h>

#include <stdint.h>

/* Operation numbers and the exit reason (Arm semihosting specification v2). */
enum {
  kSysWrite0 = 0x04,
  kSysExit = 0x18,
  kSysExitExtended = 0x20,
  kAdpStoppedApplicationExit = 0x20026,
};

static uintptr_t semihosting_call(uintptr_t operation, uintptr_t argument) {
  register uintptr_t r0 __asm__("r0") = operation;
  register uintptr_t r1 __asm__("r1") = argument;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void momenta_semihosting_write(const char* text) { (void)semihosting_call(kSysWrite0, (uintptr_t)text); }

void momenta_semihosting_exit(int status) {
  /* SYS_EXIT_EXTENDED carries the status; SYS_EXIT (AArch32 takes only a reason) is the
   * fallback for a host without the extension: then any failure still exits non-zero. */
  const uintptr_t block[2] = {kAdpStoppedApplicationExit, (uintptr_t)status};
  (void)semihosting_call(kSysExitExtended, (uintptr_t)block);
  (void)semihosting_call(kSysExit, status == 0 ? kAdpStoppedApplicationExit : 0u);
  for (;;) {
  }
}
