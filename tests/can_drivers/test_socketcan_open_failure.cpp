// SocketCAN opening must fail cleanly, with a reason, where there is no CAN: this host
// kernel has no AF_CAN at all. Where the kernel has CAN, a missing interface is used.
#include "momenta/drivers/socketcan_port.h"

#include <cstring>

#include <CppUTest/TestHarness.h>

using momenta::drivers::SocketCanPort;
using namespace momenta::platform;

TEST_GROUP(SocketCanOpenFailure){};

TEST(SocketCanOpenFailure, FailsWithAReasonAndStaysSafe) {
  char reason[160] = {};
  const bool has_can = SocketCanPort::kernel_has_can(reason, sizeof reason);
  SocketCanPort port;
  const char* name = has_can ? "momenta-none0" : "vcan0";
  CHECK_FALSE(port.open(name));
  CHECK_FALSE(port.is_open());
  const char* why = port.last_error();
  if (has_can) {
    CHECK_TRUE_TEXT(std::strstr(why, "momenta-none0") != nullptr, why);
  } else {
    CHECK_TRUE_TEXT(std::strstr(why, "AF_CAN") != nullptr, why);
    CHECK_TRUE_TEXT(std::strstr(reason, "AF_CAN") != nullptr, reason);
    STRCMP_EQUAL(reason, why);  // the probe and open() report the same cause
  }
  // A closed port refuses everything and counts the refusal.
  CanFrame f;
  f.id = 0x1;
  CHECK_TRUE(port.send(f) == TxResult::kError);
  CHECK_EQUAL(1u, port.counters().tx_dropped);
  CHECK_TRUE(port.receive(f) == RxResult::kError);
  CHECK_TRUE(port.set_filters(nullptr, 0) == PortStatus::kError);
  CHECK_TRUE(port.restart() == PortStatus::kError);
}

TEST(SocketCanOpenFailure, RejectsBadInterfaceNames) {
  SocketCanPort port;
  CHECK_FALSE(port.open(nullptr));
  CHECK_TRUE(std::strstr(port.last_error(), "interface name") != nullptr);
  CHECK_FALSE(port.open(""));
  CHECK_FALSE(port.open("a-name-longer-than-ifnamsiz"));
  CHECK_TRUE(std::strstr(port.last_error(), "IFNAMSIZ") != nullptr);
}
