// Momenta — the controller node: one control cycle of a robot arm behind a CAN bus.
//
// Platform-neutral (any CanPort, any loop, any MCU): no clock, no heap, no exceptions, no
// RTTI. Time comes in: run_cycle(now_us) is called once per control period by whoever owns
// the loop (platform LoopRunner, an MCU timer, a test), and every timeout and rate below is
// counted in cycles. Data flows one way per cycle (docs/STYLE.md):
//
//   drain CanPort rx (joint states classic or FD, config writes, error frames)
//   -> validate the joint-state sample (complete, sequence, stale, ranges)
//   -> CollisionPipeline (core/include/momenta/pipeline/collision_pipeline.h):
//        ReducedOrderVelocityObserver (q, τ -> q̇̂)              seed: reduced-order observer
//        -> MomentumResidual (ṙ = −K_I r + K_I τ_K)              seed: momentum residual
//        -> CollisionDetector (contact/collision, hysteresis, debounce)
//        -> CollisionIsolator (last significant joint)          seed: momentum-based isolation
//   -> isolation OR-ed over the event (this node's rule, below)
//   -> nominal command (joint PD + g(q) holding the first measured pose)
//   -> ReactionManager (portfolio, latch)                        seed: reaction strategies
//   -> fault reaction override (hold / stop, platform/controller/README.md table)
//   -> encode + send: commands, CollisionEvent (on change + repeated), residual stream,
//      Status heartbeat (fault word + dropped report count), ConfigAck
//   -> apply config writes received this cycle (in effect from the next cycle).
//
// τ fed to observer and residual is the joint-state "effort" of kind kJointTorque: the motor
// torque the drive applied over the interval that just ended (ZOH, kHeldOverInterval). A
// motor-current effort (kMotorCurrent) is not supported by this node: the sample is rejected
// (kFrameRejected) rather than misread as a torque.
//
// Fault reactions (README table): "hold" = the last command is repeated (the drives keep
// doing what they did, brakes ready); "stop" = DriveMode::kBrake on every joint (strategy 1).
#pragma once

