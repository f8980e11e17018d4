// A stuck real-time loop, end to end: a RealtimeThread runs LoopRunner sending one command
// frame per cycle to the drives over the loopback bus; at cycle 50 the body hangs. The
// WatchdogThread (its own CanPort on the same bus) must then take the documented safe
// reaction: send the drives a hold frame and set fault::kWatchdog (bit 20 of the status
// frame's fault word, protocol platform_faults.h). Wall time is only bounded
// generously (5 s), never asserted tightly.
#include "momenta/protocol/platform_faults.h"
#include "momenta/drivers/loopback_can_bus.h"
#include "momenta/platform/linux/linux_clock.h"
#include "momenta/platform/linux/threads.h"
#include "momenta/hal/loop_runner.h"

#include <atomic>

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;
using namespace momenta::platform::linux_rt;

namespace {
constexpr std::uint32_t kCommandId = 0x200;
constexpr std::uint32_t kHoldId = 0x201;
constexpr std::int64_t kMs = 1000000;
using Bus = momenta::drivers::LoopbackCanBus<3, 256>;

struct Plant {
  Bus bus;
  CanPort* loop_port = nullptr;
  CanPort* watchdog_port = nullptr;
  CanPort* drives = nullptr;
  std::atomic<std::uint32_t> fault_word{0};
  std::atomic<bool> release{false};
  std::atomic<int> recovered{0};
};

struct CommandingBody final : public LoopBody {
  Plant* plant = nullptr;
  LinuxMonotonicClock clock;
  std::uint64_t cycle = 0;
  bool run_cycle(const LoopTick&) override {
    if (++cycle == 50) {  // hang (bounded at 5 s so a broken watchdog cannot hang the test)
      const std::int64_t give_up = clock.now_ns() + 5000 * kMs;
      while (!plant->release.load() && clock.now_ns() < give_up) {
      }
    }
    CanFrame f;
    f.id = kCommandId;
    f.length = 1;
    plant->loop_port->send(f);
    return true;
  }
};

struct LoopContext {
  LinuxLoopTimer timer{1 * kMs};
  LoopWatchdog watchdog;
  LoopRunner<16> runner{timer.clock(), timer.timer(), &watchdog};
  CommandingBody body;
};

void run_loop(void* context, const RealtimeResult&) {
  auto* c = static_cast<LoopContext*>(context);
  c->timer.timer().start();
  c->runner.run(c->body, 100);
}

// The safe reaction, from the watchdog thread: hold + fault bit.
void on_watchdog(void* context, const WatchdogEvent& event) {
  auto* plant = static_cast<Plant*>(context);
  if (event.verdict == WatchdogVerdict::kTripped) {
    CanFrame hold;
    hold.id = kHoldId;
    hold.length = 1;
    plant->watchdog_port->send(hold);
    plant->fault_word.fetch_or(momenta::fault::kWatchdog);
  } else if (event.verdict == WatchdogVerdict::kRecovered) {
    plant->recovered.fetch_add(1);  // the bit stays latched: clearing it is the operator's call
  }
}
}  // namespace

TEST_GROUP(StuckLoopReaction){};

TEST(StuckLoopReaction, WatchdogHoldsTheDrivesAndRaisesTheFaultBit) {
  static Plant plant;
  static LoopContext loop;
  plant.loop_port = plant.bus.attach();
  plant.watchdog_port = plant.bus.attach();
  plant.drives = plant.bus.attach();
  loop.body.plant = &plant;
  RealtimeThread rt;
  RealtimeConfig config;
  config.lock_memory = false;
  config.fifo_priority = 0;  // a SCHED_FIFO spinner could starve the supervisor on 1 core
  CHECK_TRUE_TEXT(rt.start(config, &run_loop, &loop, nullptr), rt.last_error());
  LinuxMonotonicClock clock;
  LinuxAbsoluteSleeper sleeper;
  // Arm once the loop runs. 250 ms timeout: far above any scheduling hiccup of a loaded
  // shared machine, so only the deliberate hang trips it.
  for (int i = 0; i < 5000 && loop.watchdog.kicks() == 0u; ++i) {
    sleeper.sleep_until_ns(clock.now_ns() + kMs);
  }
  WatchdogThread supervisor;
  CHECK_TRUE_TEXT(supervisor.start(loop.watchdog, 250 * kMs, 5 * kMs, &on_watchdog, &plant),
                  supervisor.last_error());

  for (int i = 0; i < 5000 && (plant.fault_word.load() & momenta::fault::kWatchdog) == 0u; ++i) {
    sleeper.sleep_until_ns(clock.now_ns() + kMs);
  }
  CHECK_TRUE(plant.fault_word.load() & momenta::fault::kWatchdog);

  // While stuck: the drives got 49 commands, then the hold, and nothing else.
  CanFrame f;
  std::uint32_t commands = 0;
  bool hold_seen = false;
  bool command_after_hold = false;
  while (plant.drives->receive(f) == RxResult::kFrame) {
    if (f.id == kCommandId) {
      ++commands;
      command_after_hold = command_after_hold || hold_seen;
    }
    if (f.id == kHoldId) hold_seen = true;
  }
  CHECK_EQUAL(49u, commands);
  CHECK_TRUE(hold_seen);
  CHECK_FALSE(command_after_hold);

  plant.release.store(true);
  rt.join();
  for (int i = 0; i < 5000 && plant.recovered.load() == 0; ++i) {
    sleeper.sleep_until_ns(clock.now_ns() + kMs);
  }
  supervisor.stop();
  CHECK_EQUAL(100u, loop.runner.cycles());
  CHECK_EQUAL(1u, loop.watchdog.trips());
  CHECK_TRUE(plant.fault_word.load() & momenta::fault::kWatchdog);  // latched
}
