#include "momenta/platform/linux/threads.h"

#include <errno.h>

#include <cstdio>
#include <cstring>

#include "momenta/platform/linux/linux_clock.h"

namespace momenta {
namespace platform {
namespace linux_rt {

bool OwnedPthread::create(const char* who, void* (*body)(void*), void* arg, std::size_t stack_bytes) {
  if (started_) {
    std::snprintf(error_, sizeof error_, "%s: already running", who);
    return false;
  }
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  int e = stack_bytes > 0 ? pthread_attr_setstacksize(&attr, stack_bytes) : 0;
  if (e == 0) e = pthread_create(&thread_, &attr, body, arg);
  pthread_attr_destroy(&attr);
  if (e != 0) {
    std::snprintf(error_, sizeof error_, "%s: pthread_create: %s", who, std::strerror(e));
    return false;
  }
  started_ = true;
  return true;
}

void OwnedPthread::join() {
  if (!started_) return;
  pthread_join(thread_, nullptr);
  started_ = false;
}

bool OwnedPthread::fail(const char* text) {
  std::snprintf(error_, sizeof error_, "%s", text);
  return false;
}

bool RealtimeThread::start(const RealtimeConfig& config, Entry entry, void* context,
                           ReportSink* sink, std::size_t stack_bytes) {
  if (thread_.running()) return thread_.fail("RealtimeThread::start: already running");
  if (entry == nullptr) return thread_.fail("RealtimeThread::start: null entry function");
  config_ = config;
  entry_ = entry;
  context_ = context;
  sink_ = sink;
  return thread_.create("RealtimeThread::start", &RealtimeThread::trampoline, this, stack_bytes);
}

void* RealtimeThread::trampoline(void* self) {
  auto* t = static_cast<RealtimeThread*>(self);
  const LinuxMonotonicClock clock;
  t->result_ = apply_realtime_settings(t->config_, t->sink_, clock.now_ns());
  t->entry_(t->context_, t->result_);
  return nullptr;
}

bool WatchdogThread::start(LoopWatchdog& watchdog, std::int64_t timeout_ns,
                           std::int64_t check_period_ns, Handler handler, void* context,
                           int fifo_priority, ReportSink* sink) {
  if (thread_.running()) return thread_.fail("WatchdogThread::start: already running");
  if (timeout_ns <= 0 || check_period_ns <= 0 || handler == nullptr) {
    return thread_.fail("WatchdogThread::start: timeout and period must be > 0, handler non-null");
  }
  watchdog_ = &watchdog;
  timeout_ns_ = timeout_ns;
  period_ns_ = check_period_ns;
  handler_ = handler;
  context_ = context;
  fifo_priority_ = fifo_priority;
  sink_ = sink;
  stop_.store(false);
  const LinuxMonotonicClock clock;
  watchdog.arm(clock.now_ns(), timeout_ns);  // cannot fail: timeout checked above
  return thread_.create("WatchdogThread::start", &WatchdogThread::trampoline, this);
}

void* WatchdogThread::trampoline(void* self) {
  static_cast<WatchdogThread*>(self)->loop();
  return nullptr;
}

void WatchdogThread::loop() {
  const LinuxMonotonicClock clock;
  LinuxAbsoluteSleeper sleeper;
  if (fifo_priority_ > 0) {
    RealtimeConfig rt;
    rt.fifo_priority = fifo_priority_;
    rt.lock_memory = false;  // the process-wide lock is the loop thread's decision
    apply_realtime_settings(rt, sink_, clock.now_ns());
  }
  std::int64_t next = clock.now_ns() + period_ns_;
  while (!stop_.load(std::memory_order_relaxed)) {
    sleeper.sleep_until_ns(next);
    next += period_ns_;
    const std::int64_t now = clock.now_ns();
    if (next <= now) next = now + period_ns_;  // the supervisor itself was delayed
    const WatchdogVerdict v = watchdog_->check(now);
    checks_.fetch_add(1u, std::memory_order_relaxed);
    if (v == WatchdogVerdict::kTripped || v == WatchdogVerdict::kRecovered) {
      WatchdogEvent event;
      event.verdict = v;
      event.now_ns = now;
      event.trips = watchdog_->trips();
      handler_(context_, event);
    }
  }
}

void WatchdogThread::stop() {
  if (!thread_.running()) return;
  stop_.store(true);
  thread_.join();
}

}  // namespace linux_rt
}  // namespace platform
}  // namespace momenta
