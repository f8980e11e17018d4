// Momenta — the bus budget of a catalogue configuration: which catalogue frames a controller
// node and its drives put on the bus per control cycle, their frame times (bus_timing.h),
// nominal and worst-case bus load, and the worst-case response time of every message.
//
// Traffic of one node (protocol/README.md, platform/controller/README.md):
//   every cycle    joint states (drives -> controller): JointState0..dof−1 or one JointStatesFd
//                  commands (controller -> drives):    JointCommand0..dof−1 or one JointCommandsFd
//   every residual_period_cycles: ResidualLo (+ ResidualHi when dof > 4) or ResidualStreamFd,
//                  + EnergyResidual (classical reports only; the FD stream carries σ) when asked
//   every heartbeat_period_cycles: Status (+ BusBudget, when the node reports its budget)
//   sporadic       CollisionEvent: sent on every change of level/body/reaction/severity, so at
//                  most once per cycle: minimum inter-arrival = 1 cycle (the worst case);
//                  deadline event_deadline_ps (default one control period)
//                  ConfigWrite + ConfigAck: at most one pair per config_period_ps (an assumption
//                  about the host, stated by the caller; 0 = no config traffic in the analysis)
// Periodic messages: deadline = period, released together at the start of the cycle (jitter
// jitter_ps, default 0: the node queues a cycle's frames back to back).
//
// "nominal load" = the periodic traffic with frames without dynamic stuff bits; "worst-case
// load" = every message at its period or minimum inter-arrival time, worst-case stuffing. The
// budget fits when the worst-case load is at most max_load_ppm and every message meets its
// deadline by the response-time analysis (bus_timing.h).
//
// Header-only, no heap: the controller node evaluates its own configuration with it.
#pragma once

#include <momenta/protocol/bus_timing.h>
#include <momenta/protocol/catalogue.h>

#include <cstdint>

