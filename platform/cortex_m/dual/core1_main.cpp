// Momenta dual-core firmware, core 1 (README.md): the supervisor -- the collision pipeline
// in float on the core with the FPU. Per new sample from core 0: the firmware cycle
// (momenta_cycle.h: CollisionPipeline::step; observer, residual, detector, isolator), the
// report to core 0, a kick of the watchdog core 0 checks. While it waits, it checks core 0's
// watchdog; a trip asserts safe torque off (g_shared.sto: on a board the line that cuts the
// drives' enable), prints the event and ends the run (the stalled controller cannot).
#include "board.h"
#include "dual_image.h"

#include <momenta/protocol/platform_faults.h>
#include <momenta/platform/cortex_m/semihosting.h>
#include <momenta/platform/cortex_m/stack.h>

#include <atomic>
#include <cstdint>

namespace {
using namespace momenta::dual;

momenta::firmware::Cycle<Robot, S> g_cycle;
Record g_record;
momenta::firmware::LineWriter g_line;
std::atomic<std::uint32_t> g_marker{0};
}  // namespace

// board.h markers: the per-vCPU plugin counts core 1's passes between them.
extern "C" __attribute__((noinline, used)) void momenta_fw_cycle_begin() { g_marker.store(1u, std::memory_order_relaxed); }
extern "C" __attribute__((noinline, used)) void momenta_fw_stage_mark() { g_marker.store(3u, std::memory_order_relaxed); }
extern "C" __attribute__((noinline, used)) void momenta_fw_cycle_end() { g_marker.store(2u, std::memory_order_relaxed); }

// Returns only when core 0's watchdog trips: src/startup.c hands the value to QEMU as the
// exit status (0 when the run was meant to stall core 0, 1 otherwise).
int main() {
  SharedBlock& shared = shared_block();
  const Mode mode = static_cast<Mode>(shared.mode.load(std::memory_order_acquire));
  SampleMessage sample{};
  std::uint32_t number = 0;
  bool started = false, stack_reported = false;
  for (;;) {
    const momenta::platform::MailboxRead got = shared.samples.read(sample, number);
    const std::uint32_t read_ticks = now_ticks();
    if (got != momenta::platform::MailboxRead::kNew) {
      if (shared.run_over.load(std::memory_order_acquire) != 0u) {
        if (!stack_reported) {
          shared.core1_stack_reserve.store(momenta_stack_reserve_bytes(), std::memory_order_relaxed);
          shared.core1_stack_peak.store(momenta_stack_peak_bytes(), std::memory_order_release);
          stack_reported = true;
        }
      } else if (started && shared.controller_dog.check(ticks_to_ns(read_ticks)) ==
                                momenta::platform::WatchdogVerdict::kTripped) {
        shared.sto.store(1u, std::memory_order_release);
        g_line.clear();
        g_line.put("D watchdog core1 controller-stalled last_sample ");
        g_line.put_int(sample.k);
        g_line.put(" detected_ticks ");
        g_line.put_int(read_ticks);
        g_line.put(" reaction safe-torque-off faults ");
        g_line.put_hex(momenta::fault::kWatchdog, 8);
        g_line.put_char('\n');
        momenta_semihosting_write(g_line.c_str());
        return mode == Mode::kStallController ? 0 : 1;
      }
      relax();
      continue;
    }
    if (mode == Mode::kStallSupervisor && sample.k == kStallSample) {
      for (;;) relax();  // the stall under test: never reads or reports again
    }
    Vector q, tau;
    sample_vectors(sample, q, tau);
    if (!started) {
      momenta::FaultWord faults;
      if (!g_cycle.start(q, tau, inputs::kDtFloat, faults)) {
        momenta_semihosting_write("ERROR core 1: the pipeline did not start (configuration or first sample invalid)\n");
        return 1;
      }
      started = true;
      shared.controller_dog.arm(ticks_to_ns(read_ticks), kWatchdogTimeoutNs);
      continue;
    }
    momenta_fw_cycle_begin();
    g_cycle.step(sample.k, q, tau, g_record);
    ReportMessage report{};
    record_to_report(g_record, report);
    report.sample_latency_ticks = read_ticks - sample.published_ticks;
    report.published_ticks = now_ticks();
    shared.reports.publish(report);
    momenta_fw_cycle_end();
    shared.supervisor_dog.kick();
    relax();
  }
}
