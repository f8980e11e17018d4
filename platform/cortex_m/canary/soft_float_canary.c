/* Proves that the no-soft-float check of the Cortex-M3 image is not blind
 * (toolchains/target_check/check_elf.cmake, EXPECT_SOFT_FLOAT): on a core without FPU a float
 * and a double multiply of values the compiler cannot see must link __aeabi_fmul and
 * __aeabi_dmul. Built and checked only, never run. */
volatile float g_f = 1.5f;
volatile double g_d = 2.5;
int main(void);
int main(void) {
  const float f = g_f * g_f;
  const double d = g_d * g_d;
  return (f > 2.0f) + (d > 6.0);
}