#include <momenta/can/bus_budget.h>
#include <momenta/can/catalogue.h>
#include <momenta/can/platform_faults.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/detection/collision_detector.h>
#include <momenta/detection/isolation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/faults.h>
#include <momenta/platform/can_port.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/residuals/energy_residual.h>
#include <momenta/residuals/momentum_residual.h>

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace momenta {
namespace controller {

// Why the node is stopped on a fault (bit set in ControllerNode::stop_reasons()).
namespace stop_reason {
constexpr std::uint32_t kJointStateTimeout = 1u << 0;
constexpr std::uint32_t kRepeatedGaps = 1u << 1;
constexpr std::uint32_t kSensorRange = 1u << 2;
constexpr std::uint32_t kBusOff = 1u << 3;
constexpr std::uint32_t kWatchdog = 1u << 4;
constexpr std::uint32_t kPipeline = 1u << 5;   // a core stage failed (observer, residual, ...)
constexpr std::uint32_t kEventLost = 1u << 6;  // a CollisionEvent could not be sent in time
}  // namespace stop_reason

// Counters since construction (wrap at 2^32); the diagnostics the Status frame summarises.
struct NodeCounters {
  std::uint32_t cycles = 0;
  std::uint32_t samples_used = 0;        // joint-state samples that went through the pipeline
  std::uint32_t samples_stale = 0;       // repeated sequence (a late duplicate): not used
  std::uint32_t samples_rejected = 0;    // failed decode / range check
  std::uint32_t sequence_gaps = 0;       // gap events (frames lost before the sample)
  std::uint32_t frames_ignored = 0;      // frames that are not for this node
  std::uint32_t rx_errors = 0;           // CanPort::receive() == kError
  std::uint32_t error_frames = 0;
  std::uint32_t dropped_reports = 0;     // event/residual/status/ack frames not sent
  std::uint32_t dropped_commands = 0;    // command frames not sent
  std::uint32_t config_writes = 0;       // ConfigWrite frames answered
  std::uint32_t config_refused = 0;      // ... of them answered with anything but kApplied
  std::uint32_t bus_restarts = 0;        // restart() attempts while bus-off
  std::uint32_t acks_applied = 0;        // OperatorAck frames that released a latched reaction
  std::uint32_t acks_refused = 0;        // ... refused: the detector still asserted
  std::uint32_t acks_ignored = 0;        // ... with no reaction latched
};

template <class Robot, class S = double>
class ControllerNode {
 public:
  static constexpr int kDof = Robot::kDof;
  static_assert(kDof <= can::kMaxJoints, "the CAN catalogue carries at most kMaxJoints joints");
  using Vector = typename Robot::template Vector<S>;
  using Observer = ReducedOrderVelocityObserver<Robot, S>;
  using Residual = MomentumResidual<Robot, S>;
  using Energy = EnergyResidual<Robot, S>;
  using Detector = CollisionDetector<Robot, S>;
  using Isolator = CollisionIsolator<Robot, S>;
  using Pipeline = CollisionPipeline<Robot, S>;
  using Manager = ReactionManager<Robot, S>;
  using CommandType = Command<Robot, S>;

  static constexpr int kMaxRxFramesPerCycle = 64;  // bounded drain: a babbling bus cannot stall the loop
  static constexpr int kMaxPendingConfigWrites = 4;

  struct Config {
    can::IdMap ids;
    S period_s = S(1e-3);              // control period = joint-state sample period
    bool fd_commands = false;          // JointCommandsFd (needs an FD port) instead of per-joint frames
    bool fd_reports = false;           // ResidualStreamFd instead of ResidualLo/Hi
    // The physical bus: with a bit rate given, configure() and the heartbeat ConfigWrite refuse
    // a configuration whose frames do not fit it (bus_budget.h), and every Status is followed
    // by a BusBudget frame with the loads and the CollisionEvent's worst-case response time.
    // Default: no bit rate (the fake/loopback drivers and vcan have no bit timing).
    can::BusConfig bus;
    int joint_state_timeout_cycles = 3;  // cycles without a fresh sample before "stop"
    int gap_window_cycles = 100;         // a second sequence gap within this window: "stop"
    int fault_clear_cycles = 100;        // clean cycles before a fault stop is released
    int heartbeat_period_cycles = 10;    // Status period
    int event_repeat_cycles = 20;        // CollisionEvent repeat period while level != none
    int residual_period_cycles = 1;      // residual stream period (0 = off)
    int bus_restart_cycles = 100;        // restart() attempt period while bus-off
    S position_margin_rad = S(0.1);      // q accepted within [lower − m, upper + m] (when limited)
    S velocity_factor = S(2);            // |q̇| accepted up to factor · kVelocityLimit (when given)
    S effort_factor = S(2);              // |τ| accepted up to factor · kEffortLimit (when given)
    S isolation_fraction = S(0.5);       // isolation significance = fraction · γ_contact
    typename Observer::Params observer;
    typename Residual::Params residual;
    // The energy residual σ (seed: energy-based scalar residual, σ̇ = −k_D σ + k_D q̇ᵀτ_K) on the
    // same samples and velocity estimate as the momentum residual; when on, σ is reported with
    // the residual stream (EnergyResidual frame, or sigma_W of ResidualStreamFd) and its gain is
    // set by ConfigWrite energy_gain. Detection stays on the momentum residual.
    bool energy_residual = false;
    typename Energy::Params energy;
    typename Detector::Params detector;
    typename Manager::Params reaction;
    JointGains<Robot, S> hold_gains;     // nominal controller: PD + g(q) about the first pose
  };

  // A sensible configuration for Robot: the pipeline's default_params (K_I = 25/s, γ = 5 % /
  // 10 % of the rated (URDF effort) torque, observer k0 = 200/s: collision_pipeline.h says
  // why); isolation significance isolation_fraction · γ_contact (this node's choice, see
  // Config); contact level (severity 1): no reaction; collision (severity >= 2): stop +
  // high-gain hold at the detection pose (strategy code 2; reflex K_R = 1 selectable by
  // ConfigWrite reaction_strategy = 3).
  static Config default_config() {
    Config c;
    const typename Pipeline::Params pipeline = default_params<Robot, S>(c.period_s);
    c.observer = pipeline.observer;
    c.residual = pipeline.residual;
    c.energy = Energy::Params::uniform(S(25));  // k_D = K_I of default_params: the same 40 ms filter
    c.detector = pipeline.detector;
    Vector rated;
    for (int j = 0; j < kDof; ++j) {
      const double e = Robot::kEffortLimit[static_cast<std::size_t>(j)];
      rated(j) = static_cast<S>(e > 0.0 ? e : 100.0);
    }
    c.reaction.portfolio.by_severity = {
        {Strategy::kNone, Strategy::kNone, Strategy::kStopHold, Strategy::kStopHold, Strategy::kStopHold}};
    c.reaction.portfolio.intentional_contact = Strategy::kNone;  // no intentional-contact source here
    c.reaction.reflex_gain = Vector::Constant(S(1));
    for (int j = 0; j < kDof; ++j) {
      c.hold_gains.kp(j) = rated(j) * S(5);  // [Nm/rad]: holds against gravity errors, well damped at 1 kHz
      c.hold_gains.kd(j) = rated(j) * S(0.4);
    }
    c.reaction.hold_gains = c.hold_gains;  // kStopHold (selectable by ConfigWrite) holds as stiffly
    return c;
  }

  // A validated joint-state sample (SI units).
  struct JointSample {
    Vector q_rad = Vector::Zero();
    Vector qd_rad_s = Vector::Zero();
    Vector tau_Nm = Vector::Zero();
    std::uint8_t sequence = 0;
  };

  // Range check of one sample against the robot's limits (Config margins). Cannot fail;
  // false for NaN/Inf anywhere or any value outside its range (fault::kSensorRange or
  // kNonFiniteInput set in faults). Public so other sample sources (an MCU's ADC path) use
  // the same rule.
  static bool validate_sample(const JointSample& s, const Config& c, FaultWord& faults) {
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

  // port must outlive the node. Call configure() before the first cycle (the default
  // constructor uses default_config()).
  explicit ControllerNode(platform::CanPort& port) : port_(port) { configure(default_config()); }

  // Validates and installs a configuration; resets the pipeline (the next valid sample
  // re-initialises observer and residual). kOk, or kInvalidParameter with the fault bits of
  // every part that refused (the node then stops with kPipeline until a valid one is given).
  Status configure(const Config& config) {
    config_ = config;
    FaultWord bits;
    Status st = Status::kOk;
    FaultWord pipeline_bits;  // not reported: the word carries kBadThreshold for any bad config
    if (pipeline_.set_params(pipeline_params(config), pipeline_bits) != Status::kOk) st = Status::kInvalidParameter;
    if (manager_.set_params(config.reaction, &bits) != Status::kOk) st = Status::kInvalidParameter;
    if (config.energy_residual && energy_.set_params(config.energy) != Status::kOk) {
      config.energy.validate(&bits);
      st = Status::kInvalidParameter;
    }
    energy_.reset();
    sigma_W_ = S(0);
    if (hold_.set_params(config.hold_gains, &bits) != Status::kOk) st = Status::kInvalidParameter;
    if (!(config.period_s > S(0)) || !scalar::isfinite(config.period_s)) {
      bits.set(fault::kBadSampleTime);
      st = Status::kInvalidParameter;
    }
    if (!config.ids.valid() || config.joint_state_timeout_cycles < 1 || config.gap_window_cycles < 1 ||
        config.fault_clear_cycles < 1 || config.heartbeat_period_cycles < 1 || config.event_repeat_cycles < 1 ||
        config.residual_period_cycles < 0 || config.bus_restart_cycles < 1) {
      bits.set(fault::kBadThreshold);
      st = Status::kInvalidParameter;
    }
    config_bits_ = st == Status::kOk ? 0u : (bits.raw | fault::kBadThreshold);
    budget_bits_ = 0;
    if (st == Status::kOk && !evaluate_budget(config, config.heartbeat_period_cycles, budget_)) {
      budget_bits_ = fault::kBusOverBudget;  // reported in every Status while it lasts; stops the arm
      st = Status::kInvalidParameter;
    }
    pipeline_ready_ = false;
    return st;
  }
  // The bus budget of the installed configuration (fits == true and bus == kUntimed when the
  // configuration names no bit rate).
  struct BudgetSummary {
    can::BusKind bus = can::BusKind::kUntimed;
    bool fits = true;
    std::int64_t worst_load_ppm = 0;
    std::int64_t nominal_load_ppm = 0;
    std::int64_t event_response_ps = 0;
    can::BudgetError error = can::BudgetError::kNone;
  };
  const BudgetSummary& budget() const { return budget_; }
  const Config& config() const { return config_; }

  // Supervisor side (another thread or an ISR): the watchdog saw this loop stuck. The next
  // cycle that runs stops the arm with fault::kWatchdog (the drives' own command timeout
  // covers the time the loop is stuck). Lock-free.
  void notify_watchdog_trip() { watchdog_tripped_.store(true, std::memory_order_relaxed); }

  // One control cycle at controller time now_us (used for timestamps only). loop_overrun:
  // the loop timer reported this cycle late (fault::kLoopOverrun, no reaction). Returns false
  // never; bool kept for LoopBody adapters that stop on a commanded shutdown.
  bool run_cycle(std::uint64_t now_us, bool loop_overrun = false) {
    ++counters_.cycles;
    ++cycle_;
    now_us_ = now_us;
    active_ = 0;  // conditions seen this cycle (platform half of the word)
    if (loop_overrun) active_ |= fault::kLoopOverrun;
    if (config_bits_ != 0u) core_.set(config_bits_);

    drain_rx();
    check_bus();
    if (watchdog_tripped_.exchange(false, std::memory_order_relaxed)) {
      active_ |= fault::kWatchdog;
      raise_stop(stop_reason::kWatchdog);
    }

    bool have_command = false;
    bool new_sample = false;  // a sample that is not a late duplicate arrived this cycle
    if (fresh_) {
      fresh_ = false;
      have_command = process_sample(new_sample);
    }
    if (!new_sample && sample_seen_) {
      ++cycles_without_sample_;
      if (cycles_without_sample_ > config_.joint_state_timeout_cycles) {
        active_ |= fault::kJointStateTimeout;
        raise_stop(stop_reason::kJointStateTimeout);
        pipeline_ready_ = false;  // re-anchor observer/residual when samples return
      }
    }
    if (config_bits_ != 0u) raise_stop(stop_reason::kPipeline);
    if (budget_bits_ != 0u) {
      active_ |= budget_bits_;
      raise_stop(stop_reason::kPipeline);
    }
    update_stop_release();

    // Command: stop overrides everything; without a new sample the last command is held.
    if (stop_reasons_ != 0u || !sample_seen_) {
      command_ = reaction::brake<Robot, S>();
    } else if (have_command) {
      command_ = computed_;
    }
    send_commands();
    send_event();
    send_status();
    apply_config_writes();
    return true;
  }

  // --- observation (tests, logs, the Linux programs) ----------------------------------
  const NodeCounters& counters() const { return counters_; }
  // The fault word the next Status frame carries (core bits 0..15 + platform bits 16..31).
  std::uint32_t fault_word() const { return core_.raw | sticky_ | active_; }
  std::uint32_t stop_reasons() const { return stop_reasons_; }
  can::ControllerMode mode() const { return mode_now(); }
  const CommandType& command() const { return command_; }
  const Vector& residual() const { return pipeline_.residual(); }
  const Vector& velocity_estimate() const { return pipeline_.velocity(); }
  S energy_residual() const { return sigma_W_; }  // σ [W]; 0 while Config::energy_residual is off
  const typename Detector::Output& detection() const { return pipeline_.detection(); }
  int isolated_body() const { return event_body_; }
  const typename Manager::State& reaction_state() const { return manager_.state(); }
  std::uint64_t cycle() const { return cycle_; }
  int heartbeat_period_cycles() const { return config_.heartbeat_period_cycles; }

 private:
  // ---------------------------------------------------------------------------- receive
  void drain_rx() {
    const platform::CanPortCounters c = port_.counters();
    if (c.rx_overflow != last_rx_overflow_) {
      active_ |= fault::kRxOverflow;
      last_rx_overflow_ = c.rx_overflow;
    }
    for (int i = 0; i < kMaxRxFramesPerCycle; ++i) {
      platform::CanFrame f;
      const platform::RxResult rx = port_.receive(f);
      if (rx == platform::RxResult::kEmpty) break;
      if (rx == platform::RxResult::kError) {
        ++counters_.rx_errors;
        active_ |= fault::kFrameRejected;
        break;  // a failing driver: try again next cycle, do not spin
      }
      if (rx == platform::RxResult::kErrorFrame) {
        on_error_frame(f);
        continue;
      }
      on_frame(f);
    }
    assemble_classic_sample();
  }

  void on_error_frame(const platform::CanFrame& f) {
    ++counters_.error_frames;
    if ((f.id & platform::kErrorClassController) != 0u) {
      if ((f.data[1] & (platform::kControllerRxOverflow | platform::kControllerTxOverflow)) != 0u)
        active_ |= fault::kRxOverflow;
      if ((f.data[1] & (platform::kControllerRxPassive | platform::kControllerTxPassive)) != 0u)
        active_ |= fault::kBusErrorPassive;
    }
    if ((f.id & (platform::kErrorClassBusError | platform::kErrorClassProtocol)) != 0u) active_ |= fault::kBusErrorPassive;
  }

  void on_frame(const platform::CanFrame& f) {
    const can::Identified which = can::identify(f, config_.ids);
    switch (which.kind) {
      case can::MessageKind::kJointState: {
        if (which.joint >= kDof) break;  // a spare slot this robot has not got
        can::JointState m;
        if (!can::decode(f, m, config_.ids).ok() || m.effort_kind != can::EffortKind::kJointTorque) {
          reject_frame();
          return;
        }
        const auto u = static_cast<std::size_t>(m.joint);
        slot_[u] = m;
        slot_fresh_[u] = true;
        newest_classic_sequence_ = m.sequence;
        return;
      }
      case can::MessageKind::kJointStatesFd: {
        can::JointStatesFd m;
        if (!can::decode(f, m, config_.ids).ok() || m.joint_count != kDof ||
            m.effort_kind != can::EffortKind::kJointTorque) {
          reject_frame();
          return;
        }
        for (int j = 0; j < kDof; ++j) {
          const auto u = static_cast<std::size_t>(j);
          incoming_.q_rad(j) = static_cast<S>(m.q_rad[u]);
          incoming_.qd_rad_s(j) = static_cast<S>(m.qd_rad_s[u]);
          incoming_.tau_Nm(j) = static_cast<S>(m.effort[u]);
        }
        incoming_.sequence = m.sequence;
        fresh_ = true;
        return;
      }
      case can::MessageKind::kOperatorAck: {
        can::OperatorAck m;
        if (!can::decode(f, m, config_.ids).ok()) {
          reject_frame();
          return;
        }
        on_operator_ack();
        return;
      }
      case can::MessageKind::kConfigWrite: {
        can::ConfigWrite w;
        if (!can::decode(f, w, config_.ids).ok()) {
          send_ack(can::malformed_request_ack(f));
          return;
        }
        if (pending_count_ >= kMaxPendingConfigWrites) {
          send_ack(can::make_config_ack(w, can::ConfigResult::kNotAllowed, current_value(w)));
          return;
        }
        pending_[pending_count_++] = w;
        return;
      }
      default:
        break;
    }
    ++counters_.frames_ignored;
  }

  // Operator acknowledge: releases a latched reaction (ReactionManager::acknowledge; the
  // robot does not resume by itself after a collision, seed "Robot reaction strategies") once
  // the detector no longer asserts. While it still does, the ack is refused and the reaction
  // stays latched: acknowledging must not drive the arm back into the obstacle.
  void on_operator_ack() {
    if (!manager_.state().latched) {
      ++counters_.acks_ignored;
      return;
    }
    if (pipeline_.detection().detected) {
      ++counters_.acks_refused;
      return;
    }
    manager_.acknowledge();
    q_home_ = sample_.q_rad;  // resume by holding where the arm stopped, not where it started
    ++counters_.acks_applied;
  }

  void reject_frame() {
    ++counters_.samples_rejected;
    active_ |= fault::kFrameRejected;
  }

  // Classic frames: a sample is complete when every joint has a fresh frame of ONE sequence
  // value (the drives send them as one burst). A burst may straddle two cycles, and a newer
  // burst may start before an older one completed: frames older than the newest sequence
  // seen are dropped (that sample is lost: the sequence monitor reports the gap), the newer
  // ones wait for the rest of their burst.
  void assemble_classic_sample() {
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

  // ---------------------------------------------------------------------------- pipeline
  // Returns true when computed_ holds a fresh command.
  bool process_sample(bool& new_sample) {
    // Samples are due one per cycle: the cycles since the last one used are the clock that
    // tells a gap of 256 or more from a short one (sequence.h, explicit wrap handling).
    const std::uint32_t due = 1u + static_cast<std::uint32_t>(cycles_without_sample_);
    const can::SequenceCheck check = sequence_.accept(incoming_.sequence, due);
    if (check == can::SequenceCheck::kRepeated) {
      ++counters_.samples_stale;  // a late duplicate: the newer data was already used
      return false;
    }
    new_sample = true;
    std::uint32_t steps = 1;
    if (check == can::SequenceCheck::kGap) {
      ++counters_.sequence_gaps;
      active_ |= fault::kSequenceGap;
      steps = 1u + sequence_.last_missing;
      if (last_gap_cycle_ != 0 && cycle_ - last_gap_cycle_ <= static_cast<std::uint64_t>(config_.gap_window_cycles)) {
        raise_stop(stop_reason::kRepeatedGaps);
      }
      last_gap_cycle_ = cycle_;
    }
    previous_sequence_ = incoming_.sequence;
    sample_seen_ = true;
    cycles_without_sample_ = 0;

    FaultWord range_faults;
    if (!validate_sample(incoming_, config_, range_faults)) {
      core_.set(range_faults.raw);
      ++counters_.samples_rejected;
      raise_stop(stop_reason::kSensorRange);
      pipeline_ready_ = false;
      return false;
    }
    ++counters_.samples_used;
    sample_ = incoming_;
    const S dt = config_.period_s * static_cast<S>(steps);

    // (Re-)initialise: the pipeline's next step is its initial sample: the observer starts
    // at the measured state (q, q̇ as sent; q̇ = 0 when the drives send none), the residual
    // anchors there (r = 0, no kick); the nominal pose is the first measured one.
    const bool first = !pipeline_ready_;
    if (first) pipeline_.reset(sample_.qd_rad_s);
    if (first) energy_.reset();
    FaultWord f;
    pipeline_.step(sample_.q_rad, sample_.tau_Nm, out_, f, steps);
    core_.set(f.raw);
    if (out_.observer != Status::kOk || out_.residual != Status::kOk) {
      raise_stop(stop_reason::kPipeline);
      pipeline_ready_ = false;
      return false;
    }
    if (first && !home_set_) {
      q_home_ = sample_.q_rad;
      home_set_ = true;
    }
    pipeline_ready_ = true;
    if (config_.energy_residual) {
      // σ on the observer's velocity, the same q̇ the momentum residual's Sᵀq̇ uses; its input
      // gate (position jump, velocity plausibility) reports through the fault word.
      FaultWord fe;
      if (energy_.update(sample_.q_rad, pipeline_.velocity(), sample_.tau_Nm, dt, fe) == Status::kOk) {
        sigma_W_ = energy_.residual();
      }
      core_.set(fe.raw);
    }
    if (out_.detector != Status::kOk) {
      raise_stop(stop_reason::kPipeline);
      return false;
    }
    const Vector& r = pipeline_.residual();
    const typename Detector::Output& d = pipeline_.detection();
    // Isolation on the OR of the significant joints since the event began: joints cross
    // their thresholds at different times while r rises, and the seed's rule needs the
    // last significant joint, which may be the slowest to rise.
    if (out_.isolator == Status::kOk && d.detected) event_mask_ |= out_.isolation.joint_mask;
    if (!d.detected) event_mask_ = 0;
    event_body_ = Isolator::isolate_from_mask(event_mask_).body;

    Vector tau_nominal;
    if (hold_.compute(sample_.q_rad, pipeline_.velocity(), q_home_, Vector::Zero(), tau_nominal, f) != Status::kOk) {
      core_.set(f.raw);
      raise_stop(stop_reason::kPipeline);
      return false;
    }
    typename Manager::Inputs in;
    in.q = sample_.q_rad;
    in.qd = pipeline_.velocity();
    in.residual_Nm = r;
    in.nominal.kind = CommandType::kTorque;
    in.nominal.value = tau_nominal;
    in.detected = d.detected;
    in.severity = d.severity;
    in.isolated_link = event_body_;
    const Status st = manager_.compute(in, dt, computed_, f);
    core_.set(f.raw);
    if (st != Status::kOk && st != Status::kIllConditioned) {
      raise_stop(stop_reason::kPipeline);
      return false;
    }
    send_residuals();
    return true;
  }

  // ---------------------------------------------------------------------------- faults
  void raise_stop(std::uint32_t reason) {
    stop_reasons_ |= reason;
    clean_cycles_ = 0;
  }

  // A fault stop is released after fault_clear_cycles cycles in which no stop condition was
  // seen and fresh, valid samples flowed (watchdog and lost events included: the loop has
  // proven itself again). The pipeline then re-initialises at the current state.
  void update_stop_release() {
    if (stop_reasons_ == 0u) return;
    const bool clean = (active_ & (fault::kJointStateTimeout | fault::kBusOff | fault::kWatchdog)) == 0u &&
                       cycles_without_sample_ == 0 && sample_seen_ && config_bits_ == 0u;
    clean_cycles_ = clean ? clean_cycles_ + 1 : 0;
    if (clean_cycles_ >= config_.fault_clear_cycles) {
      stop_reasons_ = 0;
      clean_cycles_ = 0;
      pipeline_ready_ = false;
      q_home_ = sample_.q_rad;  // resume by holding where the arm stopped, not where it started
    }
  }

  void check_bus() {
    const platform::BusState state = port_.state();
    if (state == platform::BusState::kPassive) active_ |= fault::kBusErrorPassive;
    if (state != platform::BusState::kBusOff) {
      bus_off_cycles_ = 0;
      return;
    }
    active_ |= fault::kBusOff;
    raise_stop(stop_reason::kBusOff);
    if (bus_off_cycles_++ % config_.bus_restart_cycles == 0) {
      ++counters_.bus_restarts;
      port_.restart();  // kNotSupported on some backends: the bit stays until the bus recovers
    }
  }

  // ---------------------------------------------------------------------------- transmit
  // Reports: counted when refused (Status.dropped_reports), sequence advanced only when sent.
  bool send_report(const platform::CanFrame& f) {
    if (port_.send(f) == platform::TxResult::kOk) return true;
    ++counters_.dropped_reports;
    active_ |= fault::kTxOverflow;
    return false;
  }

  void send_commands() {
    const can::DriveMode mode = drive_mode(command_.kind);
    platform::CanFrame f;
    if (config_.fd_commands && port_.fd_enabled()) {
      can::JointCommandsFd m;
      m.joint_count = kDof;
      for (int j = 0; j < kDof; ++j) {
        const auto u = static_cast<std::size_t>(j);
        fill_command_value(j, mode, m.tau_Nm[u], m.q_ref_rad[u]);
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
      fill_command_value(j, mode, m.tau_Nm, m.q_ref_rad);
      m.mode = mode;
      m.sequence = command_sequence_[u].next_value;
      if (can::encode(m, f, config_.ids).ok() && send_command_frame(f)) command_sequence_[u].next();
    }
  }

  bool send_command_frame(const platform::CanFrame& f) {
    if (port_.send(f) == platform::TxResult::kOk) return true;
    ++counters_.dropped_commands;
    active_ |= fault::kTxOverflow;
    return false;
  }

  static can::DriveMode drive_mode(typename CommandType::Kind kind) {
    switch (kind) {
      case CommandType::kTorque: return can::DriveMode::kTorque;
      case CommandType::kMotorTorque: return can::DriveMode::kMotorTorque;
      case CommandType::kPositionReference: return can::DriveMode::kPositionReference;
      default: return can::DriveMode::kBrake;
    }
  }

  // Values clipped into the frame's range (the controllers already clamp τ to the torque
  // limits; the clip only guards the codec, which refuses out-of-range values).
  void fill_command_value(int j, can::DriveMode mode, double& tau, double& q_ref) const {
    tau = 0.0;
    q_ref = 0.0;
    const double v = static_cast<double>(command_.value(j));
    if (mode == can::DriveMode::kTorque || mode == can::DriveMode::kMotorTorque) tau = clip(v, 327.0);
    if (mode == can::DriveMode::kPositionReference) q_ref = clip(v, 8.38);
  }
  static double clip(double v, double limit) { return v > limit ? limit : (v < -limit ? -limit : v); }

  void send_residuals() {
    if (config_.residual_period_cycles == 0) return;
    if (++residual_cycles_ < config_.residual_period_cycles) return;
    residual_cycles_ = 0;
    const Vector& r = pipeline_.residual();
    platform::CanFrame f;
    if (config_.fd_reports && port_.fd_enabled()) {
      can::ResidualStreamFd m;
      m.joint_count = kDof;
      m.timestamp_us = now_us_ & static_cast<std::uint64_t>(can::layout::ResidualStreamFd::timestamp_us.raw_max);
      for (int j = 0; j < kDof; ++j) m.r_Nm[static_cast<std::size_t>(j)] = clip(static_cast<double>(r(j)), 327.0);
      m.sigma_W = config_.energy_residual ? clip(static_cast<double>(sigma_W_), 2147483.0) : 0.0;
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
    e.sigma_W = clip(static_cast<double>(sigma_W_), 2147483.0);
    e.sequence = energy_sequence_.next_value;
    if (can::encode(e, f, config_.ids).ok() && send_report(f)) energy_sequence_.next();
  }

  void send_event() {
    const typename Detector::Output& d = pipeline_.detection();
    can::CollisionEvent m;
    m.level = static_cast<can::EventLevel>(d.level);
    m.detected = m.level != can::EventLevel::kNone;
    m.severity = m.detected ? static_cast<std::uint8_t>(d.severity < 1 ? 1 : d.severity) : 0u;
    m.reaction = static_cast<std::uint8_t>(manager_.state().strategy);
    m.isolated_body = m.detected ? event_body_ : -1;
    const bool changed = m.level != last_event_.level || m.isolated_body != last_event_.isolated_body ||
                         m.reaction != last_event_.reaction || m.severity != last_event_.severity;
    if (changed) {
      event_pending_ = true;
      event_pending_cycles_ = 0;
      event_repeat_ = 0;
      last_event_ = m;
      last_event_.timestamp_us = now_us_;
    } else if (m.detected && ++event_repeat_ >= config_.event_repeat_cycles) {
      event_pending_ = true;
      event_repeat_ = 0;
    }
    if (!event_pending_) return;
    can::CollisionEvent out = last_event_;
    out.sequence = event_sequence_.next_value;
    platform::CanFrame f;
    if (can::encode(out, f, config_.ids).ok() && send_report(f)) {
      event_sequence_.next();
      event_pending_ = false;
      return;
    }
    // Not sent: retried every cycle; a detection that cannot reach the bus within the
    // heartbeat period stops the arm (platform_faults.h: stop if a CollisionEvent was lost).
    if (out.detected && ++event_pending_cycles_ >= config_.heartbeat_period_cycles) raise_stop(stop_reason::kEventLost);
  }

  can::ControllerMode mode_now() const {
    if (stop_reasons_ != 0u) return can::ControllerMode::kFault;
    if (!sample_seen_) return can::ControllerMode::kInitialising;
    const typename Manager::State& s = manager_.state();
    if (s.latched) {
      return (s.strategy == Strategy::kStopBrake || s.strategy == Strategy::kStopHold) ? can::ControllerMode::kStopped
                                                                                         : can::ControllerMode::kReacting;
    }
    return pipeline_.detection().detected ? can::ControllerMode::kContact : can::ControllerMode::kRunning;
  }

  void send_status() {
    sticky_ |= active_;
    if (++status_cycles_ < config_.heartbeat_period_cycles && cycle_ != 1) return;
    status_cycles_ = 0;
    can::Status m;
    m.faults.raw = core_.raw | sticky_;
    m.mode = mode_now();
    m.reaction = static_cast<std::uint8_t>(manager_.state().strategy);
    m.sequence = status_sequence_.next_value;
    // A refused Status frame cannot carry its own refusal: the next one that gets through does.
    m.dropped_reports = counters_.dropped_reports > 0xFFFFu ? std::uint16_t{0xFFFF}
                                                            : static_cast<std::uint16_t>(counters_.dropped_reports);
    platform::CanFrame f;
    if (can::encode(m, f, config_.ids).ok() && send_report(f)) {
      send_budget();
      status_sequence_.next();
      // Reported once: transient bits clear; conditions still present are set again by
      // the next cycle that sees them. Core bits are owned by this word the same way.
      sticky_ = 0;
      core_.raw = 0;
    }
  }

  // BusBudget right after each Status: the installed configuration's bus budget.
  void send_budget() {
    can::BusBudget b;
    b.bus = budget_.bus;
    b.worst_load_permille = permille(budget_.worst_load_ppm);
    b.nominal_load_permille = permille(budget_.nominal_load_ppm);
    const std::int64_t us = (budget_.event_response_ps + 999999) / 1000000;  // rounded up
    b.event_response_us = us > 0xFFFF ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(us);
    b.sequence = budget_sequence_.next_value;
    platform::CanFrame f;
    if (can::encode(b, f, config_.ids).ok() && send_report(f)) budget_sequence_.next();
  }
  static std::uint16_t permille(std::int64_t ppm) {
    const std::int64_t v = (ppm + 999) / 1000;  // rounded up
    return v > 0xFFFF ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(v);
  }

  // The frames this configuration puts on the bus (what send_*() sends: FD forms only when the
  // port can send FD) against config.bus. True when it fits or no bit rate is given.
  bool evaluate_budget(const Config& c, int heartbeat_cycles, BudgetSummary& out) const {
    out = BudgetSummary{};
    if (!c.bus.timed()) return true;
    can::Traffic t;
    t.dof = kDof;
    t.period_ps = static_cast<std::int64_t>(static_cast<double>(c.period_s) * 1e12 + 0.5);
    t.fd_joint_states = c.bus.joint_states_fd;
    t.fd_commands = c.fd_commands && port_.fd_enabled();
    t.fd_reports = c.fd_reports && port_.fd_enabled();
    t.residual_period_cycles = c.residual_period_cycles;
    t.energy_residual = c.energy_residual;
    t.heartbeat_period_cycles = heartbeat_cycles;
    t.bus_budget_report = true;
    t.event_deadline_ps = static_cast<std::int64_t>(c.bus.event_deadline_us) * 1000000;
    t.max_load_ppm = static_cast<std::int64_t>(c.bus.max_load_permille) * 1000;
    t.ids = c.ids;
    const can::Budget b = can::analyse(t, c.bus.rates());
    out.bus = c.bus.data_bit_rate_bps > 0u ? can::BusKind::kFd : can::BusKind::kClassic;
    out.error = b.error;
    out.fits = b.fits;
    out.worst_load_ppm = b.worst_load_ppm;
    out.nominal_load_ppm = b.nominal_load_ppm;
    if (b.event_entry >= 0) out.event_response_ps = b.entries[b.event_entry].response.R_ps;
    return b.fits;
  }

  void send_ack(const can::ConfigAck& a) {
    ++counters_.config_writes;
    if (a.result != can::ConfigResult::kApplied) ++counters_.config_refused;
    platform::CanFrame f;
    if (can::encode(a, f, config_.ids).ok()) send_report(f);
  }

  // ---------------------------------------------------------------------------- config
  // The pipeline's parameters for a node configuration. Isolation significance =
  // isolation_fraction · γ_contact (default 0.5, not the pipeline default's 1.0: this node
  // ORs the significant joints over the event and tested its isolation with the half).
  static typename Pipeline::Params pipeline_params(const Config& c) {
    typename Pipeline::Params p;
    p.period_s = c.period_s;
    p.observer = c.observer;
    p.residual = c.residual;
    p.detector = c.detector;
    p.isolator = isolation_params(c);
    return p;
  }
  static typename Isolator::Params isolation_params(const Config& c) {
    typename Isolator::Params p;
    p.significance_threshold = c.detector.cruising.contact * c.isolation_fraction;
    return p;
  }

  double current_value(const can::ConfigWrite& w) const {
    const int j = w.joint == can::kAllJoints ? 0 : (w.joint < kDof ? w.joint : 0);
    switch (static_cast<can::ConfigParameter>(w.parameter)) {
      case can::ConfigParameter::kMomentumGain: return static_cast<double>(config_.residual.gain_per_s(j));
      case can::ConfigParameter::kContactThreshold: return static_cast<double>(config_.detector.cruising.contact(j));
      case can::ConfigParameter::kCollisionThreshold: return static_cast<double>(config_.detector.cruising.collision(j));
      case can::ConfigParameter::kHysteresisRatio: return static_cast<double>(config_.detector.hysteresis_ratio);
      case can::ConfigParameter::kDebounceOnSamples: return config_.detector.debounce_on_samples;
      case can::ConfigParameter::kDebounceOffSamples: return config_.detector.debounce_off_samples;
      case can::ConfigParameter::kResidualCombination: return static_cast<double>(config_.detector.combination);
      case can::ConfigParameter::kReactionStrategy:
        return static_cast<double>(config_.reaction.portfolio.by_severity[2]);
      case can::ConfigParameter::kReflexGain: return static_cast<double>(config_.reaction.reflex_gain(0));
      case can::ConfigParameter::kHeartbeatPeriod:
        return static_cast<double>(config_.heartbeat_period_cycles) * static_cast<double>(config_.period_s) * 1e3;
      case can::ConfigParameter::kEnergyGain: return static_cast<double>(config_.energy.gain_per_s);
      default: return 0.0;  // σ thresholds: this node detects on the momentum residual only
    }
  }

  void apply_config_writes() {
    for (int i = 0; i < pending_count_; ++i) {
      const can::ConfigWrite& w = pending_[i];
      const can::ConfigResult r = apply_config_write(w);
      send_ack(can::make_config_ack(w, r, current_value(w)));
    }
    pending_count_ = 0;
  }

  // Table checks (catalogue), then this node's rules; a change the component refuses is
  // undone (kRejected) so the node never runs with a half-applied configuration.
  can::ConfigResult apply_config_write(const can::ConfigWrite& w) {
    const can::ConfigResult table = can::check_config_write(w, kDof);
    if (table != can::ConfigResult::kApplied) return table;
    const auto param = static_cast<can::ConfigParameter>(w.parameter);
    if (manager_.state().latched && param != can::ConfigParameter::kHeartbeatPeriod) {
      return can::ConfigResult::kNotAllowed;  // not while a reaction holds the arm
    }
    const S v = static_cast<S>(w.value);
    const bool all = w.joint == can::kAllJoints;
    auto set_joint = [&](Vector& target) {
      for (int j = 0; j < kDof; ++j) {
        if (all || j == w.joint) target(j) = v;
      }
    };
    switch (param) {
      case can::ConfigParameter::kMomentumGain: {
        typename Residual::Params p = config_.residual;
        set_joint(p.gain_per_s);
        FaultWord refused;  // the write is answered "rejected"; the old gains stay
        if (pipeline_.set_residual_params(p, refused) != Status::kOk) return can::ConfigResult::kRejected;
        config_.residual = p;
        return can::ConfigResult::kApplied;
      }
      case can::ConfigParameter::kContactThreshold:
      case can::ConfigParameter::kCollisionThreshold:
      case can::ConfigParameter::kHysteresisRatio:
      case can::ConfigParameter::kDebounceOnSamples:
      case can::ConfigParameter::kDebounceOffSamples:
      case can::ConfigParameter::kResidualCombination: {
        typename Detector::Params p = config_.detector;
        if (param == can::ConfigParameter::kContactThreshold) {
          set_joint(p.cruising.contact);
          set_joint(p.accelerating.contact);
        } else if (param == can::ConfigParameter::kCollisionThreshold) {
          set_joint(p.cruising.collision);
          set_joint(p.accelerating.collision);
        } else if (param == can::ConfigParameter::kHysteresisRatio) {
          p.hysteresis_ratio = v;
        } else if (param == can::ConfigParameter::kDebounceOnSamples) {
          p.debounce_on_samples = static_cast<int>(w.value);
        } else if (param == can::ConfigParameter::kDebounceOffSamples) {
          p.debounce_off_samples = static_cast<int>(w.value);
        } else {
          // Only "momentum only": this node runs no energy residual (README).
          if (static_cast<int>(w.value) != 0) return can::ConfigResult::kRejected;
          p.combination = ResidualCombination::kMomentumOnly;
        }
        if (p.validate() != Status::kOk) return can::ConfigResult::kRejected;  // e.g. γ_contact >= γ_collision
        config_.detector = p;
        FaultWord ignored;  // validated above
        pipeline_.set_detector_params(p, ignored);  // restarts the debounce state: no event is active here
        pipeline_.set_isolator_params(isolation_params(config_), ignored);
        return can::ConfigResult::kApplied;
      }
      case can::ConfigParameter::kReactionStrategy:
      case can::ConfigParameter::kReflexGain: {
        typename Manager::Params p = config_.reaction;
        if (param == can::ConfigParameter::kReactionStrategy) {
          const Strategy s = static_cast<Strategy>(static_cast<int>(w.value));
          for (int k = 2; k <= Portfolio::kMaxSeverity; ++k) p.portfolio.by_severity[static_cast<std::size_t>(k)] = s;
          if (s == Strategy::kStopHold) p.hold_gains = config_.hold_gains;
        } else {
          p.reflex_gain = Vector::Constant(v);
        }
        if (manager_.set_params(p) != Status::kOk) {
          manager_.set_params(config_.reaction);
          return can::ConfigResult::kRejected;
        }
        config_.reaction = p;
        return can::ConfigResult::kApplied;
      }
      case can::ConfigParameter::kHeartbeatPeriod: {
        const double cycles = w.value * 1e-3 / static_cast<double>(config_.period_s);
        const int n = static_cast<int>(cycles + 0.5);
        if (n < 1 || cycles - static_cast<double>(n) > 1e-6 || static_cast<double>(n) - cycles > 1e-6) {
          return can::ConfigResult::kRejected;  // not a whole number of control periods
        }
        BudgetSummary with_new;
        if (!evaluate_budget(config_, n, with_new)) return can::ConfigResult::kOverBudget;  // e.g. a faster heartbeat
        config_.heartbeat_period_cycles = n;
        budget_ = with_new;
        return can::ConfigResult::kApplied;
      }
      case can::ConfigParameter::kEnergyGain: {
        if (!config_.energy_residual) return can::ConfigResult::kRejected;  // σ is off in this node
        typename Energy::Params p = config_.energy;
        p.gain_per_s = static_cast<S>(w.value);
        if (p.validate() != Status::kOk) return can::ConfigResult::kRejected;
        config_.energy = p;
        energy_.set_params(p);  // keeps σ, re-anchors at the next sample
        return can::ConfigResult::kApplied;
      }
      default:
        return can::ConfigResult::kRejected;  // σ thresholds: this node detects on the momentum residual only
    }
  }

  platform::CanPort& port_;
  Config config_;
  std::uint32_t config_bits_ = 0;
  std::uint32_t budget_bits_ = 0;  // fault::kBusOverBudget while the configuration does not fit
  BudgetSummary budget_;
  Pipeline pipeline_;
  Energy energy_;
  S sigma_W_ = S(0);
  typename Pipeline::Output out_;
  Manager manager_;
  JointPdGravity<Robot, S> hold_;

  NodeCounters counters_;
  std::uint64_t cycle_ = 0;
  std::uint64_t now_us_ = 0;
  FaultWord core_;              // core bits since the last Status sent
  std::uint32_t sticky_ = 0;    // platform bits since the last Status sent
  std::uint32_t active_ = 0;    // platform bits seen this cycle
  std::uint32_t stop_reasons_ = 0;
  int clean_cycles_ = 0;
  std::uint32_t last_rx_overflow_ = 0;
  std::uint32_t bus_off_cycles_ = 0;
  std::atomic<bool> watchdog_tripped_{false};

  can::JointState slot_[can::kMaxJoints];
  bool slot_fresh_[can::kMaxJoints] = {};
  std::uint8_t newest_classic_sequence_ = 0;
  JointSample incoming_;
  JointSample sample_;
  bool fresh_ = false;
  bool sample_seen_ = false;
  int cycles_without_sample_ = 0;
  can::SequenceMonitor sequence_;
  std::uint8_t previous_sequence_ = 0;
  std::uint64_t last_gap_cycle_ = 0;
  bool pipeline_ready_ = false;
  bool home_set_ = false;
  Vector q_home_ = Vector::Zero();
  CommandType computed_;
  CommandType command_;
  std::uint32_t event_mask_ = 0;
  int event_body_ = -1;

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
  can::ConfigWrite pending_[kMaxPendingConfigWrites];
  int pending_count_ = 0;
};

}  // namespace controller
}  // namespace momenta
