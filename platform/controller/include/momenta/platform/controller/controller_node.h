// Momenta — the controller node: one control cycle of a robot arm behind a CAN bus.
//
// Platform-neutral (any CanPort, any loop, any MCU): no clock, no heap, no exceptions, no
// RTTI. Time comes in: run_cycle(now_us) is called once per control period by whoever owns
// the loop (platform LoopRunner, an MCU timer, a test), and every timeout and rate is counted
// in cycles. The node is a composition of five parts, each in its own header with its own
// tests (tests/controller_node); data flows one way per cycle (docs/STYLE.md):
//
//   drain CanPort rx: joint states -> SampleAssembly (sample_assembly.h: complete, sequence,
//     stale, ranges), ConfigWrites -> ConfigService (config_service.h: queued), error frames
//     and bus state -> FaultSupervisor (fault_supervisor.h)
//   -> CollisionStage (collision_stage.h): CollisionPipeline (observer, momentum residual,
//      detector, isolator; seed: reduced-order observer, momentum residual, momentum-based
//      isolation), isolation OR-ed over the event, nominal command (joint PD + g(q) holding
//      the first measured pose), ReactionManager (seed: reaction strategies)
//   -> fault reaction override (FaultSupervisor stop reasons; platform/controller/README.md)
//   -> ReportScheduler (report_scheduler.h): commands, CollisionEvent (on change + repeated),
//      residual stream, Status heartbeat (fault word + dropped report count) + BusBudget
//   -> ConfigService applies this cycle's writes (in effect from the next cycle), ConfigAcks.
//
// τ fed to observer and residual is the joint-state "effort" of kind kJointTorque: the motor
// torque the drive applied over the interval that just ended (ZOH, kHeldOverInterval). A
// motor-current effort (kMotorCurrent) is not supported by this node: the sample is rejected
// (kFrameRejected) rather than misread as a torque.
//
// Fault reactions (README table): "hold" = the last command is repeated (the drives keep
// doing what they did, brakes ready); "stop" = DriveMode::kBrake on every joint (strategy 1).
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/protocol/platform_faults.h>
#include <momenta/platform/controller/collision_stage.h>
#include <momenta/platform/controller/config_service.h>
#include <momenta/platform/controller/fault_supervisor.h>
#include <momenta/platform/controller/node_config.h>
#include <momenta/platform/controller/report_scheduler.h>
#include <momenta/platform/controller/sample_assembly.h>
#include <momenta/faults.h>
#include <momenta/hal/can_port.h>
#include <momenta/reaction/strategies.h>

#include <cstdint>

namespace momenta {
namespace controller {

template <class Robot, class S = double>
class ControllerNode {
 public:
  static constexpr int kDof = Robot::kDof;
  static_assert(kDof <= can::kMaxJoints, "the CAN catalogue carries at most kMaxJoints joints");
  using Vector = typename Robot::template Vector<S>;
  using Config = NodeConfig<Robot, S>;
  using JointSample = controller::JointSample<Robot, S>;
  using Assembly = SampleAssembly<Robot, S>;
  using Stage = CollisionStage<Robot, S>;
  using Reports = ReportScheduler<Robot, S>;
  using Configs = ConfigService<Robot, S>;
  using Detector = typename Stage::Detector;
  using Manager = typename Stage::Manager;
  using CommandType = typename Stage::CommandType;

  static constexpr int kMaxRxFramesPerCycle = 64;  // bounded drain: a babbling bus cannot stall the loop
  static constexpr int kMaxPendingConfigWrites = Configs::kMaxPending;

  // node_config.h: the pipeline's defaults for Robot and this node's choices.
  static Config default_config() { return Config::defaults(); }
  // sample_assembly.h: the range check, public so other sample sources use the same rule.
  static bool validate_sample(const JointSample& s, const Config& c, FaultWord& faults) {
    return Assembly::validate(s, c, faults);
  }

  // port must outlive the node. Call configure() before the first cycle (the constructor
  // installs default_config()).
  explicit ControllerNode(platform::CanPort& port) : port_(port) { configure(default_config()); }

