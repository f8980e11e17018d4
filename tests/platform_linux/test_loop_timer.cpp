// DeadlineLoopTimer and LoopRunner on a fake clock: the deadline grid, overrun and skip
// counting, latency and compute-time samples are checked exactly, so nothing can flake.
#include "momenta/hal/loop_runner.h"
#include "momenta/hal/loop_timer.h"

#include "fake_time.h"

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;
using momenta_test::FakeClock;
using momenta_test::FakeSleeper;

namespace {
constexpr std::int64_t kPeriod = 1000000;  // 1 ms
constexpr std::int64_t kStart = 5000000000;
}  // namespace

TEST_GROUP(DeadlineLoopTimer) {
  FakeClock clock;
  FakeSleeper sleeper{clock};
  DeadlineLoopTimer timer{clock, sleeper, kPeriod};
  void setup() override { clock.set(kStart); }
};

TEST(DeadlineLoopTimer, OnTimeCyclesFollowTheAbsoluteGrid) {
  CHECK_TRUE(timer.start());
  sleeper.wake_latency_ns = 7000;
  for (std::uint64_t k = 0; k < 100; ++k) {
    clock.advance(300000);  // 0.3 ms of work, well inside the period
    const LoopTick t = timer.wait_next();
    CHECK_TRUE(t.started);
    CHECK_EQUAL(k, t.cycle);
    // absolute: t0 + (k+1) T, independent of work time and wake latency (no drift)
    CHECK_EQUAL(kStart + static_cast<std::int64_t>(k + 1) * kPeriod, t.deadline_ns);
    CHECK_EQUAL(t.deadline_ns + 7000, t.woke_ns);
    CHECK_FALSE(t.overrun);
    CHECK_EQUAL(0u, t.skipped);
  }
  CHECK_EQUAL(0u, timer.overruns());
  CHECK_EQUAL(0u, timer.skipped_deadlines());
}

TEST(DeadlineLoopTimer, LateCycleIsAnOverrunAndRunsAtOnce) {
  timer.start();
  timer.wait_next();                  // cycle 0 at kStart + T
  clock.advance(kPeriod + 200000);    // work took 1.2 periods: deadline 1 passed
  const int calls_before = sleeper.calls;
  const LoopTick t = timer.wait_next();
  CHECK_EQUAL(calls_before, sleeper.calls);  // no sleep when late
  CHECK_TRUE(t.overrun);
  CHECK_EQUAL(1u, t.cycle);
  CHECK_EQUAL(kStart + 2 * kPeriod, t.deadline_ns);
  CHECK_EQUAL(kStart + 2 * kPeriod + 200000, t.woke_ns);
  CHECK_EQUAL(0u, t.skipped);  // deadline 2 (kStart + 3T) is still ahead
  CHECK_EQUAL(1u, timer.overruns());
  const LoopTick next = timer.wait_next();  // back on the grid, phase kept
  CHECK_FALSE(next.overrun);
  CHECK_EQUAL(kStart + 3 * kPeriod, next.deadline_ns);
}

TEST(DeadlineLoopTimer, DeadlinesPassedCompletelyAreSkippedNotBurst) {
  timer.start();
  timer.wait_next();                   // deadline kStart + T
  clock.advance(3 * kPeriod + 500000);  // stuck 3.5 periods
  const LoopTick t = timer.wait_next();
  CHECK_TRUE(t.overrun);
  CHECK_EQUAL(kStart + 2 * kPeriod, t.deadline_ns);
  // now = kStart + 4.5 T: deadlines kStart+3T and kStart+4T have passed entirely
  CHECK_EQUAL(2u, t.skipped);
  CHECK_EQUAL(2u, timer.skipped_deadlines());
  CHECK_EQUAL(kStart + 5 * kPeriod, timer.next_deadline_ns());
  const LoopTick next = timer.wait_next();
  CHECK_FALSE(next.overrun);
  CHECK_EQUAL(4u, next.cycle);  // cycles 2 and 3 were skipped
  CHECK_EQUAL(kStart + 5 * kPeriod, next.deadline_ns);
}

TEST(DeadlineLoopTimer, EarlyWakeUpsAreSleptAgain) {
  timer.start();
  sleeper.early_returns = 2;
  const LoopTick t = timer.wait_next();
  CHECK_EQUAL(3, sleeper.calls);
  CHECK_EQUAL(t.deadline_ns, t.woke_ns);
}

TEST(DeadlineLoopTimer, EndlessEarlyWakeUpsCannotHangTheLoop) {
  timer.start();
  sleeper.early_returns = 1000000;
  const LoopTick t = timer.wait_next();
  CHECK_TRUE(sleeper.calls <= 4);
  CHECK_TRUE(t.woke_ns < t.deadline_ns);  // ran early, visibly (latency < 0)
}

