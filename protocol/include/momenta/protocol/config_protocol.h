// Momenta — the CAN configuration protocol: parameter ids and their range table, the request
// checks and the acknowledgement (the ConfigWrite / ConfigAck frames are generated_codec.h's).
#pragma once

#include <momenta/protocol/codes.h>
#include <momenta/protocol/generated_codec.h>
#include <momenta/protocol/signal.h>

#include <cstdint>

namespace momenta {
namespace can {

// Configuration protocol. The host sends ConfigWrite{parameter, joint, transaction, value};
// the controller checks it (check_config_write: known id, joint, integer-ness, range table;
// then its own consistency rules, e.g. γ_contact < γ_collision -> kRejected), applies it
// between two cycles, and answers ConfigAck{same parameter/joint/transaction, result, value in
// effect after the request}. Every ConfigWrite frame with the catalogue id gets an ack, also a
// malformed one (result kMalformedRequest, fields as far as readable). Values are sent as
// int32 counts of 1e-4 (±214748.3647) for every parameter.
enum class ConfigParameter : std::uint8_t {
  kMomentumGain = 1,             // K_I per joint [1/s]       (seed: ṙ = −K_I r + K_I τ_K)
  kContactThreshold = 2,         // γ_contact per joint [Nm]
  kCollisionThreshold = 3,       // γ_collision per joint [Nm]
  kEnergyGain = 4,               // K_O of σ [1/s]
  kSigmaContactThreshold = 5,    // [W]
  kSigmaCollisionThreshold = 6,  // [W]
  kHysteresisRatio = 7,          // (0, 1]
  kDebounceOnSamples = 8,        // [samples]
  kDebounceOffSamples = 9,       // [samples]
  kResidualCombination = 10,     // 0 momentum only, 1 energy only, 2 either, 3 both
  kReactionStrategy = 11,        // strategy code 0..kMaxReactionCode
  kReflexGain = 12,              // K_R of the reflex τ = K_R r + g(q) [-]
  kHeartbeatPeriod = 13,         // Status period [ms]
};
constexpr std::uint8_t kAllJoints = 15;  // ConfigWrite.joint: every joint / not per-joint

struct ConfigParameterSpec {
  ConfigParameter id;
  const char* name;
  const char* unit;
  double min;
  double max;
  bool per_joint;  // joint = 0..dof-1 or kAllJoints; else joint must be kAllJoints
  bool integer;
};
constexpr ConfigParameterSpec kConfigParameters[] = {
    {ConfigParameter::kMomentumGain, "momentum_gain", "1/s", 0.1, 1000.0, true, false},
    {ConfigParameter::kContactThreshold, "contact_threshold", "Nm", 0.01, 1000.0, true, false},
    {ConfigParameter::kCollisionThreshold, "collision_threshold", "Nm", 0.01, 1000.0, true, false},
    {ConfigParameter::kEnergyGain, "energy_gain", "1/s", 0.1, 1000.0, false, false},
    {ConfigParameter::kSigmaContactThreshold, "sigma_contact_threshold", "W", 0.001, 100000.0, false, false},
    {ConfigParameter::kSigmaCollisionThreshold, "sigma_collision_threshold", "W", 0.001, 100000.0, false, false},
    {ConfigParameter::kHysteresisRatio, "hysteresis_ratio", "", 0.01, 1.0, false, false},
    {ConfigParameter::kDebounceOnSamples, "debounce_on_samples", "samples", 1.0, 1000.0, false, true},
    {ConfigParameter::kDebounceOffSamples, "debounce_off_samples", "samples", 1.0, 1000.0, false, true},
    {ConfigParameter::kResidualCombination, "residual_combination", "", 0.0, 3.0, false, true},
    {ConfigParameter::kReactionStrategy, "reaction_strategy", "", 0.0, static_cast<double>(kMaxReactionCode), false, true},
    {ConfigParameter::kReflexGain, "reflex_gain", "", 0.0, 100.0, false, false},
    {ConfigParameter::kHeartbeatPeriod, "heartbeat_period", "ms", 10.0, 1000.0, false, true},
};
constexpr int kConfigParameterCount = static_cast<int>(sizeof(kConfigParameters) / sizeof(kConfigParameters[0]));

// nullptr for an unknown id.
constexpr const ConfigParameterSpec* find_config_parameter(std::uint8_t id) {
  for (const ConfigParameterSpec& p : kConfigParameters) {
    if (static_cast<std::uint8_t>(p.id) == id) return &p;
  }
  return nullptr;
}
// The table checks of a request for a robot with `dof` joints (consistency between
// parameters is the receiver's: kRejected). kApplied means "may be applied".
constexpr ConfigResult check_config_write(const ConfigWrite& w, int dof) {
  const ConfigParameterSpec* p = find_config_parameter(w.parameter);
  if (p == nullptr) return ConfigResult::kUnknownParameter;
  if (p->per_joint ? (w.joint != kAllJoints && static_cast<int>(w.joint) >= dof) : w.joint != kAllJoints) {
    return ConfigResult::kBadJoint;
  }
  if (!detail::is_finite(w.value) || w.value < p->min || w.value > p->max) return ConfigResult::kOutOfRange;
  if (p->integer && static_cast<double>(static_cast<std::int64_t>(w.value)) != w.value) {
    return ConfigResult::kNotInteger;
  }
  return ConfigResult::kApplied;
}

constexpr ConfigAck make_config_ack(const ConfigWrite& w, ConfigResult result, double value_in_effect) {
  ConfigAck a;
  a.parameter = w.parameter;
  a.joint = w.joint;
  a.result = result;
  a.transaction = w.transaction;
  a.value = value_in_effect;
  return a;
}

// The ack for a frame that carried the ConfigWrite id but did not decode: what is readable
// (parameter, joint, transaction bytes) is echoed, result kMalformedRequest, value 0.
inline ConfigAck malformed_request_ack(const CanFrame& f) {
  ConfigAck a;
  a.result = ConfigResult::kMalformedRequest;
  if (f.length >= 1u) a.parameter = f.data[0];
  if (f.length >= 2u) a.joint = static_cast<std::uint8_t>(f.data[1] & 0x0Fu);
  if (f.length >= 3u) a.transaction = f.data[2];
  return a;
}

}  // namespace can
}  // namespace momenta
