// The shared HAL helpers every backend relies on (can_port.h, can_error.h).
#include "momenta/hal/can_error.h"
#include "momenta/hal/can_port.h"

#include <CppUTest/TestHarness.h>

using namespace momenta::platform;

namespace {
int as_int(BusState s) { return static_cast<int>(s); }
}  // namespace

TEST_GROUP(CanHal){};

TEST(CanHal, BusStateFollowsErrorFrames) {
  const BusState all[] = {BusState::kActive, BusState::kPassive, BusState::kBusOff};
  for (BusState s : all) {
    // bus-off wins even over "restarted" in the same frame
    CHECK_EQUAL(as_int(BusState::kBusOff),
                as_int(next_bus_state(s, make_error_frame(kErrorClassBusOff | kErrorClassRestarted))));
    CHECK_EQUAL(as_int(BusState::kActive),
                as_int(next_bus_state(s, make_error_frame(kErrorClassRestarted))));
    CHECK_EQUAL(as_int(BusState::kPassive),
                as_int(next_bus_state(s, make_error_frame(kErrorClassController, kControllerRxPassive))));
    CHECK_EQUAL(as_int(BusState::kActive),
                as_int(next_bus_state(s, make_error_frame(kErrorClassController, kControllerActive))));
    // warnings, arbitration, protocol errors: no state change
    CHECK_EQUAL(as_int(s), as_int(next_bus_state(s, make_error_frame(kErrorClassController,
                                                                     kControllerTxWarning))));
    CHECK_EQUAL(as_int(s), as_int(next_bus_state(s, make_error_frame(kErrorClassLostArbitration))));
    // passive bits without the controller class are not read
    CHECK_EQUAL(as_int(s), as_int(next_bus_state(s, make_error_frame(kErrorClassProtocol,
                                                                     kControllerRxPassive))));
    CanFrame data;  // a data frame never changes the state
    data.id = kErrorClassBusOff;
    CHECK_EQUAL(as_int(s), as_int(next_bus_state(s, data)));
  }
}

TEST(CanHal, ErrorFrameLayoutIsTheKernels) {
  const CanFrame f = make_error_frame(kErrorClassController | kErrorClassCounters,
                                      kControllerTxPassive, 200, 17);
  CHECK_TRUE(f.error);
  CHECK_EQUAL(8, f.length);
  CHECK_EQUAL(0x204u, f.id);  // CAN_ERR_CRTL | CAN_ERR_CNT in linux/can/error.h
  CHECK_EQUAL(0x20, f.data[1]);
  CHECK_EQUAL(200, f.data[6]);
  CHECK_EQUAL(17, f.data[7]);
}

TEST(CanHal, FilterMatchesIdMaskAndFormat) {
  CanFrame f;
  f.id = 0x123;
  const CanFilter any{0x120, 0x7F0, IdFormat::kAny};
  const CanFilter standard{0x120, 0x7F0, IdFormat::kStandard};
  const CanFilter extended{0x120, 0x7F0, IdFormat::kExtended};
  CHECK_TRUE(filter_accepts(any, f));
  CHECK_TRUE(filter_accepts(standard, f));
  CHECK_FALSE(filter_accepts(extended, f));
  f.extended = true;
  CHECK_TRUE(filter_accepts(any, f));
  CHECK_FALSE(filter_accepts(standard, f));
  CHECK_TRUE(filter_accepts(extended, f));
  f.id = 0x133;
  CHECK_FALSE(filter_accepts(any, f));
}

TEST(CanHal, TxCheckRefusesWhatNoBusCarries) {
  CanFrame ok;
  ok.id = 0x7FF;
  ok.length = 8;
  CHECK_TRUE(check_tx_frame(ok, false) == TxResult::kOk);
  CanFrame fd = ok;
  fd.fd = true;
  fd.length = 48;
  fd.bit_rate_switch = true;
  CHECK_TRUE(check_tx_frame(fd, true) == TxResult::kOk);
  CHECK_TRUE(check_tx_frame(fd, false) == TxResult::kInvalidFrame);
  for (std::uint8_t len = 0; len <= 64; ++len) {
    CanFrame l = fd;
    l.length = len;
    const bool allowed = len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 ||
                         len == 32 || len == 48 || len == 64;
    CHECK_EQUAL(allowed, check_tx_frame(l, true) == TxResult::kOk);
  }
  CanFrame e = ok;
  e.extended = true;
  e.id = 0x1FFFFFFF;
  CHECK_TRUE(check_tx_frame(e, false) == TxResult::kOk);
  e.id = 0x20000000;
  CHECK_TRUE(check_tx_frame(e, false) == TxResult::kInvalidFrame);
}

TEST(CanHal, FilterCheckBoundsCountAndIds) {
  CanFilter f[kMaxCanFilters + 1];
  CHECK_TRUE(check_filters(f, kMaxCanFilters) == PortStatus::kOk);
  CHECK_TRUE(check_filters(f, kMaxCanFilters + 1) == PortStatus::kInvalidArgument);
  CHECK_TRUE(check_filters(nullptr, 0) == PortStatus::kOk);
  CHECK_TRUE(check_filters(nullptr, 1) == PortStatus::kInvalidArgument);
  f[0] = CanFilter{0x1FFFFFFF, 0x1FFFFFFF, IdFormat::kExtended};
  CHECK_TRUE(check_filters(f, 1) == PortStatus::kOk);
  f[0].format = IdFormat::kStandard;
  CHECK_TRUE(check_filters(f, 1) == PortStatus::kInvalidArgument);
}
