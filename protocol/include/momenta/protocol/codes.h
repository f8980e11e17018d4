// Momenta — codes carried in CAN catalogue frames (values are the bus interface: never
// renumber). generated_codec.h static_asserts each enumerator against the DBC's VAL_ table.
#pragma once

#include <cstdint>

namespace momenta {
namespace can {


// Same values as momenta::ContactLevel (core/detection/collision_detector.h; a test checks).
enum class EventLevel : std::uint8_t { kNone = 0, kContact = 1, kCollision = 2 };
// What the joint-state "effort" field holds: measured joint torque τ_J [Nm] (or force [N] on a
// prismatic joint), or motor current [A] for closed architectures (seed: current-based detection).
enum class EffortKind : std::uint8_t { kJointTorque = 0, kMotorCurrent = 1 };
// What a drive does with a command (matches the reaction layer's Command kinds).
enum class DriveMode : std::uint8_t {
  kDisabled = 0,           // no torque, brakes per the drive's own policy
  kTorque = 1,             // tau_Nm is the joint torque to apply
  kMotorTorque = 2,        // tau_Nm is the motor-side torque (elastic joints: τ_m)
  kPositionReference = 3,  // track q_ref_rad with the drive's own position loop
  kBrake = 4,              // engage the brake
};
constexpr std::uint8_t kMaxDriveMode = 4;
// Controller state in the heartbeat.
enum class ControllerMode : std::uint8_t {
  kInitialising = 0,
  kRunning = 1,    // monitoring, no contact
  kContact = 2,    // contact level asserted, task continues
  kReacting = 3,   // a reaction strategy is active
  kStopped = 4,    // stopped (strategy 1 or a stop request)
  kFault = 5,      // stopped on a fault; see fault_word
};
constexpr std::uint8_t kMaxControllerMode = 5;
// Reaction strategy codes 0..kMaxReactionCode, as core's reaction Strategy enum:
// 0 none, 1 stop (brake), 2 stop (freeze + high-gain hold), 3 reflex τ = K_R r + g(q),
// 4 zero gravity, 5 floating, 6 reflex torque, 7 admittance, 8 time scaling,
// 9 task preserving, 10 collaboration (seed: "Robot reaction strategy"), 11 impedance
// (core's reaction/impedance_reaction.h). tests/can_catalogue checks this list against core's
// Strategy names and momenta.dbc's value table.
constexpr std::uint8_t kMaxReactionCode = 11;
constexpr int kMaxSeverity = 4;  // as CollisionDetector::kMaxSeverity

// The bus a node is configured for (BusConfig in the node's configuration).
enum class BusKind : std::uint8_t {
  kUntimed = 0,   // no bit rate given (vcan, loopback, fake): no budget was computed
  kClassic = 1,   // classical CAN at the nominal bit rate
  kFd = 2,        // CAN FD with bit rate switch
};
constexpr std::uint8_t kMaxBusKind = 2;

enum class ConfigResult : std::uint8_t {
  kApplied = 0,            // in effect from the next cycle; ack.value = the new value
  kUnknownParameter = 1,   // no such parameter id
  kOutOfRange = 2,         // outside the range table (kConfigParameters)
  kBadJoint = 3,           // joint >= dof, or a joint given for a scalar parameter
  kNotInteger = 4,         // an integer parameter with a fractional value
  kRejected = 5,           // the receiver's consistency rules (e.g. γ_contact >= γ_collision)
  kNotAllowed = 6,         // not in the current controller mode (e.g. while reacting)
  kMalformedRequest = 7,   // the ConfigWrite frame itself did not decode
  kOverBudget = 8,         // the configuration would not fit the bus (load or a deadline miss)
};
constexpr std::uint8_t kMaxConfigResult = 8;

constexpr const char* to_string(ConfigResult r) {
  switch (r) {
    case ConfigResult::kApplied: return "applied";
    case ConfigResult::kUnknownParameter: return "unknown parameter";
    case ConfigResult::kOutOfRange: return "value outside the parameter's range";
    case ConfigResult::kBadJoint: return "joint index not valid for this parameter";
    case ConfigResult::kNotInteger: return "integer parameter given a fractional value";
    case ConfigResult::kRejected: return "rejected by the controller's consistency rules";
    case ConfigResult::kNotAllowed: return "not allowed in the current mode";
    case ConfigResult::kMalformedRequest: return "malformed request frame";
    case ConfigResult::kOverBudget: return "the configuration would not fit the bus";
  }
  return "unknown";
}

}  // namespace can
}  // namespace momenta