namespace momenta {
namespace can {

struct Traffic {
  int dof = 7;
  std::int64_t period_ps = 1000000000;  // control period (1 ms)
  bool fd_joint_states = false;         // drives send JointStatesFd
  bool fd_commands = false;             // JointCommandsFd
  bool fd_reports = false;              // ResidualStreamFd
  int residual_period_cycles = 1;       // 0: no residual stream
  bool energy_residual = false;         // classical EnergyResidual with the residual stream
  int heartbeat_period_cycles = 100;    // Status period (100 ms at 1 kHz, momenta.dbc)
  bool bus_budget_report = false;       // a BusBudget frame with each Status
  std::int64_t event_deadline_ps = 0;   // CollisionEvent deadline; 0: one control period
  std::int64_t config_period_ps = 0;    // ConfigWrite/ConfigAck minimum spacing; 0: none
  std::int64_t jitter_ps = 0;           // queuing jitter of every periodic message
  std::int64_t max_load_ppm = 1000000;  // worst-case load allowed (1e6 = 100 %)
  IdMap ids;
};

// The bus a controller node is on (its Config::bus).
struct BusConfig {
  std::uint32_t nominal_bit_rate_bps = 0;  // 0: a bus without bit timing (vcan, loopback, the fake
                                           // driver): nothing to budget, BusBudget says "untimed"
  std::uint32_t data_bit_rate_bps = 0;     // CAN FD data phase; 0: classical CAN
  bool joint_states_fd = false;            // the drives send JointStatesFd (one frame per sample)
  std::uint32_t event_deadline_us = 0;     // CollisionEvent deadline; 0: one control period
  std::uint32_t max_load_permille = 1000;  // worst-case load allowed
  constexpr bool timed() const { return nominal_bit_rate_bps > 0u; }
  constexpr timing::BusRates rates() const { return timing::BusRates{nominal_bit_rate_bps, data_bit_rate_bps}; }
};

struct BudgetEntry {
  timing::Message message;         // id, C (worst case), T, D, J; name = the DBC message name
  std::uint32_t offset = 0;        // catalogue offset
  int length = 0;                  // payload bytes
  bool fd = false;
  bool periodic = true;            // false: sporadic (CollisionEvent, config traffic)
  timing::FrameBits bits_nominal;  // without dynamic stuff bits
  timing::FrameBits bits_worst;
  std::int64_t C_nominal_ps = 0;
  timing::Response response;
};

constexpr int kMaxBudgetEntries = 2 * kMaxJoints + 10;

enum class BudgetError : std::uint8_t {
  kNone = 0,
  kBadTraffic,    // dof outside 1..8, period <= 0, negative cycles or times
  kBadBus,        // bit rates 0, or a data rate below the nominal rate
  kFdOnClassic,   // FD frames asked on a classical bus (no data bit rate)
  kBadFrame,      // a payload length the frame format cannot carry
};

constexpr const char* to_string(BudgetError e) {
  switch (e) {
    case BudgetError::kNone: return "ok";
    case BudgetError::kBadTraffic: return "traffic description out of range (dof 1..8, period > 0, cycles >= 0)";
    case BudgetError::kBadBus: return "bit rates must be > 0 and the data bit rate >= the nominal bit rate";
    case BudgetError::kFdOnClassic: return "CAN FD frames on a classical bus (no data bit rate given)";
    case BudgetError::kBadFrame: return "a payload length the frame format cannot carry";
  }
  return "unknown";
}

struct Budget {
  BudgetError error = BudgetError::kNone;
  BudgetEntry entries[kMaxBudgetEntries];
  int count = 0;
  std::int64_t nominal_load_ppm = 0;  // periodic traffic, no stuff bits
  std::int64_t worst_load_ppm = 0;    // everything at its fastest, worst-case stuffing
  std::int64_t cycle_ps = 0;          // control period
  int misses = 0;                     // messages whose worst-case response exceeds the deadline
  int first_miss = -1;                // entry index
  int event_entry = -1;               // the CollisionEvent's entry
  bool fits = false;                  // error == kNone, worst load <= max, no miss
};

namespace budget_detail {
constexpr const char* kJointStateNames[kMaxJoints] = {"JointState0", "JointState1", "JointState2", "JointState3",
                                                      "JointState4", "JointState5", "JointState6", "JointState7"};
constexpr const char* kJointCommandNames[kMaxJoints] = {"JointCommand0", "JointCommand1", "JointCommand2",
                                                        "JointCommand3", "JointCommand4", "JointCommand5",
                                                        "JointCommand6", "JointCommand7"};
constexpr void add(Budget& b, const char* name, std::uint32_t off, int length, bool fd, std::int64_t T,
                   std::int64_t D, std::int64_t J, bool periodic, const IdMap& ids) {
  if (b.count >= kMaxBudgetEntries) return;
  BudgetEntry& e = b.entries[b.count++];
  e.message.name = name;
  e.message.id = ids.id(off);
  e.message.extended = ids.extended;
  e.message.T_ps = T;
  e.message.D_ps = D;
  e.message.J_ps = J;
  e.offset = off;
  e.length = length;
  e.fd = fd;
  e.periodic = periodic;
}
// A joint stream sent every cycle: one CAN FD frame for all joints, or one classic frame per
// joint (names[j] at offset0 + j). Joint states and joint commands are both such a stream.
struct JointStream {
  const char* fd_name;
  std::uint32_t fd_offset;
  int fd_length;
  const char* const* names;
  std::uint32_t offset0;
  int length;
};
constexpr void add_joint_stream(Budget& b, bool fd, const JointStream& s, int dof, std::int64_t T, std::int64_t J,
                                const IdMap& ids) {
  if (fd) {
    add(b, s.fd_name, s.fd_offset, s.fd_length, true, T, T, J, true, ids);
    return;
  }
  for (int j = 0; j < dof; ++j)
    add(b, s.names[j], s.offset0 + static_cast<std::uint32_t>(j), s.length, false, T, T, J, true, ids);
}
}  // namespace budget_detail

// Step 1: the messages of a configuration (ids, lengths, formats from the catalogue; periods
// and deadlines from the traffic). A tool may replace lengths/formats/ids (from a DBC) before
// step 2.
constexpr Budget list_messages(const Traffic& t) {
  Budget b;
  b.cycle_ps = t.period_ps;
  if (t.dof < 1 || t.dof > kMaxJoints || t.period_ps <= 0 || t.residual_period_cycles < 0 ||
      t.heartbeat_period_cycles < 1 || t.event_deadline_ps < 0 || t.config_period_ps < 0 || t.jitter_ps < 0 ||
      t.max_load_ppm <= 0 || !t.ids.valid()) {
    b.error = BudgetError::kBadTraffic;
    return b;
  }
  using budget_detail::add;
  const std::int64_t T = t.period_ps, J = t.jitter_ps;
  const std::int64_t event_D = t.event_deadline_ps > 0 ? t.event_deadline_ps : T;
  add(b, "CollisionEvent", offset::kCollisionEvent, layout::CollisionEvent::kLength, false, T, event_D, 0, false, t.ids);
  b.event_entry = 0;
  budget_detail::add_joint_stream(b, t.fd_joint_states,
                                  {"JointStatesFd", offset::kJointStatesFd, layout::JointStatesFd::kLength,
                                   budget_detail::kJointStateNames, offset::kJointState0, layout::JointState::kLength},
                                  t.dof, T, J, t.ids);
  budget_detail::add_joint_stream(b, t.fd_commands,
                                  {"JointCommandsFd", offset::kJointCommandsFd, layout::JointCommandsFd::kLength,
                                   budget_detail::kJointCommandNames, offset::kJointCommand0,
                                   layout::JointCommand::kLength},
                                  t.dof, T, J, t.ids);
  if (t.residual_period_cycles > 0) {
    const std::int64_t TR = T * t.residual_period_cycles;
    if (t.fd_reports) {
      add(b, "ResidualStreamFd", offset::kResidualStreamFd, layout::ResidualStreamFd::kLength, true, TR, TR, J, true,
          t.ids);
    } else {
      add(b, "ResidualLo", offset::kResidualLo, layout::ResidualBlock::kLength, false, TR, TR, J, true, t.ids);
      if (t.dof > 4) add(b, "ResidualHi", offset::kResidualHi, layout::ResidualBlock::kLength, false, TR, TR, J, true, t.ids);
      if (t.energy_residual)
        add(b, "EnergyResidual", offset::kEnergyResidual, layout::EnergyResidual::kLength, false, TR, TR, J, true, t.ids);
    }
  }
  const std::int64_t TH = T * t.heartbeat_period_cycles;
  add(b, "Status", offset::kStatus, layout::Status::kLength, false, TH, TH, J, true, t.ids);
  if (t.bus_budget_report)
    add(b, "BusBudget", offset::kBusBudget, layout::BusBudget::kLength, false, TH, TH, J, true, t.ids);
  if (t.config_period_ps > 0) {
    add(b, "ConfigWrite", offset::kConfigWrite, layout::ConfigWrite::kLength, false, t.config_period_ps, t.config_period_ps,
        0, false, t.ids);
    add(b, "ConfigAck", offset::kConfigAck, layout::ConfigWrite::kLength, false, t.config_period_ps, t.config_period_ps, 0,
        false, t.ids);
  }
  return b;
}

// Step 2: frame times, loads, response times on a bus.
constexpr void evaluate(Budget& b, const timing::BusRates& bus, std::int64_t max_load_ppm = 1000000) {
  b.fits = false;
  if (b.error != BudgetError::kNone) return;
  if (!bus.valid()) {
    b.error = BudgetError::kBadBus;
    return;
  }
  timing::Message set[kMaxBudgetEntries];
  b.nominal_load_ppm = 0;
  for (int i = 0; i < b.count; ++i) {
    BudgetEntry& e = b.entries[i];
    if (e.fd && !bus.fd()) {
      b.error = BudgetError::kFdOnClassic;
      return;
    }
    const bool ext = e.message.extended;
    e.bits_nominal = e.fd ? timing::fd_frame_bits(e.length, ext, true, timing::Stuffing::kNone)
                          : timing::classic_frame_bits(e.length, ext, timing::Stuffing::kNone);
    e.bits_worst = e.fd ? timing::fd_frame_bits(e.length, ext, true, timing::Stuffing::kWorstCase)
                        : timing::classic_frame_bits(e.length, ext, timing::Stuffing::kWorstCase);
    if (!e.bits_nominal.ok || !e.bits_worst.ok) {
      b.error = BudgetError::kBadFrame;
      return;
    }
    e.C_nominal_ps = timing::frame_time_ps(e.bits_nominal, bus);
    e.message.C_ps = timing::frame_time_ps(e.bits_worst, bus);
    if (e.periodic) b.nominal_load_ppm += timing::detail::ceil_div(e.C_nominal_ps * 1000000, e.message.T_ps);
    set[i] = e.message;
  }
  b.worst_load_ppm = timing::utilisation_ppm(set, b.count);
  b.misses = 0;
  b.first_miss = -1;
  for (int i = 0; i < b.count; ++i) {
    b.entries[i].response = timing::response_time(set, b.count, i, bus.bit_time_ps());
    if (!b.entries[i].response.schedulable) {
      ++b.misses;
      if (b.first_miss < 0) b.first_miss = i;
    }
  }
  b.fits = b.worst_load_ppm <= max_load_ppm && b.misses == 0;
}

constexpr Budget analyse(const Traffic& t, const timing::BusRates& bus) {
  Budget b = list_messages(t);
  evaluate(b, bus, t.max_load_ppm);
  return b;
}

}  // namespace can
}  // namespace momenta
