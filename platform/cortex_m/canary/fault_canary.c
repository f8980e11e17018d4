/* Proves the fault path of src/startup.c: executes a permanently undefined instruction
 * (UDF), which must end in the UsageFault handler's report ("FAULT UsageFault ...") and
 * exit status 106 (tools/firmware/run_firmware.sh checks both). Not product code. */
int main(void);
int main(void) {
  __asm__ volatile("udf #0");
  return 0; /* not reached */
}
