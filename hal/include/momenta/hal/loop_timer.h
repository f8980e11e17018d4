// Momenta HAL — the periodic loop timer: wake at absolute deadlines t0 + k*period.
//
// Absolute deadlines (never "sleep one period") so the loop does not drift by its own
// compute time. LoopTimer is the interface the control loop uses; DeadlineLoopTimer is the
// one implementation of the policy, over any MonotonicClock and AbsoluteSleeper, so the
// policy is tested with a fake clock (tests/platform_linux) and runs unchanged on Linux
// (clock_nanosleep TIMER_ABSTIME, platform/linux) and on an MCU (WFI until a timer match).
//
// Overrun policy (the loop body took longer than its period):
// - wait_next() called after its deadline returns at once, with overrun = true, and the
//   overrun counter grows by one; the late cycle still runs (the controller needs fresh
//   outputs more than it needs phase);
// - deadlines that have passed completely by the time wait_next() returns are skipped (no
//   burst of catch-up cycles) and counted in skipped_deadlines; the grid phase is kept.
#pragma once

#include <cstdint>

#include "momenta/hal/clock.h"

namespace momenta {
namespace platform {

struct LoopTick {
  bool started = false;          // false: the timer was never started (period invalid)
  std::uint64_t cycle = 0;       // index k of this deadline (0 = first)
  std::int64_t deadline_ns = 0;  // t0 + k*period
  std::int64_t woke_ns = 0;      // clock reading when wait_next() returned
  bool overrun = false;          // wait_next() was entered after deadline_ns
  std::uint32_t skipped = 0;     // deadlines after this one dropped as already passed
};

class LoopTimer {
 public:
  // Block until the next deadline (or return at once if it has passed). Cannot fail once
  // started; before a successful start it returns at once with started == false.
  virtual LoopTick wait_next() = 0;
  virtual std::uint64_t overruns() const = 0;           // late wait_next() calls
  virtual std::uint64_t skipped_deadlines() const = 0;  // deadlines dropped entirely
  virtual std::int64_t period_ns() const = 0;

  MOMENTA_HAL_INTERFACE_MEMBERS(LoopTimer);  // interface.h: no virtual destructor on purpose
};

// Sleeps until an absolute time on the same clock as the MonotonicClock it is paired with.
// May return early (signal); DeadlineLoopTimer re-checks the clock.
class AbsoluteSleeper {
 public:
  virtual void sleep_until_ns(std::int64_t t_ns) = 0;

  MOMENTA_HAL_INTERFACE_MEMBERS(AbsoluteSleeper);  // interface.h: no virtual destructor on purpose
};

class DeadlineLoopTimer final : public LoopTimer {
 public:
  DeadlineLoopTimer(const MonotonicClock& clock, AbsoluteSleeper& sleeper, std::int64_t period_ns)
      : clock_(clock), sleeper_(sleeper), period_ns_(period_ns) {}

  // First deadline = now + period. false (and the timer stays stopped) when period <= 0.
  bool start() {
    if (period_ns_ <= 0) return false;
    next_deadline_ns_ = clock_.now_ns() + period_ns_;
    next_cycle_ = 0;
    overruns_ = 0;
    skipped_ = 0;
    started_ = true;
    return true;
  }

  LoopTick wait_next() override {
    LoopTick tick;
    if (!started_) return tick;
    tick.started = true;
    tick.cycle = next_cycle_;
    tick.deadline_ns = next_deadline_ns_;
    std::int64_t now = clock_.now_ns();
    tick.overrun = now > next_deadline_ns_;
    // Bounded: a sleeper that keeps returning early (signals) gets a few retries, then the
    // cycle runs slightly early rather than the loop hanging here.
    for (int attempt = 0; attempt < kMaxSleepAttempts && now < next_deadline_ns_; ++attempt) {
      sleeper_.sleep_until_ns(next_deadline_ns_);
      now = clock_.now_ns();
    }
    tick.woke_ns = now;
    if (tick.overrun) ++overruns_;

    std::int64_t following = next_deadline_ns_ + period_ns_;
    if (now >= following) {
      const std::int64_t passed = (now - following) / period_ns_ + 1;
      following += passed * period_ns_;
      tick.skipped = static_cast<std::uint32_t>(passed);
      skipped_ += static_cast<std::uint64_t>(passed);
    }
    next_cycle_ += 1u + tick.skipped;
    next_deadline_ns_ = following;
    return tick;
  }

  std::uint64_t overruns() const override { return overruns_; }
  std::uint64_t skipped_deadlines() const override { return skipped_; }
  std::int64_t period_ns() const override { return period_ns_; }
  std::int64_t next_deadline_ns() const { return next_deadline_ns_; }

 private:
  static constexpr int kMaxSleepAttempts = 4;
  const MonotonicClock& clock_;
  AbsoluteSleeper& sleeper_;
  std::int64_t period_ns_;
  std::int64_t next_deadline_ns_ = 0;
  std::uint64_t next_cycle_ = 0;
  std::uint64_t overruns_ = 0;
  std::uint64_t skipped_ = 0;
  bool started_ = false;
};

}  // namespace platform
}  // namespace momenta
