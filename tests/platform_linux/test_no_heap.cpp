// The per-cycle path allocates nothing: malloc/calloc/realloc are wrapped at link time
// (-Wl,--wrap=...) and counted while a scope is open; one "cycle" of every HAL piece and
// of the fake and loopback drivers runs inside it, many times.
#include "momenta/drivers/fake_can_port.h"
#include "momenta/drivers/loopback_can_bus.h"
#include "momenta/platform/linux/linux_clock.h"
#include "momenta/hal/loop_runner.h"
#include "momenta/hal/report_sink.h"

#include <atomic>
#include <cstddef>
#include <cstdlib>

#include <CppUTest/TestHarness.h>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t s) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __real_realloc(p, n);
}
}

using namespace momenta::platform;

namespace {
struct CountAllocations {
  CountAllocations() {
    g_allocations.store(0);
    g_counting.store(true);
  }
  ~CountAllocations() { g_counting.store(false); }
  long count() const { return g_allocations.load(); }
};

struct Echo final : public LoopBody {
  CanPort* in = nullptr;
  CanPort* out = nullptr;
  RingReportSink<8>* log = nullptr;
  bool run_cycle(const LoopTick& tick) override {
    CanFrame f;
    while (in->receive(f) == RxResult::kFrame) out->send(f);
    f.id = 0x100;
    f.length = 8;
    out->send(f);
    log->submit(make_report(tick.woke_ns, Severity::kInfo, 0, "cycle"));
    Report r;
    log->pop(r);
    return true;
  }
};
}  // namespace

TEST_GROUP(NoHeapPerCycle){};

TEST(NoHeapPerCycle, WrapperSeesAllocations) {  // the probe itself works
  long seen = 0;
  {
    CountAllocations scope;
    void* volatile p = std::malloc(16);
    std::free(p);
    seen = scope.count();
  }
  CHECK_EQUAL(1, seen);
}

TEST(NoHeapPerCycle, LoopRunnerFakeLoopbackAndSinkAllocateNothing) {
  static momenta::drivers::LoopbackCanBus<3, 16> bus;
  static momenta::drivers::FakeCanPort fake;
  static momenta::platform::linux_rt::LinuxLoopTimer timer(20000);  // 50 kHz: quick
  static LoopWatchdog watchdog;
  static LoopRunner<64> runner(timer.clock(), timer.timer(), &watchdog, 1000);
  static RingReportSink<8> log;
  CanPort* a = bus.attach();
  CanPort* b = bus.attach(false);
  Echo body;
  body.in = b;
  body.out = &fake;
  body.log = &log;
  CHECK_TRUE(timer.timer().start());
  watchdog.arm(timer.clock().now_ns(), 1000000000);
  long allocations = -1;
  {
    CountAllocations scope;
    for (int i = 0; i < 200; ++i) {
      CanFrame f;
      f.id = static_cast<std::uint32_t>(i);
      f.length = 4;
      a->send(f);
      fake.inject_rx(f);
      fake.inject_error(kErrorClassController, kControllerTxWarning);
      while (fake.receive(f) != RxResult::kEmpty) {
      }
      while (fake.take_tx(f)) {
      }
      runner.run(body, static_cast<std::uint64_t>(i + 1));
      watchdog.check(timer.clock().now_ns());
      (void)runner.latency().percentile_ns(0.999);
    }
    allocations = scope.count();
  }
  CHECK_EQUAL(0, allocations);
  CHECK_EQUAL(200u, runner.cycles());
}
