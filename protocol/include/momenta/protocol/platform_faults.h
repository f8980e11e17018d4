// Momenta — fault bits 16..31 of the 32-bit fault word: platform and driver faults.
//
// core/include/momenta/faults.h owns bits 0..15 (the algorithms) and reserves 16..31 for the
// platform; this header is where those upper bits are defined. The Status frame of the CAN
// catalogue (catalogue.h, momenta.dbc: Status.fault_word) carries the whole word as-is, so
// bit positions are part of the bus interface: never renumber, only append.
//
// Each bit names a condition a driver or the controller loop detects; the documented safe
// reaction is the controller's (a "hold" keeps the last command with the brakes ready, a
// "stop" engages strategy 1: brake or freeze + high-gain hold).
#pragma once

#include <momenta/faults.h>

#include <cstdint>

namespace momenta {
namespace fault {

// A joint-state frame missed its deadline (rx timeout: no fresh q, q̇, τ for a cycle budget).
// Reaction: stop — the residual cannot be computed without the state.
constexpr std::uint32_t kJointStateTimeout = 1u << 16;
// A sequence counter skipped values (frames lost between sender and receiver).
// Reaction: hold for one gap, stop when gaps repeat (the policy is the controller's).
constexpr std::uint32_t kSequenceGap = 1u << 17;
// The local CAN controller is bus-off (transmits nothing until restarted). Reaction: stop.
constexpr std::uint32_t kBusOff = 1u << 18;
// A report (event, residual, status) could not be queued for transmission; the Status frame's
// dropped_reports counts them. Reaction: none for streams, stop if a CollisionEvent was lost.
constexpr std::uint32_t kTxOverflow = 1u << 19;
// The control loop stopped making progress (stuck loop seen by the watchdog). Reaction: stop.
constexpr std::uint32_t kWatchdog = 1u << 20;
// The receive queue overflowed: frames were lost before the loop could read them.
constexpr std::uint32_t kRxOverflow = 1u << 21;
// A received frame with a catalogue id was rejected by the decoder (wrong length, value out
// of range, malformed): its data was not used. Reaction: as for a missing frame.
constexpr std::uint32_t kFrameRejected = 1u << 22;
// The controller is error-passive or reports bus errors (the bus is degrading).
constexpr std::uint32_t kBusErrorPassive = 1u << 23;
// The control loop missed its deadline (an overrun; counts are the loop timer's).
constexpr std::uint32_t kLoopOverrun = 1u << 24;
// A command frame (controller -> drives) is missing at the drive side (drive timeout).
constexpr std::uint32_t kCommandTimeout = 1u << 25;
// The node's configuration does not fit its bus (protocol bus_budget.h: worst-case
// load above the limit or a message that misses its deadline). Reaction: stop until a
// configuration that fits is installed.
constexpr std::uint32_t kBusOverBudget = 1u << 26;
// 27..31: free, reserved for later platform faults.

// All platform bits defined above, and the mask of the platform half of the word.
constexpr std::uint32_t kPlatformDefined = kJointStateTimeout | kSequenceGap | kBusOff | kTxOverflow |
                                           kWatchdog | kRxOverflow | kFrameRejected |
                                           kBusErrorPassive | kLoopOverrun | kCommandTimeout | kBusOverBudget;
constexpr std::uint32_t kPlatformMask = 0xFFFF0000u;
static_assert((kPlatformDefined & ~kPlatformMask) == 0u, "platform faults live in bits 16..31");

}  // namespace fault
}  // namespace momenta
