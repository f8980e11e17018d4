// Momenta HAL — stuck-loop detection (software watchdog), the logic only.
//
// The loop calls kick() once per cycle (one relaxed 32-bit atomic increment: lock-free on
// Cortex-M and Linux alike, no 64-bit atomics). A supervisor on another thread (Linux:
// platform/linux WatchdogThread) or a timer interrupt (MCU) calls check(now_ns) at any rate:
// when the kick count has not moved for longer than the timeout, the loop is stuck, and
// check() returns kTripped exactly once per stall. The safe reaction (hold/stop, fault bit
// on the status frame) belongs to whoever owns the outputs; this class only decides.
#pragma once

#include <atomic>
#include <cstdint>

namespace momenta {
namespace platform {

enum class WatchdogVerdict : std::uint8_t {
  kAlive = 0,        // kicked within the timeout
  kTripped = 1,      // stuck: first check() that found it so (react now)
  kStillStuck = 2,   // stuck, already reported
  kRecovered = 3,    // was stuck, kicked again since (the loop came back)
  kNotArmed = 4,     // arm() not called yet, or timeout <= 0
};

class LoopWatchdog {
 public:
  // Loop side: one call per cycle. Cannot fail.
  void kick() { kicks_.fetch_add(1u, std::memory_order_relaxed); }

  // Supervisor side. Starts the timeout from now; false when timeout_ns <= 0.
  bool arm(std::int64_t now_ns, std::int64_t timeout_ns) {
    if (timeout_ns <= 0) return false;
    timeout_ns_ = timeout_ns;
    last_kicks_ = kicks_.load(std::memory_order_relaxed);
    last_progress_ns_ = now_ns;
    stuck_ = false;
    armed_ = true;
    return true;
  }

  // Supervisor side, any rate. A stall is measured from the last check() that saw progress,
  // so detection is within timeout + one check interval.
  WatchdogVerdict check(std::int64_t now_ns) {
    if (!armed_) return WatchdogVerdict::kNotArmed;
    const std::uint32_t kicks = kicks_.load(std::memory_order_relaxed);
    if (kicks != last_kicks_) {
      last_kicks_ = kicks;
      last_progress_ns_ = now_ns;
      if (stuck_) {
        stuck_ = false;
        return WatchdogVerdict::kRecovered;
      }
      return WatchdogVerdict::kAlive;
    }
    if (now_ns - last_progress_ns_ <= timeout_ns_) {
      return stuck_ ? WatchdogVerdict::kStillStuck : WatchdogVerdict::kAlive;
    }
    if (stuck_) return WatchdogVerdict::kStillStuck;
    stuck_ = true;
    trips_.fetch_add(1u, std::memory_order_relaxed);
    return WatchdogVerdict::kTripped;
  }

  // Readable from any thread.
  std::uint32_t trips() const { return trips_.load(std::memory_order_relaxed); }
  std::uint32_t kicks() const { return kicks_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint32_t> kicks_{0};  // written by the loop
  std::atomic<std::uint32_t> trips_{0};  // written by the supervisor
  // Supervisor-only state.
  std::uint32_t last_kicks_ = 0;
  std::int64_t last_progress_ns_ = 0;
  std::int64_t timeout_ns_ = 0;
  bool stuck_ = false;
  bool armed_ = false;
};

}  // namespace platform
}  // namespace momenta
