// Momenta — the controller node's transmit side: commands and reports on the bus, each with
// its own sequence counter (controller_node.h).
//
//   commands    every cycle: 7 classic JointCommand or one JointCommandsFd (FD port only)
//   residuals   every residual_period_cycles: ResidualLo/Hi (both frames of one sample carry
//               one sequence value) or ResidualStreamFd
//   event       CollisionEvent on every change of level / body / reaction / severity, repeated
//               every event_repeat_cycles while detected; retried every cycle until sent, and
//               a detection that cannot reach the bus within the heartbeat period is reported
//               lost (the node stops: platform_faults.h)
//   status      Status every heartbeat_period_cycles (and on the first cycle), each followed by
//               a BusBudget
//   ack         ConfigAck
// A refused report frame is counted (NodeCounters::dropped_reports, on the next Status) and
// sets fault::kTxOverflow; its sequence counter advances only when sent. The codec calls for
// everything the node sends (can::encode) are here and nowhere else in the node.
// No heap, no exceptions, no RTTI.
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/protocol/platform_faults.h>
#include <momenta/platform/controller/fault_supervisor.h>
#include <momenta/platform/controller/node_config.h>
#include <momenta/hal/can_port.h>
#include <momenta/reaction/reaction_manager.h>

#include <cstddef>
#include <cstdint>

namespace momenta {
namespace controller {

template <class Robot, class S = double>
class ReportScheduler {
 public:
  static constexpr int kDof = Robot::kDof;
  using Vector = typename Robot::template Vector<S>;
  using Config = NodeConfig<Robot, S>;
  using CommandType = Command<Robot, S>;

  // What the CollisionEvent reports this cycle.
  struct EventState {
    can::EventLevel level = can::EventLevel::kNone;
    int severity = 0;
    std::uint8_t reaction = 0;  // strategy code
    int isolated_body = -1;
  };

  // port, config, counters and faults must outlive the scheduler (the node owns them all).
  ReportScheduler(platform::CanPort& port, const Config& config, NodeCounters& counters, FaultSupervisor& faults)
      : port_(port), config_(config), counters_(counters), faults_(faults) {}

  void send_commands(const CommandType& command) {
    const can::DriveMode mode = drive_mode(command.kind);
    platform::CanFrame f;
    if (config_.fd_commands && port_.fd_enabled()) {
      can::JointCommandsFd m;
      m.joint_count = kDof;
      for (int j = 0; j < kDof; ++j) {
        const auto u = static_cast<std::size_t>(j);
        fill_command_value(command, j, mode, m.tau_Nm[u], m.q_ref_rad[u]);
        m.mode[u] = mode;
      }
      m.sequence = command_fd_sequence_.next_value;
      if (!can::encode(m, f, config_.ids).ok() || !send_command_frame(f)) return;
      command_fd_sequence_.next();
      return;
    }
    for (int j = 0; j < kDof; ++j) {
      const auto u = static_cast<std::size_t>(j);
      can::JointCommand m;
      m.joint = j;
      fill_command_value(command, j, mode, m.tau_Nm, m.q_ref_rad);
      m.mode = mode;
      m.sequence = command_sequence_[u].next_value;
      if (can::encode(m, f, config_.ids).ok() && send_command_frame(f)) command_sequence_[u].next();
    }
  }

  // Called once per sample that went through the pipeline. sigma_W: the energy residual σ
  // (sent only when Config::energy_residual is on).
  void send_residuals(const Vector& r, S sigma_W, std::uint64_t now_us) {
    if (config_.residual_period_cycles == 0) return;
    if (++residual_cycles_ < config_.residual_period_cycles) return;
    residual_cycles_ = 0;
    platform::CanFrame f;
    if (config_.fd_reports && port_.fd_enabled()) {
      can::ResidualStreamFd m;
      m.joint_count = kDof;
      m.timestamp_us = now_us & static_cast<std::uint64_t>(can::layout::ResidualStreamFd::timestamp_us.raw_max);
      for (int j = 0; j < kDof; ++j) m.r_Nm[static_cast<std::size_t>(j)] = clip(static_cast<double>(r(j)), 327.0);
      m.sigma_W = config_.energy_residual ? clip(static_cast<double>(sigma_W), 2147483.0) : 0.0;
      m.sequence = residual_sequence_.next_value;
      if (can::encode(m, f, config_.ids).ok() && send_report(f)) residual_sequence_.next();
      return;
    }
    bool sent = false;
    for (int half = 0; half < 2; ++half) {
      if (half == 1 && kDof <= 4) break;
      can::ResidualBlock m;
      m.high = half == 1;
      for (int i = 0; i < 4; ++i) {
        const int j = half * 4 + i;
        m.r_Nm[static_cast<std::size_t>(i)] = j < kDof ? clip(static_cast<double>(r(j)), 163.0) : 0.0;
      }
      m.sequence = residual_sequence_.next_value;  // both frames of one sample: same value
      if (can::encode(m, f, config_.ids).ok() && send_report(f)) sent = true;
    }
    if (sent) residual_sequence_.next();
    if (!config_.energy_residual) return;
    can::EnergyResidual e;
    e.sigma_W = clip(static_cast<double>(sigma_W), 2147483.0);
    e.sequence = energy_sequence_.next_value;
    if (can::encode(e, f, config_.ids).ok() && send_report(f)) energy_sequence_.next();
  }

