// Test-side description of every catalogue message: its fields, the codec's SignalSpec for
// each, and the signal's name in momenta.dbc. The generic tests (round trip, boundaries, one
// LSB, agreement with the DBC) run over these tables, so every signal of every message is
// covered; test_codec_vs_dbc also checks that the tables name every signal the DBC has.
#pragma once

#include <momenta/protocol/catalogue.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace catalogue_test {

using momenta::can::SignalSpec;
namespace can = momenta::can;
namespace layout = momenta::can::layout;

template <class Msg>
struct Field {
  std::string dbc_name;  // signal name in the DBC message
  SignalSpec spec;       // the codec's descriptor (start bit already shifted to the slot)
  std::function<void(Msg&, double)> set;
  std::function<double(const Msg&)> get;
  bool coupled = false;  // constrained by other fields (checked by dedicated tests instead)
};

template <class Msg>
struct MessageCase {
  std::string dbc_name;  // DBC message name (JointState3, ResidualHi, ...)
  Msg prototype;         // fixed non-signal parts (joint index, high/low block)
  std::vector<Field<Msg>> fields;
  // Makes a randomly filled message consistent (coupled fields); identity by default.
  std::function<void(Msg&)> fixup = [](Msg&) {};
};

// Random physical value on the signal's grid of counts (exactly representable by the codec).
inline double random_on_grid(const SignalSpec& s, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::int64_t> d(s.raw_min, s.raw_max);
  return static_cast<double>(d(rng)) * s.scale + s.offset;
}
// Random physical value anywhere in the range (rounding is the codec's business).
inline double random_in_range(const SignalSpec& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(s.physical_min(), s.physical_max());
  return d(rng);
}

// Integer fields via int64 (a double outside the target type would be undefined behaviour;
// through int64 it wraps, which the boundary tests detect as "not representable").
template <class T>
T to_int(double v) {
  return static_cast<T>(static_cast<std::int64_t>(v));
}

inline std::string joint_prefix(int j) { return "J" + std::to_string(j) + "_"; }

// ---- classic per-joint messages ------------------------------------------------------------
inline MessageCase<can::JointState> joint_state_case(int joint) {
  MessageCase<can::JointState> c;
  c.dbc_name = "JointState" + std::to_string(joint);
  c.prototype.joint = joint;
  c.fields = {
      {"q_rad", layout::JointState::q_rad, [](can::JointState& m, double v) { m.q_rad = v; },
       [](const can::JointState& m) { return m.q_rad; }},
      {"qd_rad_s", layout::JointState::qd_rad_s, [](can::JointState& m, double v) { m.qd_rad_s = v; },
       [](const can::JointState& m) { return m.qd_rad_s; }},
      {"effort", layout::JointState::effort, [](can::JointState& m, double v) { m.effort = v; },
       [](const can::JointState& m) { return m.effort; }},
      {"effort_kind", layout::JointState::effort_kind,
       [](can::JointState& m, double v) { m.effort_kind = static_cast<can::EffortKind>(to_int<int>(v)); },
       [](const can::JointState& m) { return static_cast<double>(m.effort_kind); }},
      {"sequence", layout::JointState::sequence,
       [](can::JointState& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const can::JointState& m) { return static_cast<double>(m.sequence); }},
  };
  return c;
}

inline MessageCase<can::JointCommand> joint_command_case(int joint) {
  MessageCase<can::JointCommand> c;
  c.dbc_name = "JointCommand" + std::to_string(joint);
  c.prototype.joint = joint;
  c.fields = {
      {"tau_Nm", layout::JointCommand::tau_Nm, [](can::JointCommand& m, double v) { m.tau_Nm = v; },
       [](const can::JointCommand& m) { return m.tau_Nm; }},
      {"q_ref_rad", layout::JointCommand::q_ref_rad, [](can::JointCommand& m, double v) { m.q_ref_rad = v; },
       [](const can::JointCommand& m) { return m.q_ref_rad; }},
      {"mode", layout::JointCommand::mode,
       [](can::JointCommand& m, double v) { m.mode = static_cast<can::DriveMode>(to_int<int>(v)); },
       [](const can::JointCommand& m) { return static_cast<double>(m.mode); }},
      {"sequence", layout::JointCommand::sequence,
       [](can::JointCommand& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const can::JointCommand& m) { return static_cast<double>(m.sequence); }},
  };
  return c;
}

