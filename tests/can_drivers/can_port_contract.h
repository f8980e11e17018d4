// The CanPort contract: ONE suite, run unchanged against every backend (fake, loopback,
// SocketCAN). A backend supplies a ContractBus — two FD-capable ports and one classic-only
// port on the same bus, freshly opened for each test — and the suite checks what
// platform/can_port.h promises: frames arrive intact and in order, nobody hears their own
// frames, invalid frames are refused and counted, filters select by id/mask/format, a
// classic port never sees FD, and a flood is accounted for frame by frame (received +
// rx_overflow == sent), never lost silently.
//
// Use: MOMENTA_CAN_CONTRACT_TESTS(GroupName, BackendType) where BackendType has
//   bool open(ContractBus& bus);   const char* error() const;
#pragma once

#include <time.h>

#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <cstring>

#include "momenta/hal/can_port.h"

#include <CppUTest/TestHarness.h>

namespace momenta_test {

using momenta::platform::CanFilter;
using momenta::platform::CanFrame;
using momenta::platform::CanPort;
using momenta::platform::IdFormat;
using momenta::platform::PortStatus;
using momenta::platform::RxResult;
using momenta::platform::TxResult;

struct ContractBus {
  CanPort* a = nullptr;        // FD-capable
  CanPort* b = nullptr;        // FD-capable, hears a
  CanPort* classic = nullptr;  // classic-only, hears a and b
  bool asynchronous = false;   // frames travel through a kernel: allow time to arrive
  unsigned flood_frames = 0;   // sending this many from a without draining must overflow b
};

inline void sleep_ms(long ms) {
  struct timespec t;
  t.tv_sec = ms / 1000;
  t.tv_nsec = (ms % 1000) * 1000000L;
  nanosleep(&t, nullptr);
}

// Next data frame on port (error frames are skipped: vcan/fake produce none unprompted).
inline RxResult receive_data(const ContractBus& bus, CanPort& port, CanFrame& out) {
  const int attempts = bus.asynchronous ? 500 : 1;
  for (int i = 0; i < attempts; ++i) {
    for (int spin = 0; spin < 8; ++spin) {
      const RxResult r = port.receive(out);
      if (r == RxResult::kErrorFrame) continue;
      if (r != RxResult::kEmpty) return r;
      break;
    }
    if (bus.asynchronous) sleep_ms(1);
  }
  return RxResult::kEmpty;
}

inline void expect_nothing(const ContractBus& bus, CanPort& port, const char* where) {
  if (bus.asynchronous) sleep_ms(20);
  CanFrame f;
  RxResult r;
  do {
    r = port.receive(f);
  } while (r == RxResult::kErrorFrame);
  if (r != RxResult::kEmpty) {
    char text[128];
    std::snprintf(text, sizeof text, "%s: expected no frame, got id 0x%X len %u (result %d)",
                  where, static_cast<unsigned>(f.id), static_cast<unsigned>(f.length),
                  static_cast<int>(r));
    FAIL(text);
  }
}

inline CanFrame make_frame(std::uint32_t id, std::uint8_t length, bool fd = false,
                           bool extended = false, bool brs = false, std::uint8_t seed = 0) {
  CanFrame f;
  f.id = id;
  f.length = length;
  f.fd = fd;
  f.extended = extended;
  f.bit_rate_switch = brs;
  for (std::uint8_t i = 0; i < length; ++i) {
    f.data[i] = static_cast<std::uint8_t>(seed * 31u + i * 7u + 1u);
  }
  return f;
}

inline void check_same_frame(const CanFrame& sent, const CanFrame& got) {
  CHECK_EQUAL(sent.id, got.id);
  CHECK_EQUAL(sent.extended, got.extended);
  CHECK_EQUAL(sent.fd, got.fd);
  CHECK_EQUAL(sent.bit_rate_switch, got.bit_rate_switch);
  CHECK_FALSE(got.error);
  CHECK_EQUAL(sent.length, got.length);
  MEMCMP_EQUAL(sent.data, got.data, sent.length);
}

inline void send_ok(CanPort& port, const CanFrame& f) {
  CHECK_EQUAL(static_cast<int>(TxResult::kOk), static_cast<int>(port.send(f)));
}

inline void expect_frame(const ContractBus& bus, CanPort& port, const CanFrame& sent) {
  CanFrame got;
  got.id = 0xDEAD;
  CHECK_EQUAL(static_cast<int>(RxResult::kFrame), static_cast<int>(receive_data(bus, port, got)));
  check_same_frame(sent, got);
}

// --- the contract ----------------------------------------------------------------------

inline void contract_starts_active_and_quiet(ContractBus& bus) {
  CanPort* ports[] = {bus.a, bus.b, bus.classic};
  for (CanPort* p : ports) {
    CHECK_EQUAL(static_cast<int>(momenta::platform::BusState::kActive),
                static_cast<int>(p->state()));
    const auto c = p->counters();
    CHECK_EQUAL(0u, c.tx_frames + c.tx_dropped + c.rx_frames + c.rx_overflow + c.error_frames);
  }
  CHECK_TRUE(bus.a->fd_enabled());
  CHECK_TRUE(bus.b->fd_enabled());
  CHECK_FALSE(bus.classic->fd_enabled());
}

inline void contract_receive_on_empty_leaves_output_untouched(ContractBus& bus) {
  CanFrame f = make_frame(0x123, 3);
  const CanFrame before = f;
  CHECK_EQUAL(static_cast<int>(RxResult::kEmpty), static_cast<int>(bus.b->receive(f)));
  check_same_frame(before, f);
}

inline void contract_classic_frames_arrive_intact(ContractBus& bus) {
  for (std::uint8_t len = 0; len <= 8; ++len) {
    const CanFrame f = make_frame(0x100u + len, len, false, false, false, len);
    send_ok(*bus.a, f);
    expect_frame(bus, *bus.b, f);
    expect_frame(bus, *bus.classic, f);
  }
  const CanFrame ext = make_frame(0x1ABCDEF5u, 8, false, true);
  send_ok(*bus.classic, ext);  // classic ports send too
  expect_frame(bus, *bus.a, ext);
  expect_frame(bus, *bus.b, ext);
  const CanFrame top = make_frame(0x7FF, 1);
  send_ok(*bus.b, top);
  expect_frame(bus, *bus.a, top);
}

inline void contract_fd_frames_arrive_intact(ContractBus& bus) {
  const std::uint8_t lengths[] = {0, 5, 8, 12, 16, 20, 24, 32, 48, 64};
  std::uint8_t seed = 0;
  for (std::uint8_t len : lengths) {
    for (bool brs : {false, true}) {
      const CanFrame f = make_frame(0x18DA00F1u + seed, len, true, true, brs, seed);
      ++seed;
      send_ok(*bus.a, f);
      expect_frame(bus, *bus.b, f);
    }
  }
  const CanFrame std_fd = make_frame(0x321, 64, true, false, true, 9);
  send_ok(*bus.b, std_fd);
  expect_frame(bus, *bus.a, std_fd);
}

inline void contract_classic_port_never_sees_fd(ContractBus& bus) {
  send_ok(*bus.a, make_frame(0x200, 16, true, false, true));
  send_ok(*bus.a, make_frame(0x201, 8, true));  // FD with a classic length is still FD
  const CanFrame marker = make_frame(0x202, 2);
  send_ok(*bus.a, marker);
  expect_frame(bus, *bus.classic, marker);  // the FD frames were never queued before it
  const auto before = bus.classic->counters().tx_dropped;
  CHECK_EQUAL(static_cast<int>(TxResult::kInvalidFrame),
              static_cast<int>(bus.classic->send(make_frame(0x203, 12, true))));
  CHECK_EQUAL(before + 1u, bus.classic->counters().tx_dropped);
  expect_frame(bus, *bus.b, make_frame(0x200, 16, true, false, true));
  expect_frame(bus, *bus.b, make_frame(0x201, 8, true));
  expect_frame(bus, *bus.b, marker);
  expect_nothing(bus, *bus.b, "FD frame refused by the classic port");
}

inline void contract_sender_does_not_hear_itself(ContractBus& bus) {
  send_ok(*bus.a, make_frame(0x10, 1));
  send_ok(*bus.a, make_frame(0x11, 12, true));
  expect_frame(bus, *bus.b, make_frame(0x10, 1));
  expect_nothing(bus, *bus.a, "own frame");
}

inline void contract_invalid_frames_are_refused_and_counted(ContractBus& bus) {
  CanFrame bad_std_id = make_frame(0x800, 1);
  CanFrame bad_ext_id = make_frame(0x20000000u, 1, false, true);
  CanFrame bad_classic_len = make_frame(0x1, 8);
  bad_classic_len.length = 9;
  CanFrame bad_fd_len = make_frame(0x1, 12, true);
  bad_fd_len.length = 13;
  CanFrame bad_fd_len_65 = make_frame(0x1, 64, true);
  bad_fd_len_65.length = 65;
  CanFrame brs_on_classic = make_frame(0x1, 1);
  brs_on_classic.bit_rate_switch = true;
  CanFrame error_flag = make_frame(0x1, 8);
  error_flag.error = true;
  const CanFrame bad[] = {bad_std_id,    bad_ext_id,     bad_classic_len, bad_fd_len,
                          bad_fd_len_65, brs_on_classic, error_flag};
  for (const CanFrame& f : bad) {
    CHECK_EQUAL(static_cast<int>(TxResult::kInvalidFrame), static_cast<int>(bus.a->send(f)));
  }
  const auto c = bus.a->counters();
  CHECK_EQUAL(sizeof bad / sizeof bad[0], c.tx_dropped);
  CHECK_EQUAL(0u, c.tx_frames);
  expect_nothing(bus, *bus.b, "invalid frame");
  expect_nothing(bus, *bus.classic, "invalid frame");
}

inline void contract_frames_keep_send_order(ContractBus& bus) {
  for (std::uint8_t i = 0; i < 24; ++i) {
    send_ok(*bus.a, make_frame(0x400u + (i * 37u) % 0x3F, 8, (i % 3) == 0, false, false, i));
  }
  for (std::uint8_t i = 0; i < 24; ++i) {
    expect_frame(bus, *bus.b, make_frame(0x400u + (i * 37u) % 0x3F, 8, (i % 3) == 0, false, false, i));
  }
  expect_nothing(bus, *bus.b, "after the burst");
}

inline void contract_filters_select_by_id_mask_and_format(ContractBus& bus) {
  const CanFilter filters[] = {
      {0x120, 0x7F0, IdFormat::kStandard},    // 0x120..0x12F, standard only
      {0x00ABC000u, 0x1FFFF000u, IdFormat::kExtended},  // extended 0x00ABCxxx
      {0x555, 0x7FF, IdFormat::kAny},         // exactly 0x555 in either format
  };
  CHECK_EQUAL(static_cast<int>(PortStatus::kOk),
              static_cast<int>(bus.b->set_filters(filters, 3)));
  const CanFrame pass[] = {make_frame(0x120, 1), make_frame(0x12F, 2, true),
                           make_frame(0x00ABC123u, 3, false, true),
                           make_frame(0x555, 4), make_frame(0x555, 5, false, true)};
  const CanFrame stop[] = {make_frame(0x130, 1), make_frame(0x120, 1, false, true),
                           make_frame(0x00ABD000u, 1, false, true), make_frame(0x554, 1),
                           make_frame(0x7AB, 1)};
  for (std::size_t i = 0; i < 5; ++i) {
    send_ok(*bus.a, stop[i]);
    send_ok(*bus.a, pass[i]);
  }
  for (const CanFrame& f : pass) expect_frame(bus, *bus.b, f);
  expect_nothing(bus, *bus.b, "filtered frame");
  // The classic port keeps its own (accept-all) filters.
  for (std::size_t i = 0; i < 5; ++i) {
    if (!stop[i].fd) expect_frame(bus, *bus.classic, stop[i]);
    if (!pass[i].fd) expect_frame(bus, *bus.classic, pass[i]);
  }
}

inline void contract_empty_filter_set_accepts_nothing(ContractBus& bus) {
  CHECK_EQUAL(static_cast<int>(PortStatus::kOk), static_cast<int>(bus.b->set_filters(nullptr, 0)));
  send_ok(*bus.a, make_frame(0x1, 1));
  send_ok(*bus.a, make_frame(0x1, 1, false, true));
  expect_nothing(bus, *bus.b, "empty filter set");
  const CanFilter all{0, 0, IdFormat::kAny};
  CHECK_EQUAL(static_cast<int>(PortStatus::kOk), static_cast<int>(bus.b->set_filters(&all, 1)));
  send_ok(*bus.a, make_frame(0x2, 2));
  expect_frame(bus, *bus.b, make_frame(0x2, 2));
}

inline void contract_bad_filters_are_refused_and_old_ones_kept(ContractBus& bus) {
  CanFilter only_0x42{0x42, 0x7FF, IdFormat::kStandard};
  CHECK_EQUAL(static_cast<int>(PortStatus::kOk), static_cast<int>(bus.b->set_filters(&only_0x42, 1)));
  CanFilter many[momenta::platform::kMaxCanFilters + 1];
  CHECK_EQUAL(static_cast<int>(PortStatus::kInvalidArgument),
              static_cast<int>(bus.b->set_filters(many, momenta::platform::kMaxCanFilters + 1)));
  CHECK_EQUAL(static_cast<int>(PortStatus::kInvalidArgument),
              static_cast<int>(bus.b->set_filters(nullptr, 2)));
  const CanFilter too_wide{0x800, 0x7FF, IdFormat::kStandard};
  CHECK_EQUAL(static_cast<int>(PortStatus::kInvalidArgument),
              static_cast<int>(bus.b->set_filters(&too_wide, 1)));
  send_ok(*bus.a, make_frame(0x43, 1));
  send_ok(*bus.a, make_frame(0x42, 1));
  expect_frame(bus, *bus.b, make_frame(0x42, 1));
  expect_nothing(bus, *bus.b, "old filter still in force");
}

inline void contract_counters_account_for_every_frame(ContractBus& bus) {
  for (std::uint8_t i = 0; i < 10; ++i) send_ok(*bus.a, make_frame(0x60u + i, i % 9));
  CanFrame invalid = make_frame(0x1, 1);
  invalid.length = 9;
  CHECK_EQUAL(static_cast<int>(TxResult::kInvalidFrame), static_cast<int>(bus.a->send(invalid)));
  for (std::uint8_t i = 0; i < 10; ++i) expect_frame(bus, *bus.b, make_frame(0x60u + i, i % 9));
  const auto a = bus.a->counters();
  const auto b = bus.b->counters();
  CHECK_EQUAL(10u, a.tx_frames);
  CHECK_EQUAL(1u, a.tx_dropped);
  CHECK_EQUAL(10u, b.rx_frames);
  CHECK_EQUAL(0u, b.rx_overflow);
  CHECK_EQUAL(0u, b.tx_frames);
}

// Nothing is dropped silently: after a flood, what b received plus what b counted as lost
// equals what a sent. A marker frame after the drain lets backends that learn their loss
// count with the next frame (SocketCAN's SO_RXQ_OVFL) report it.
inline void contract_flood_is_counted_frame_by_frame(ContractBus& bus) {
  CHECK_TRUE_TEXT(bus.flood_frames > 0, "backend must declare a flood size");
  std::uint32_t sent = 0;
  for (unsigned i = 0; i < bus.flood_frames; ++i) {
    if (bus.a->send(make_frame(0x700, 8, false, false, false, static_cast<std::uint8_t>(i))) ==
        TxResult::kOk) {
      ++sent;
    }
  }
  std::uint32_t received = 0;
  CanFrame f;
  while (receive_data(bus, *bus.b, f) == RxResult::kFrame) ++received;
  const CanFrame marker = make_frame(0x701, 1);
  send_ok(*bus.a, marker);
  ++sent;
  expect_frame(bus, *bus.b, marker);
  ++received;
  const auto b = bus.b->counters();
  UT_PRINT(StringFromFormat("flood: %u sent, %u received, %u counted as rx_overflow",
                            static_cast<unsigned>(sent), static_cast<unsigned>(received),
                            static_cast<unsigned>(b.rx_overflow)).asCharString());
  CHECK_TRUE_TEXT(b.rx_overflow > 0, "the flood did not overflow b: flood_frames too small");
  CHECK_EQUAL(bus.a->counters().tx_frames, sent);
  CHECK_EQUAL(received, b.rx_frames);
  CHECK_EQUAL(sent, received + b.rx_overflow);
}

inline void contract_restart_of_active_port_is_harmless(ContractBus& bus) {
  const PortStatus r = bus.a->restart();
  CHECK_TRUE(r == PortStatus::kOk || r == PortStatus::kNotSupported);
  CHECK_EQUAL(static_cast<int>(momenta::platform::BusState::kActive),
              static_cast<int>(bus.a->state()));
  send_ok(*bus.a, make_frame(0x77, 7));
  expect_frame(bus, *bus.b, make_frame(0x77, 7));
}

}  // namespace momenta_test

#define MOMENTA_CAN_CONTRACT_TEST(GROUP, NAME) \
  TEST(GROUP, NAME) { ::momenta_test::contract_##NAME(bus); }

#define MOMENTA_CAN_CONTRACT_TESTS(GROUP, BACKEND)                          \
  TEST_GROUP(GROUP) {                                                       \
    BACKEND backend;                                                        \
    ::momenta_test::ContractBus bus;                                        \
    void setup() override { CHECK_TRUE_TEXT(backend.open(bus), backend.error()); } \
  };                                                                        \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, starts_active_and_quiet)                 \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, receive_on_empty_leaves_output_untouched) \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, classic_frames_arrive_intact)            \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, fd_frames_arrive_intact)                 \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, classic_port_never_sees_fd)              \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, sender_does_not_hear_itself)             \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, invalid_frames_are_refused_and_counted)  \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, frames_keep_send_order)                  \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, filters_select_by_id_mask_and_format)    \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, empty_filter_set_accepts_nothing)        \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, bad_filters_are_refused_and_old_ones_kept) \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, counters_account_for_every_frame)        \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, flood_is_counted_frame_by_frame)         \
  MOMENTA_CAN_CONTRACT_TEST(GROUP, restart_of_active_port_is_harmless)
