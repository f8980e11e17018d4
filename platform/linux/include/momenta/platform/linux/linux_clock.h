// Momenta Linux platform — CLOCK_MONOTONIC as the HAL clock, clock_nanosleep(TIMER_ABSTIME)
// as the HAL sleeper: together they drive DeadlineLoopTimer (platform/loop_timer.h).
#pragma once

#include <cstdint>

#include "momenta/hal/clock.h"
#include "momenta/hal/loop_timer.h"

namespace momenta {
namespace platform {
namespace linux_rt {

class LinuxMonotonicClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() const override;
};

// Sleeps until t_ns on CLOCK_MONOTONIC; retries on EINTR (bounded by the deadline itself:
// an absolute sleep resumed after a signal does not drift).
class LinuxAbsoluteSleeper final : public AbsoluteSleeper {
 public:
  void sleep_until_ns(std::int64_t t_ns) override;
};

// The usual pairing: a periodic timer on CLOCK_MONOTONIC.
class LinuxLoopTimer {
 public:
  explicit LinuxLoopTimer(std::int64_t period_ns) : timer_(clock_, sleeper_, period_ns) {}
  LinuxLoopTimer(const LinuxLoopTimer&) = delete;
  LinuxLoopTimer& operator=(const LinuxLoopTimer&) = delete;
  DeadlineLoopTimer& timer() { return timer_; }
  const LinuxMonotonicClock& clock() const { return clock_; }

 private:
  LinuxMonotonicClock clock_;
  LinuxAbsoluteSleeper sleeper_;
  DeadlineLoopTimer timer_;
};

}  // namespace linux_rt
}  // namespace platform
}  // namespace momenta