// ---- FD all-joint messages -----------------------------------------------------------------
inline MessageCase<can::JointStatesFd> joint_states_fd_case() {
  using M = can::JointStatesFd;
  MessageCase<M> c;
  c.dbc_name = "JointStatesFd";
  c.fields = {
      {"sequence", layout::JointStatesFd::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
      {"joint_count", layout::JointStatesFd::joint_count, [](M& m, double v) { m.joint_count = to_int<int>(v); },
       [](const M& m) { return static_cast<double>(m.joint_count); }, true},
      {"effort_kind", layout::JointStatesFd::effort_kind,
       [](M& m, double v) { m.effort_kind = static_cast<can::EffortKind>(to_int<int>(v)); },
       [](const M& m) { return static_cast<double>(m.effort_kind); }},
      {"timestamp_us", layout::JointStatesFd::timestamp_us,
       [](M& m, double v) { m.timestamp_us = to_int<std::uint64_t>(v); },
       [](const M& m) { return static_cast<double>(m.timestamp_us); }},
  };
  for (int j = 0; j < can::kMaxJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    c.fields.push_back({joint_prefix(j) + "q_rad", layout::JointStatesFd::q_rad[u],
                        [u](M& m, double v) { m.q_rad[u] = v; }, [u](const M& m) { return m.q_rad[u]; }});
    c.fields.push_back({joint_prefix(j) + "qd_rad_s", layout::JointStatesFd::qd_rad_s[u],
                        [u](M& m, double v) { m.qd_rad_s[u] = v; }, [u](const M& m) { return m.qd_rad_s[u]; }});
    c.fields.push_back({joint_prefix(j) + "effort", layout::JointStatesFd::effort[u],
                        [u](M& m, double v) { m.effort[u] = v; }, [u](const M& m) { return m.effort[u]; }});
  }
  return c;
}

inline MessageCase<can::JointCommandsFd> joint_commands_fd_case() {
  using M = can::JointCommandsFd;
  MessageCase<M> c;
  c.dbc_name = "JointCommandsFd";
  c.fields = {
      {"sequence", layout::JointCommandsFd::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
      {"joint_count", layout::JointCommandsFd::joint_count, [](M& m, double v) { m.joint_count = to_int<int>(v); },
       [](const M& m) { return static_cast<double>(m.joint_count); }, true},
  };
  for (int j = 0; j < can::kMaxJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    c.fields.push_back({joint_prefix(j) + "tau_Nm", layout::JointCommandsFd::tau_Nm[u],
                        [u](M& m, double v) { m.tau_Nm[u] = v; }, [u](const M& m) { return m.tau_Nm[u]; }});
    c.fields.push_back({joint_prefix(j) + "q_ref_rad", layout::JointCommandsFd::q_ref_rad[u],
                        [u](M& m, double v) { m.q_ref_rad[u] = v; }, [u](const M& m) { return m.q_ref_rad[u]; }});
    c.fields.push_back({joint_prefix(j) + "mode", layout::JointCommandsFd::mode[u],
                        [u](M& m, double v) { m.mode[u] = static_cast<can::DriveMode>(to_int<int>(v)); },
                        [u](const M& m) { return static_cast<double>(m.mode[u]); }});
  }
  return c;
}

// ---- reports ---------------------------------------------------------------------------------
inline MessageCase<can::ResidualBlock> residual_block_case(bool high) {
  using M = can::ResidualBlock;
  MessageCase<M> c;
  c.dbc_name = high ? "ResidualHi" : "ResidualLo";
  c.prototype.high = high;
  for (int i = 0; i < 4; ++i) {
    const auto u = static_cast<std::size_t>(i);
    c.fields.push_back({"r" + std::to_string(i),
                        layout::ResidualBlock::r_Nm[u],
                        [u](M& m, double v) { m.r_Nm[u] = v; }, [u](const M& m) { return m.r_Nm[u]; }});
  }
  c.fields.push_back({"sequence", layout::ResidualBlock::sequence,
                      [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
                      [](const M& m) { return static_cast<double>(m.sequence); }});
  return c;
}

inline MessageCase<can::ResidualStreamFd> residual_stream_fd_case() {
  using M = can::ResidualStreamFd;
  MessageCase<M> c;
  c.dbc_name = "ResidualStreamFd";
  c.fields = {
      {"sequence", layout::ResidualStreamFd::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
      {"joint_count", layout::ResidualStreamFd::joint_count, [](M& m, double v) { m.joint_count = to_int<int>(v); },
       [](const M& m) { return static_cast<double>(m.joint_count); }, true},
      {"timestamp_us", layout::ResidualStreamFd::timestamp_us,
       [](M& m, double v) { m.timestamp_us = to_int<std::uint64_t>(v); },
       [](const M& m) { return static_cast<double>(m.timestamp_us); }},
      {"sigma_W", layout::ResidualStreamFd::sigma_W, [](M& m, double v) { m.sigma_W = v; },
       [](const M& m) { return m.sigma_W; }},
  };
  for (int j = 0; j < can::kMaxJoints; ++j) {
    const auto u = static_cast<std::size_t>(j);
    c.fields.push_back({joint_prefix(j) + "r_Nm",
                        layout::ResidualStreamFd::r_Nm[u],
                        [u](M& m, double v) { m.r_Nm[u] = v; }, [u](const M& m) { return m.r_Nm[u]; }});
  }
  return c;
}

inline MessageCase<can::EnergyResidual> energy_residual_case() {
  using M = can::EnergyResidual;
  MessageCase<M> c;
  c.dbc_name = "EnergyResidual";
  c.fields = {
      {"sigma_W", layout::EnergyResidual::sigma_W, [](M& m, double v) { m.sigma_W = v; }, [](const M& m) { return m.sigma_W; }},
      {"sequence", layout::EnergyResidual::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
  };
  return c;
}

inline MessageCase<can::CollisionEvent> collision_event_case() {
  using M = can::CollisionEvent;
  MessageCase<M> c;
  c.dbc_name = "CollisionEvent";
  c.fields = {
      {"detected", layout::CollisionEvent::detected, [](M& m, double v) { m.detected = v != 0.0; },
       [](const M& m) { return m.detected ? 1.0 : 0.0; }, true},
      {"level", layout::CollisionEvent::level, [](M& m, double v) { m.level = static_cast<can::EventLevel>(to_int<int>(v)); },
       [](const M& m) { return static_cast<double>(m.level); }, true},
      {"severity", layout::CollisionEvent::severity, [](M& m, double v) { m.severity = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.severity); }, true},
      {"reaction", layout::CollisionEvent::reaction, [](M& m, double v) { m.reaction = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.reaction); }},
      {"isolated_body", layout::CollisionEvent::isolated_body, [](M& m, double v) { m.isolated_body = to_int<int>(v); },
       [](const M& m) { return static_cast<double>(m.isolated_body); }},
      {"sequence", layout::CollisionEvent::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
      {"timestamp_us", layout::CollisionEvent::timestamp_us, [](M& m, double v) { m.timestamp_us = to_int<std::uint64_t>(v); },
       [](const M& m) { return static_cast<double>(m.timestamp_us); }},
  };
  // detected and severity follow the level (catalogue.h: detected = level != none,
  // severity 0 exactly when level is none).
  c.fixup = [](M& m) {
    m.detected = m.level != can::EventLevel::kNone;
    if (!m.detected) m.severity = 0;
    if (m.detected && m.severity == 0) m.severity = 1;
  };
  return c;
}

inline MessageCase<can::Status> status_case() {
  using M = can::Status;
  MessageCase<M> c;
  c.dbc_name = "Status";
  c.fields = {
      {"fault_word", layout::Status::faults, [](M& m, double v) { m.faults.raw = to_int<std::uint32_t>(v); },
       [](const M& m) { return static_cast<double>(m.faults.raw); }},
      {"mode", layout::Status::mode, [](M& m, double v) { m.mode = static_cast<can::ControllerMode>(to_int<int>(v)); },
       [](const M& m) { return static_cast<double>(m.mode); }},
      {"reaction", layout::Status::reaction, [](M& m, double v) { m.reaction = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.reaction); }},
      {"dropped_reports", layout::Status::dropped_reports, [](M& m, double v) { m.dropped_reports = to_int<std::uint16_t>(v); },
       [](const M& m) { return static_cast<double>(m.dropped_reports); }},
      {"sequence", layout::Status::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
  };
  return c;
}

inline MessageCase<can::BusBudget> bus_budget_case() {
  using M = can::BusBudget;
  MessageCase<M> c;
  c.dbc_name = "BusBudget";
  c.fields = {
      {"worst_load_permille", layout::BusBudget::worst_load_permille,
       [](M& m, double v) { m.worst_load_permille = to_int<std::uint16_t>(v); },
       [](const M& m) { return static_cast<double>(m.worst_load_permille); }},
      {"nominal_load_permille", layout::BusBudget::nominal_load_permille,
       [](M& m, double v) { m.nominal_load_permille = to_int<std::uint16_t>(v); },
       [](const M& m) { return static_cast<double>(m.nominal_load_permille); }},
      {"event_response_us", layout::BusBudget::event_response_us,
       [](M& m, double v) { m.event_response_us = to_int<std::uint16_t>(v); },
       [](const M& m) { return static_cast<double>(m.event_response_us); }},
      {"bus", layout::BusBudget::bus, [](M& m, double v) { m.bus = static_cast<can::BusKind>(to_int<int>(v)); },
       [](const M& m) { return static_cast<double>(m.bus); }},
      {"sequence", layout::BusBudget::sequence, [](M& m, double v) { m.sequence = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.sequence); }},
  };
  return c;
}

template <class M>
std::vector<Field<M>> config_common_fields() {
  return {
      {"parameter", layout::ConfigWrite::parameter, [](M& m, double v) { m.parameter = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.parameter); }},
      {"joint", layout::ConfigWrite::joint, [](M& m, double v) { m.joint = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.joint); }},
      {"transaction", layout::ConfigWrite::transaction, [](M& m, double v) { m.transaction = to_int<std::uint8_t>(v); },
       [](const M& m) { return static_cast<double>(m.transaction); }},
      {"value", layout::ConfigWrite::value, [](M& m, double v) { m.value = v; }, [](const M& m) { return m.value; }},
  };
}

inline MessageCase<can::ConfigWrite> config_write_case() {
  MessageCase<can::ConfigWrite> c;
  c.dbc_name = "ConfigWrite";
  c.fields = config_common_fields<can::ConfigWrite>();
  return c;
}

inline MessageCase<can::ConfigAck> config_ack_case() {
  MessageCase<can::ConfigAck> c;
  c.dbc_name = "ConfigAck";
  c.fields = config_common_fields<can::ConfigAck>();
  c.fields.push_back({"result", layout::ConfigAck::result,
                      [](can::ConfigAck& m, double v) { m.result = static_cast<can::ConfigResult>(to_int<int>(v)); },
                      [](const can::ConfigAck& m) { return static_cast<double>(m.result); }});
  return c;
}

inline MessageCase<can::OperatorAck> operator_ack_case() {
  MessageCase<can::OperatorAck> c;
  c.dbc_name = "OperatorAck";
  c.fields = {
      {"acknowledge", layout::OperatorAck::acknowledge,
       [](can::OperatorAck& m, double v) { m.acknowledge = to_int<std::uint8_t>(v); },
       [](const can::OperatorAck& m) { return static_cast<double>(m.acknowledge); }},
  };
  return c;
}

// Calls f(case) for every message of the catalogue (all joints of the per-joint messages).
template <class F>
void for_each_case(F&& f) {
  for (int j = 0; j < can::kMaxJoints; ++j) f(joint_state_case(j));
  for (int j = 0; j < can::kMaxJoints; ++j) f(joint_command_case(j));
  f(joint_states_fd_case());
  f(joint_commands_fd_case());
  f(residual_block_case(false));
  f(residual_block_case(true));
  f(residual_stream_fd_case());
  f(energy_residual_case());
  f(collision_event_case());
  f(status_case());
  f(bus_budget_case());
  f(config_write_case());
  f(config_ack_case());
  f(operator_ack_case());
}

// A random consistent message: every field on its grid.
template <class M>
M random_message(const MessageCase<M>& c, std::mt19937_64& rng) {
  M m = c.prototype;
  for (const Field<M>& f : c.fields) f.set(m, random_on_grid(f.spec, rng));
  // FD joint counts: all slots used by default (the joint_count tests vary it).
  for (const Field<M>& f : c.fields) {
    if (f.dbc_name == "joint_count") f.set(m, can::kMaxJoints);
  }
  c.fixup(m);
  return m;
}

}  // namespace catalogue_test
