// Fake-only behaviour: the scripted faults that real buses produce but vcan cannot
// (error frames, error-passive, bus-off and restart, full transmit queue, driver failure).
#include "momenta/drivers/fake_can_port.h"

#include <CppUTest/TestHarness.h>

using momenta::drivers::FakeCanPort;
using namespace momenta::platform;

namespace {
CanFrame frame(std::uint32_t id, std::uint8_t len = 1) {
  CanFrame f;
  f.id = id;
  f.length = len;
  return f;
}
int as_int(TxResult r) { return static_cast<int>(r); }
int as_int(RxResult r) { return static_cast<int>(r); }
int as_int(BusState s) { return static_cast<int>(s); }
int as_int(PortStatus s) { return static_cast<int>(s); }
}  // namespace

TEST_GROUP(FakeCanPortFaults) {
  FakeCanPort port{true};
};

TEST(FakeCanPortFaults, BusOffStopsTransmissionUntilRestart) {
  CHECK_TRUE(port.inject_error(kErrorClassBusOff));
  CHECK_EQUAL(as_int(BusState::kBusOff), as_int(port.state()));
  CHECK_EQUAL(1u, port.counters().bus_off_events);
  CHECK_EQUAL(as_int(TxResult::kBusOff), as_int(port.send(frame(0x10))));
  CHECK_EQUAL(1u, port.counters().tx_dropped);
  CHECK_EQUAL(0u, port.tx_pending());

  CanFrame got;
  CHECK_EQUAL(as_int(RxResult::kErrorFrame), as_int(port.receive(got)));
  CHECK_TRUE(got.error);
  CHECK_EQUAL(kErrorClassBusOff, got.id);
  CHECK_EQUAL(1u, port.counters().error_frames);

  CHECK_EQUAL(as_int(PortStatus::kOk), as_int(port.restart()));
  CHECK_EQUAL(as_int(BusState::kActive), as_int(port.state()));
  CHECK_EQUAL(as_int(TxResult::kOk), as_int(port.send(frame(0x11))));
  CHECK_EQUAL(1u, port.tx_pending());
}

TEST(FakeCanPortFaults, RefusedRestartLeavesBusOff) {
  port.inject_error(kErrorClassBusOff);
  port.set_restart_result(PortStatus::kNotSupported);
  CHECK_EQUAL(as_int(PortStatus::kNotSupported), as_int(port.restart()));
  CHECK_EQUAL(as_int(BusState::kBusOff), as_int(port.state()));
  CHECK_EQUAL(as_int(TxResult::kBusOff), as_int(port.send(frame(0x10))));
  CHECK_EQUAL(1u, port.restarts());
}

TEST(FakeCanPortFaults, EachEntryIntoBusOffIsCounted) {
  port.inject_error(kErrorClassBusOff);
  port.inject_error(kErrorClassBusOff);  // still the same bus-off
  port.restart();
  port.inject_error(kErrorClassBusOff);
  CHECK_EQUAL(2u, port.counters().bus_off_events);
}

TEST(FakeCanPortFaults, ErrorPassiveStillSendsAndRecovers) {
  port.inject_error(kErrorClassController | kErrorClassCounters, kControllerTxPassive, 130, 4);
  CHECK_EQUAL(as_int(BusState::kPassive), as_int(port.state()));
  CHECK_EQUAL(as_int(TxResult::kOk), as_int(port.send(frame(0x20))));
  CanFrame got;
  CHECK_EQUAL(as_int(RxResult::kErrorFrame), as_int(port.receive(got)));
  CHECK_EQUAL(kControllerTxPassive, got.data[1]);
  CHECK_EQUAL(130, got.data[6]);
  CHECK_EQUAL(4, got.data[7]);
  port.inject_error(kErrorClassController, kControllerActive);
  CHECK_EQUAL(as_int(BusState::kActive), as_int(port.state()));
}

