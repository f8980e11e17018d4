// ControllerNode configuration over CAN (catalogue: ConfigWrite -> ConfigAck): every write is
// answered, table checks and the node's own consistency rules refuse bad ones (value in
// effect unchanged), and an applied write changes what the node does from the next cycle.
#include "node_test_support.h"

#include <CppUTest/TestHarness.h>

using namespace node_test;
using momenta::drivers::FakeCanPort;

namespace {
int as_int(can::ConfigResult r) { return static_cast<int>(r); }
int as_int(can::EventLevel l) { return static_cast<int>(l); }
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
