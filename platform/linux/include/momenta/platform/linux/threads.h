// Momenta Linux platform — the real-time loop thread and the watchdog thread.
//
// RealtimeThread: a pthread (stack allocated at start-up, never per cycle) that first
// applies RealtimeConfig (realtime.h: mlockall, affinity, SCHED_FIFO or a warned fallback)
// and then calls the entry function — typically LoopRunner::run over a LinuxLoopTimer.
//
// WatchdogThread: a supervisor that calls LoopWatchdog::check() every check_period_ns on
// CLOCK_MONOTONIC (absolute deadlines) and calls the handler on kTripped and kRecovered.
// The handler is the safe reaction to a stuck loop and runs in the watchdog thread, so it
// must not depend on the stuck loop: e.g. send the drives a hold/stop frame on its own
// CanPort and set the watchdog fault bit for the status frame. Run it at a higher
// SCHED_FIFO priority than the loop (or on another core), or a spinning loop starves it.
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "momenta/platform/linux/realtime.h"
#include "momenta/hal/watchdog.h"

namespace momenta {
namespace platform {
namespace linux_rt {

// The one pthread each thread class below owns: created once (refused while it runs),
// joined once, and the reason of the last failure as text. Both classes start, fail and
// join the same way; only what runs inside differs.
class OwnedPthread {
 public:
  OwnedPthread() = default;
  OwnedPthread(const OwnedPthread&) = delete;
  OwnedPthread& operator=(const OwnedPthread&) = delete;

  // false with error() "<who>: already running" when a thread runs, or "<who>:
  // pthread_create: <strerror>" when it cannot be created. stack_bytes 0: the default stack.
  bool create(const char* who, void* (*body)(void*), void* arg, std::size_t stack_bytes = 0);
  // Waits for the thread to end. Safe to call twice or without create().
  void join();
  // Records why a start was refused before create(); always false, for `return fail(...)`.
  bool fail(const char* text);
  bool running() const { return started_; }
  const char* error() const { return error_; }

 private:
  pthread_t thread_{};
  bool started_ = false;
  char error_[96] = {};
};

class RealtimeThread {
 public:
  using Entry = void (*)(void* context, const RealtimeResult& realtime);

  // Not copyable (its OwnedPthread is not); the thread ends before the members it reads.
  ~RealtimeThread() { join(); }

  // false with last_error() when the thread cannot be created (or one is running).
  // stack_bytes 0: the default pthread stack.
  bool start(const RealtimeConfig& config, Entry entry, void* context, ReportSink* sink,
             std::size_t stack_bytes = 512 * 1024);
  // Waits for the entry function to return. Safe to call twice or without start().
  void join() { thread_.join(); }
  bool running() const { return thread_.running(); }
  const RealtimeResult& realtime() const { return result_; }  // valid once entry runs
  const char* last_error() const { return thread_.error(); }

 private:
  static void* trampoline(void* self);
  OwnedPthread thread_;
  RealtimeConfig config_;
  Entry entry_ = nullptr;
  void* context_ = nullptr;
  ReportSink* sink_ = nullptr;
  RealtimeResult result_;
};

struct WatchdogEvent {
  WatchdogVerdict verdict = WatchdogVerdict::kAlive;  // kTripped or kRecovered
  std::int64_t now_ns = 0;
  std::uint32_t trips = 0;
};

class WatchdogThread {
 public:
  using Handler = void (*)(void* context, const WatchdogEvent& event);

  // Not copyable (its OwnedPthread is not); the thread ends before the members it reads.
  ~WatchdogThread() { stop(); }

  // false with last_error() for timeout/period <= 0, a null handler, a running watchdog or
  // a failed pthread_create. fifo_priority > 0 asks for SCHED_FIFO (warned fallback).
  bool start(LoopWatchdog& watchdog, std::int64_t timeout_ns, std::int64_t check_period_ns,
             Handler handler, void* context, int fifo_priority = 0, ReportSink* sink = nullptr);
  void stop();  // returns after the thread has exited; safe to call twice
  std::uint64_t checks() const { return checks_.load(std::memory_order_relaxed); }
  const char* last_error() const { return thread_.error(); }

 private:
  static void* trampoline(void* self);
  void loop();
  OwnedPthread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> checks_{0};
  LoopWatchdog* watchdog_ = nullptr;
  std::int64_t timeout_ns_ = 0;
  std::int64_t period_ns_ = 0;
  Handler handler_ = nullptr;
  void* context_ = nullptr;
  int fifo_priority_ = 0;
  ReportSink* sink_ = nullptr;
};

}  // namespace linux_rt
}  // namespace platform
}  // namespace momenta
