// ControllerNode on the FAKE driver: every fault of platform/controller/README.md's table
// leads to its documented reaction and fault bit on the Status frame, and clears as stated.
// The drive is a static pose holding exactly g(q) (node_test_support.h): the residual is
// zero, so every reaction seen here comes from the injected condition.
#include "node_test_support.h"

#include <momenta/hal/loop_runner.h>
#include <momenta/hal/loop_timer.h>
#include <momenta/hal/watchdog.h>

#include <cmath>
#include <limits>

#include <CppUTest/TestHarness.h>

using namespace node_test;
using momenta::drivers::FakeCanPort;
using momenta_test::NoHeapScope;

namespace {
int as_int(can::ControllerMode m) { return static_cast<int>(m); }
}  // namespace

TEST_GROUP(NodeFaults) {
  FakeCanPort port{true};
  Node node{port};
  StaticDrive drive;
  TxLog log;
  std::vector<can::Status> history;  // every Status frame of the test
  std::size_t mark = 0;              // history[mark..] not yet inspected
  std::uint64_t t_us = 0;

  // One cycle with (or without) a fresh sample; returns what was sent.
  const TxLog& cycle(bool with_sample = true) {
    if (with_sample) drive.send(port);
    log.clear();
    {
      NoHeapScope no_heap;
      node.run_cycle(t_us);
    }
    t_us += 1000;
    log.take_all(port);
    history.insert(history.end(), log.statuses.begin(), log.statuses.end());
    return log;
  }
  // n cycles whose Status frames are not inspected by next_status_faults().
  void cycles(int n, bool with_sample = true) {
    for (int i = 0; i < n; ++i) cycle(with_sample);
    mark = history.size();
  }
  // OR of the fault words of every Status frame sent since the previous call (including
  // the cycles already run); runs cycles until at least one was sent.
  std::uint32_t next_status_faults(bool with_sample = true) {
    for (int i = 0; i < 50 && history.size() <= mark; ++i) cycle(with_sample);
    if (history.size() <= mark) FAIL("no Status frame within 50 cycles");
    std::uint32_t word = 0;
    for (std::size_t i = mark; i < history.size(); ++i) word |= history[i].faults.raw;
    mark = history.size();
    return word;
  }
};

TEST(NodeFaults, NominalRunSendsTorqueCommandsHeartbeatAndNoFaults) {
  cycle();
  CHECK_EQUAL(1u, log.statuses.size());  // the heartbeat starts at the first cycle
  int statuses = 0;
  for (int k = 1; k < 100; ++k) {
    cycle();
    CHECK_EQUAL(Robot::kDof, static_cast<int>(log.commands.size()));
    CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));
    statuses += static_cast<int>(log.statuses.size());
    for (const auto& s : log.statuses) {
      UNSIGNED_LONGS_EQUAL(0u, s.faults.raw);
      CHECK_EQUAL(as_int(can::ControllerMode::kRunning), as_int(s.mode));
    }
  }
  CHECK_EQUAL(99 / node.heartbeat_period_cycles(), statuses);  // one every heartbeat period
  CHECK_EQUAL(0, log.undecodable);
  // The hold command at the pose is g(q) itself (PD error 0): compare with the model.
  Vec g;
  Robot::gravity_torque(home_pose(), g);
  for (const auto& c : log.commands) DOUBLES_EQUAL(g(c.joint), c.tau_Nm, 0.011);
}

TEST(NodeFaults, MissingJointStatesHoldThenStopWithTimeoutBitAndRecover) {
  cycles(20);
  const can::JointCommand last = log.commands.back();
  const int timeout = node.config().joint_state_timeout_cycles;
  for (int k = 0; k < timeout; ++k) {
    cycle(false);  // within the budget: hold = the last command repeated
    CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));
    DOUBLES_EQUAL(last.tau_Nm, log.commands.back().tau_Nm, 1e-9);
  }
  cycle(false);  // budget exceeded: stop
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  CHECK_TRUE((node.fault_word() & fault::kJointStateTimeout) != 0u);
  CHECK_EQUAL(as_int(can::ControllerMode::kFault), as_int(node.mode()));
  mark = history.size();  // the heartbeat sent during the hold did not know of the timeout yet
  const std::uint32_t word = next_status_faults(false);
  CHECK_TRUE((word & fault::kJointStateTimeout) != 0u);
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));

  // Samples return: still stopped until fault_clear_cycles clean cycles have passed.
  const int clear = node.config().fault_clear_cycles;
  for (int k = 0; k < clear - 1; ++k) {
    cycle();
    CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  }
  cycle();
  CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));
  next_status_faults();  // the report of the recovery cycle may still carry the old bit
  UNSIGNED_LONGS_EQUAL(0u, next_status_faults());
}

