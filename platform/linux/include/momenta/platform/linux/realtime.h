// Momenta Linux platform — making the calling thread real-time, as far as permitted.
//
// apply_realtime_settings() tries, in order: mlockall(MCL_CURRENT | MCL_FUTURE) (no page
// faults in the loop), pre-faulting stack_prefault_bytes of stack, CPU affinity to one core
// (the plant/other work stays on the other core), SCHED_FIFO at the given priority. Each
// step that is refused (no CAP_SYS_NICE / RLIMIT_RTPRIO, RLIMIT_MEMLOCK, container limits)
// is recorded with its errno in the result AND posted as a warning to the ReportSink; a
// refused SCHED_FIFO leaves the thread on SCHED_OTHER and says so. Nothing fails silently,
// and nothing here is fatal: the caller decides whether a non-RT run is acceptable.
// Call once at start-up, from the thread that will run the loop (not per cycle).
#pragma once

#include <cstddef>
#include <cstdint>

#include "momenta/hal/report_sink.h"

namespace momenta {
namespace platform {
namespace linux_rt {

struct RealtimeConfig {
  int fifo_priority = 80;          // 1..99; <= 0 means "do not ask for SCHED_FIFO"
  int cpu = -1;                    // core to pin to; -1 = leave affinity alone
  bool lock_memory = true;         // mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t stack_prefault_bytes = 64 * 1024;
};

struct RealtimeResult {
  bool fifo = false;            // running SCHED_FIFO at fifo_priority
  bool memory_locked = false;
  bool pinned = false;          // affinity set to config.cpu
  int sched_errno = 0;          // 0 when the step succeeded or was not asked for
  int mlock_errno = 0;
  int affinity_errno = 0;
  char summary[160] = {};       // one line for a log, e.g. "SCHED_FIFO 80, mlockall, cpu 1"
};

// sink may be nullptr (then only the result carries the warnings). Allocates nothing.
RealtimeResult apply_realtime_settings(const RealtimeConfig& config, ReportSink* sink,
                                       std::int64_t now_ns);

}  // namespace linux_rt
}  // namespace platform
}  // namespace momenta
