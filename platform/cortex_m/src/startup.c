/* Momenta Cortex-M startup: vector table, reset handler, fault handlers. Shared by every
 * bare-metal program of the project (the firmware image, toolchains/target_check).
 *
 * Reset (Armv7-M ARM B1.5.5): the core loads SP from vector 0 and jumps to vector 1 with
 * the FPU disabled and RAM undefined. Reset_Handler therefore, in this order:
 *   1. points VTOR at this table (it may not sit at address 0 on a real part);
 *   2. enables CP10/CP11 in CPACR (full access) and the MemManage/BusFault/UsageFault
 *      exceptions (SHCSR), and synchronises (DSB/ISB) BEFORE any
 *      floating-point instruction: the compiler may use VFP registers anywhere in C code
 *      that follows, including the copy loops (Armv7-M ARM B3.2.20);
 *   3. copies .data from its load address in flash, clears .bss (linker symbols from
 *      ld/cortex_m_sections.ld);
 *   4. paints the unused stack reserve (src/stack.c: high-water mark), runs static constructors (__libc_init_array: preinit_array, _init, init_array);
 *   5. calls main() and hands its return value to the simulator as the exit code
 *      (semihosting; on a part without a debugger returning from main is a bug anyway).
 *
 * Faults (HardFault, MemManage, BusFault, UsageFault) print the exception, the stacked PC,
 * LR and xPSR and the fault status registers over semihosting and exit with status
 * 100 + exception number (103 HardFault, 104 MemManage, 105 BusFault, 106 UsageFault);
 * any other exception or interrupt (none is enabled) prints "unexpected exception <n>"
 * and exits with 100 + n. So a crash is never silent and never looks like success. */
#include <momenta/platform/cortex_m/semihosting.h>

#include <stdint.h>

extern uint32_t __stack_top;
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
extern void __libc_init_array(void);
void momenta_stack_paint(void); /* src/stack.c */
int main(void);

void Reset_Handler(void) __attribute__((noreturn));
void Default_Handler(void) __attribute__((noreturn));
void HardFault_Handler(void) __attribute__((naked, noreturn));
void MemManage_Handler(void) __attribute__((naked, noreturn));
void BusFault_Handler(void) __attribute__((naked, noreturn));
void UsageFault_Handler(void) __attribute__((naked, noreturn));
void momenta_fault_report(const uint32_t* frame, uint32_t exception) __attribute__((noreturn, used));

/* newlib's __libc_init_array calls _init() between the two arrays; it normally comes from
 * crti.o, which -nostartfiles leaves out. Nothing to do here: C++ constructors sit in
 * .init_array. */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}

#define MOMENTA_REG(address) (*(volatile uint32_t*)(address))
#define MOMENTA_SCB_VTOR MOMENTA_REG(0xE000ED08u)
#define MOMENTA_SCB_CPACR MOMENTA_REG(0xE000ED88u)
#define MOMENTA_SCB_SHCSR MOMENTA_REG(0xE000ED24u)
#define MOMENTA_SCB_CFSR MOMENTA_REG(0xE000ED28u)
#define MOMENTA_SCB_HFSR MOMENTA_REG(0xE000ED2Cu)
#define MOMENTA_SCB_MMFAR MOMENTA_REG(0xE000ED34u)
#define MOMENTA_SCB_BFAR MOMENTA_REG(0xE000ED38u)

typedef void (*VectorEntry)(void);
extern const VectorEntry g_vector_table[];