TEST(NodeFaults, LateDuplicateSamplesAreNotUsedAndTimeOut) {
  cycles(5);
  const std::uint8_t old = static_cast<std::uint8_t>(drive.seq - 1);
  const std::uint32_t used = node.counters().samples_used;
  for (int k = 0; k <= node.config().joint_state_timeout_cycles; ++k) {
    drive.send_with_sequence(port, old);  // the same sample again, arriving late
    cycle(false);
  }
  CHECK_EQUAL(used, node.counters().samples_used);
  CHECK_TRUE(node.counters().samples_stale > 0u);
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  CHECK_TRUE((node.fault_word() & fault::kJointStateTimeout) != 0u);
}

TEST(NodeFaults, OneSequenceGapIsReportedAndTheSecondStops) {
  cycles(10);
  drive.seq++;  // one sample lost on the bus
  cycle();
  CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));  // one gap: keep going (bridged)
  CHECK_TRUE((next_status_faults() & fault::kSequenceGap) != 0u);
  CHECK_EQUAL(1u, node.counters().sequence_gaps);
  UNSIGNED_LONGS_EQUAL(0u, node.stop_reasons());
  drive.seq++;  // a second gap within gap_window_cycles
  cycle();
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  CHECK_TRUE((node.stop_reasons() & momenta::controller::stop_reason::kRepeatedGaps) != 0u);
}

TEST(NodeFaults, OutOfRangeValueStopsWithSensorRangeBit) {
  cycles(5);
  drive.q(3) = Robot::kPositionUpper[3] + 0.5;  // beyond the joint range + margin
  cycle();
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  CHECK_TRUE((next_status_faults() & fault::kSensorRange) != 0u);
}

TEST(NodeFaults, NonFiniteOrOutOfRangeSampleFailsValidation) {
  Node::JointSample s;
  s.q_rad = home_pose();
  momenta::FaultWord f;
  CHECK_TRUE(Node::validate_sample(s, node.config(), f));
  UNSIGNED_LONGS_EQUAL(0u, f.raw);
  s.qd_rad_s(2) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(Node::validate_sample(s, node.config(), f));
  CHECK_TRUE(f.has(fault::kNonFiniteInput));
  s.qd_rad_s(2) = 0.0;
  f = momenta::FaultWord{};
  s.tau_Nm(5) = 3.0 * Robot::kEffortLimit[5];
  CHECK_FALSE(Node::validate_sample(s, node.config(), f));
  CHECK_TRUE(f.has(fault::kSensorRange));
}

TEST(NodeFaults, UndecodableJointStateIsRejectedAndCountsAsMissing) {
  cycles(5);
  // Motor-current efforts cannot be used as torques: rejected, never misread.
  for (int k = 0; k <= node.config().joint_state_timeout_cycles; ++k) {
    for (int j = 0; j < Robot::kDof; ++j) {
      can::JointState m;
      m.joint = j;
      m.q_rad = drive.q(j);
      m.effort_kind = can::EffortKind::kMotorCurrent;
      m.sequence = drive.seq;
      CanFrame f;
      can::encode(m, f);
      port.inject_rx(f);
    }
    drive.seq++;
    cycle(false);
  }
  CHECK_TRUE(node.counters().samples_rejected > 0u);
  CHECK_TRUE((node.fault_word() & fault::kFrameRejected) != 0u);
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  // A frame with a wrong length under a joint-state id: rejected as well.
  CanFrame bad;
  bad.id = can::IdMap{}.id(can::offset::kJointState0);
  bad.length = 3;
  port.inject_rx(bad);
  const std::uint32_t rejected = node.counters().samples_rejected;
  cycle(false);
  CHECK_EQUAL(rejected + 1u, node.counters().samples_rejected);
}