  // Validates and installs a configuration; resets the pipeline (the next valid sample
  // re-initialises observer and residual). kOk, or kInvalidParameter with the fault bits of
  // every part that refused (the node then stops with kPipeline until a valid one is given);
  // a configuration whose frames do not fit Config::bus: kInvalidParameter and
  // fault::kBusOverBudget in every Status while it lasts.
  Status configure(const Config& config) {
    config_ = config;
    FaultWord bits;
    Status st = stage_.configure(config, bits);
    if (!(config.period_s > S(0)) || !scalar::isfinite(config.period_s)) {
      bits.set(fault::kBadSampleTime);
      st = Status::kInvalidParameter;
    }
    if (!config.timing_valid()) {
      bits.set(fault::kBadThreshold);
      st = Status::kInvalidParameter;
    }
    config_bits_ = st == Status::kOk ? 0u : (bits.raw | fault::kBadThreshold);
    budget_bits_ = 0;
    if (st == Status::kOk && !evaluate_budget(config, config.heartbeat_period_cycles, port_.fd_enabled(), budget_)) {
      budget_bits_ = fault::kBusOverBudget;
      st = Status::kInvalidParameter;
    }
    return st;
  }
  const BudgetSummary& budget() const { return budget_; }
  const Config& config() const { return config_; }

  // Supervisor side (another thread or an ISR): the watchdog saw this loop stuck. The next
  // cycle that runs stops the arm with fault::kWatchdog (the drives' own command timeout
  // covers the time the loop is stuck). Lock-free.
  void notify_watchdog_trip() { faults_.notify_watchdog_trip(); }

  // One control cycle at controller time now_us (used for timestamps only). loop_overrun:
  // the loop timer reported this cycle late (fault::kLoopOverrun, no reaction). Returns false
  // never; bool kept for LoopBody adapters that stop on a commanded shutdown.
  bool run_cycle(std::uint64_t now_us, bool loop_overrun = false) {
    ++counters_.cycles;
    ++cycle_;
    now_us_ = now_us;
    faults_.begin_cycle(loop_overrun, config_bits_);
    drain_rx();
    if (faults_.check_bus(port_.state(), config_.bus_restart_cycles)) {
      ++counters_.bus_restarts;
      port_.restart();  // kNotSupported on some backends: the bit stays until the bus recovers
    }
    faults_.check_watchdog();

    bool new_sample = false;  // a sample that is not a late duplicate arrived this cycle
    const bool have_command = process_sample(new_sample);
    if (assembly_.count_missing(new_sample, config_.joint_state_timeout_cycles)) {
      faults_.set_active(fault::kJointStateTimeout);
      faults_.stop(stop_reason::kJointStateTimeout);
      stage_.invalidate();  // re-anchor observer/residual when samples return
    }
    if (config_bits_ != 0u) faults_.stop(stop_reason::kPipeline);
    if (budget_bits_ != 0u) {
      faults_.set_active(budget_bits_);
      faults_.stop(stop_reason::kPipeline);
    }
    if (faults_.update_release(assembly_.flowing(), config_bits_ == 0u, config_.fault_clear_cycles)) {
      stage_.resume_here();
    }

    // Command: stop overrides everything; without a new sample the last command is held.
    if (faults_.stopped() || !assembly_.seen()) {
      command_ = reaction::brake<Robot, S>();
    } else if (have_command) {
      command_ = stage_.command();
    }
    reports_.send_commands(command_);
    const typename Detector::Output& d = stage_.detection();
    typename Reports::EventState e;
    e.level = static_cast<can::EventLevel>(d.level);
    e.severity = d.severity;
    e.reaction = strategy_code();
    e.isolated_body = stage_.isolated_body();
    if (reports_.send_event(e, now_us_)) faults_.stop(stop_reason::kEventLost);
    reports_.send_status(cycle_, mode(), strategy_code(), budget_);
    configs_.apply_pending(port_.fd_enabled());
    return true;
  }

  // --- observation (tests, logs, the Linux programs) ----------------------------------
  const NodeCounters& counters() const { return counters_; }
  // The fault word the next Status frame carries (core bits 0..15 + platform bits 16..31).
  std::uint32_t fault_word() const { return faults_.fault_word(); }
  std::uint32_t stop_reasons() const { return faults_.stop_reasons(); }
  can::ControllerMode mode() const {
    if (faults_.stopped()) return can::ControllerMode::kFault;
    if (!assembly_.seen()) return can::ControllerMode::kInitialising;
    const typename Manager::State& s = stage_.reaction_state();
    if (s.latched) {
      return (s.strategy == Strategy::kStopBrake || s.strategy == Strategy::kStopHold) ? can::ControllerMode::kStopped
                                                                                         : can::ControllerMode::kReacting;
    }
    return stage_.detection().detected ? can::ControllerMode::kContact : can::ControllerMode::kRunning;
  }
  const CommandType& command() const { return command_; }
  const Vector& residual() const { return stage_.residual(); }
  const Vector& velocity_estimate() const { return stage_.velocity(); }
  S energy_residual() const { return stage_.energy_residual(); }  // σ [W]; 0 while Config::energy_residual is off
  const typename Detector::Output& detection() const { return stage_.detection(); }
  int isolated_body() const { return stage_.isolated_body(); }
  const typename Manager::State& reaction_state() const { return stage_.reaction_state(); }
  std::uint64_t cycle() const { return cycle_; }
  int heartbeat_period_cycles() const { return config_.heartbeat_period_cycles; }

