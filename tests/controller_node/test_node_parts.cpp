// The controller node's parts on their own (platform/controller/include/momenta/platform/controller/):
// SampleAssembly, CollisionStage, ReportScheduler, ConfigService. The node's own tests
// (test_node_*.cpp, test_closed_loop.cpp) show them composed; these pin each part's rule.
#include "node_test_support.h"

#include <momenta/platform/controller/collision_stage.h>
#include <momenta/platform/controller/config_service.h>
#include <momenta/platform/controller/report_scheduler.h>
#include <momenta/platform/controller/sample_assembly.h>

#include <cmath>
#include <limits>

#include <CppUTest/TestHarness.h>

using namespace node_test;
using momenta::drivers::FakeCanPort;
using momenta_test::NoHeapScope;
namespace mc = momenta::controller;
using Config = mc::NodeConfig<Robot, double>;
using Assembly = mc::SampleAssembly<Robot, double>;
using Stage = mc::CollisionStage<Robot, double>;
using Reports = mc::ReportScheduler<Robot, double>;
using Configs = mc::ConfigService<Robot, double>;
using Sample = mc::JointSample<Robot, double>;

namespace {

int as_int(can::ConfigResult r) { return static_cast<int>(r); }

CanFrame joint_state_frame(int joint, double q, double tau, std::uint8_t seq,
                           can::EffortKind kind = can::EffortKind::kJointTorque) {
  can::JointState m;
  m.joint = joint;
  m.q_rad = q;
  m.effort = tau;
  m.effort_kind = kind;
  m.sequence = seq;
  CanFrame f;
  can::encode(m, f);
  return f;
}

// Feeds one classic burst (joints [first, last]) of sequence seq; q_j = 0.1 j, τ_j = j.
void burst(Assembly& a, std::uint8_t seq, int first = 0, int last = Robot::kDof - 1) {
  for (int j = first; j <= last; ++j) {
    const CanFrame f = joint_state_frame(j, 0.1 * j, 1.0 * j, seq);
    CHECK_TRUE(a.intake(f, can::identify(f), can::IdMap{}) == Assembly::Intake::kTaken);
  }
  a.assemble();
}

}  // namespace

// ------------------------------------------------------------------------ SampleAssembly
TEST_GROUP(SampleAssembly) {
  Assembly a;
};

TEST(SampleAssembly, ACompleteBurstIsOneSampleInSiUnits) {
  burst(a, 5);
  const Assembly::Taken t = a.take();
  CHECK_TRUE(t.fresh);
  CHECK_FALSE(t.stale);
  CHECK_FALSE(t.gap);
  CHECK_EQUAL(1u, t.steps);
  for (int j = 0; j < Robot::kDof; ++j) {
    DOUBLES_EQUAL(0.1 * j, a.sample().q_rad(j), 0.5e-6);  // DBC: q 1e-6 rad per count (round to nearest)
    DOUBLES_EQUAL(1.0 * j, a.sample().tau_Nm(j), 0.5e-2);  // effort 0.01 Nm per count
  }
  CHECK_EQUAL(5, a.sample().sequence);
  CHECK_FALSE(a.take().fresh);  // taken once
}

TEST(SampleAssembly, ABurstStraddlingTwoCyclesCompletesInTheSecond) {
  burst(a, 1, 0, 3);
  CHECK_FALSE(a.take().fresh);
  burst(a, 1, 4, Robot::kDof - 1);
  CHECK_TRUE(a.take().fresh);
}

TEST(SampleAssembly, ANewerBurstDropsTheIncompleteOlderOne) {
  burst(a, 1);
  a.take();
  burst(a, 2, 0, 3);                 // sample 2 never completes
  burst(a, 3, 4, Robot::kDof - 1);   // sample 3 starts with the joints sample 2 lacked:
  CHECK_FALSE(a.take().fresh);       // no sample mixed of 2 and 3 (joints 0..3 of 2 dropped)
  burst(a, 3, 0, 3);
  const Assembly::Taken t = a.take();
  CHECK_TRUE(t.fresh);
  CHECK_TRUE(t.gap);       // sample 2 was lost
  CHECK_EQUAL(2u, t.steps);  // the sample bridges two periods
  CHECK_EQUAL(3, a.sample().sequence);
}

