#include "momenta/platform/linux/realtime.h"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cstdio>
#include <cstring>

namespace momenta {
namespace platform {
namespace linux_rt {
namespace {

// Touch the stack so its pages are resident (and locked) before the first cycle.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 4096;
  unsigned char chunk[kChunk];
  for (std::size_t i = 0; i < kChunk; i += 64) chunk[i] = 0;
  asm volatile("" : : "r"(chunk) : "memory");  // keep the writes: they are the point
  if (bytes > kChunk) prefault_stack(bytes - kChunk);
}

void warn(ReportSink* sink, std::int64_t now_ns, const char* what, int error) {
  if (sink == nullptr) return;
  char text[Report::kMaxText];
  std::snprintf(text, sizeof text, "%s: %s", what, std::strerror(error));
  sink->submit(make_report(now_ns, Severity::kWarning, 0, text, error));
}

}  // namespace

RealtimeResult apply_realtime_settings(const RealtimeConfig& config, ReportSink* sink,
                                       std::int64_t now_ns) {
  RealtimeResult r;
  if (config.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.mlock_errno = errno;
      warn(sink, now_ns, "mlockall refused, page faults possible", r.mlock_errno);
    }
  }
  prefault_stack(config.stack_prefault_bytes);

  if (config.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (config.cpu < CPU_SETSIZE) CPU_SET(config.cpu, &set);
    const int e = config.cpu < CPU_SETSIZE
                      ? pthread_setaffinity_np(pthread_self(), sizeof set, &set)
                      : EINVAL;
    if (e == 0) {
      r.pinned = true;
    } else {
      r.affinity_errno = e;
      warn(sink, now_ns, "CPU affinity refused", e);
    }
  }

  if (config.fifo_priority > 0) {
    struct sched_param p;
    std::memset(&p, 0, sizeof p);
    p.sched_priority = config.fifo_priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (e == 0) {
      r.fifo = true;
    } else {
      r.sched_errno = e;
      warn(sink, now_ns, "SCHED_FIFO refused, staying SCHED_OTHER", e);
    }
  }

  char sched[40];
  if (r.fifo) {
    std::snprintf(sched, sizeof sched, "SCHED_FIFO %d", config.fifo_priority);
  } else {
    std::snprintf(sched, sizeof sched, "%s",
                  config.fifo_priority > 0 ? "SCHED_OTHER (FIFO refused)" : "SCHED_OTHER");
  }
  std::snprintf(r.summary, sizeof r.summary, "%s, %s, %s", sched,
                r.memory_locked ? "memory locked"
                                : (config.lock_memory ? "memory NOT locked" : "memory not locked"),
                r.pinned ? "pinned" : (config.cpu >= 0 ? "NOT pinned" : "not pinned"));
  return r;
}

}  // namespace linux_rt
}  // namespace platform
}  // namespace momenta
