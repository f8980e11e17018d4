// Momenta — the controller node's sample assembly: joint-state frames in, one validated
// sample per control period out (controller_node.h).
//
//   intake(frame)   decodes JointState (classic, one frame per joint) or JointStatesFd (one
//                   frame for all joints); a frame that does not decode, carries a motor-current
//                   effort or the wrong joint count is rejected (the node counts it and sets
//                   fault::kFrameRejected)
//   assemble()      classic: a sample is complete when every joint has a fresh frame of ONE
//                   sequence value (the drives send them as one burst)
//   take()          the sequence check of a complete sample: a late duplicate is stale (not
//                   used), a gap says how many periods the sample bridges
//   count_missing() cycles without a new sample (the node's joint-state timeout)
//   validate()      range check against the robot's limits and the configuration's margins
//
// The codec calls for joint states (can::decode of JointState / JointStatesFd) are here and
// nowhere else in the node. No heap, no exceptions, no RTTI.
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/platform/controller/node_config.h>
#include <momenta/faults.h>
#include <momenta/hal/can_frame.h>
#include <momenta/scalar.h>

#include <cstddef>
#include <cstdint>

namespace momenta {
namespace controller {

template <class Robot, class S = double>
class SampleAssembly {
 public:
  static constexpr int kDof = Robot::kDof;
  using Sample = JointSample<Robot, S>;
  using Config = NodeConfig<Robot, S>;

  enum class Intake : std::uint8_t {
    kTaken,     // a joint-state frame for this robot, stored
    kRejected,  // a joint-state frame that cannot be used (decode, effort kind, joint count)
    kSpare,     // a classic joint-state frame of a slot this robot has not got
  };
  // What take() found.
  struct Taken {
    bool fresh = false;     // a complete sample was waiting
    bool stale = false;     // ... and it repeats the last sequence value: not used
    bool gap = false;       // ... frames were lost before it
    std::uint32_t steps = 1;  // control periods since the previous sample (1 + frames lost)
  };

  // kind is can::identify()'s verdict on f (kJointState or kJointStatesFd; joint for classic).
  Intake intake(const platform::CanFrame& f, const can::Identified& which, const can::IdMap& ids) {
    if (which.kind == can::MessageKind::kJointState) {
      if (which.joint >= kDof) return Intake::kSpare;
      can::JointState m;
      if (!can::decode(f, m, ids).ok() || m.effort_kind != can::EffortKind::kJointTorque) return Intake::kRejected;
      const auto u = static_cast<std::size_t>(m.joint);
      slot_[u] = m;
      slot_fresh_[u] = true;
      newest_classic_sequence_ = m.sequence;
      return Intake::kTaken;
    }
    can::JointStatesFd m;
    if (!can::decode(f, m, ids).ok() || m.joint_count != kDof || m.effort_kind != can::EffortKind::kJointTorque) {
      return Intake::kRejected;
    }
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      incoming_.q_rad(j) = static_cast<S>(m.q_rad[u]);
      incoming_.qd_rad_s(j) = static_cast<S>(m.qd_rad_s[u]);
      incoming_.tau_Nm(j) = static_cast<S>(m.effort[u]);
    }
    incoming_.sequence = m.sequence;
    fresh_ = true;
    return Intake::kTaken;
  }

  // Classic frames: a burst may straddle two cycles, and a newer burst may start before an
  // older one completed: frames older than the newest sequence seen are dropped (that sample
  // is lost: the sequence check reports the gap), the newer ones wait for the rest of their
  // burst.
  void assemble() {
    bool complete = true;
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      if (slot_fresh_[u] && slot_[u].sequence != newest_classic_sequence_) slot_fresh_[u] = false;
      complete = complete && slot_fresh_[u];
    }
    if (!complete) return;
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      slot_fresh_[u] = false;
      incoming_.q_rad(j) = static_cast<S>(slot_[u].q_rad);
      incoming_.qd_rad_s(j) = static_cast<S>(slot_[u].qd_rad_s);
      incoming_.tau_Nm(j) = static_cast<S>(slot_[u].effort);
    }
    incoming_.sequence = newest_classic_sequence_;
    fresh_ = true;
  }

  // The complete sample, if one waits (sample() holds it). A sample that is not stale counts
  // as seen and restarts the missing-sample count.
  Taken take() {
    Taken t;
    if (!fresh_) return t;
    fresh_ = false;
    t.fresh = true;
    // Samples are due one per cycle: the cycles since the last one used are the clock that
    // tells a gap of 256 or more from a short one (sequence.h, explicit wrap handling).
    const std::uint32_t due = 1u + static_cast<std::uint32_t>(cycles_without_sample_);
    const can::SequenceCheck check = sequence_.accept(incoming_.sequence, due);
    if (check == can::SequenceCheck::kRepeated) {
      t.stale = true;  // a late duplicate: the newer data was already used
      return t;
    }
    if (check == can::SequenceCheck::kGap) {
      t.gap = true;
      t.steps = 1u + sequence_.last_missing;
    }
    seen_ = true;
    cycles_without_sample_ = 0;
    return t;
  }
  const Sample& sample() const { return incoming_; }

  // Called once per cycle after take(): true when more than timeout_cycles cycles have passed
  // without a new sample since the first one.
  bool count_missing(bool new_sample, int timeout_cycles) {
    if (new_sample || !seen_) return false;
    ++cycles_without_sample_;
    return cycles_without_sample_ > timeout_cycles;
  }
  bool seen() const { return seen_; }
  bool flowing() const { return seen_ && cycles_without_sample_ == 0; }

  // Range check of one sample against the robot's limits (Config margins). Cannot fail;
  // false for NaN/Inf anywhere or any value outside its range (fault::kSensorRange or
  // kNonFiniteInput set in faults). Static so other sample sources (an MCU's ADC path) use
  // the same rule.
  static bool validate(const Sample& s, const Config& c, FaultWord& faults) {
    bool ok = true;
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const S q = s.q_rad(j), qd = s.qd_rad_s(j), tau = s.tau_Nm(j);
      if (!(scalar::isfinite(q) && scalar::isfinite(qd) && scalar::isfinite(tau))) {
        faults.set(fault::kNonFiniteInput);
        ok = false;
        continue;
      }
      const double lo = Robot::kPositionLower[u], hi = Robot::kPositionUpper[u];
      if (lo != 0.0 || hi != 0.0) {
        if (q < static_cast<S>(lo) - c.position_margin_rad || static_cast<S>(hi) + c.position_margin_rad < q) ok = false;
      }
      const double vmax = Robot::kVelocityLimit[u];
      if (vmax > 0.0 && c.velocity_factor * static_cast<S>(vmax) < scalar::abs(qd)) ok = false;
      const double emax = Robot::kEffortLimit[u];
      if (emax > 0.0 && c.effort_factor * static_cast<S>(emax) < scalar::abs(tau)) ok = false;
      if (!ok) faults.set(fault::kSensorRange);
    }
    return ok;
  }

 private:
  can::JointState slot_[can::kMaxJoints];
  bool slot_fresh_[can::kMaxJoints] = {};
  std::uint8_t newest_classic_sequence_ = 0;
  Sample incoming_;
  bool fresh_ = false;
  bool seen_ = false;
  int cycles_without_sample_ = 0;
  can::SequenceMonitor sequence_;
};

}  // namespace controller
}  // namespace momenta
