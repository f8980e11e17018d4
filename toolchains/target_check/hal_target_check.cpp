// Compile check: every HAL header and the MCU-capable drivers (fake, loopback), with their
// templates instantiated, under product flags + -Wconversion. Built in every build,
// including the Cortex-M cross builds, so a header that needs the heap, exceptions, RTTI
// or a narrowing conversion breaks the build where it matters. Not linked into anything.
#include "momenta/drivers/fake_can_port.h"
#include "momenta/drivers/loopback_can_bus.h"
#include "momenta/hal/can_error.h"
#include "momenta/hal/can_port.h"
#include "momenta/hal/clock.h"
#include "momenta/hal/duration_histogram.h"
#include "momenta/hal/loop_runner.h"
#include "momenta/hal/loop_timer.h"
#include "momenta/hal/report_sink.h"
#include "momenta/hal/watchdog.h"

namespace momenta {
namespace drivers {
namespace target_check {

class NullClock final : public platform::MonotonicClock {
 public:
  std::int64_t now_ns() const override { return 0; }
};
class NullSleeper final : public platform::AbsoluteSleeper {
 public:
  void sleep_until_ns(std::int64_t) override {}
};
class NullBody final : public platform::LoopBody {
 public:
  bool run_cycle(const platform::LoopTick&) override { return false; }
};

// One pass over every API; the results are returned so nothing is optimised away.
std::uint32_t exercise_hal() {
  static LoopbackCanBus<2, 8> bus;
  static FakeCanPort fake;
  static platform::RingReportSink<4> sink;
  static platform::LoopWatchdog watchdog;
  static NullClock clock;
  static NullSleeper sleeper;
  static platform::DeadlineLoopTimer timer(clock, sleeper, 1000);
  static platform::LoopRunner<16> runner(clock, timer, &watchdog);
  static NullBody body;
  platform::CanPort* a = bus.attach(true);
  platform::CanPort* b = bus.attach(false);
  platform::CanFrame f;
  std::uint32_t sum = 0;
  if (a != nullptr && b != nullptr) {
    sum += static_cast<std::uint32_t>(a->send(f));
    sum += static_cast<std::uint32_t>(b->receive(f));
    sum += b->counters().rx_frames;
  }
  fake.inject_error(platform::kErrorClassBusOff);
  sum += static_cast<std::uint32_t>(fake.send(f));
  sum += static_cast<std::uint32_t>(fake.restart());
  sink.submit(platform::make_report(0, platform::Severity::kFault, 1u, "check"));
  sum += sink.dropped();
  timer.start();
  runner.run(body, 1);
  sum += static_cast<std::uint32_t>(runner.latency().percentile_ns(0.99));
  watchdog.arm(0, 10);
  sum += static_cast<std::uint32_t>(watchdog.check(20));
  return sum;
}

}  // namespace target_check
}  // namespace drivers
}  // namespace momenta