TEST(SampleAssembly, LateDuplicateIsStaleAndAGapCountsTheLostPeriods) {
  burst(a, 10);
  a.take();
  burst(a, 10);
  const Assembly::Taken dup = a.take();
  CHECK_TRUE(dup.fresh);
  CHECK_TRUE(dup.stale);
  burst(a, 14);  // 11, 12, 13 lost
  const Assembly::Taken t = a.take();
  CHECK_TRUE(t.gap);
  CHECK_EQUAL(4u, t.steps);
  burst(a, 0);  // wraps 14 -> 0: 241 lost (a timeout catches longer outages)
  CHECK_EQUAL(242u, a.take().steps);
}

// Explicit wrap handling (sequence.h): the counter gives the loss modulo 256, the cycles
// without a sample (count_missing) the multiple of 256. 259 cycles without a sample after 10,
// then 14 in the 260th: the counter alone says 3 lost; the clock says 260 were due, so 259 lost
// (3 + 256), and the sample bridges 260 periods (the residual must integrate over all of them).
TEST(SampleAssembly, ALongOutageIsCountedByTheCyclesWithoutASampleNotModulo256) {
  burst(a, 10);
  a.take();
  for (int i = 0; i < 259; ++i) CHECK_FALSE(a.count_missing(false, 1000));  // timeout not reached
  burst(a, 14);
  const Assembly::Taken t = a.take();
  CHECK_TRUE(t.gap);
  CHECK_EQUAL(260u, t.steps);
  // The same counter value after >= 128 due cycles is a gap of 255 + 256 k, not a duplicate.
  for (int i = 0; i < 255; ++i) a.count_missing(false, 1000);
  burst(a, 14);
  const Assembly::Taken w = a.take();
  CHECK_FALSE(w.stale);
  CHECK_EQUAL(256u, w.steps);
}

TEST(SampleAssembly, UnusableFramesAreRejectedAndSpareSlotsSaidSo) {
  const CanFrame current = joint_state_frame(0, 0.0, 1.0, 0, can::EffortKind::kMotorCurrent);
  CHECK_TRUE(a.intake(current, can::identify(current), can::IdMap{}) == Assembly::Intake::kRejected);
  const CanFrame spare = joint_state_frame(Robot::kDof, 0.0, 1.0, 0);  // joint 7: the panda has 0..6
  CHECK_TRUE(a.intake(spare, can::identify(spare), can::IdMap{}) == Assembly::Intake::kSpare);
  CanFrame short_frame = joint_state_frame(0, 0.0, 1.0, 0);
  short_frame.length = 3;
  CHECK_TRUE(a.intake(short_frame, can::identify(short_frame), can::IdMap{}) == Assembly::Intake::kRejected);
  can::JointStatesFd fd;
  fd.joint_count = Robot::kDof - 1;  // wrong robot
  CanFrame f;
  CHECK_TRUE(can::encode(fd, f).ok());
  CHECK_TRUE(a.intake(f, can::identify(f), can::IdMap{}) == Assembly::Intake::kRejected);
  fd.joint_count = Robot::kDof;
  fd.q_rad[2] = 0.25;
  fd.sequence = 9;
  CHECK_TRUE(can::encode(fd, f).ok());
  CHECK_TRUE(a.intake(f, can::identify(f), can::IdMap{}) == Assembly::Intake::kTaken);
  CHECK_TRUE(a.take().fresh);
  DOUBLES_EQUAL(0.25, a.sample().q_rad(2), 0.5e-6);
}

TEST(SampleAssembly, MissingSamplesCountOnlyAfterTheFirst) {
  for (int k = 0; k < 10; ++k) CHECK_FALSE(a.count_missing(false, 3));  // none seen yet: no timeout
  CHECK_FALSE(a.seen());
  burst(a, 0);
  a.take();
  CHECK_TRUE(a.flowing());
  CHECK_FALSE(a.count_missing(true, 3));
  for (int k = 1; k <= 3; ++k) CHECK_FALSE(a.count_missing(false, 3));
  CHECK_TRUE(a.count_missing(false, 3));  // the 4th cycle without: more than 3
  CHECK_FALSE(a.flowing());
}

