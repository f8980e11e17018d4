// Momenta — Linux SocketCAN CanPort: one CAN_RAW socket on one interface (can0, vcan0, ...).
//
// - CAN FD: CAN_RAW_FD_FRAMES when requested AND the interface MTU is CANFD_MTU (72);
//   otherwise the port is classic-only (fd_enabled() == false).
// - Filters: CAN_RAW_FILTER (RTR frames are always filtered out: CanFrame has no RTR).
// - Error frames: CAN_RAW_ERR_FILTER = all classes; delivered as RxResult::kErrorFrame in
//   the kernel's layout (can_error.h); they drive state() (bus-off, passive, restarted).
//   state() is therefore "as of the last error frame received": call receive() each cycle.
// - Non-blocking: O_NONBLOCK; EAGAIN/ENOBUFS on send -> kWouldBlock.
// - Receive overflow: SO_RXQ_OVFL (the socket's drop count arrives with each frame).
// - restart(): RTM_NEWLINK with IFLA_CAN_RESTART over rtnetlink, as `ip link set canX type
//   can restart` does. Needs CAP_NET_ADMIN; answers kNotSupported on vcan (no "can" link
//   type) and when not permitted. Never waits: the kernel handles the request inside
//   sendto() and the ack is read with MSG_DONTWAIT (a few syscalls, one netlink socket per
//   call: fine every N cycles while bus-off, not something to call every cycle). Boards
//   can instead auto-restart (`ip link set canX type can restart-ms 100`).
// Open/close allocate nothing; no exceptions. Every failure leaves a reason in last_error().
#pragma once

#include <cstddef>
#include <cstdint>

#include "momenta/hal/can_port.h"

namespace momenta {
namespace drivers {

struct SocketCanOptions {
  bool enable_fd = true;          // ask for CAN FD (granted only on an FD-MTU interface)
  int receive_buffer_bytes = 0;   // SO_RCVBUF; 0 = kernel default
  bool receive_error_frames = true;
};

class SocketCanPort final : public platform::CanPort {
 public:
  SocketCanPort() = default;
  ~SocketCanPort() { close(); }
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  // false with last_error() set (e.g. "socket(AF_CAN, SOCK_RAW, CAN_RAW): Address family
  // not supported by protocol"); the port stays closed. Re-opening closes the old socket.
  bool open(const char* interface_name, const SocketCanOptions& options = SocketCanOptions{});
  void close();
  bool is_open() const { return socket_ >= 0; }
  const char* last_error() const { return error_; }
  int native_handle() const { return socket_; }  // for poll()/epoll in a non-RT thread

  platform::TxResult send(const platform::CanFrame& frame) override;
  platform::RxResult receive(platform::CanFrame& frame) override;
  platform::PortStatus set_filters(const platform::CanFilter* filters,
                                   std::size_t count) override;
  platform::BusState state() const override { return state_; }
  platform::PortStatus restart() override;
  platform::CanPortCounters counters() const override { return counters_; }
  bool fd_enabled() const override { return fd_enabled_; }

  // Frames the kernel delivered that CanFrame cannot represent (RTR; filtered out by
  // default, so non-zero means someone changed the filters underneath): skipped, counted.
  std::uint32_t unsupported_frames() const { return unsupported_frames_; }
  // Frames of a size or length no CAN frame has: receive() answered kError for each.
  std::uint32_t malformed_frames() const { return malformed_frames_; }

  // True when this kernel has AF_CAN at all (socket(AF_CAN, ...) works); reason otherwise.
  static bool kernel_has_can(char* reason, std::size_t reason_size);

 private:
  void set_error(const char* what, int errno_value);

  int socket_ = -1;
  int interface_index_ = 0;
  bool fd_enabled_ = false;
  platform::BusState state_ = platform::BusState::kActive;
  platform::CanPortCounters counters_;
  std::uint32_t unsupported_frames_ = 0;
  std::uint32_t malformed_frames_ = 0;
  char interface_name_[16] = {};
  char error_[160] = {};
};

}  // namespace drivers
}  // namespace momenta
