// A settable clock whose sleeper advances it: loop-timer logic tested without wall time.
#pragma once

#include <cstdint>

#include "momenta/hal/clock.h"
#include "momenta/hal/loop_timer.h"

namespace momenta_test {

class FakeClock final : public momenta::platform::MonotonicClock {
 public:
  std::int64_t now_ns() const override { return now_; }
  void set(std::int64_t t) { now_ = t; }
  void advance(std::int64_t dt) { now_ += dt; }

 private:
  std::int64_t now_ = 0;
};

// Sleeping jumps the clock to the target plus a scripted wake-up latency; it can also be
// told to return early (a signal) a number of times.
class FakeSleeper final : public momenta::platform::AbsoluteSleeper {
 public:
  explicit FakeSleeper(FakeClock& clock) : clock_(clock) {}
  void sleep_until_ns(std::int64_t t) override {
    ++calls;
    if (early_returns > 0) {
      --early_returns;
      return;  // woke by a signal: time does not move
    }
    if (clock_.now_ns() < t) clock_.set(t + wake_latency_ns);
  }
  std::int64_t wake_latency_ns = 0;
  int early_returns = 0;
  int calls = 0;

 private:
  FakeClock& clock_;
};

}  // namespace momenta_test