TEST(SampleAssembly, RangeCheckUsesTheLimitsAndTheMargins) {
  const Config c = Config::defaults();
  Sample s;
  s.q_rad = home_pose();
  momenta::FaultWord f;
  CHECK_TRUE(Assembly::validate(s, c, f));
  CHECK_EQUAL(0u, f.raw);
  s.q_rad(3) = Robot::kPositionUpper[3] + 0.9 * c.position_margin_rad;  // inside the margin
  CHECK_TRUE(Assembly::validate(s, c, f));
  s.q_rad(3) = Robot::kPositionUpper[3] + 1.1 * c.position_margin_rad;
  CHECK_FALSE(Assembly::validate(s, c, f));
  CHECK_TRUE(f.has(fault::kSensorRange));
  s.q_rad = home_pose();
  s.tau_Nm(0) = 2.1 * Robot::kEffortLimit[0];  // beyond effort_factor (2) x the limit
  f = momenta::FaultWord{};
  CHECK_FALSE(Assembly::validate(s, c, f));
  s.tau_Nm(0) = std::numeric_limits<double>::quiet_NaN();
  f = momenta::FaultWord{};
  CHECK_FALSE(Assembly::validate(s, c, f));
  CHECK_TRUE(f.has(fault::kNonFiniteInput));
}

// ------------------------------------------------------------------------ CollisionStage
// The arm held still at the home pose; the drives apply τ = g(q) − τ_K: by the rigid model
// (M q̈ + c + g = τ + τ_ext with q̈ = q̇ = 0) the external torque is τ_ext = τ_K exactly.
TEST_GROUP(CollisionStage) {
  Config c = Config::defaults();
  Stage stage;
  Sample s;
  Vec g;

  void setup() override {
    momenta::FaultWord bits;
    CHECK_TRUE(stage.configure(c, bits) == momenta::Status::kOk);
    s.q_rad = home_pose();
    Robot::gravity_torque(s.q_rad, g);
    s.tau_Nm = g;
  }
  bool step() {
    momenta::FaultWord f;
    NoHeapScope no_heap;
    return stage.step(s, 1, c.period_s, f);
  }
};

TEST(CollisionStage, AtRestWithGravityOnlyTheResidualIsZeroAndTheHoldCommandIsG) {
  for (int k = 0; k < 200; ++k) CHECK_TRUE(step());
  for (int j = 0; j < Robot::kDof; ++j) {
    DOUBLES_EQUAL(0.0, stage.residual()(j), 1e-9);  // ṗ = 0 = τ − g + Sᵀq̇: r ≡ 0
    DOUBLES_EQUAL(g(j), stage.command().value(j), 1e-9);  // PD about the first pose + g(q), at that pose
  }
  CHECK_FALSE(stage.detection().detected);
  CHECK_EQUAL(-1, stage.isolated_body());
  CHECK_EQUAL(static_cast<int>(Stage::CommandType::kTorque), static_cast<int>(stage.command().kind));
}

TEST(CollisionStage, ATorqueOnJoint4IsDetectedInTimeIsolatedOnBody3AndStopsAndHolds) {
  const double tau_K = 20.0;  // joint 4 (index 3): > γ_collision = 10 % of 87 Nm
  for (int k = 0; k < 10; ++k) step();
  s.tau_Nm(3) = g(3) - tau_K;
  int detected_at = -1;
  for (int k = 1; k <= 1000; ++k) {
    CHECK_TRUE(step());
    if (detected_at < 0 && stage.detection().detected) detected_at = k;
  }
  // Delay bounds (test_closed_loop.cpp's header): the residual through the observer is the
  // cascade K_I k0/((s + K_I)(s + k0)) of τ_K, slower than the first-order response
  // 1 − e^{−K_I t}; here the torque is in the first sample after the step (no transport).
  const double K_I = c.residual.gain_per_s(3), k0 = c.observer.gain_per_s, T = c.period_s;
  const double level = c.detector.cruising.contact(3) / tau_K;
  const double first_order_s = -std::log(1.0 - level) / K_I;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double y = 1.0 - (k0 * std::exp(-K_I * mid) - K_I * std::exp(-k0 * mid)) / (k0 - K_I);
    (y < level ? lo : hi) = mid;
  }
  CHECK_TRUE(detected_at > 0);
  CHECK_TRUE(detected_at * T >= first_order_s - T);
  CHECK_TRUE(detected_at * T <= hi + 2.0 * T);
  // Steady state (1 s = 25 time constants): r = τ_ext = τ_K e_4 (DC gain 1 of the cascade).
  for (int j = 0; j < Robot::kDof; ++j) DOUBLES_EQUAL(j == 3 ? tau_K : 0.0, stage.residual()(j), 1e-3 * tau_K);
  CHECK_EQUAL(static_cast<int>(momenta::ContactLevel::kCollision), static_cast<int>(stage.detection().level));
  CHECK_EQUAL(3, stage.isolated_body());  // the last significant joint is joint 4 -> body 3 (panda_link4)
  CHECK_TRUE(stage.reaction_state().latched);
  CHECK_EQUAL(static_cast<int>(momenta::Strategy::kStopHold), static_cast<int>(stage.reaction_state().strategy));
}

