// The SocketCAN driver's frame conversion, on any host (no AF_CAN needed): kernel frames
// built with linux/can.h's own flags, so the error-frame and bus-off decoding of the real
// driver is checked here, where vcan cannot produce them.
#include "momenta/drivers/socketcan_frames.h"
#include "momenta/hal/can_error.h"

#include <linux/can/error.h>

#include <cstring>

#include <CppUTest/TestHarness.h>

using namespace momenta::drivers::socketcan;
using namespace momenta::platform;

namespace {
int as_int(KernelFrameKind k) { return static_cast<int>(k); }
struct canfd_frame kernel_frame(canid_t id, unsigned char len) {
  struct canfd_frame k;
  std::memset(&k, 0, sizeof k);
  k.can_id = id;
  k.len = len;
  for (unsigned char i = 0; i < len; ++i) k.data[i] = static_cast<unsigned char>(0xA0 + i);
  return k;
}
}  // namespace

TEST_GROUP(SocketCanFrames){};

TEST(SocketCanFrames, KernelBusOffErrorFrameDrivesTheState) {
  struct canfd_frame k = kernel_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_CNT, CAN_ERR_DLC);
  k.data[6] = 255;
  k.data[7] = 3;
  CanFrame f;
  CHECK_EQUAL(as_int(KernelFrameKind::kError), as_int(from_kernel(k, CAN_MTU, f)));
  CHECK_TRUE(f.error);
  CHECK_EQUAL(static_cast<std::uint32_t>(CAN_ERR_BUSOFF | CAN_ERR_CNT), f.id);
  CHECK_EQUAL(255, f.data[6]);
  CHECK_EQUAL(3, f.data[7]);
  CHECK_TRUE(next_bus_state(BusState::kActive, f) == BusState::kBusOff);

  struct canfd_frame restarted = kernel_frame(CAN_ERR_FLAG | CAN_ERR_RESTARTED, CAN_ERR_DLC);
  CHECK_EQUAL(as_int(KernelFrameKind::kError), as_int(from_kernel(restarted, CAN_MTU, f)));
  CHECK_TRUE(next_bus_state(BusState::kBusOff, f) == BusState::kActive);

  struct canfd_frame passive = kernel_frame(CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_DLC);
  passive.data[1] = CAN_ERR_CRTL_TX_PASSIVE;
  CHECK_EQUAL(as_int(KernelFrameKind::kError), as_int(from_kernel(passive, CAN_MTU, f)));
  CHECK_TRUE(next_bus_state(BusState::kActive, f) == BusState::kPassive);
}

TEST(SocketCanFrames, DataFramesRoundTripEveryLengthAndFlag) {
  const unsigned char fd_lengths[] = {0, 1, 8, 12, 16, 20, 24, 32, 48, 64};
  for (bool fd : {false, true}) {
    for (bool extended : {false, true}) {
      for (unsigned char len : fd_lengths) {
        if (!fd && len > 8) continue;
        CanFrame sent;
        sent.id = extended ? 0x1ABCDEF0u : 0x7F0u;
        sent.extended = extended;
        sent.fd = fd;
        sent.bit_rate_switch = fd && (len % 2 == 0);
        sent.length = len;
        for (unsigned char i = 0; i < len; ++i) sent.data[i] = static_cast<unsigned char>(i * 3);
        struct canfd_frame k;
        const std::size_t bytes = to_kernel(sent, k);
        CHECK_EQUAL(fd ? CANFD_MTU : CAN_MTU, bytes);
        CHECK_EQUAL(extended, (k.can_id & CAN_EFF_FLAG) != 0u);
        CanFrame got;
        CHECK_EQUAL(as_int(KernelFrameKind::kData), as_int(from_kernel(k, bytes, got)));
        CHECK_EQUAL(sent.id, got.id);
        CHECK_EQUAL(sent.extended, got.extended);
        CHECK_EQUAL(sent.fd, got.fd);
        CHECK_EQUAL(sent.bit_rate_switch, got.bit_rate_switch);
        CHECK_FALSE(got.error);
        CHECK_EQUAL(sent.length, got.length);
        MEMCMP_EQUAL(sent.data, got.data, len);
      }
    }
  }
}

TEST(SocketCanFrames, WhatCanFrameCannotCarryIsRefusedNotGuessed) {
  CanFrame untouched;
  untouched.id = 0x55;
  CanFrame f = untouched;
  struct canfd_frame rtr = kernel_frame(0x123 | CAN_RTR_FLAG, 0);
  CHECK_EQUAL(as_int(KernelFrameKind::kUnsupported), as_int(from_kernel(rtr, CAN_MTU, f)));
  struct canfd_frame ok = kernel_frame(0x123, 8);
  CHECK_EQUAL(as_int(KernelFrameKind::kMalformed), as_int(from_kernel(ok, 10, f)));  // size
  struct canfd_frame long_classic = kernel_frame(0x123, 8);
  long_classic.len = 9;
  CHECK_EQUAL(as_int(KernelFrameKind::kMalformed), as_int(from_kernel(long_classic, CAN_MTU, f)));
  struct canfd_frame odd_fd = kernel_frame(0x123, 12);
  odd_fd.len = 13;
  CHECK_EQUAL(as_int(KernelFrameKind::kMalformed), as_int(from_kernel(odd_fd, CANFD_MTU, f)));
  struct canfd_frame fd_error = kernel_frame(CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8);
  CHECK_EQUAL(as_int(KernelFrameKind::kMalformed), as_int(from_kernel(fd_error, CANFD_MTU, f)));
  CHECK_EQUAL(untouched.id, f.id);  // never half-written
}
