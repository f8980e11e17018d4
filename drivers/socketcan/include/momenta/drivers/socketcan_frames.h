// Momenta — conversion between the kernel's struct canfd_frame and platform::CanFrame, the
// only place SocketCAN's flag bits are interpreted. Pure functions: tested on any Linux
// host, even one whose kernel has no AF_CAN (tests/can_drivers).
#pragma once

#include <linux/can.h>

#include <cstddef>

#include "momenta/hal/can_frame.h"

namespace momenta {
namespace drivers {
namespace socketcan {

enum class KernelFrameKind : unsigned char {
  kData = 0,         // a data frame, converted
  kError = 1,        // an error frame (CAN_ERR_FLAG), converted to the can_error.h layout
  kUnsupported = 2,  // RTR: CanFrame cannot carry it; out untouched
  kMalformed = 3,    // wrong size, or a length the frame type does not allow; out untouched
};

// bytes: what read()/recvmsg() returned (CAN_MTU = classic, CANFD_MTU = FD).
KernelFrameKind from_kernel(const struct canfd_frame& in, std::size_t bytes,
                            platform::CanFrame& out);

// Fills out for write(); returns the byte count to write (CAN_MTU or CANFD_MTU). The frame
// must have passed platform::check_tx_frame().
std::size_t to_kernel(const platform::CanFrame& in, struct canfd_frame& out);

}  // namespace socketcan
}  // namespace drivers
}  // namespace momenta