TEST(FakeCanPortFaults, ErrorsThatSayNothingAboutStateKeepIt) {
  port.inject_error(kErrorClassController, kControllerRxPassive);
  port.inject_error(kErrorClassLostArbitration);
  port.inject_error(kErrorClassProtocol | kErrorClassBusError);
  CHECK_EQUAL(as_int(BusState::kPassive), as_int(port.state()));
  CanFrame got;
  int errors = 0;
  while (port.receive(got) == RxResult::kErrorFrame) ++errors;
  CHECK_EQUAL(3, errors);
  CHECK_EQUAL(3u, port.counters().error_frames);
}

TEST(FakeCanPortFaults, ErrorFramesBypassFilters) {
  CHECK_EQUAL(as_int(PortStatus::kOk), as_int(port.set_filters(nullptr, 0)));
  port.inject_rx(frame(0x1));
  port.inject_error(kErrorClassNoAck);
  CanFrame got;
  CHECK_EQUAL(as_int(RxResult::kErrorFrame), as_int(port.receive(got)));
  CHECK_EQUAL(as_int(RxResult::kEmpty), as_int(port.receive(got)));
}

TEST(FakeCanPortFaults, FullTransmitQueueWouldBlockAndCounts) {
  port.set_tx_full(true);
  CHECK_EQUAL(as_int(TxResult::kWouldBlock), as_int(port.send(frame(0x30))));
  CHECK_EQUAL(as_int(TxResult::kWouldBlock), as_int(port.send(frame(0x31))));
  CHECK_EQUAL(2u, port.counters().tx_dropped);
  port.set_tx_full(false);
  for (std::uint32_t i = 0; i < FakeCanPort::kTxCapacity; ++i) {
    CHECK_EQUAL(as_int(TxResult::kOk), as_int(port.send(frame(0x100 + i))));
  }
  CHECK_EQUAL(as_int(TxResult::kWouldBlock), as_int(port.send(frame(0x7FF))));
  CHECK_EQUAL(3u, port.counters().tx_dropped);
  CanFrame got;
  for (std::uint32_t i = 0; i < FakeCanPort::kTxCapacity; ++i) {
    CHECK_TRUE(port.take_tx(got));
    CHECK_EQUAL(0x100 + i, got.id);  // recorded in send order
  }
  CHECK_FALSE(port.take_tx(got));
}

TEST(FakeCanPortFaults, DriverFailuresAreReportedNotHidden) {
  port.set_tx_failure(true);
  CHECK_EQUAL(as_int(TxResult::kError), as_int(port.send(frame(0x1))));
  CHECK_EQUAL(1u, port.counters().tx_dropped);
  port.inject_rx(frame(0x2));
  port.set_rx_failure(true);
  CanFrame got = frame(0x55);
  CHECK_EQUAL(as_int(RxResult::kError), as_int(port.receive(got)));
  CHECK_EQUAL(0x55u, got.id);  // untouched
  port.set_rx_failure(false);
  CHECK_EQUAL(as_int(RxResult::kFrame), as_int(port.receive(got)));
  CHECK_EQUAL(0x2u, got.id);
}

TEST(FakeCanPortFaults, ReceiveOverflowIsCounted) {
  for (std::uint32_t i = 0; i < FakeCanPort::kRxCapacity; ++i) CHECK_TRUE(port.inject_rx(frame(i)));
  CHECK_FALSE(port.inject_rx(frame(0x7FF)));
  port.inject_rx_overflow(5);  // e.g. the controller FIFO lost frames
  CHECK_EQUAL(6u, port.counters().rx_overflow);
  CanFrame got;
  CHECK_EQUAL(as_int(RxResult::kFrame), as_int(port.receive(got)));
  CHECK_EQUAL(0u, got.id);  // oldest first; the newest was the one lost
}

TEST(FakeCanPortFaults, ConnectRefusesNonsense) {
  FakeCanPort others[FakeCanPort::kMaxPeers + 1];
  CHECK_FALSE(port.connect(nullptr));
  CHECK_FALSE(port.connect(&port));
  for (std::size_t i = 0; i < FakeCanPort::kMaxPeers; ++i) CHECK_TRUE(port.connect(&others[i]));
  CHECK_FALSE(port.connect(&others[FakeCanPort::kMaxPeers]));
}
