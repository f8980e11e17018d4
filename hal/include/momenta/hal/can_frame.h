// Momenta — one CAN frame, classic or FD, as plain data.
//
// The one frame type shared by the HAL (platform/can_port.h), every driver (drivers/) and
// the message catalogue codec (protocol/). No heap, no exceptions: usable on the
// MCU. Layout follows SocketCAN's struct canfd_frame so the Linux driver copies, never
// converts field meanings.
#pragma once

#include <cstdint>

namespace momenta {
namespace platform {

struct CanFrame {
  static constexpr std::uint8_t kMaxClassicLength = 8;
  static constexpr std::uint8_t kMaxFdLength = 64;

  std::uint32_t id = 0;       // 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;      // 29-bit identifier
  bool fd = false;            // CAN FD frame (length up to 64)
  bool bit_rate_switch = false;  // FD only: data phase at the fast bit rate
  bool error = false;         // error frame reported by the controller/driver (data = reason)
  std::uint8_t length = 0;    // payload bytes: 0..8 classic; FD: 0..8,12,16,20,24,32,48,64
  std::uint8_t data[kMaxFdLength] = {};
};

// CAN FD's allowed payload lengths; a frame with any other length is malformed.
constexpr bool valid_length(const CanFrame& f) {
  if (!f.fd) return f.length <= CanFrame::kMaxClassicLength;
  const std::uint8_t n = f.length;
  return n <= 8 || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}

constexpr bool valid_id(const CanFrame& f) {
  return f.extended ? f.id <= 0x1FFFFFFFu : f.id <= 0x7FFu;
}

}  // namespace platform
}  // namespace momenta
