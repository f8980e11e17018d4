// Momenta dual-core firmware (README.md): what the two images share -- the memory block
// both address at the same place (ld/mps2_an521_core0.ld, _core1.ld: the SHARED region at
// 0x38300000), the messages, the shared timer, the watchdog timeout and the test modes.
// Core 0's image is built without floating point (the SSE-200 of the AN521 has no FPU on
// core 0), core 1's with the single-precision FPU: the block holds only integers, floats
// as data and 32-bit atomics, whose layout is the same under both (AAPCS).
#pragma once

#include MOMENTA_ROBOT_HEADER

#include <momenta/hal/spsc_mailbox.h>
#include <momenta/hal/watchdog.h>

#include <atomic>
#include <cstdint>

namespace momenta {
namespace dual {

using Robot = momenta::robots::MOMENTA_ROBOT;
constexpr int N = Robot::kDof;

// ---- messages (whole 32-bit words: the mailbox copies words) ----
struct SampleMessage {
  std::int32_t k;
  std::uint32_t published_ticks;  // shared timer, just before publish()
  float q[N];
  float tau[N];
};
struct ReportMessage {
  std::int32_t k;
  std::int32_t status[4];  // observer, residual, detector, isolator
  std::uint32_t faults;
  std::int32_t level, severity, isolated_body;
  std::uint32_t contact_joints;
  float r[N];
  float qd_hat[N];
  std::uint32_t sample_latency_ticks;  // sample published (core 0) -> read (core 1)
  std::uint32_t published_ticks;
};

enum class Mode : std::uint32_t { kNormal = 0, kStallSupervisor = 1, kStallController = 2 };
constexpr std::int32_t kStallSample = 200;
// Each side declares its peer stalled after 5 control periods without progress (the
// detector's own delay budget is tens of samples: tools/firmware/compare.cpp).
constexpr std::int64_t kWatchdogTimeoutNs = 5 * 1000000LL;

struct SharedBlock {
  platform::SpscMailbox<SampleMessage> samples;  // core 0 -> core 1
  platform::SpscMailbox<ReportMessage> reports;  // core 1 -> core 0
  platform::LoopWatchdog supervisor_dog;         // kicked by core 1, checked by core 0
  platform::LoopWatchdog controller_dog;         // kicked by core 0, checked by core 1
  std::atomic<std::uint32_t> mode{0};
  std::atomic<std::uint32_t> run_over{0};        // core 0 finished: core 1 stops checking
  std::atomic<std::uint32_t> sto{0};             // core 1: safe torque off asserted
  std::atomic<std::uint32_t> core1_stack_peak{0};  // written by core 1 once run_over is set
  std::atomic<std::uint32_t> core1_stack_reserve{0};
};
static_assert(sizeof(SharedBlock) <= 0x10000u, "the shared block must fit the SHARED region of the linker scripts");

}  // namespace dual
}  // namespace momenta

// The SHARED region of both linker scripts (0x38300000): raw memory, so that no image has an
// initialiser for it. Core 0 constructs the block there (placement new) before it starts core
// 1; core 1 only uses it.
extern "C" unsigned char __momenta_shared_start[];

namespace momenta {
namespace dual {
inline SharedBlock& shared_block() { return *reinterpret_cast<SharedBlock*>(__momenta_shared_start); }

// ---- the shared timer: CMSDK APB timer 0 of the SSE-200 (Secure alias 0x50000000), a
// 32-bit down counter on the AN521's 20 MHz main clock (QEMU 7.2 hw/arm/mps2-tz.c), read
// by both cores; started by core 0. Timer 1 (0x50001000) reloads every kQuantumTicks with
// no interrupt: under QEMU's -icount its expiries bound each vCPU's time slice (~1,600
// instructions), so the two vCPUs interleave instead of one running until it yields (on
// silicon both cores run at once and timer 1 is not needed). ----
constexpr std::uint32_t kTimer0 = 0x50000000u;
constexpr std::uint32_t kTimer1 = 0x50001000u;
constexpr std::uint32_t kTimerHz = 20000000u;
constexpr std::uint32_t kQuantumTicks = 1024u;
inline volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
inline void timers_start() {
  reg(kTimer0 + 0x0u) = 0u;           // CTRL: stopped
  reg(kTimer0 + 0x8u) = 0xFFFFFFFFu;  // RELOAD
  reg(kTimer0 + 0x4u) = 0xFFFFFFFFu;  // VALUE
  reg(kTimer0 + 0x0u) = 1u;           // CTRL: enable, no interrupt
  reg(kTimer1 + 0x0u) = 0u;
  reg(kTimer1 + 0x8u) = kQuantumTicks;
  reg(kTimer1 + 0x4u) = kQuantumTicks;
  reg(kTimer1 + 0x0u) = 1u;
}
// Ticks since timers_start() (wraps after 214 s; a run lasts well under one).
inline std::uint32_t now_ticks() { return 0xFFFFFFFFu - reg(kTimer0 + 0x4u); }
inline std::int64_t ticks_to_ns(std::uint32_t ticks) {
  return static_cast<std::int64_t>(ticks) * 1000000000LL / static_cast<std::int64_t>(kTimerHz);
}
// A polling loop's pause: YIELD is a hint (a NOP on silicon); QEMU's round-robin TCG
// switches to the other vCPU on it.
inline void relax() { __asm__ volatile("yield" ::: "memory"); }

}  // namespace dual
}  // namespace momenta