 private:
  std::uint8_t strategy_code() const { return static_cast<std::uint8_t>(stage_.reaction_state().strategy); }

  // At most kMaxRxFramesPerCycle frames; each goes to the part it is for, or is counted.
  void drain_rx() {
    faults_.watch_rx_overflow(port_.counters().rx_overflow);
    for (int i = 0; i < kMaxRxFramesPerCycle; ++i) {
      platform::CanFrame f;
      const platform::RxResult rx = port_.receive(f);
      if (rx == platform::RxResult::kEmpty) break;
      if (rx == platform::RxResult::kError) {
        ++counters_.rx_errors;
        faults_.set_active(fault::kFrameRejected);
        break;  // a failing driver: try again next cycle, do not spin
      }
      if (rx == platform::RxResult::kErrorFrame) {
        ++counters_.error_frames;
        faults_.on_error_frame(f);
        continue;
      }
      const can::Identified which = can::identify(f, config_.ids);
      if (which.kind == can::MessageKind::kJointState || which.kind == can::MessageKind::kJointStatesFd) {
        const typename Assembly::Intake in = assembly_.intake(f, which, config_.ids);
        if (in == Assembly::Intake::kRejected) {
          ++counters_.samples_rejected;
          faults_.set_active(fault::kFrameRejected);
        }
        if (in != Assembly::Intake::kSpare) continue;
      } else if (which.kind == can::MessageKind::kOperatorAck) {
        on_operator_ack(f);
        continue;
      } else if (which.kind == can::MessageKind::kConfigWrite) {
        configs_.receive(f);
        continue;
      }
      ++counters_.frames_ignored;
    }
    assembly_.assemble();
  }

  // An OperatorAck frame (collision_stage.h operator_ack() says when it releases); one that
  // does not decode is rejected like any malformed frame.
  void on_operator_ack(const platform::CanFrame& f) {
    can::OperatorAck m;
    if (!can::decode(f, m, config_.ids).ok()) {
      ++counters_.samples_rejected;
      faults_.set_active(fault::kFrameRejected);
      return;
    }
    switch (stage_.operator_ack()) {
      case Stage::Ack::kApplied: ++counters_.acks_applied; break;
      case Stage::Ack::kRefused: ++counters_.acks_refused; break;
      case Stage::Ack::kIgnored: ++counters_.acks_ignored; break;
    }
  }

  // The sample assembled this cycle (if any) through range check and collision stage.
  // Returns true when the stage computed a fresh command.
  bool process_sample(bool& new_sample) {
    const typename Assembly::Taken t = assembly_.take();
    if (!t.fresh) return false;
    if (t.stale) {
      ++counters_.samples_stale;  // a late duplicate: the newer data was already used
      return false;
    }
    new_sample = true;
    if (t.gap) {
      ++counters_.sequence_gaps;
      faults_.on_gap(cycle_, config_.gap_window_cycles);
    }
    FaultWord range_faults;
    if (!Assembly::validate(assembly_.sample(), config_, range_faults)) {
      faults_.set_core(range_faults.raw);
      ++counters_.samples_rejected;
      faults_.stop(stop_reason::kSensorRange);
      stage_.invalidate();
      return false;
    }
    ++counters_.samples_used;
    FaultWord f;
    const bool ok = stage_.step(assembly_.sample(), t.steps, config_.period_s * static_cast<S>(t.steps), f);
    faults_.set_core(f.raw);
    if (!ok) {
      faults_.stop(stop_reason::kPipeline);
      return false;
    }
    reports_.send_residuals(stage_.residual(), stage_.energy_residual(), now_us_);
    return true;
  }

  platform::CanPort& port_;
  Config config_;
  NodeCounters counters_;
  FaultSupervisor faults_;
  BudgetSummary budget_;
  std::uint32_t config_bits_ = 0;
  std::uint32_t budget_bits_ = 0;  // fault::kBusOverBudget while the configuration does not fit
  Assembly assembly_;
  Stage stage_;
  Reports reports_{port_, config_, counters_, faults_};
  Configs configs_{config_, stage_, reports_, budget_};
  std::uint64_t cycle_ = 0;
  std::uint64_t now_us_ = 0;
  CommandType command_;
};

}  // namespace controller
}  // namespace momenta
