// ControllerNode configuration over CAN (catalogue: ConfigWrite -> ConfigAck): every write is
// answered, table checks and the node's own consistency rules refuse bad ones (value in
// effect unchanged), and an applied write changes what the node does from the next cycle.
#include "node_test_support.h"

#include <CppUTest/TestHarness.h>

#include <cmath>

using namespace node_test;
using momenta::drivers::FakeCanPort;

namespace {
int as_int(can::ConfigResult r) { return static_cast<int>(r); }
}  // namespace

TEST_GROUP(NodeConfig) {
  FakeCanPort port{true};
  Node node{port};
  StaticDrive drive;
  TxLog log;
  std::uint8_t transaction = 0;

  void cycle() {
    drive.send(port);
    node.run_cycle(0);
  }
  // Sends a write, runs one cycle, returns its ack (fails the test when there is none).
  can::ConfigAck write(can::ConfigParameter p, std::uint8_t joint, double value) {
    can::ConfigWrite w;
    w.parameter = static_cast<std::uint8_t>(p);
    w.joint = joint;
    w.value = value;
    w.transaction = ++transaction;
    CanFrame f;
    CHECK_TRUE(can::encode(w, f).ok());
    port.inject_rx(f);
    return ack_after_cycle();
  }
  can::ConfigAck ack_after_cycle() {
    log.clear();
    cycle();
    log.take_all(port);
    CHECK_EQUAL(1u, log.acks.size());
    return log.acks.empty() ? can::ConfigAck{} : log.acks.front();
  }
  // Runs n cycles and collects every transmitted frame.
  void run(int n, TxLog& into) {
    for (int i = 0; i < n; ++i) {
      cycle();
      into.take_all(port);
    }
  }
};

TEST(NodeConfig, AppliedWriteIsAcknowledgedWithTheValueInEffect) {
  cycle();
  const can::ConfigAck a = write(can::ConfigParameter::kContactThreshold, 2, 7.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(a.result));
  CHECK_EQUAL(transaction, a.transaction);
  CHECK_EQUAL(2, a.joint);
  DOUBLES_EQUAL(7.0, a.value, 1e-4);
  DOUBLES_EQUAL(7.0, node.config().detector.cruising.contact(2), 1e-12);
  DOUBLES_EQUAL(0.05 * Robot::kEffortLimit[1], node.config().detector.cruising.contact(1), 1e-12);  // others kept
}

TEST(NodeConfig, RefusedWritesKeepTheValueAndSayWhy) {
  cycle();
  const double contact = node.config().detector.cruising.contact(0);
  const double collision = node.config().detector.cruising.collision(0);
  can::ConfigAck a = write(can::ConfigParameter::kContactThreshold, 0, collision + 1.0);  // γ_contact >= γ_collision
  CHECK_EQUAL(as_int(can::ConfigResult::kRejected), as_int(a.result));
  DOUBLES_EQUAL(contact, a.value, 1e-4);
  DOUBLES_EQUAL(contact, node.config().detector.cruising.contact(0), 1e-12);
  a = write(can::ConfigParameter::kContactThreshold, 0, 5000.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kOutOfRange), as_int(a.result));
  a = write(can::ConfigParameter::kContactThreshold, 9, 1.0);  // panda has joints 0..6
  CHECK_EQUAL(as_int(can::ConfigResult::kBadJoint), as_int(a.result));
  a = write(can::ConfigParameter::kDebounceOnSamples, can::kAllJoints, 2.5);
  CHECK_EQUAL(as_int(can::ConfigResult::kNotInteger), as_int(a.result));
  a = write(static_cast<can::ConfigParameter>(99), can::kAllJoints, 1.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kUnknownParameter), as_int(a.result));
  a = write(can::ConfigParameter::kEnergyGain, can::kAllJoints, 10.0);  // no energy residual here
  CHECK_EQUAL(as_int(can::ConfigResult::kRejected), as_int(a.result));
  a = write(can::ConfigParameter::kHeartbeatPeriod, can::kAllJoints, 10.5 + 0.0);  // not integer ms
  CHECK_EQUAL(as_int(can::ConfigResult::kNotInteger), as_int(a.result));
  // A frame under the ConfigWrite id that does not decode is answered too.
  CanFrame bad;
  bad.id = can::IdMap{}.id(can::offset::kConfigWrite);
  bad.length = 3;
  bad.data[0] = 2;
  bad.data[1] = 1;
  bad.data[2] = 77;
  port.inject_rx(bad);
  a = ack_after_cycle();
  CHECK_EQUAL(as_int(can::ConfigResult::kMalformedRequest), as_int(a.result));
  CHECK_EQUAL(77, a.transaction);
}

