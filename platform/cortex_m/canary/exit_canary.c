/* Proves that main's return value reaches the simulator's exit status (src/startup.c,
 * semihosting SYS_EXIT_EXTENDED): must exit 42 (tools/firmware/run_firmware.sh). */
int main(void);
int main(void) { return 42; }