TEST(CollisionStage, ANonFiniteSampleFailsTheStageWithItsBit) {
  step();
  s.q_rad(0) = std::numeric_limits<double>::quiet_NaN();
  momenta::FaultWord f;
  CHECK_FALSE(stage.step(s, 1, c.period_s, f));
  CHECK_TRUE(f.has(fault::kNonFiniteInput));
}

// ------------------------------------------------------------------------ ReportScheduler
TEST_GROUP(ReportScheduler) {
  FakeCanPort port{false};
  Config c = Config::defaults();
  mc::NodeCounters counters;
  mc::FaultSupervisor faults;
  Reports reports{port, c, counters, faults};
  mc::BudgetSummary budget;
  TxLog log;
};

TEST(ReportScheduler, StatusOnTheFirstCycleThenEveryHeartbeatEachWithABusBudget) {
  for (std::uint64_t cycle = 1; cycle <= 35; ++cycle) reports.send_status(cycle, can::ControllerMode::kRunning, 0, budget);
  log.take_all(port);
  // cycle 1, then 10, 20, 30 (the count restarts at the first Status; the first heartbeat
  // period ends 9 cycles later, as on the node: test_node_faults NominalRun)
  CHECK_EQUAL(4u, log.statuses.size());
  CHECK_EQUAL(4u, log.budgets.size());
  for (std::size_t i = 0; i < log.statuses.size(); ++i) CHECK_EQUAL(i, log.statuses[i].sequence);
}

TEST(ReportScheduler, TheStatusCarriesTheBitsSinceTheLastOneAndTheDroppedCount) {
  faults.begin_cycle(true, 0u);
  port.set_tx_full(true);
  reports.send_status(1, can::ControllerMode::kRunning, 0, budget);  // refused
  CHECK_EQUAL(1u, counters.dropped_reports);
  CHECK_TRUE((faults.fault_word() & fault::kTxOverflow) != 0u);
  port.set_tx_full(false);
  for (std::uint64_t cycle = 2; cycle <= 11; ++cycle) {
    faults.begin_cycle(false, 0u);
    reports.send_status(cycle, can::ControllerMode::kRunning, 0, budget);
  }
  log.take_all(port);
  CHECK_EQUAL(1u, log.statuses.size());
  // the refused Status's own kTxOverflow too: it was seen after the cycle's bits were closed
  CHECK_EQUAL(fault::kLoopOverrun | fault::kTxOverflow, log.statuses[0].faults.raw);
  CHECK_EQUAL(1, log.statuses[0].dropped_reports);
  CHECK_EQUAL(0u, faults.report_word());  // reported: starts over
}

TEST(ReportScheduler, EventOnChangeRepeatedWhileDetectedAndLostWhenItCannotBeSent) {
  Reports::EventState e;
  for (int k = 0; k < 5; ++k) CHECK_FALSE(reports.send_event(e, 0));
  log.take_all(port);
  CHECK_EQUAL(0u, log.events.size());  // nothing to say while nothing happens
  e.level = can::EventLevel::kContact;
  e.severity = 1;
  e.isolated_body = 3;
  for (int k = 0; k <= 2 * c.event_repeat_cycles; ++k) CHECK_FALSE(reports.send_event(e, 1000u + k));
  log.take_all(port);
  CHECK_EQUAL(3u, log.events.size());  // the change, then a repeat event_repeat_cycles and 2x later
  for (const can::CollisionEvent& m : log.events) {
    CHECK_EQUAL(1000u, m.timestamp_us);  // the detection time, repeated
    CHECK_EQUAL(3, m.isolated_body);
  }
  e.level = can::EventLevel::kCollision;
  e.severity = 2;
  port.set_tx_full(true);
  bool lost = false;
  int cycles = 0;
  while (!lost && cycles < 100) {
    lost = reports.send_event(e, 5000u);
    ++cycles;
  }
  CHECK_EQUAL(c.heartbeat_period_cycles, cycles);  // not sent within the heartbeat period
}

