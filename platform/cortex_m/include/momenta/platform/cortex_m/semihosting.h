/* Momenta Cortex-M — semihosting: console output and exit status through a debugger or
 * QEMU (`-semihosting`). Arm "Semihosting for AArch32 and AArch64" v2: `bkpt 0xAB` with
 * the operation in r0 and its argument (block) in r1.
 *
 * Only a debug/simulation channel: on a part running without a debugger a semihosting
 * call is an unhandled BKPT (HardFault). Product firmware reports over CAN instead.
 * No heap, no newlib stdio: text goes out a line at a time from a caller's buffer. */
#ifndef MOMENTA_PLATFORM_CORTEX_M_SEMIHOSTING_H
#define MOMENTA_PLATFORM_CORTEX_M_SEMIHOSTING_H

#ifdef __cplusplus
extern "C" {
#endif

/* Writes a NUL-terminated string to the host console (SYS_WRITE0). */
void momenta_semihosting_write(const char* text);

/* Ends the program with `status` as the simulator's exit code (SYS_EXIT_EXTENDED with
 * ADP_Stopped_ApplicationExit: QEMU exits with `status`). Does not return. */
void momenta_semihosting_exit(int status) __attribute__((noreturn));

#ifdef __cplusplus
}
#endif

#endif
