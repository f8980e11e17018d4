// Momenta HAL — the periodic loop itself: wait for the deadline, run one cycle, measure.
//
// Per cycle: LoopTimer::wait_next() -> latency sample (woke - deadline) -> body.run_cycle()
// -> compute-time sample (end - woke) -> watchdog kick. Both samples go into preallocated
// DurationHistograms (p50/p99/p99.9/max for the timing report); overruns and skipped
// deadlines are the timer's counters. Platform-neutral (any clock, any timer): the Linux RT
// thread (platform/linux) and an MCU main loop run the same code, and tests drive it with a
// fake clock. Allocation-free after construction.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "momenta/hal/clock.h"
#include "momenta/hal/duration_histogram.h"
#include "momenta/hal/loop_timer.h"
#include "momenta/hal/watchdog.h"

namespace momenta {
namespace platform {

class LoopBody {
 public:
  // One control cycle. Return false to stop the loop (e.g. a commanded shutdown).
  virtual bool run_cycle(const LoopTick& tick) = 0;

  MOMENTA_HAL_INTERFACE_MEMBERS(LoopBody);  // interface.h: no virtual destructor on purpose
};

enum class LoopExit : std::uint8_t {
  kMaxCycles = 0,      // ran the requested number of cycles
  kBodyStopped = 1,    // run_cycle() returned false
  kStopRequested = 2,  // request_stop() from another thread/ISR
  kTimerNotStarted = 3,  // the LoopTimer was never (successfully) started
};

template <std::size_t HistogramBins = 2000>
class LoopRunner {
 public:
  // watchdog may be nullptr. bin_width_ns: histogram resolution (default 1 us, so the
  // default 2000 bins cover 0..2 ms exactly and anything beyond is still counted, max exact).
  LoopRunner(const MonotonicClock& clock, LoopTimer& timer, LoopWatchdog* watchdog,
             std::int64_t bin_width_ns = 1000)
      : clock_(clock), timer_(timer), watchdog_(watchdog), latency_(bin_width_ns),
        compute_(bin_width_ns) {}

  // Runs in the calling thread. max_cycles == 0: until stopped.
  LoopExit run(LoopBody& body, std::uint64_t max_cycles) {
    while (!stop_.load(std::memory_order_relaxed)) {
      if (max_cycles != 0 && cycles_ >= max_cycles) return LoopExit::kMaxCycles;
      const LoopTick tick = timer_.wait_next();
      if (!tick.started) return LoopExit::kTimerNotStarted;
      latency_.add(tick.woke_ns - tick.deadline_ns);
      const bool keep_going = body.run_cycle(tick);
      compute_.add(clock_.now_ns() - tick.woke_ns);
      ++cycles_;
      if (watchdog_ != nullptr) watchdog_->kick();
      if (!keep_going) return LoopExit::kBodyStopped;
    }
    return LoopExit::kStopRequested;
  }

  void request_stop() { stop_.store(true, std::memory_order_relaxed); }

  const DurationHistogram<HistogramBins>& latency() const { return latency_; }
  const DurationHistogram<HistogramBins>& compute() const { return compute_; }
  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t overruns() const { return timer_.overruns(); }
  std::uint64_t skipped_deadlines() const { return timer_.skipped_deadlines(); }

 private:
  const MonotonicClock& clock_;
  LoopTimer& timer_;
  LoopWatchdog* watchdog_;
  DurationHistogram<HistogramBins> latency_;
  DurationHistogram<HistogramBins> compute_;
  std::uint64_t cycles_ = 0;
  std::atomic<bool> stop_{false};
};

}  // namespace platform
}  // namespace momenta