TEST(NodeConfig, HeartbeatPeriodWriteChangesTheStatusRate) {
  cycle();
  TxLog discard;
  discard.take_all(port);  // the first cycle's frames (its Status is the heartbeat's start)
  TxLog before;
  run(100, before);
  CHECK_EQUAL(10u, before.statuses.size());  // default 10 cycles at 1 kHz
  const can::ConfigAck a = write(can::ConfigParameter::kHeartbeatPeriod, can::kAllJoints, 25.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(a.result));
  DOUBLES_EQUAL(25.0, a.value, 1e-4);
  TxLog after;
  run(100, after);
  CHECK_EQUAL(4u, after.statuses.size());
  for (std::size_t i = 1; i < after.statuses.size(); ++i) {  // and no status sequence gap
    CHECK_EQUAL(static_cast<std::uint8_t>(after.statuses[i - 1].sequence + 1), after.statuses[i].sequence);
  }
}

TEST(NodeConfig, ThresholdWriteChangesTheDetectedLevel) {
  // τ_K = 30 Nm on joint 1 (drive torque offset, arm held still): default γ_collision,1 =
  // 8.7 Nm -> collision. With γ_collision,1 = 50 Nm the same contact stays a contact.
  cycle();
  const can::ConfigAck a = write(can::ConfigParameter::kCollisionThreshold, 1, 50.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(a.result));
  drive.tau(1) -= 30.0;
  TxLog seen;
  run(300, seen);
  CHECK_FALSE(seen.events.empty());
  for (const auto& e : seen.events) CHECK_EQUAL(as_int(can::EventLevel::kContact), as_int(e.level));
  CHECK_EQUAL(1, seen.events.back().isolated_body);
  CHECK_EQUAL(0, seen.events.back().reaction);  // contact level: no reaction in the portfolio
}

TEST(NodeConfig, ReactionStrategyWriteSelectsTheReactionAndIsRefusedWhileReacting) {
  cycle();
  // Default: collision -> stop + hold (2). Select the reflex τ = K_R r + g (3).
  can::ConfigAck a = write(can::ConfigParameter::kReactionStrategy, can::kAllJoints, 3.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(a.result));
  DOUBLES_EQUAL(3.0, a.value, 1e-4);
  drive.tau(1) -= 30.0;
  TxLog seen;
  run(300, seen);
  CHECK_FALSE(seen.events.empty());
  CHECK_EQUAL(as_int(can::EventLevel::kCollision), as_int(seen.events.back().level));
  CHECK_EQUAL(3, seen.events.back().reaction);
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kReacting), static_cast<int>(seen.statuses.back().mode));
  // The reflex command is K_R r + g(q) (strategies.h), K_R = 1: compare joint 1 with r_1 + g_1.
  Vec g;
  Robot::gravity_torque(home_pose(), g);
  DOUBLES_EQUAL(node.residual()(1) + g(1), node.command().value(1), 1e-9);
  a = write(can::ConfigParameter::kReactionStrategy, can::kAllJoints, 2.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kNotAllowed), as_int(a.result));
  DOUBLES_EQUAL(3.0, a.value, 1e-4);
}

TEST(NodeConfig, DefaultCollisionReactionIsStopAndHold) {
  cycle();
  drive.tau(1) -= 30.0;
  TxLog seen;
  run(300, seen);
  CHECK_FALSE(seen.events.empty());
  CHECK_EQUAL(2, seen.events.back().reaction);
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kStopped), static_cast<int>(seen.statuses.back().mode));
}

// Operator acknowledge (catalogue OperatorAck): the default stop + hold stays latched until an
// operator acknowledges (reaction_manager.h: stop strategies never release by themselves); an
// ack while the external torque still acts is refused (a safe node does not resume into the
// obstacle); after the contact has ended the ack releases it and the node runs again.
TEST(NodeConfig, OperatorAckReleasesALatchedReactionOnlyAfterTheCollisionEnded) {
  auto send_operator_ack = [this] {
    can::OperatorAck a;
    CanFrame f;
    CHECK_TRUE(can::encode(a, f).ok());
    port.inject_rx(f);
  };
  cycle();
  drive.tau(1) -= 30.0;  // external torque on joint 1, well above the collision threshold
  TxLog seen;
  run(300, seen);
  CHECK_TRUE(node.reaction_state().latched);
  CHECK_TRUE(node.detection().detected);
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kStopped), static_cast<int>(node.mode()));

  send_operator_ack();  // the collision persists: refused
  run(1, seen);
  CHECK_TRUE(node.reaction_state().latched);
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kStopped), static_cast<int>(node.mode()));
  CHECK_EQUAL(1u, node.counters().acks_refused);
  CHECK_EQUAL(0u, node.counters().acks_applied);

  drive.tau(1) += 30.0;  // the contact ends: the residual decays and the detector clears ...
  int cycles = 0;
  while (node.detection().detected && cycles < 5000) {
    run(1, seen);
    ++cycles;
  }
  CHECK_FALSE(node.detection().detected);
  run(50, seen);  // ... but the reaction does not release by itself
  CHECK_TRUE(node.reaction_state().latched);
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kStopped), static_cast<int>(node.mode()));

  send_operator_ack();
  TxLog after;
  run(200, after);  // covers at least one heartbeat
  CHECK_FALSE(node.reaction_state().latched);
  CHECK_EQUAL(1u, node.counters().acks_applied);
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kRunning), static_cast<int>(node.mode()));
  CHECK_FALSE(after.statuses.empty());
  CHECK_EQUAL(static_cast<int>(can::ControllerMode::kRunning), static_cast<int>(after.statuses.back().mode));
  CHECK_EQUAL(0, after.statuses.back().reaction);
  CHECK_EQUAL(0, after.undecodable);

  send_operator_ack();  // nothing latched: ignored
  run(1, after);
  CHECK_EQUAL(1u, node.counters().acks_ignored);
  CHECK_EQUAL(1u, node.counters().acks_applied);
}

