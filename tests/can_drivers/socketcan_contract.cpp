// The CanPort contract against real SocketCAN (vcan in the test VM, or any CAN interface),
// plus what only SocketCAN can show: a classic-MTU interface, restart over netlink.
//
// Run: momenta-can-contract-socketcan[-static] [--iface vcan0] [--classic-iface vcan1]
//      [CppUTest options]   (or MOMENTA_CAN_IFACE / MOMENTA_CAN_CLASSIC_IFACE)
// Exit 77 with "skipped: ..." when the kernel has no AF_CAN or the interface is missing:
// ctest shows it as skipped, and the VM harness (which expects 0) fails loudly.
#include "momenta/drivers/socketcan_port.h"

#include <net/if.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "can_port_contract.h"

#include <CppUTest/CommandLineTestRunner.h>

namespace momenta_test {
namespace {
const char* g_interface = "vcan0";
const char* g_classic_interface = nullptr;  // optional: an interface with MTU 16

struct SocketCanBackend {
  momenta::drivers::SocketCanPort a;
  momenta::drivers::SocketCanPort b;
  momenta::drivers::SocketCanPort classic;
  const char* why = "";
  bool open(ContractBus& bus) {
    momenta::drivers::SocketCanOptions fd;
    momenta::drivers::SocketCanOptions no_fd;
    no_fd.enable_fd = false;
    if (!a.open(g_interface, fd)) return fail(a);
    if (!b.open(g_interface, fd)) return fail(b);
    if (!classic.open(g_interface, no_fd)) return fail(classic);
    if (!a.fd_enabled()) {
      why = "the contract interface must be CAN FD (MTU 72); pass a classic one as --classic-iface";
      return false;
    }
    bus.a = &a;
    bus.b = &b;
    bus.classic = &classic;
    bus.asynchronous = true;
    bus.flood_frames = 4000;  // far beyond the default receive buffer (~200 frames)
    return true;
  }
  bool fail(const momenta::drivers::SocketCanPort& p) {
    why = p.last_error();
    return false;
  }
  const char* error() const { return why; }
};
}  // namespace
}  // namespace momenta_test

MOMENTA_CAN_CONTRACT_TESTS(SocketCanContract, momenta_test::SocketCanBackend)

using momenta::drivers::SocketCanPort;
using namespace momenta::platform;

TEST_GROUP(SocketCanSpecific){};

TEST(SocketCanSpecific, ClassicMtuInterfaceRefusesFd) {
  if (momenta_test::g_classic_interface == nullptr) {
    UT_PRINT("no classic interface given (--classic-iface): check not run");
    return;
  }
  SocketCanPort a;
  SocketCanPort b;
  CHECK_TRUE_TEXT(a.open(momenta_test::g_classic_interface), a.last_error());
  CHECK_TRUE_TEXT(b.open(momenta_test::g_classic_interface), b.last_error());
  // FD asked for, not granted on MTU 16. If this fails, the interface given is not
  // classic-only: the harness should have run `ip link set <iface> mtu 16`.
  CHECK_FALSE_TEXT(a.fd_enabled(), "--classic-iface is CAN FD (MTU 72), expected MTU 16");
  CHECK_TRUE(a.send(momenta_test::make_frame(0x1, 12, true)) == TxResult::kInvalidFrame);
  const CanFrame classic = momenta_test::make_frame(0x2, 8);
  momenta_test::ContractBus bus;
  bus.asynchronous = true;
  momenta_test::send_ok(a, classic);
  momenta_test::expect_frame(bus, b, classic);
}

TEST(SocketCanSpecific, RestartOnVirtualBusIsNotSupportedAndSaysWhy) {
  SocketCanPort a;
  CHECK_TRUE_TEXT(a.open(momenta_test::g_interface), a.last_error());
  const PortStatus r = a.restart();
  // vcan has no "can" link type: the kernel answers EOPNOTSUPP. On a real controller that
  // is not bus-off the kernel answers EBUSY, which restart() reports as kOk.
  CHECK_TRUE(r == PortStatus::kNotSupported || r == PortStatus::kOk);
  if (r == PortStatus::kNotSupported) {
    CHECK_TRUE_TEXT(std::strstr(a.last_error(), "IFLA_CAN_RESTART") != nullptr, a.last_error());
  }
  CHECK_TRUE(a.state() == BusState::kActive);
}

TEST(SocketCanSpecific, MissingInterfaceFailsWithItsName) {
  SocketCanPort p;
  CHECK_FALSE(p.open("momenta-none0"));
  CHECK_TRUE_TEXT(std::strstr(p.last_error(), "momenta-none0") != nullptr, p.last_error());
}

int main(int argc, char** argv) {
  if (const char* env = std::getenv("MOMENTA_CAN_IFACE")) momenta_test::g_interface = env;
  if (const char* env = std::getenv("MOMENTA_CAN_CLASSIC_IFACE")) {
    momenta_test::g_classic_interface = env;
  }
  // Take our options out; pass the rest to CppUTest.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--iface") == 0 && i + 1 < argc) {
      momenta_test::g_interface = argv[++i];
    } else if (std::strcmp(argv[i], "--classic-iface") == 0 && i + 1 < argc) {
      momenta_test::g_classic_interface = argv[++i];
    } else {
      argv[kept++] = argv[i];
    }
  }
  argc = kept;
  char reason[160] = {};
  if (!SocketCanPort::kernel_has_can(reason, sizeof reason)) {
    std::printf("skipped: no AF_CAN in this kernel (%s)\n", reason);
    return 77;
  }
  if (if_nametoindex(momenta_test::g_interface) == 0) {
    std::printf("skipped: no CAN interface '%s' (create one: ip link add dev %s type vcan)\n",
                momenta_test::g_interface, momenta_test::g_interface);
    return 77;
  }
  if (momenta_test::g_classic_interface != nullptr &&
      if_nametoindex(momenta_test::g_classic_interface) == 0) {
    std::printf("FAILED: --classic-iface '%s' does not exist\n",
                momenta_test::g_classic_interface);
    return 2;
  }
  std::printf("SocketCAN contract on '%s' (classic-only interface: %s)\n",
              momenta_test::g_interface,
              momenta_test::g_classic_interface ? momenta_test::g_classic_interface : "none");
  return CommandLineTestRunner::RunAllTests(argc, argv);
}
