// Momenta HAL — what a CAN error frame says, and the bus state it implies.
//
// Every driver delivers controller/bus errors as a CanFrame with error = true in ONE layout:
// SocketCAN's (linux/can/error.h), so the Linux driver copies the kernel's frame as it is
// and the fake driver scripts the very same bytes:
//   id      = error class bits (kErrorClass* below; SocketCAN's can_id without CAN_ERR_FLAG)
//   data[1] = controller status (kControllerStatus* below), valid with kErrorClassController
//   data[6] = transmit error counter, data[7] = receive error counter (with kErrorClassCounters)
//   length  = 8
// Values are the kernel's; they are part of this interface and never renumbered.
#pragma once

#include <cstdint>

#include "momenta/hal/can_frame.h"

namespace momenta {
namespace platform {

// Error classes (CAN_ERR_* in linux/can/error.h).
constexpr std::uint32_t kErrorClassTxTimeout = 0x001u;
constexpr std::uint32_t kErrorClassLostArbitration = 0x002u;
constexpr std::uint32_t kErrorClassController = 0x004u;  // data[1] holds the status
constexpr std::uint32_t kErrorClassProtocol = 0x008u;
constexpr std::uint32_t kErrorClassTransceiver = 0x010u;
constexpr std::uint32_t kErrorClassNoAck = 0x020u;
constexpr std::uint32_t kErrorClassBusOff = 0x040u;
constexpr std::uint32_t kErrorClassBusError = 0x080u;
constexpr std::uint32_t kErrorClassRestarted = 0x100u;  // controller back to error-active
constexpr std::uint32_t kErrorClassCounters = 0x200u;   // data[6], data[7] valid

// Controller status in data[1] (CAN_ERR_CRTL_*).
constexpr std::uint8_t kControllerRxOverflow = 0x01u;
constexpr std::uint8_t kControllerTxOverflow = 0x02u;
constexpr std::uint8_t kControllerRxWarning = 0x04u;
constexpr std::uint8_t kControllerTxWarning = 0x08u;
constexpr std::uint8_t kControllerRxPassive = 0x10u;
constexpr std::uint8_t kControllerTxPassive = 0x20u;
constexpr std::uint8_t kControllerActive = 0x40u;  // back to error-active

// Fault confinement state of the local controller (ISO 11898-1). Error-warning is a flavour
// of active (still transmits normally) and is reported through error frames only.
enum class BusState : std::uint8_t {
  kActive = 0,   // normal operation
  kPassive = 1,  // error counter >= 128: still sends, but cannot signal errors actively
  kBusOff = 2,   // counter > 255: the controller no longer transmits until restarted
};

// Builds an error frame in the layout above (used by the fake driver and by tests).
inline CanFrame make_error_frame(std::uint32_t error_class, std::uint8_t controller_status = 0,
                                 std::uint8_t tx_errors = 0, std::uint8_t rx_errors = 0) {
  CanFrame f;
  f.error = true;
  f.id = error_class;
  f.length = 8;
  f.data[1] = controller_status;
  f.data[6] = tx_errors;
  f.data[7] = rx_errors;
  return f;
}

// The state an error frame moves the controller to. Cannot fail: a frame that says
// nothing about the state (arbitration lost, protocol error, ...) leaves it unchanged.
// Bus-off wins over everything else in the same frame; "restarted" or "active" bring the
// controller back to kActive; passive bits move it to kPassive.
inline BusState next_bus_state(BusState current, const CanFrame& error_frame) {
  if (!error_frame.error) return current;
  const std::uint32_t cls = error_frame.id;
  if ((cls & kErrorClassBusOff) != 0u) return BusState::kBusOff;
  if ((cls & kErrorClassRestarted) != 0u) return BusState::kActive;
  if ((cls & kErrorClassController) != 0u) {
    const std::uint8_t st = error_frame.data[1];
    if ((st & (kControllerRxPassive | kControllerTxPassive)) != 0u) return BusState::kPassive;
    if ((st & kControllerActive) != 0u) return BusState::kActive;
  }
  return current;
}

}  // namespace platform
}  // namespace momenta
