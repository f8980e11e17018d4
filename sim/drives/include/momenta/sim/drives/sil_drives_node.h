// Momenta — simulated joint drives on a CAN bus: the SIL plant (sim/plant) behind the
// catalogue, so a ControllerNode is integrated exactly as on a robot (same frames, same ids).
// Host only (the plant allocates during set-up); advance() itself does not allocate.
//
// Lock-step: the drives advance the plant by exactly one period per complete command set
// received (every joint's JointCommand with one sequence value, or one JointCommandsFd),
// then send the joint state of the new instant. Emulation speed therefore never changes the
// physics: a slow VM only makes the run take longer. start() sends the state at t = 0.
//
// Per joint, what a command's mode does (a rigid plant in torque mode underneath):
//   kTorque / kMotorTorque   τ_m = tau_Nm (the plant clamps to the torque limit)
//   kPositionReference       the drive's own loop τ_m = K_P (q_ref − q) − K_D q̇ + g_j(q)
//   kBrake                   a brake modelled as that loop about q at the brake onset
//   kDisabled                τ_m = 0
// State frames: q and q̇ from the SensorModel (encoder quantisation, noise, delay as
// configured), effort = τ_m applied over the interval just ended (EffortKind::kJointTorque),
// classic per-joint frames or one JointStatesFd (timestamp = plant time).
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/hal/can_port.h>
#include <momenta/sim/plant/contacts.h>
#include <momenta/sim/plant/plant.h>
#include <momenta/sim/plant/sensors.h>

#include <cmath>
#include <cstdint>
#include <string>

namespace momenta {
namespace controller {

struct SilDrivesCounters {
  std::uint32_t periods = 0;             // plant advances (= command sets applied)
  std::uint32_t states_sent = 0;         // samples sent (one per period + the start)
  std::uint32_t state_frames_dropped = 0;  // send() refused
  std::uint32_t commands_rejected = 0;   // command frames that did not decode
  std::uint32_t command_gaps = 0;        // command sequence gaps seen
  std::uint32_t mixed_command_sets = 0;  // per-joint frames of one set with different sequences
};

template <class Robot>
class SilDrivesNode {
 public:
  static constexpr int kDof = Robot::kDof;
  static_assert(kDof <= can::kMaxJoints, "the CAN catalogue carries at most kMaxJoints joints");
  using Plant = sil::Plant<Robot>;
  using Sensors = sil::SensorModel<Robot>;
  using Vec = typename Plant::Vec;

  struct Options {
    can::IdMap ids;
    double period_s = 1e-3;
    bool fd_states = false;    // JointStatesFd (needs an FD port) instead of per-joint frames
    Vec drive_kp = Vec::Constant(2000.0);  // drive position loop / brake [Nm/rad]
    Vec drive_kd = Vec::Constant(60.0);    // [Nms/rad]
  };

  explicit SilDrivesNode(platform::CanPort& port) : port_(port) {}

  // Plant and sensor options, start pose. false with *error saying which part refused.
  bool init(const typename Plant::Options& plant_options, const typename Sensors::Options& sensor_options,
            const Options& options, const Vec& q0, std::string* error) {
    if (!(options.period_s > 0.0) || !std::isfinite(options.period_s)) {
      if (error != nullptr) *error = "SilDrivesNode: period_s must be finite and > 0";
      return false;
    }
    if (!options.ids.valid()) {
      if (error != nullptr) *error = "SilDrivesNode: the IdMap puts ids outside the id space";
      return false;
    }
    if (options.fd_states && !port_.fd_enabled()) {
      if (error != nullptr) *error = "SilDrivesNode: fd_states needs a CAN FD port";
      return false;
    }
    if (!plant_.init(plant_options, error) || !sensors_.init(sensor_options, error)) return false;
    if (!plant_.reset(q0, Vec::Zero())) {
      if (error != nullptr) *error = "SilDrivesNode: start pose q0 is not finite";
      return false;
    }
    options_ = options;
    return true;
  }

  Plant& plant() { return plant_; }
  const Plant& plant() const { return plant_; }
  Sensors& sensors() { return sensors_; }
  const SilDrivesCounters& counters() const { return counters_; }
  double time_s() const { return plant_.time_s(); }
  const Vec& applied_torque() const { return tau_applied_; }

  // Test hook: the next n samples are not sent (their sequence values are used up, so the
  // controller sees a gap, as after frames lost on the bus).
  void drop_next_states(int n) { drop_states_ = n; }

  // Sends the state at the current plant time.
  void start() { send_state(); }

  // Drains the receive queue; applies at most one complete command set (the newest) and then
  // advances one period and sends the new state. true when the plant advanced.
  bool step() {
    bool complete = false;
    for (int i = 0; i < 256; ++i) {
      platform::CanFrame f;
      const platform::RxResult rx = port_.receive(f);
      if (rx != platform::RxResult::kFrame && rx != platform::RxResult::kErrorFrame) break;
      if (rx == platform::RxResult::kFrame && on_frame(f)) complete = true;
    }
    if (!complete) return false;
    apply_command();
    plant_.advance(options_.period_s);
    ++counters_.periods;
    send_state();
    return true;
  }