TEST(NodeFaults, BusOffStopsRestartsAndRecovers) {
  cycles(5);
  history.clear();
  mark = 0;
  port.set_restart_result(momenta::platform::PortStatus::kNotSupported);  // stays bus-off for now
  port.inject_error(momenta::platform::kErrorClassBusOff);
  cycle();
  CHECK_TRUE((node.fault_word() & fault::kBusOff) != 0u);
  CHECK_TRUE((node.stop_reasons() & momenta::controller::stop_reason::kBusOff) != 0u);
  CHECK_EQUAL(1u, port.restarts());                // restart attempted at once
  CHECK_TRUE(log.commands.empty());                // nothing leaves a bus-off controller ...
  CHECK_TRUE(node.counters().dropped_commands >= static_cast<std::uint32_t>(Robot::kDof));  // ... and it is counted
  CHECK_TRUE(node.command().kind == Node::CommandType::kBrake);
  cycles(node.config().bus_restart_cycles);
  CHECK_EQUAL(2u, port.restarts());                // retried every bus_restart_cycles
  CHECK_TRUE(history.empty());  // nothing left the bus-off controller
  port.set_restart_result(momenta::platform::PortStatus::kOk);
  cycles(node.config().bus_restart_cycles);        // the next attempt succeeds
  CHECK_EQUAL(3u, port.restarts());
  cycle();
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));  // back on the bus, still stopped
  next_status_faults();
  // The first Status that got through after the outage reports it (bits are sticky until sent).
  CHECK_FALSE(history.empty());
  CHECK_TRUE((history.front().faults.raw & fault::kBusOff) != 0u);
  CHECK_TRUE((history.front().faults.raw & fault::kTxOverflow) != 0u);
  CHECK_EQUAL(as_int(can::ControllerMode::kFault), as_int(history.front().mode));
  cycles(node.config().fault_clear_cycles);
  CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));
}

TEST(NodeFaults, ErrorPassiveIsReportedWithoutReaction) {
  cycles(5);
  port.inject_error(momenta::platform::kErrorClassController, momenta::platform::kControllerTxPassive);
  cycle();
  CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));
  CHECK_TRUE((next_status_faults() & fault::kBusErrorPassive) != 0u);
}

TEST(NodeFaults, FullTransmitQueueIsCountedAndReported) {
  cycles(3);
  const std::uint32_t refused_before = port.counters().tx_dropped;
  port.set_tx_full(true);
  const int full_cycles = 25;  // spans two heartbeat periods: status frames are refused too
  cycles(full_cycles);
  port.set_tx_full(false);
  const std::uint32_t refused = port.counters().tx_dropped - refused_before;
  // Every refused frame is either a command (kDof per cycle) or a report.
  const std::uint32_t refused_reports = refused - static_cast<std::uint32_t>(full_cycles * Robot::kDof);
  CHECK_TRUE(refused_reports >= static_cast<std::uint32_t>(2 * full_cycles));  // residual Lo+Hi each cycle
  CHECK_EQUAL(refused_reports, node.counters().dropped_reports);
  std::uint32_t word = 0;
  std::uint16_t dropped = 0;
  for (int i = 0; i < 20 && log.statuses.empty(); ++i) cycle();
  CHECK_FALSE(log.statuses.empty());
  word = log.statuses.back().faults.raw;
  dropped = log.statuses.back().dropped_reports;
  CHECK_TRUE((word & fault::kTxOverflow) != 0u);
  CHECK_EQUAL(refused_reports, static_cast<std::uint32_t>(dropped));
}

TEST(NodeFaults, CollisionEventThatCannotBeSentIsRetriedAndStopsWhenLost) {
  // A drive pushing against the hold: τ differs from g by a constant τ_K on joint 1 (the arm
  // is held still): r rises as τ_K (1 − e^{−K_I t}) and crosses the collision threshold.
  cycles(5);
  port.set_tx_full(true);
  drive.tau(1) -= 30.0;  // τ − g = −τ_K: an external torque +30 Nm on joint 1
  cycles(200);
  CHECK_TRUE(node.detection().detected);
  CHECK_TRUE((node.stop_reasons() & momenta::controller::stop_reason::kEventLost) != 0u);
  port.set_tx_full(false);
  cycle();
  CHECK_FALSE(log.events.empty());  // the pending event goes out as soon as the bus takes it
  CHECK_TRUE(log.events.front().detected);
  CHECK_EQUAL(1, log.events.front().isolated_body);
}

// Watchdog: a loop body that gets stuck once (the fake clock jumps 50 ms inside one cycle);
// the supervisor's check during the stall trips the watchdog, and the next cycle stops.
namespace {
struct FakeClock final : momenta::platform::MonotonicClock {
  std::int64_t t = 0;
  std::int64_t now_ns() const override { return t; }
};
struct FakeSleeper final : momenta::platform::AbsoluteSleeper {
  FakeClock* clock = nullptr;
  void sleep_until_ns(std::int64_t t_ns) override {
    if (clock->t < t_ns) clock->t = t_ns;
  }
};
struct StuckOnceBody final : momenta::platform::LoopBody {
  Node* node = nullptr;
  StaticDrive* drive = nullptr;
  FakeCanPort* port = nullptr;
  FakeClock* clock = nullptr;
  momenta::platform::LoopWatchdog* watchdog = nullptr;
  std::uint64_t stuck_cycle = 0;
  int verdict_tripped = 0;
  bool run_cycle(const momenta::platform::LoopTick& tick) override {
    drive->send(*port);
    node->run_cycle(static_cast<std::uint64_t>(tick.deadline_ns / 1000), tick.overrun);
    if (tick.cycle == stuck_cycle) {
      for (int i = 0; i < 10; ++i) {  // the supervisor runs every 5 ms while the loop hangs
        clock->t += 5000000;
        if (watchdog->check(clock->t) == momenta::platform::WatchdogVerdict::kTripped) {
          ++verdict_tripped;
          node->notify_watchdog_trip();
        }
      }
    }
    return true;
  }
};
}  // namespace

