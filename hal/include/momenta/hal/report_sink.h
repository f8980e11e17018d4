// Momenta HAL — the log/report sink: where the real-time side puts human-readable events
// (fault raised, bus-off, watchdog trip, scheduler fallback) without ever blocking.
//
// Bounded by construction: a sink that cannot take a report drops it and COUNTS it; the
// count goes onto the status frame, so nothing disappears silently. RingReportSink is the
// standard implementation: a fixed-capacity single-producer/single-consumer ring (the RT
// thread submits, a low-priority thread or the main loop pops and prints/sends).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "momenta/hal/interface.h"

namespace momenta {
namespace platform {

enum class Severity : std::uint8_t { kInfo = 0, kWarning = 1, kFault = 2 };

struct Report {
  static constexpr std::size_t kMaxText = 64;  // including the terminating NUL
  std::int64_t t_ns = 0;                       // MonotonicClock time of the event
  Severity severity = Severity::kInfo;
  std::uint32_t code = 0;   // fault bits (core/faults.h + platform bits) or an event code
  std::int64_t value = 0;   // one number that goes with it (errno, count, latency ns, ...)
  char text[kMaxText] = {};  // NUL-terminated; longer text is truncated, never overrun
};

// Fills a Report; text is copied up to Report::kMaxText - 1 characters (nullptr = empty).
inline Report make_report(std::int64_t t_ns, Severity severity, std::uint32_t code,
                          const char* text, std::int64_t value = 0) {
  Report r;
  r.t_ns = t_ns;
  r.severity = severity;
  r.code = code;
  r.value = value;
  std::size_t i = 0;
  if (text != nullptr) {
    for (; i + 1 < Report::kMaxText && text[i] != '\0'; ++i) r.text[i] = text[i];
  }
  r.text[i] = '\0';
  return r;
}

class ReportSink {
 public:
  // Never blocks. true: accepted. false: dropped, and dropped() grew by one.
  virtual bool submit(const Report& report) = 0;
  // Reports refused since start (wraps at 2^32).
  virtual std::uint32_t dropped() const = 0;

  MOMENTA_HAL_INTERFACE_MEMBERS(ReportSink);  // interface.h: no virtual destructor on purpose
};

// Fixed-capacity SPSC ring: submit() from one thread, pop() from one other thread.
// Capacity must be a power of two (index arithmetic by mask, wrap-safe 32-bit counters).
template <std::size_t Capacity>
class RingReportSink final : public ReportSink {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "RingReportSink capacity must be a power of two >= 2");

 public:
  bool submit(const Report& report) override {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) {
      dropped_.fetch_add(1u, std::memory_order_relaxed);
      return false;
    }
    slots_[head & kMask] = report;
    head_.store(head + 1u, std::memory_order_release);
    return true;
  }

  // Consumer side: the oldest report, or false when empty.
  bool pop(Report& out) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = slots_[tail & kMask];
    tail_.store(tail + 1u, std::memory_order_release);
    return true;
  }

  std::uint32_t dropped() const override { return dropped_.load(std::memory_order_relaxed); }
  std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr std::size_t capacity() { return Capacity; }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(Capacity - 1);
  Report slots_[Capacity];
  std::atomic<std::uint32_t> head_{0};  // written by the producer only
  std::atomic<std::uint32_t> tail_{0};  // written by the consumer only
  std::atomic<std::uint32_t> dropped_{0};
};

}  // namespace platform
}  // namespace momenta
