// Linux specifics: the clock, absolute sleeps, RT set-up with an honest fallback, and a
// short real loop on a real thread (counts only; timing figures are printed, not asserted).
#include "momenta/platform/linux/linux_clock.h"
#include "momenta/platform/linux/realtime.h"
#include "momenta/platform/linux/threads.h"
#include "momenta/hal/loop_runner.h"

#include <errno.h>
#include <sched.h>

#include <cstdio>
#include <cstring>

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;
using namespace momenta::platform::linux_rt;

TEST_GROUP(LinuxRealtime){};

TEST(LinuxRealtime, ClockNeverGoesBackAndSleepReachesItsDeadline) {
  LinuxMonotonicClock clock;
  LinuxAbsoluteSleeper sleeper;
  std::int64_t previous = clock.now_ns();
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t now = clock.now_ns();
    CHECK_TRUE(now >= previous);
    previous = now;
  }
  const std::int64_t target = clock.now_ns() + 2000000;
  sleeper.sleep_until_ns(target);
  CHECK_TRUE(clock.now_ns() >= target);  // one-sided: cannot flake
}

TEST(LinuxRealtime, RefusedSchedulingIsReportedNeverSilent) {
  RingReportSink<16> sink;
  RealtimeConfig config;
  config.fifo_priority = 10;
  config.cpu = 0;
  config.lock_memory = false;  // do not lock the whole test process
  cpu_set_t saved;
  CPU_ZERO(&saved);
  sched_getaffinity(0, sizeof saved, &saved);
  const RealtimeResult r = apply_realtime_settings(config, &sink, 0);
  sched_setaffinity(0, sizeof saved, &saved);  // leave the test process as it was
  // exactly one warning per refused step
  const std::size_t expected_warnings = (r.fifo ? 0u : 1u) + (r.pinned ? 0u : 1u);
  CHECK_EQUAL(expected_warnings, sink.size());
  std::printf("\n  realtime: %s (%u warnings)\n", r.summary, static_cast<unsigned>(sink.size()));
  if (r.fifo) {
    CHECK_EQUAL(SCHED_FIFO, sched_getscheduler(0));
    CHECK_TRUE(std::strstr(r.summary, "SCHED_FIFO 10") != nullptr);
    struct sched_param p {};
    p.sched_priority = 0;
    sched_setscheduler(0, SCHED_OTHER, &p);  // back to normal for the other tests
  } else {
    CHECK_TRUE(r.sched_errno != 0);
    CHECK_TRUE(std::strstr(r.summary, "SCHED_OTHER (FIFO refused)") != nullptr);
    Report w;
    bool warned = false;
    while (sink.pop(w)) warned = warned || std::strstr(w.text, "SCHED_FIFO refused") != nullptr;
    CHECK_TRUE(warned);
  }
  CHECK_EQUAL(r.pinned, r.affinity_errno == 0);
}

// Whatever this machine permits, an impossible priority is refused by the kernel: the
// fallback path (SCHED_OTHER + warning + errno) runs here even as root.
TEST(LinuxRealtime, ImpossiblePriorityFallsBackToSchedOtherWithAWarning) {
  RingReportSink<4> sink;
  RealtimeConfig config;
  config.fifo_priority = 1000;  // SCHED_FIFO allows 1..99
  config.lock_memory = false;
  const int policy_before = sched_getscheduler(0);
  const RealtimeResult r = apply_realtime_settings(config, &sink, 42);
  CHECK_FALSE(r.fifo);
  CHECK_EQUAL(EINVAL, r.sched_errno);
  CHECK_EQUAL(policy_before, sched_getscheduler(0));
  STRCMP_CONTAINS("SCHED_OTHER (FIFO refused)", r.summary);
  Report w;
  CHECK_TRUE(sink.pop(w));
  CHECK_EQUAL(static_cast<int>(Severity::kWarning), static_cast<int>(w.severity));
  CHECK_EQUAL(42, w.t_ns);
  CHECK_EQUAL(EINVAL, w.value);
  STRCMP_CONTAINS("SCHED_FIFO refused", w.text);
  CHECK_FALSE(sink.pop(w));
}

namespace {
struct Blink final : public LoopBody {
  bool run_cycle(const LoopTick&) override { return true; }
};
struct LoopContext {
  LinuxLoopTimer* timer;
  LoopRunner<2000>* runner;
  Blink body;
  LoopExit exit = LoopExit::kBodyStopped;
};
void run_loop(void* context, const RealtimeResult&) {
  auto* c = static_cast<LoopContext*>(context);
  c->timer->timer().start();
  c->exit = c->runner->run(c->body, 200);
}
}  // namespace

TEST(LinuxRealtime, ShortRealLoopOnItsOwnThread) {
  static LinuxLoopTimer timer(1000000);  // 1 kHz
  static LoopWatchdog watchdog;
  static LoopRunner<2000> runner(timer.clock(), timer.timer(), &watchdog, 1000);
  LoopContext context{&timer, &runner, {}, LoopExit::kBodyStopped};
  RingReportSink<16> sink;
  RealtimeThread thread;
  RealtimeConfig config;
  config.lock_memory = false;
  config.fifo_priority = 10;
  CHECK_TRUE_TEXT(thread.start(config, &run_loop, &context, &sink), thread.last_error());
  thread.join();
  CHECK_EQUAL(static_cast<int>(LoopExit::kMaxCycles), static_cast<int>(context.exit));
  CHECK_EQUAL(200u, runner.cycles());
  CHECK_EQUAL(200u, runner.latency().count());
  CHECK_EQUAL(200u, watchdog.kicks());
  std::printf("\n  1 kHz x 200 (%s): latency p50 %lld us p99 %lld us max %lld us; overruns %llu\n",
              thread.realtime().summary,
              static_cast<long long>(runner.latency().percentile_ns(0.5) / 1000),
              static_cast<long long>(runner.latency().percentile_ns(0.99) / 1000),
              static_cast<long long>(runner.latency().max_ns() / 1000),
              static_cast<unsigned long long>(runner.overruns()));
}