TEST(NodeFaults, StuckLoopTripsWatchdogAndStops) {
  FakeClock clock;
  FakeSleeper sleeper;
  sleeper.clock = &clock;
  momenta::platform::DeadlineLoopTimer timer(clock, sleeper, 1000000);
  momenta::platform::LoopWatchdog watchdog;
  CHECK_TRUE(timer.start());
  CHECK_TRUE(watchdog.arm(clock.t, 20000000));  // 20 ms
  momenta::platform::LoopRunner<16> runner(clock, timer, &watchdog);
  StuckOnceBody body;
  body.node = &node;
  body.drive = &drive;
  body.port = &port;
  body.clock = &clock;
  body.watchdog = &watchdog;
  body.stuck_cycle = 30;
  runner.run(body, 30);
  log.clear();
  log.take_all(port);
  CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));  // fine up to the stall
  runner.run(body, 31);                                    // the stuck cycle (count is cumulative)
  CHECK_EQUAL(1, body.verdict_tripped);
  log.clear();
  log.take_all(port);
  runner.run(body, 32);                                    // the loop is back
  log.clear();
  log.take_all(port);
  CHECK_TRUE(log.all_commands(can::DriveMode::kBrake));
  CHECK_TRUE((node.fault_word() & fault::kWatchdog) != 0u);
  CHECK_TRUE((node.fault_word() & fault::kLoopOverrun) != 0u);  // the late cycle is reported too
  CHECK_EQUAL(as_int(can::ControllerMode::kFault), as_int(node.mode()));
}

// Classic per-joint bursts may straddle cycles (timer-driven loop): the sample is assembled
// across them; a burst overtaken by a newer one is dropped and shows as one sequence gap.
TEST(NodeFaults, PerJointBurstsAreAssembledAcrossCyclesAndOvertakenOnesDropped) {
  cycles(5);
  std::vector<CanFrame> burst;
  auto make_burst = [&](std::uint8_t s) {
    burst.clear();
    for (int j = 0; j < Robot::kDof; ++j) {
      can::JointState m;
      m.joint = j;
      m.q_rad = drive.q(j);
      m.effort = drive.tau(j);
      m.sequence = s;
      CanFrame f;
      can::encode(m, f);
      burst.push_back(f);
    }
  };
  const std::uint32_t used = node.counters().samples_used;
  make_burst(drive.seq);
  for (int j = 0; j < 3; ++j) port.inject_rx(burst[static_cast<std::size_t>(j)]);
  cycle(false);
  CHECK_EQUAL(used, node.counters().samples_used);  // incomplete: not used yet (hold)
  for (int j = 3; j < Robot::kDof; ++j) port.inject_rx(burst[static_cast<std::size_t>(j)]);
  cycle(false);
  CHECK_EQUAL(used + 1u, node.counters().samples_used);
  CHECK_EQUAL(0u, node.counters().sequence_gaps);
  drive.seq++;
  make_burst(drive.seq);  // only the last joints of this burst arrive (the first ones are lost)
  for (int j = 4; j < Robot::kDof; ++j) port.inject_rx(burst[static_cast<std::size_t>(j)]);
  drive.seq++;
  make_burst(drive.seq);  // the next burst's first joints: together with the old ones "all fresh"
  for (int j = 0; j < 4; ++j) port.inject_rx(burst[static_cast<std::size_t>(j)]);
  cycle(false);
  CHECK_EQUAL(used + 1u, node.counters().samples_used);  // a mixed sample is never used
  for (int j = 4; j < Robot::kDof; ++j) port.inject_rx(burst[static_cast<std::size_t>(j)]);
  cycle(false);
  CHECK_EQUAL(used + 2u, node.counters().samples_used);
  CHECK_EQUAL(1u, node.counters().sequence_gaps);  // the overtaken sample is reported lost
  CHECK_EQUAL(0u, node.counters().samples_rejected);
  CHECK_TRUE(log.all_commands(can::DriveMode::kTorque));
}
