// Momenta HAL — one CAN port (a controller on a bus), classic CAN and CAN FD.
//
// Every call is non-blocking and bounded, so the control loop can call it every cycle.
// Backends: drivers/socketcan (Linux raw sockets), drivers/fake (scriptable, for tests),
// drivers/loopback (an in-process bus); tests/can_drivers runs ONE contract suite against
// each. Nothing is dropped silently: every frame a port refuses or loses is counted in
// CanPortCounters, which the controller reports on its status frame.
#pragma once

#include <cstddef>
#include <cstdint>

#include "momenta/hal/can_error.h"
#include "momenta/hal/can_frame.h"
#include "momenta/hal/interface.h"

namespace momenta {
namespace platform {

enum class TxResult : std::uint8_t {
  kOk = 0,            // queued for transmission
  kWouldBlock = 1,    // transmit queue full: frame NOT sent (retry next cycle or drop)
  kBusOff = 2,        // controller is bus-off: frame NOT sent; restart() first
  kInvalidFrame = 3,  // bad id/length, or an FD frame on a classic-only port: NOT sent
  kError = 4,         // any other driver/OS failure: NOT sent
};

enum class RxResult : std::uint8_t {
  kFrame = 0,       // a data frame was written to the output
  kErrorFrame = 1,  // an error frame (CanFrame::error, layout in can_error.h) was written
  kEmpty = 2,       // nothing pending; the output is untouched
  kError = 3,       // driver/OS failure; the output is untouched
};

enum class PortStatus : std::uint8_t {
  kOk = 0,
  kInvalidArgument = 1,  // e.g. more than kMaxCanFilters filters, bad id/mask
  kNotSupported = 2,     // the backend cannot do this (e.g. restart on vcan)
  kError = 3,            // driver/OS failure
};

// Which identifier format a filter matches.
enum class IdFormat : std::uint8_t { kAny = 0, kStandard = 1, kExtended = 2 };

// Accept a data frame when (frame.id & mask) == (id & mask) and its format matches.
// Error frames bypass the filters (they are about the bus, not a message).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  IdFormat format = IdFormat::kAny;
};

constexpr std::size_t kMaxCanFilters = 16;

constexpr bool filter_accepts(const CanFilter& filter, const CanFrame& frame) {
  if (filter.format == IdFormat::kStandard && frame.extended) return false;
  if (filter.format == IdFormat::kExtended && !frame.extended) return false;
  return (frame.id & filter.mask) == (filter.id & filter.mask);
}

// Monotonic counters since open (wrap at 2^32). Each loss is counted exactly once.
struct CanPortCounters {
  std::uint32_t tx_frames = 0;     // send() == kOk
  std::uint32_t tx_dropped = 0;    // send() != kOk (the frame did not leave this port)
  std::uint32_t rx_frames = 0;     // data frames delivered by receive()
  std::uint32_t rx_overflow = 0;   // frames lost because a receive buffer was full
  std::uint32_t error_frames = 0;  // error frames delivered by receive()
  std::uint32_t bus_off_events = 0;  // transitions into BusState::kBusOff
};

class CanPort {
 public:
  // Queue one frame. Never blocks. Anything but kOk means the frame was not sent and
  // counters().tx_dropped grew by one.
  virtual TxResult send(const CanFrame& frame) = 0;

  // Take the oldest pending frame (data or error). Never blocks. Frames are delivered in
  // bus order; a port never receives the frames it sent itself.
  virtual RxResult receive(CanFrame& frame) = 0;

  // Replace the acceptance filters. count == 0 accepts no data frames (error frames still
  // come through). A freshly opened port accepts everything. On any failure the previous
  // filters stay in force.
  virtual PortStatus set_filters(const CanFilter* filters, std::size_t count) = 0;

  // Fault confinement state, as last reported by the controller.
  virtual BusState state() const = 0;

  // Leave bus-off (or reset the controller). kNotSupported where the backend cannot
  // (documented per driver); the state stays what it was on failure.
  virtual PortStatus restart() = 0;

  virtual CanPortCounters counters() const = 0;

  // True when this port sends and receives CAN FD frames (a classic-only port refuses to
  // send them and never receives them).
  virtual bool fd_enabled() const = 0;

  MOMENTA_HAL_INTERFACE_MEMBERS(CanPort);  // interface.h: no virtual destructor on purpose
};

// Checks a frame before it is queued; shared by every backend so they refuse the same
// frames. Returns kOk or kInvalidFrame.
constexpr TxResult check_tx_frame(const CanFrame& frame, bool port_fd_enabled) {
  if (frame.error) return TxResult::kInvalidFrame;  // error frames come from controllers
  if (!valid_id(frame) || !valid_length(frame)) return TxResult::kInvalidFrame;
  if (frame.fd && !port_fd_enabled) return TxResult::kInvalidFrame;
  if (!frame.fd && frame.bit_rate_switch) return TxResult::kInvalidFrame;
  return TxResult::kOk;
}

// Checks a filter set; shared by every backend. kOk or kInvalidArgument.
constexpr PortStatus check_filters(const CanFilter* filters, std::size_t count) {
  if (count > kMaxCanFilters) return PortStatus::kInvalidArgument;
  if (count > 0 && filters == nullptr) return PortStatus::kInvalidArgument;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t limit =
        filters[i].format == IdFormat::kStandard ? 0x7FFu : 0x1FFFFFFFu;
    if (filters[i].id > limit || filters[i].mask > limit) return PortStatus::kInvalidArgument;
  }
  return PortStatus::kOk;
}

}  // namespace platform
}  // namespace momenta