TEST(DeadlineLoopTimer, InvalidPeriodNeverStarts) {
  DeadlineLoopTimer zero{clock, sleeper, 0};
  DeadlineLoopTimer negative{clock, sleeper, -5};
  CHECK_FALSE(zero.start());
  CHECK_FALSE(negative.start());
  CHECK_FALSE(zero.wait_next().started);
  CHECK_EQUAL(0, sleeper.calls);
}

TEST(DeadlineLoopTimer, NotStartedReturnsAtOnce) {
  CHECK_FALSE(timer.wait_next().started);
  CHECK_EQUAL(0, sleeper.calls);
}

namespace {
// A body whose compute time is scripted per cycle.
class ScriptedBody final : public LoopBody {
 public:
  ScriptedBody(FakeClock& clock, const std::int64_t* work_ns, std::size_t n)
      : clock_(clock), work_(work_ns), n_(n) {}
  bool run_cycle(const LoopTick&) override {
    clock_.advance(work_[cycles % n_]);
    ++cycles;
    return stop_after == 0 || cycles < stop_after;
  }
  std::uint64_t cycles = 0;
  std::uint64_t stop_after = 0;

 private:
  FakeClock& clock_;
  const std::int64_t* work_;
  std::size_t n_;
};
}  // namespace

TEST_GROUP(LoopRunner) {
  FakeClock clock;
  FakeSleeper sleeper{clock};
  DeadlineLoopTimer timer{clock, sleeper, kPeriod};
  LoopWatchdog watchdog;
  void setup() override { clock.set(kStart); }
};

TEST(LoopRunner, MeasuresLatencyComputeAndOverruns) {
  // 10 cycles: nine of 200 us, one of 1500 us (overrun on the next wait).
  const std::int64_t work[] = {200000, 200000, 200000, 1500000, 200000,
                               200000, 200000, 200000, 200000,  200000};
  ScriptedBody body(clock, work, 10);
  sleeper.wake_latency_ns = 12000;
  LoopRunner<4000> runner(clock, timer, &watchdog, 1000);
  CHECK_TRUE(timer.start());
  CHECK_EQUAL(static_cast<int>(LoopExit::kMaxCycles), static_cast<int>(runner.run(body, 10)));
  CHECK_EQUAL(10u, runner.cycles());
  CHECK_EQUAL(10u, body.cycles);
  CHECK_EQUAL(10u, watchdog.kicks());
  CHECK_EQUAL(1u, runner.overruns());
  CHECK_EQUAL(10u, runner.compute().count());
  CHECK_EQUAL(1500000, runner.compute().max_ns());
  CHECK_EQUAL(200000, runner.compute().min_ns());
  // Latency: 12 us after every sleep. Cycle 3 woke at t0+4T+12us and worked 1.5 ms, so
  // cycle 4 starts without sleeping at t0+5T+512us: 512 us late.
  CHECK_EQUAL(10u, runner.latency().count());
  CHECK_EQUAL(12000, runner.latency().min_ns());
  CHECK_EQUAL(512000, runner.latency().max_ns());
  const std::int64_t p50 = runner.latency().percentile_ns(0.5);
  CHECK_TRUE(p50 >= 12000 && p50 < 13000);
  CHECK_EQUAL(512000, runner.latency().percentile_ns(0.999));
}

TEST(LoopRunner, StopsWhenTheBodySaysSo) {
  const std::int64_t work[] = {1000};
  ScriptedBody body(clock, work, 1);
  body.stop_after = 3;
  LoopRunner<16> runner(clock, timer, nullptr);
  timer.start();
  CHECK_EQUAL(static_cast<int>(LoopExit::kBodyStopped), static_cast<int>(runner.run(body, 0)));
  CHECK_EQUAL(3u, runner.cycles());
}

TEST(LoopRunner, StopRequestEndsTheLoopAndUnstartedTimerIsReported) {
  const std::int64_t work[] = {1000};
  ScriptedBody body(clock, work, 1);
  LoopRunner<16> runner(clock, timer, nullptr);
  CHECK_EQUAL(static_cast<int>(LoopExit::kTimerNotStarted), static_cast<int>(runner.run(body, 5)));
  CHECK_EQUAL(0u, body.cycles);
  timer.start();
  runner.request_stop();
  CHECK_EQUAL(static_cast<int>(LoopExit::kStopRequested), static_cast<int>(runner.run(body, 5)));
  CHECK_EQUAL(0u, body.cycles);
}