void Reset_Handler(void) {
  MOMENTA_SCB_VTOR = (uint32_t)(uintptr_t)g_vector_table;
  MOMENTA_SCB_CPACR |= 0xFu << 20; /* CP10, CP11: full access */
  /* MemManage, BusFault and UsageFault as their own exceptions (SHCSR bits 16-18) rather
   * than escalated to HardFault, so the report names the fault class. */
  MOMENTA_SCB_SHCSR |= 0x7u << 16;
  __asm__ volatile("dsb\n\tisb" ::: "memory");

  const uint32_t* src = &_sidata;
  for (uint32_t* dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0u;
  momenta_stack_paint(); /* after .bss: the reserve is its own NOLOAD section */
  __libc_init_array();

  momenta_semihosting_exit(main());
}

/* "0x" + 8 hex digits into out (11 bytes with the NUL). */
static void hex32(uint32_t value, char* out) {
  static const char kDigits[] = "0123456789abcdef";
  out[0] = '0';
  out[1] = 'x';
  for (int i = 0; i < 8; ++i) out[2 + i] = kDigits[(value >> (28 - 4 * i)) & 0xFu];
  out[10] = '\0';
}

static void write_field(const char* name, uint32_t value) {
  char text[11];
  hex32(value, text);
  momenta_semihosting_write(name);
  momenta_semihosting_write(text);
}

static const char* exception_name(uint32_t exception) {
  switch (exception) {
    case 2: return "NMI";
    case 3: return "HardFault";
    case 4: return "MemManage";
    case 5: return "BusFault";
    case 6: return "UsageFault";
    case 11: return "SVCall";
    case 14: return "PendSV";
    case 15: return "SysTick";
    default: return "IRQ";
  }
}

/* frame: the 8 words the core stacked on entry (r0-r3, r12, lr, pc, xpsr). */
void momenta_fault_report(const uint32_t* frame, uint32_t exception) {
  momenta_semihosting_write("\nFAULT ");
  momenta_semihosting_write(exception_name(exception));
  write_field(" exception=", exception);
  write_field(" pc=", frame[6]);
  write_field(" lr=", frame[5]);
  write_field(" xpsr=", frame[7]);
  write_field(" cfsr=", MOMENTA_SCB_CFSR);
  write_field(" hfsr=", MOMENTA_SCB_HFSR);
  write_field(" mmfar=", MOMENTA_SCB_MMFAR);
  write_field(" bfar=", MOMENTA_SCB_BFAR);
  momenta_semihosting_write("\n");
  momenta_semihosting_exit(100 + (int)exception);
}

/* The fault handlers find the stacked frame on MSP or PSP (EXC_RETURN bit 2 in LR) and
 * pass it on; naked: no prologue may touch the stack of a possibly corrupt context. */
#define MOMENTA_FAULT_HANDLER(name, number)                  \
  void name(void) {                                          \
    __asm__ volatile("tst lr, #4\n\t"                        \
                     "ite eq\n\t"                            \
                     "mrseq r0, msp\n\t"                     \
                     "mrsne r0, psp\n\t"                     \
                     "movs r1, #" #number "\n\t"             \
                     "b momenta_fault_report\n\t");          \
  }
MOMENTA_FAULT_HANDLER(HardFault_Handler, 3)
MOMENTA_FAULT_HANDLER(MemManage_Handler, 4)
MOMENTA_FAULT_HANDLER(BusFault_Handler, 5)
MOMENTA_FAULT_HANDLER(UsageFault_Handler, 6)

/* Anything else: nothing is enabled, so any other exception is a bug. */
void Default_Handler(void) {
  uint32_t ipsr;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  momenta_semihosting_write("\nFAULT unexpected exception ");
  write_field("", ipsr & 0x1FFu);
  momenta_semihosting_write("\n");
  momenta_semihosting_exit(100 + (int)(ipsr & 0x1FFu));
}

/* 16 system vectors + 48 external interrupts (the MPS2 FPGA images use fewer than 48);
 * every unused entry reports itself instead of jumping to address 0. */
#define MOMENTA_IRQ8                                                                     \
  Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,   \
      Default_Handler, Default_Handler, Default_Handler
__attribute__((section(".isr_vector"), used)) const VectorEntry g_vector_table[16 + 48] = {
    (VectorEntry)(uintptr_t)&__stack_top, /* initial main stack pointer */
    Reset_Handler,
    Default_Handler,    /* NMI */
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    0, 0, 0, 0,         /* reserved */
    Default_Handler,    /* SVCall */
    Default_Handler,    /* DebugMonitor */
    0,                  /* reserved */
    Default_Handler,    /* PendSV */
    Default_Handler,    /* SysTick (its interrupt is never enabled) */
    MOMENTA_IRQ8, MOMENTA_IRQ8, MOMENTA_IRQ8, MOMENTA_IRQ8, MOMENTA_IRQ8, MOMENTA_IRQ8,
};