// The energy residual σ in the node (Config::energy_residual): off by default (no frame, the
// gain write refused); on, one EnergyResidual frame per residual sample with consecutive
// sequence values, the gain k_D writable like K_I. Physics check: the drive is at rest, so the
// external power q̇ᵀτ_K is 0 and σ stays ~0 under a 30 Nm external torque the momentum residual
// sees in full (seed: the energy residual is blind when the robot does not move). Bound 0.01 W:
// 1/300 of the 3 W that 30 Nm would give at 0.1 rad/s.
TEST(NodeConfig, EnergyResidualIsReportedWhenOnAndBlindAtRest) {
  cycle();
  TxLog off;
  run(20, off);
  CHECK_TRUE(off.energies.empty());
  CHECK_EQUAL(as_int(can::ConfigResult::kRejected),
              as_int(write(can::ConfigParameter::kEnergyGain, can::kAllJoints, 50.0).result));

  Node::Config c = Node::default_config();
  c.energy_residual = true;
  CHECK_TRUE(node.configure(c) == momenta::Status::kOk);
  TxLog first;
  run(1, first);
  CHECK_EQUAL(1u, first.energies.size());
  // k_D is written like K_I (before the collision: writes are refused while a reaction holds).
  const can::ConfigAck a = write(can::ConfigParameter::kEnergyGain, can::kAllJoints, 50.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(a.result));
  DOUBLES_EQUAL(50.0, a.value, 1e-4);
  drive.tau(1) -= 30.0;
  TxLog seen;
  run(300, seen);
  DOUBLES_EQUAL(30.0, node.residual()(1), 0.5);  // r ≈ τ_K (K_I = 25/s: settled after 0.3 s)
  CHECK_TRUE(node.detection().detected);
  CHECK_TRUE(std::abs(node.energy_residual()) < 0.01);
  CHECK_EQUAL(300u, seen.energies.size());
  for (std::size_t i = 1; i < seen.energies.size(); ++i) {
    CHECK_EQUAL(static_cast<std::uint8_t>(seen.energies[i - 1].sequence + 1u), seen.energies[i].sequence);
  }
  DOUBLES_EQUAL(node.energy_residual(), seen.energies.back().sigma_W, 0.0005);  // 1e-3 W per count
  CHECK_EQUAL(0, seen.undecodable);
}

