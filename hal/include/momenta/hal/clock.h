// Momenta HAL — the monotonic clock.
//
// One question only: "what time is it now, in nanoseconds, on a clock that never jumps?"
// Implementations: platform/linux (CLOCK_MONOTONIC), Cortex-M (cycle counter), tests (a
// settable fake). core/ never sees a clock: time is passed into it as dt_s.
#pragma once

#include <cstdint>

namespace momenta {
namespace platform {

class MonotonicClock {
 public:
  // Nanoseconds since an arbitrary epoch (boot, power-on). Never decreases; cannot fail.
  virtual std::int64_t now_ns() const = 0;

 protected:
  // Not deleted through the interface: no virtual destructor, so no deleting destructor and
  // no operator delete is pulled into a bare-metal image.
  MonotonicClock() = default;
  MonotonicClock(const MonotonicClock&) = default;
  MonotonicClock& operator=(const MonotonicClock&) = default;
  ~MonotonicClock() = default;
};

}  // namespace platform
}  // namespace momenta
