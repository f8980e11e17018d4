// Board of the firmware image on the host (platform/cortex_m/firmware/board.h): console =
// stdout, no tick source, no stack measurement. Used by the host reference build of the same firmware source.
#include "board.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

extern "C" void momenta_fw_cycle_begin() {}
extern "C" void momenta_fw_cycle_end() {}
extern "C" void momenta_fw_stage_mark() {}

namespace momenta {
namespace firmware {
namespace board {

void init() {}
void write(const char* text) { std::fputs(text, stdout); }
std::int64_t last_cycle_ticks() { return -1; }
std::int64_t stack_peak_bytes() { return -1; }
std::int64_t stack_reserve_bytes() { return -1; }
bool scripted_rejects() {
  const char* clean = std::getenv("MOMENTA_FIRMWARE_CLEAN_INPUTS");
  return clean == nullptr || std::strcmp(clean, "1") != 0;
}

}  // namespace board
}  // namespace firmware
}  // namespace momenta