TEST(ReportScheduler, ResidualsEveryPeriodBothHalvesOneSequenceClippedToTheFrame) {
  c.residual_period_cycles = 2;
  Vec r = Vec::Zero();
  r(0) = 1.5;
  r(5) = 500.0;  // beyond the classic frame's ±163 Nm
  for (int k = 0; k < 6; ++k) reports.send_residuals(r, 12.5, 0);
  log.take_all(port);
  CHECK_EQUAL(0u, log.energies.size());   // σ is off by default: no EnergyResidual frame
  CHECK_EQUAL(6u, log.residuals.size());  // 3 samples x (Lo + Hi)
  for (std::size_t i = 0; i < log.residuals.size(); i += 2) {
    CHECK_EQUAL(log.residuals[i].sequence, log.residuals[i + 1].sequence);
    CHECK_EQUAL(i / 2, log.residuals[i].sequence);
  }
  DOUBLES_EQUAL(1.5, log.residuals[0].r_Nm[0], 0.005);
  DOUBLES_EQUAL(163.0, log.residuals[1].r_Nm[1], 0.005);  // joint 5 = Hi slot 1
}

// With Config::energy_residual on, σ follows each residual sample in its own EnergyResidual
// frame with its own sequence counter (catalogue: one counter per message).
TEST(ReportScheduler, EnergyResidualFollowsEachResidualSampleWithItsOwnSequence) {
  c.energy_residual = true;
  const Vec r = Vec::Zero();
  for (int k = 0; k < 3; ++k) reports.send_residuals(r, -2.5 * k, 0);
  log.take_all(port);
  CHECK_EQUAL(6u, log.residuals.size());
  CHECK_EQUAL(3u, log.energies.size());
  for (std::size_t k = 0; k < log.energies.size(); ++k) {
    CHECK_EQUAL(k, log.energies[k].sequence);
    DOUBLES_EQUAL(-2.5 * static_cast<double>(k), log.energies[k].sigma_W, 0.0005);  // 1e-3 W per count
  }
}

TEST(ReportScheduler, CommandsCarryTheValuesAndTheKind) {
  Reports::CommandType cmd;
  cmd.kind = Reports::CommandType::kTorque;
  for (int j = 0; j < Robot::kDof; ++j) cmd.value(j) = 2.0 * j - 5.0;
  reports.send_commands(cmd);
  cmd.kind = Reports::CommandType::kBrake;
  reports.send_commands(cmd);
  log.take_all(port);
  CHECK_EQUAL(2u * Robot::kDof, log.commands.size());
  for (int j = 0; j < Robot::kDof; ++j) {
    const can::JointCommand& m = log.commands[static_cast<std::size_t>(j)];
    CHECK_EQUAL(j, m.joint);
    CHECK_TRUE(m.mode == can::DriveMode::kTorque);
    DOUBLES_EQUAL(2.0 * j - 5.0, m.tau_Nm, 0.005);
    const can::JointCommand& b = log.commands[static_cast<std::size_t>(Robot::kDof + j)];
    CHECK_TRUE(b.mode == can::DriveMode::kBrake);
    DOUBLES_EQUAL(0.0, b.tau_Nm, 0.0);
    CHECK_EQUAL(1, b.sequence);  // per joint, +1 per command sent
  }
}

// ------------------------------------------------------------------------ ConfigService
TEST_GROUP(ConfigService) {
  FakeCanPort port{false};
  Config c = Config::defaults();
  mc::NodeCounters counters;
  mc::FaultSupervisor faults;
  Stage stage;
  Reports reports{port, c, counters, faults};
  mc::BudgetSummary budget;
  Configs configs{c, stage, reports, budget};
  TxLog log;

  void setup() override {
    momenta::FaultWord bits;
    CHECK_TRUE(stage.configure(c, bits) == momenta::Status::kOk);
  }
  void receive(can::ConfigParameter p, std::uint8_t joint, double value, std::uint8_t transaction) {
    can::ConfigWrite w;
    w.parameter = static_cast<std::uint8_t>(p);
    w.joint = joint;
    w.value = value;
    w.transaction = transaction;
    CanFrame f;
    CHECK_TRUE(can::encode(w, f).ok());
    configs.receive(f);
  }
};

