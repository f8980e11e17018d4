// Momenta HAL — the monotonic clock.
//
// One question only: "what time is it now, in nanoseconds, on a clock that never jumps?"
// Implementations: platform/linux (CLOCK_MONOTONIC), Cortex-M (cycle counter), tests (a
// settable fake). core/ never sees a clock: time is passed into it as dt_s.
#pragma once

#include <cstdint>

#include "momenta/hal/interface.h"

namespace momenta {
namespace platform {

class MonotonicClock {
 public:
  // Nanoseconds since an arbitrary epoch (boot, power-on). Never decreases; cannot fail.
  virtual std::int64_t now_ns() const = 0;

  MOMENTA_HAL_INTERFACE_MEMBERS(MonotonicClock);  // interface.h: no virtual destructor on purpose
};

}  // namespace platform
}  // namespace momenta
