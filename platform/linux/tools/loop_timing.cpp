// momenta-loop-timing: how well does this machine keep a periodic real-time loop?
//
//   momenta-loop-timing [--rate-hz 1000] [--cycles 5000] [--cpu N] [--priority 80]
//                       [--work-us 0] [--no-mlock]
//
// Runs LoopRunner on a RealtimeThread (SCHED_FIFO where permitted, mlockall, affinity),
// optionally burning --work-us of CPU per cycle, and prints wake-up latency and compute
// time percentiles (p50/p99/p99.9/max), overruns and skipped deadlines. Exit 0 on a
// completed run, 2 on bad arguments, 1 when the thread could not start.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "momenta/platform/linux/linux_clock.h"
#include "momenta/platform/linux/threads.h"
#include "momenta/platform/loop_runner.h"

using namespace momenta::platform;
using namespace momenta::platform::linux_rt;

namespace {
constexpr std::size_t kBins = 5000;  // 1 us bins: 0..5 ms resolved, beyond counted + max

struct Busy final : public LoopBody {
  const LinuxMonotonicClock* clock = nullptr;
  std::int64_t work_ns = 0;
  bool run_cycle(const LoopTick& tick) override {
    while (clock->now_ns() - tick.woke_ns < work_ns) {
    }
    return true;
  }
};

struct Run {
  LinuxLoopTimer* timer;
  LoopRunner<kBins>* runner;
  Busy* body;
  unsigned long long cycles;
};

void run_loop(void* context, const RealtimeResult&) {
  auto* r = static_cast<Run*>(context);
  if (!r->timer->timer().start()) return;
  r->runner->run(*r->body, r->cycles);
}

bool parse_long(const char* text, long min, long max, long* out) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < min || v > max) return false;
  *out = v;
  return true;
}

void print_row(const char* name, const DurationHistogram<kBins>& h) {
  std::printf("%-8s p50 %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us  (n=%llu)\n", name,
              static_cast<double>(h.percentile_ns(0.5)) / 1e3,
              static_cast<double>(h.percentile_ns(0.99)) / 1e3,
              static_cast<double>(h.percentile_ns(0.999)) / 1e3,
              static_cast<double>(h.max_ns()) / 1e3, static_cast<unsigned long long>(h.count()));
}
}  // namespace

int main(int argc, char** argv) {
  long rate = 1000, cycles = 5000, cpu = -1, priority = 80, work_us = 0;
  bool mlock = true;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    bool ok = true;
    if (std::strcmp(a, "--no-mlock") == 0) {
      mlock = false;
      continue;
    } else if (v == nullptr) {
      ok = false;
    } else if (std::strcmp(a, "--rate-hz") == 0) {
      ok = parse_long(v, 1, 100000, &rate);
    } else if (std::strcmp(a, "--cycles") == 0) {
      ok = parse_long(v, 1, 100000000, &cycles);
    } else if (std::strcmp(a, "--cpu") == 0) {
      ok = parse_long(v, -1, 1023, &cpu);
    } else if (std::strcmp(a, "--priority") == 0) {
      ok = parse_long(v, 0, 99, &priority);
    } else if (std::strcmp(a, "--work-us") == 0) {
      ok = parse_long(v, 0, 1000000, &work_us);
    } else {
      ok = false;
    }
    if (!ok) {
      std::fprintf(stderr,
                   "momenta-loop-timing: bad argument '%s'%s%s\nusage: momenta-loop-timing "
                   "[--rate-hz 1..100000] [--cycles N] [--cpu N] [--priority 0..99] "
                   "[--work-us N] [--no-mlock]\n",
                   a, v ? " " : "", v ? v : "");
      return 2;
    }
    ++i;
  }
  static LinuxLoopTimer timer(1000000000L / rate);
  static LoopWatchdog watchdog;
  static LoopRunner<kBins> runner(timer.clock(), timer.timer(), &watchdog, 1000);
  static Busy body;
  body.clock = &timer.clock();
  body.work_ns = work_us * 1000;
  Run run{&timer, &runner, &body, static_cast<unsigned long long>(cycles)};
  static RingReportSink<16> warnings;
  RealtimeConfig config;
  config.fifo_priority = static_cast<int>(priority);
  config.cpu = static_cast<int>(cpu);
  config.lock_memory = mlock;
  RealtimeThread thread;
  if (!thread.start(config, &run_loop, &run, &warnings)) {
    std::fprintf(stderr, "momenta-loop-timing: %s\n", thread.last_error());
    return 1;
  }
  thread.join();
  Report w;
  while (warnings.pop(w)) std::fprintf(stderr, "warning: %s\n", w.text);
  std::printf("%ld Hz x %llu cycles, %s, work %ld us\n", rate,
              static_cast<unsigned long long>(runner.cycles()),
              thread.realtime().summary, work_us);
  print_row("latency", runner.latency());
  print_row("compute", runner.compute());
  std::printf("overruns %llu, skipped deadlines %llu\n",
              static_cast<unsigned long long>(runner.overruns()),
              static_cast<unsigned long long>(runner.skipped_deadlines()));
  return 0;
}
