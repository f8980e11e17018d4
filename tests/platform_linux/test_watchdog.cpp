// Stuck-loop detection: the decision logic with injected times (exact), then the Linux
// supervisor thread against a loop that really stops kicking (only "it trips eventually"
// is asserted on wall time, with a generous bound, so a loaded machine cannot flake it).
#include "momenta/hal/watchdog.h"

#include "momenta/platform/linux/linux_clock.h"
#include "momenta/platform/linux/threads.h"

#include <atomic>

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;
using namespace momenta::platform::linux_rt;

namespace {
int as_int(WatchdogVerdict v) { return static_cast<int>(v); }
constexpr std::int64_t kMs = 1000000;
}  // namespace

TEST_GROUP(LoopWatchdog) {
  LoopWatchdog dog;
};

TEST(LoopWatchdog, TripsOnceAfterTheTimeoutAndReportsRecovery) {
  CHECK_EQUAL(as_int(WatchdogVerdict::kNotArmed), as_int(dog.check(0)));
  CHECK_TRUE(dog.arm(0, 10 * kMs));
  for (std::int64_t t = 1; t <= 50; ++t) {  // kicked every ms: alive
    dog.kick();
    CHECK_EQUAL(as_int(WatchdogVerdict::kAlive), as_int(dog.check(t * kMs)));
  }
  // the loop stops at t = 50 ms
  CHECK_EQUAL(as_int(WatchdogVerdict::kAlive), as_int(dog.check(60 * kMs)));  // == timeout
  CHECK_EQUAL(as_int(WatchdogVerdict::kTripped), as_int(dog.check(60 * kMs + 1)));
  CHECK_EQUAL(as_int(WatchdogVerdict::kStillStuck), as_int(dog.check(61 * kMs)));
  CHECK_EQUAL(as_int(WatchdogVerdict::kStillStuck), as_int(dog.check(500 * kMs)));
  CHECK_EQUAL(1u, dog.trips());
  dog.kick();
  CHECK_EQUAL(as_int(WatchdogVerdict::kRecovered), as_int(dog.check(501 * kMs)));
  CHECK_EQUAL(as_int(WatchdogVerdict::kAlive), as_int(dog.check(505 * kMs)));
  CHECK_EQUAL(as_int(WatchdogVerdict::kTripped), as_int(dog.check(512 * kMs)));
  CHECK_EQUAL(2u, dog.trips());
}

TEST(LoopWatchdog, NeverKickedLoopTrips) {
  dog.arm(100, 5);
  CHECK_EQUAL(as_int(WatchdogVerdict::kAlive), as_int(dog.check(105)));
  CHECK_EQUAL(as_int(WatchdogVerdict::kTripped), as_int(dog.check(106)));
}

TEST(LoopWatchdog, BadTimeoutIsRefused) {
  CHECK_FALSE(dog.arm(0, 0));
  CHECK_FALSE(dog.arm(0, -1));
  CHECK_EQUAL(as_int(WatchdogVerdict::kNotArmed), as_int(dog.check(1000)));
}

namespace {
struct Trips {
  std::atomic<int> tripped{0};
  std::atomic<int> recovered{0};
};
void on_watchdog(void* context, const WatchdogEvent& e) {
  auto* t = static_cast<Trips*>(context);
  if (e.verdict == WatchdogVerdict::kTripped) t->tripped.fetch_add(1);
  if (e.verdict == WatchdogVerdict::kRecovered) t->recovered.fetch_add(1);
}
void sleep_ns(std::int64_t ns) {
  LinuxMonotonicClock c;
  LinuxAbsoluteSleeper s;
  s.sleep_until_ns(c.now_ns() + ns);
}
}  // namespace

TEST(LoopWatchdog, SupervisorThreadCatchesAStuckLoop) {
  Trips trips;
  WatchdogThread supervisor;
  CHECK_TRUE_TEXT(supervisor.start(dog, 20 * kMs, 2 * kMs, &on_watchdog, &trips),
                  supervisor.last_error());
  // Nobody kicks: it must trip (within 20 ms + a check; allow 5 s for a loaded machine).
  for (int i = 0; i < 5000 && trips.tripped.load() == 0; ++i) sleep_ns(kMs);
  CHECK_EQUAL(1, trips.tripped.load());
  // The loop comes back: keep kicking until the supervisor has seen it.
  for (int i = 0; i < 5000 && trips.recovered.load() == 0; ++i) {
    dog.kick();
    sleep_ns(kMs);
  }
  CHECK_EQUAL(1, trips.recovered.load());
  supervisor.stop();
  CHECK_TRUE(supervisor.checks() > 0);
}

TEST(LoopWatchdog, SupervisorRefusesBadArguments) {
  WatchdogThread supervisor;
  CHECK_FALSE(supervisor.start(dog, 0, kMs, &on_watchdog, nullptr));
  CHECK_FALSE(supervisor.start(dog, kMs, 0, &on_watchdog, nullptr));
  CHECK_FALSE(supervisor.start(dog, kMs, kMs, nullptr, nullptr));
}