TEST(ConfigService, WritesWaitForTheEndOfTheCycleAndAreAnsweredInOrder) {
  const double contact0 = c.detector.cruising.contact(0);
  receive(can::ConfigParameter::kContactThreshold, 2, 7.0, 1);
  receive(can::ConfigParameter::kDebounceOnSamples, can::kAllJoints, 3.0, 2);
  DOUBLES_EQUAL(contact0 * Robot::kEffortLimit[2] / Robot::kEffortLimit[0], c.detector.cruising.contact(2), 1e-12);
  log.take_all(port);
  CHECK_EQUAL(0u, log.acks.size());  // queued, not yet applied
  configs.apply_pending(false);
  log.take_all(port);
  CHECK_EQUAL(2u, log.acks.size());
  CHECK_EQUAL(1, log.acks[0].transaction);
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied), as_int(log.acks[0].result));
  DOUBLES_EQUAL(7.0, log.acks[0].value, 1e-4);
  DOUBLES_EQUAL(7.0, c.detector.cruising.contact(2), 1e-12);
  DOUBLES_EQUAL(7.0, c.detector.accelerating.contact(2), 1e-12);
  DOUBLES_EQUAL(contact0, c.detector.cruising.contact(0), 1e-12);  // other joints kept
  CHECK_EQUAL(3, c.detector.debounce_on_samples);
  CHECK_EQUAL(2u, counters.config_writes);
  CHECK_EQUAL(0u, counters.config_refused);
}

TEST(ConfigService, AFullQueueAnswersNotAllowedAtOnce) {
  for (int i = 0; i < Configs::kMaxPending + 1; ++i)
    receive(can::ConfigParameter::kDebounceOffSamples, can::kAllJoints, 2.0, static_cast<std::uint8_t>(i));
  log.take_all(port);
  CHECK_EQUAL(1u, log.acks.size());
  CHECK_EQUAL(Configs::kMaxPending, log.acks[0].transaction);
  CHECK_EQUAL(as_int(can::ConfigResult::kNotAllowed), as_int(log.acks[0].result));
  configs.apply_pending(false);
  log.clear();
  log.take_all(port);
  CHECK_EQUAL(static_cast<std::size_t>(Configs::kMaxPending), log.acks.size());
}

TEST(ConfigService, TheComponentsRefusalKeepsTheOldValue) {
  const double collision = c.detector.cruising.collision(1);
  CHECK_EQUAL(as_int(can::ConfigResult::kRejected),
              as_int(configs.apply(can::ConfigWrite{static_cast<std::uint8_t>(can::ConfigParameter::kContactThreshold),
                                                    1, 0, collision + 1.0},
                                   false)));  // γ_contact >= γ_collision
  DOUBLES_EQUAL(collision * 0.5, c.detector.cruising.contact(1), 1e-12);  // defaults: 5 % vs 10 %
  CHECK_EQUAL(as_int(can::ConfigResult::kRejected),
              as_int(configs.apply(can::ConfigWrite{static_cast<std::uint8_t>(can::ConfigParameter::kResidualCombination),
                                                    can::kAllJoints, 0, 1.0},
                                   false)));  // energy only: no energy residual in this node
}

TEST(ConfigService, HeartbeatMustBeAWholeNumberOfPeriods) {
  CHECK_EQUAL(as_int(can::ConfigResult::kApplied),
              as_int(configs.apply(can::ConfigWrite{static_cast<std::uint8_t>(can::ConfigParameter::kHeartbeatPeriod),
                                                    can::kAllJoints, 0, 15.0},
                                   false)));
  CHECK_EQUAL(15, c.heartbeat_period_cycles);  // 15 ms at 1 ms
  c.period_s = 2e-3;
  CHECK_EQUAL(as_int(can::ConfigResult::kRejected),
              as_int(configs.apply(can::ConfigWrite{static_cast<std::uint8_t>(can::ConfigParameter::kHeartbeatPeriod),
                                                    can::kAllJoints, 0, 15.0},
                                   false)));  // 7.5 periods of 2 ms
  CHECK_EQUAL(15, c.heartbeat_period_cycles);
  DOUBLES_EQUAL(30.0,
                Configs::current_value(c, can::ConfigWrite{static_cast<std::uint8_t>(can::ConfigParameter::kHeartbeatPeriod),
                                                           can::kAllJoints, 0, 0.0}),
                1e-9);  // 15 cycles of 2 ms
}

TEST(ConfigService, MalformedFrameIsAnsweredToo) {
  CanFrame bad;
  bad.id = can::IdMap{}.id(can::offset::kConfigWrite);
  bad.length = 3;
  bad.data[2] = 42;
  configs.receive(bad);
  log.take_all(port);
  CHECK_EQUAL(1u, log.acks.size());
  CHECK_EQUAL(as_int(can::ConfigResult::kMalformedRequest), as_int(log.acks[0].result));
  CHECK_EQUAL(42, log.acks[0].transaction);
  CHECK_EQUAL(1u, counters.config_refused);
}