 private:
  // true when this frame completed a command set.
  bool on_frame(const platform::CanFrame& f) {
    const can::Identified which = can::identify(f, options_.ids);
    if (which.kind == can::MessageKind::kJointCommand) {
      if (which.joint >= kDof) return false;
      can::JointCommand m;
      if (!can::decode(f, m, options_.ids).ok()) {
        ++counters_.commands_rejected;
        return false;
      }
      const auto u = static_cast<std::size_t>(m.joint);
      slot_[u] = m;
      fresh_[u] = true;
      for (int j = 0; j < kDof; ++j) {
        if (!fresh_[static_cast<std::size_t>(j)]) return false;
      }
      bool same = true;
      for (int j = 0; j < kDof; ++j) {
        const auto v = static_cast<std::size_t>(j);
        fresh_[v] = false;
        same = same && slot_[v].sequence == slot_[0].sequence;
        mode_[v] = slot_[v].mode;
        tau_cmd_(j) = slot_[v].tau_Nm;
        q_ref_(j) = slot_[v].q_ref_rad;
      }
      if (!same) ++counters_.mixed_command_sets;  // still applied: each joint's newest command
      note_sequence(slot_[0].sequence);
      return true;
    }
    if (which.kind == can::MessageKind::kJointCommandsFd) {
      can::JointCommandsFd m;
      if (!can::decode(f, m, options_.ids).ok() || m.joint_count != kDof) {
        ++counters_.commands_rejected;
        return false;
      }
      for (int j = 0; j < kDof; ++j) {
        const auto u = static_cast<std::size_t>(j);
        mode_[u] = m.mode[u];
        tau_cmd_(j) = m.tau_Nm[u];
        q_ref_(j) = m.q_ref_rad[u];
      }
      note_sequence(m.sequence);
      return true;
    }
    return false;
  }

  void note_sequence(std::uint8_t s) {
    if (command_sequence_.accept(s) == can::SequenceCheck::kGap) ++counters_.command_gaps;
  }

  void apply_command() {
    Vec g;
    Robot::gravity_torque(plant_.q(), g);
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const can::DriveMode m = mode_[u];
      if (m == can::DriveMode::kBrake) {
        if (!braking_[u]) q_brake_(j) = plant_.q()(j);
        braking_[u] = true;
      } else {
        braking_[u] = false;
      }
      double tau = 0.0;
      if (m == can::DriveMode::kTorque || m == can::DriveMode::kMotorTorque) {
        tau = tau_cmd_(j);
      } else if (m == can::DriveMode::kPositionReference || m == can::DriveMode::kBrake) {
        const double target = m == can::DriveMode::kBrake ? q_brake_(j) : q_ref_(j);
        tau = options_.drive_kp(j) * (target - plant_.q()(j)) - options_.drive_kd(j) * plant_.qd()(j) + g(j);
      }
      tau_cmd_applied_(j) = tau;
    }
    plant_.set_command(tau_cmd_applied_);
  }

  static double clip(double v, double limit) { return v > limit ? limit : (v < -limit ? -limit : v); }

  void send_state() {
    const typename Sensors::Measurement m = sensors_.sample(plant_);
    tau_applied_ = plant_.tau_motor();
    const std::uint8_t seq = state_sequence_.next();
    ++counters_.states_sent;
    if (drop_states_ > 0) {
      --drop_states_;
      return;
    }
    platform::CanFrame f;
    if (options_.fd_states) {
      can::JointStatesFd s;
      s.joint_count = kDof;
      s.effort_kind = can::EffortKind::kJointTorque;
      s.timestamp_us = static_cast<std::uint64_t>(std::llround(m.t_s * 1e6));
      for (int j = 0; j < kDof; ++j) {
        const auto u = static_cast<std::size_t>(j);
        s.q_rad[u] = clip(m.q(j), 8.388);
        s.qd_rad_s[u] = clip(m.qd(j), 16.38);
        s.effort[u] = clip(tau_applied_(j), 327.6);
      }
      s.sequence = seq;
      if (!can::encode(s, f, options_.ids).ok() || port_.send(f) != platform::TxResult::kOk) {
        ++counters_.state_frames_dropped;
      }
      return;
    }
    for (int j = 0; j < kDof; ++j) {
      can::JointState s;
      s.joint = j;
      s.q_rad = clip(m.q(j), 8.388);
      s.qd_rad_s = clip(m.qd(j), 16.38);
      s.effort = clip(tau_applied_(j), 163.8);
      s.effort_kind = can::EffortKind::kJointTorque;
      s.sequence = seq;
      if (!can::encode(s, f, options_.ids).ok() || port_.send(f) != platform::TxResult::kOk) {
        ++counters_.state_frames_dropped;
      }
    }
  }

  platform::CanPort& port_;
  Options options_;
  Plant plant_;
  Sensors sensors_;
  SilDrivesCounters counters_;
  can::JointCommand slot_[can::kMaxJoints];
  bool fresh_[can::kMaxJoints] = {};
  can::DriveMode mode_[can::kMaxJoints] = {};
  bool braking_[can::kMaxJoints] = {};
  Vec tau_cmd_ = Vec::Zero(), q_ref_ = Vec::Zero(), q_brake_ = Vec::Zero();
  Vec tau_cmd_applied_ = Vec::Zero(), tau_applied_ = Vec::Zero();
  can::SequenceCounter state_sequence_;
  can::SequenceMonitor command_sequence_;
  int drop_states_ = 0;
};

}  // namespace controller
}  // namespace momenta