// ---------------------------------------------------------------------------------------------
// Bus budget (protocol bus_budget.h). Frame times by hand (tests/can_catalogue/
// test_bus_timing.cpp): on CAN FD 1 Mbit/s / 5 Mbit/s JointStatesFd and JointCommandsFd 168.8 µs,
// ResidualStreamFd 104.8 µs, classic 8-byte frames (CollisionEvent, Status, BusBudget) 135 µs
// worst case; nominal 139.8, 139.8, 88.6 and 111 µs.
TEST(NodeConfig, DefaultConfigurationFitsAndEveryStatusCarriesItsBudget) {
  // Default: no bit rate (fake driver, vcan): nothing to refuse, BusBudget says "untimed".
  CHECK_TRUE(node.budget().fits);
  TxLog out;
  run(30, out);
  CHECK_EQUAL(0, out.undecodable);
  CHECK_EQUAL(out.statuses.size(), out.budgets.size());  // one BusBudget after each Status
  CHECK_TRUE(out.budgets.size() >= 3u);
  CHECK_TRUE(out.budgets.back().bus == can::BusKind::kUntimed);
  for (const can::Status& s : out.statuses) CHECK_EQUAL(0u, s.faults.raw & momenta::fault::kBusOverBudget);

  // The default configuration on the bus it is meant for (FD 1M/5M, FD frames both ways):
  // per 1 ms cycle worst 168.8 + 168.8 + 104.8 + 135 (event) = 577.4 µs, + Status and BusBudget
  // 2 x 135 µs per 10 ms = 27 µs -> 604.4 ‰ (605 rounded up); nominal 139.8 + 139.8 + 88.6 +
  // 2 x 11.1 = 390.4 ‰ (391); event: blocked by one 168.8 µs frame, then 135 µs -> 303.8 µs (304).
  Node::Config c = Node::default_config();
  c.fd_commands = c.fd_reports = true;
  c.bus.nominal_bit_rate_bps = 1000000;
  c.bus.data_bit_rate_bps = 5000000;
  c.bus.joint_states_fd = true;
  CHECK_TRUE(node.configure(c) == momenta::Status::kOk);
  CHECK_TRUE(node.budget().fits);
  CHECK_EQUAL(604400, node.budget().worst_load_ppm);
  TxLog fd;
  run(10, fd);
  CHECK_EQUAL(1u, fd.budgets.size());
  CHECK_TRUE(fd.budgets[0].bus == can::BusKind::kFd);
  CHECK_EQUAL(605, fd.budgets[0].worst_load_permille);
  CHECK_EQUAL(391, fd.budgets[0].nominal_load_permille);
  CHECK_EQUAL(304, fd.budgets[0].event_response_us);
}

// Panda, 1 kHz, classic frames on a classical 1 Mbit/s bus: 7 x 135 + 7 x 125 + 2 x 135 + 135
// (event) = 2225 µs of worst-case frames per 1000 µs cycle: refused, and the node stops.
TEST(NodeConfig, ConfigurationThatCannotFitTheBusIsRefused) {
  Node::Config c = Node::default_config();
  c.bus.nominal_bit_rate_bps = 1000000;  // classical CAN, classic frames (the defaults)
  CHECK_TRUE(node.configure(c) == momenta::Status::kInvalidParameter);
  CHECK_FALSE(node.budget().fits);
  CHECK_TRUE(node.budget().worst_load_ppm > 2225000);
  TxLog out;
  run(3, out);
  CHECK_TRUE(node.mode() == can::ControllerMode::kFault);
  CHECK_FALSE(out.statuses.empty());
  CHECK_EQUAL(momenta::fault::kBusOverBudget, out.statuses.back().faults.raw & momenta::fault::kBusOverBudget);
  CHECK_TRUE(out.all_commands(can::DriveMode::kBrake));
  // The same arm, FD frames on FD 1M/5M: accepted, the fault clears from the word.
  c.fd_commands = c.fd_reports = true;
  c.bus.data_bit_rate_bps = 5000000;
  c.bus.joint_states_fd = true;
  CHECK_TRUE(node.configure(c) == momenta::Status::kOk);
  // FD frames asked on a classical bus (no data bit rate): refused.
  c.bus.data_bit_rate_bps = 0;
  CHECK_TRUE(node.configure(c) == momenta::Status::kInvalidParameter);
  CHECK_TRUE(node.budget().error == can::BudgetError::kFdOnClassic);
}

// A ConfigWrite that would push the bus over its limit is answered kOverBudget and changes
// nothing. FD 1M/5M, heartbeat 100 ms: 577.4 µs per cycle + 2 x 135 µs per 100 ms = 580.1 ‰;
// heartbeat 10 ms: 604.4 ‰; 50 ms: 582.8 ‰. Limit 590 ‰: 10 ms is refused, 50 ms applied.
TEST(NodeConfig, HeartbeatWriteThatOverloadsTheBusIsRefusedWithOverBudget) {
  Node::Config c = Node::default_config();
  c.fd_commands = c.fd_reports = true;
  c.bus.nominal_bit_rate_bps = 1000000;
  c.bus.data_bit_rate_bps = 5000000;
  c.bus.joint_states_fd = true;
  c.bus.max_load_permille = 590;
  c.heartbeat_period_cycles = 100;
  CHECK_TRUE(node.configure(c) == momenta::Status::kOk);
  CHECK_EQUAL(580100, node.budget().worst_load_ppm);
  cycle();
  const can::ConfigAck refused = write(can::ConfigParameter::kHeartbeatPeriod, can::kAllJoints, 10.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kOverBudget), as_int(refused.result));
  DOUBLES_EQUAL(100.0, refused.value, 1e-4);  // the value in effect is unchanged
  CHECK_EQUAL(100, node.heartbeat_period_cycles());
  const can::ConfigAck applied = write(can::ConfigParameter::kHeartbeatPeriod, can::kAllJoints, 50.0);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(applied.result));
  CHECK_EQUAL(50, node.heartbeat_period_cycles());
  CHECK_EQUAL(582800, node.budget().worst_load_ppm);
}
