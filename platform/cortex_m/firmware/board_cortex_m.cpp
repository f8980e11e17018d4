// Board of the firmware image on Cortex-M (board.h): console = semihosting, cycle ticks =
// SysTick (platform/cortex_m/include/momenta/platform/cortex_m/systick.h), stack peak =
// the painted stack's high-water mark (stack.h).
#include "board.h"

#include <momenta/platform/cortex_m/semihosting.h>
#include <momenta/platform/cortex_m/stack.h>
#include <momenta/platform/cortex_m/systick.h>

namespace {
std::uint32_t g_cycle_start = 0;
std::uint32_t g_cycle_ticks = 0;
volatile std::uint32_t g_marker = 0;  // keeps the markers distinct (no identical-code folding)
}  // namespace

extern "C" __attribute__((noinline, used)) void momenta_fw_cycle_begin() {
  g_marker = 1u;
  g_cycle_start = momenta_systick_now();
}

extern "C" __attribute__((noinline, used)) void momenta_fw_stage_mark() { g_marker = 3u; }

extern "C" __attribute__((noinline, used)) void momenta_fw_cycle_end() {
  g_cycle_ticks = momenta_systick_elapsed(g_cycle_start, momenta_systick_now());
  g_marker = 2u;
}

namespace momenta {
namespace firmware {
namespace board {

void init() { momenta_systick_start(); }
void write(const char* text) { momenta_semihosting_write(text); }
std::int64_t last_cycle_ticks() { return g_cycle_ticks; }
std::int64_t stack_peak_bytes() { return momenta_stack_peak_bytes(); }
std::int64_t stack_reserve_bytes() { return momenta_stack_reserve_bytes(); }
bool scripted_rejects() { return true; }

}  // namespace board
}  // namespace firmware
}  // namespace momenta
