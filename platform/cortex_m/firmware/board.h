// Momenta firmware — what the firmware image needs from the machine it runs on. Two
// implementations: board_cortex_m.cpp (semihosting, SysTick; qemu-system-arm) and
// tools/firmware/host_board.cpp (stdout; the host reference build).
#pragma once

#include <cstdint>

// Executed once at the start and once at the end of every control cycle. Not inlined and
// distinct (each writes its own value), so their addresses in the ELF mark the cycle for
// the instruction-counting QEMU plugin (tools/firmware/insn_count_plugin.c).
extern "C" void momenta_fw_cycle_begin();
extern "C" void momenta_fw_cycle_end();
// Executed inside the cycle after each pipeline stage (observer, residual, detector,
// isolator; what follows up to momenta_fw_cycle_end is the reports stage): the plugin splits
// the cycle's count at each execution. A call costs a few instructions per stage (the call,
// the store, the return, caller-saved registers around it): tools/firmware/README.md.
extern "C" void momenta_fw_stage_mark();

namespace momenta {
namespace firmware {
namespace board {

void init();
// One complete line (NUL-terminated) to the console.
void write(const char* text);
// Ticks of the last begin/end pair, or -1 where there is no tick source (host).
std::int64_t last_cycle_ticks();
// Peak stack use so far and the size of the reserve [bytes]; -1 where not measured (host).
std::int64_t stack_peak_bytes();
std::int64_t stack_reserve_bytes();
// Apply the scripted rejected samples (scripted_rejects.h): always on the target; on the
// host unless MOMENTA_FIRMWARE_CLEAN_INPUTS=1 (the double reference of the Q31.32 image,
// whose inputs carry none: run_firmware.sh --target cortex-m3).
bool scripted_rejects();

}  // namespace board
}  // namespace firmware
}  // namespace momenta
