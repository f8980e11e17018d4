// Loopback-only behaviour: more than two ports, per-port overflow, concurrent senders.
#include "momenta/drivers/loopback_can_bus.h"

#include <atomic>
#include <thread>

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;

namespace {
using Bus = momenta::drivers::LoopbackCanBus<4, 16>;
CanFrame frame(std::uint32_t id, std::uint32_t sequence = 0) {
  CanFrame f;
  f.id = id;
  f.length = 4;
  for (int i = 0; i < 4; ++i) f.data[i] = static_cast<std::uint8_t>(sequence >> (8 * i));
  return f;
}
std::uint32_t sequence_of(const CanFrame& f) {
  return static_cast<std::uint32_t>(f.data[0]) | static_cast<std::uint32_t>(f.data[1]) << 8 |
         static_cast<std::uint32_t>(f.data[2]) << 16 | static_cast<std::uint32_t>(f.data[3]) << 24;
}
}  // namespace

TEST_GROUP(LoopbackCanBus) {
  Bus bus;
};

TEST(LoopbackCanBus, EveryOtherPortHearsEachFrame) {
  Bus::Port* p[4];
  for (auto& port : p) port = bus.attach();
  CHECK_TRUE(bus.attach() == nullptr);  // capacity is part of the type
  CHECK_EQUAL(4u, bus.attached());
  CHECK_TRUE(p[2]->send(frame(0x42)) == TxResult::kOk);
  CanFrame got;
  for (int i = 0; i < 4; ++i) {
    const RxResult r = p[i]->receive(got);
    if (i == 2) {
      CHECK_TRUE(r == RxResult::kEmpty);
    } else {
      CHECK_TRUE(r == RxResult::kFrame);
      CHECK_EQUAL(0x42u, got.id);
    }
  }
}

TEST(LoopbackCanBus, OverflowIsCountedOnTheFullPortOnly) {
  Bus::Port* sender = bus.attach();
  Bus::Port* slow = bus.attach();
  Bus::Port* fast = bus.attach();
  const std::uint32_t n = 3 * Bus::depth();
  CanFrame got;
  std::uint32_t fast_received = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    CHECK_TRUE(sender->send(frame(0x10, i)) == TxResult::kOk);
    while (fast->receive(got) == RxResult::kFrame) {
      CHECK_EQUAL(fast_received, sequence_of(got));
      ++fast_received;
    }
  }
  CHECK_EQUAL(n, fast_received);
  CHECK_EQUAL(0u, fast->counters().rx_overflow);
  CHECK_EQUAL(n - Bus::depth(), slow->counters().rx_overflow);
  for (std::uint32_t i = 0; i < Bus::depth(); ++i) {
    CHECK_TRUE(slow->receive(got) == RxResult::kFrame);
    CHECK_EQUAL(i, sequence_of(got));  // the oldest frames were kept, newer ones lost
  }
  CHECK_EQUAL(n, sender->counters().tx_frames);
}

// Two threads send on two ports while a third drains a fourth: every frame is either
// received in its sender's order or counted as overflow, none vanishes.
TEST(LoopbackCanBus, ConcurrentSendersLoseNothingSilently) {
  Bus::Port* s1 = bus.attach();
  Bus::Port* s2 = bus.attach();
  Bus::Port* reader = bus.attach();
  const CanFilter only_senders[] = {{0x100, 0x7FF, IdFormat::kStandard},
                                    {0x200, 0x7FF, IdFormat::kStandard}};
  CHECK_TRUE(reader->set_filters(only_senders, 2) == PortStatus::kOk);
  // s1 and s2 hear each other: filter that out so their rings do not matter.
  CHECK_TRUE(s1->set_filters(nullptr, 0) == PortStatus::kOk);
  CHECK_TRUE(s2->set_filters(nullptr, 0) == PortStatus::kOk);
  const std::uint32_t per_sender = 20000;
  std::atomic<int> running{2};
  auto sender = [&](Bus::Port* port, std::uint32_t id) {
    for (std::uint32_t i = 0; i < per_sender; ++i) port->send(frame(id, i));
    running.fetch_sub(1);
  };
  std::uint32_t received = 0;
  std::uint32_t next[2] = {0, 0};
  bool in_order = true;
  std::thread t1(sender, s1, 0x100);
  std::thread t2(sender, s2, 0x200);
  CanFrame got;
  for (;;) {
    const bool senders_done = running.load() == 0;  // read BEFORE the last receive
    if (reader->receive(got) == RxResult::kFrame) {
      ++received;
      const int k = got.id == 0x100 ? 0 : 1;
      if (sequence_of(got) < next[k]) in_order = false;
      next[k] = sequence_of(got) + 1;
      continue;
    }
    if (senders_done) break;
  }
  t1.join();
  t2.join();
  CHECK_TRUE(in_order);
  CHECK_EQUAL(2 * per_sender, s1->counters().tx_frames + s2->counters().tx_frames);
  CHECK_EQUAL(2 * per_sender, received + reader->counters().rx_overflow);
}