  // Returns true when a detection could not be sent within the heartbeat period (the caller
  // stops with stop_reason::kEventLost).
  bool send_event(const EventState& e, std::uint64_t now_us) {
    can::CollisionEvent m;
    m.level = e.level;
    m.detected = m.level != can::EventLevel::kNone;
    m.severity = m.detected ? static_cast<std::uint8_t>(e.severity < 1 ? 1 : e.severity) : 0u;
    m.reaction = e.reaction;
    m.isolated_body = m.detected ? e.isolated_body : -1;
    const bool changed = m.level != last_event_.level || m.isolated_body != last_event_.isolated_body ||
                         m.reaction != last_event_.reaction || m.severity != last_event_.severity;
    if (changed) {
      event_pending_ = true;
      event_pending_cycles_ = 0;
      event_repeat_ = 0;
      last_event_ = m;
      last_event_.timestamp_us = now_us;
    } else if (m.detected && ++event_repeat_ >= config_.event_repeat_cycles) {
      event_pending_ = true;
      event_repeat_ = 0;
    }
    if (!event_pending_) return false;
    can::CollisionEvent out = last_event_;
    out.sequence = event_sequence_.next_value;
    platform::CanFrame f;
    if (can::encode(out, f, config_.ids).ok() && send_report(f)) {
      event_sequence_.next();
      event_pending_ = false;
      return false;
    }
    // Not sent: retried every cycle (platform_faults.h: stop if a CollisionEvent was lost).
    return out.detected && ++event_pending_cycles_ >= config_.heartbeat_period_cycles;
  }

  // Once per cycle, last of the cycle's checks: the Status (+ BusBudget) when it is due. A
  // refused Status cannot carry its own refusal: the next one that gets through does.
  void send_status(std::uint64_t cycle, can::ControllerMode mode, std::uint8_t reaction, const BudgetSummary& budget) {
    faults_.end_cycle();
    if (++status_cycles_ < config_.heartbeat_period_cycles && cycle != 1) return;
    status_cycles_ = 0;
    can::Status m;
    m.faults.raw = faults_.report_word();
    m.mode = mode;
    m.reaction = reaction;
    m.sequence = status_sequence_.next_value;
    m.dropped_reports = counters_.dropped_reports > 0xFFFFu ? std::uint16_t{0xFFFF}
                                                            : static_cast<std::uint16_t>(counters_.dropped_reports);
    platform::CanFrame f;
    if (can::encode(m, f, config_.ids).ok() && send_report(f)) {
      send_budget(budget);
      status_sequence_.next();
      faults_.reported();
    }
  }

  void send_ack(const can::ConfigAck& a) {
    ++counters_.config_writes;
    if (a.result != can::ConfigResult::kApplied) ++counters_.config_refused;
    platform::CanFrame f;
    if (can::encode(a, f, config_.ids).ok()) send_report(f);
  }
  // The ack of a ConfigWrite frame that did not decode.
  void send_malformed_ack(const platform::CanFrame& request) { send_ack(can::malformed_request_ack(request)); }

  static can::DriveMode drive_mode(typename CommandType::Kind kind) {
    switch (kind) {
      case CommandType::kTorque: return can::DriveMode::kTorque;
      case CommandType::kMotorTorque: return can::DriveMode::kMotorTorque;
      case CommandType::kPositionReference: return can::DriveMode::kPositionReference;
      default: return can::DriveMode::kBrake;
    }
  }

 private:
  // BusBudget right after each Status: the installed configuration's bus budget.
  void send_budget(const BudgetSummary& budget) {
    can::BusBudget b;
    b.bus = budget.bus;
    b.worst_load_permille = permille(budget.worst_load_ppm);
    b.nominal_load_permille = permille(budget.nominal_load_ppm);
    const std::int64_t us = (budget.event_response_ps + 999999) / 1000000;  // rounded up
    b.event_response_us = us > 0xFFFF ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(us);
    b.sequence = budget_sequence_.next_value;
    platform::CanFrame f;
    if (can::encode(b, f, config_.ids).ok() && send_report(f)) budget_sequence_.next();
  }
  static std::uint16_t permille(std::int64_t ppm) {
    const std::int64_t v = (ppm + 999) / 1000;  // rounded up
    return v > 0xFFFF ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(v);
  }

  bool send_report(const platform::CanFrame& f) {
    if (port_.send(f) == platform::TxResult::kOk) return true;
    ++counters_.dropped_reports;
    faults_.set_active(fault::kTxOverflow);
    return false;
  }
  bool send_command_frame(const platform::CanFrame& f) {
    if (port_.send(f) == platform::TxResult::kOk) return true;
    ++counters_.dropped_commands;
    faults_.set_active(fault::kTxOverflow);
    return false;
  }

  // Values clipped into the frame's range (the controllers already clamp τ to the torque
  // limits; the clip only guards the codec, which refuses out-of-range values).
  static void fill_command_value(const CommandType& command, int j, can::DriveMode mode, double& tau, double& q_ref) {
    tau = 0.0;
    q_ref = 0.0;
    const double v = static_cast<double>(command.value(j));
    if (mode == can::DriveMode::kTorque || mode == can::DriveMode::kMotorTorque) tau = clip(v, 327.0);
    if (mode == can::DriveMode::kPositionReference) q_ref = clip(v, 8.38);
  }
  static double clip(double v, double limit) { return v > limit ? limit : (v < -limit ? -limit : v); }

  platform::CanPort& port_;
  const Config& config_;
  NodeCounters& counters_;
  FaultSupervisor& faults_;
  can::CollisionEvent last_event_;
  bool event_pending_ = false;
  int event_pending_cycles_ = 0;
  int event_repeat_ = 0;
  int status_cycles_ = 0;
  int residual_cycles_ = 0;
  can::SequenceCounter command_sequence_[can::kMaxJoints];
  can::SequenceCounter command_fd_sequence_;
  can::SequenceCounter residual_sequence_;
  can::SequenceCounter energy_sequence_;
  can::SequenceCounter event_sequence_;
  can::SequenceCounter status_sequence_;
  can::SequenceCounter budget_sequence_;
};

}  // namespace controller
}  // namespace momenta
