// Momenta — the reaction manager: one object that, every cycle, turns the detector's
// verdict into the command actually sent (seed: "'Portfolio' of reaction strategies":
// "residual amplitude ∝ severity level of collision"; "in case of intentional contacts ...
// physical collaboration").
//
// Portfolio: severity 1..4 (detection/collision_detector.h, Output::severity) → Strategy,
// and an intentional contact (e.g. wrist F/T fusion says the force is at the tool and
// expected) → kCollaboration. Severity 0 / no detection → the nominal command.
//
// Latching. The first detection latches the event: the strategy, the severity, the
// isolated link (for logs and the reflex direction) and q at detection (the hold position).
// While latched, an unexpected detection of HIGHER severity escalates to its strategy
// (e.g. time scaling → stop); a lower one changes nothing.
//
// Release rules:
//   kStopBrake, kStopHold, kReflex, kZeroGravity, kFloating, kReflexTorque, kAdmittance,
//   kTaskPreserving, kImpedance    hold until acknowledge() (an operator decision: the robot does not
//                      resume by itself after a collision)
//   kTimeScaling       the path is slowed/stopped/reversed (Params::time_scaling_action) at
//                      the latch; after time_scaling_quiet_time_s without detection it
//                      reprises and the event is released (the path resumes at nominal speed)
//   kCollaboration     ends after ‖r‖∞ < collaboration_quiet_residual_Nm for
//                      collaboration_quiet_time_s; then after_collaboration (default
//                      kStopHold at the position where the human left the arm) is latched.
//                      An unexpected detection during collaboration escalates.
//   a sequence         (Params::sequence, strategy_sequence.h) latched by its first phase:
//                      each phase until its transition (time, or residual below a level),
//                      the last until acknowledge(); an escalation leaves it.
//
// Time scaling is always running (time_scaling() gives s, ṡ, s̈): the caller evaluates its
// path at s, forms q̇_d = q′ṡ, q̈_d = q″ṡ² + q′s̈, computes the nominal command with it and
// passes that in; compute() then steps the timing law for the next cycle.
//
// Closed architecture (Params::position_controlled): only kNone, kStopBrake, kStopHold
// (frozen position reference) and kTimeScaling are possible; the portfolio is validated
// against that, and against Params::elastic_joints for strategies 2/3/4.
//
// Failures: invalid parameters, bad input, or a strategy that cannot compute (e.g. a
// singular projection is handled inside, but NaN inputs are not) → Command::kBrake, the
// status and fault bits: a safe reaction, never silence.
#pragma once

#include <momenta/control/joint_controllers.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/reaction/impedance_reaction.h>
#include <momenta/reaction/strategies.h>
#include <momenta/reaction/strategy_sequence.h>
#include <momenta/reaction/task_preservation.h>
#include <momenta/reaction/time_scaling.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace momenta {

struct Portfolio {
  static constexpr int kMaxSeverity = 4;
  // Index = severity (0..4); entry 0 is ignored (no detection → nominal).
  std::array<Strategy, kMaxSeverity + 1> by_severity = {
      {Strategy::kNone, Strategy::kTimeScaling, Strategy::kReflex, Strategy::kReflex, Strategy::kStopBrake}};
  Strategy intentional_contact = Strategy::kCollaboration;

  Strategy select(int severity, bool intentional) const {
    if (severity <= 0) return Strategy::kNone;
    if (intentional) return intentional_contact;
    const int s = severity > kMaxSeverity ? kMaxSeverity : severity;
    return by_severity[static_cast<std::size_t>(s)];
  }
  bool uses(Strategy strategy) const {
    bool used = intentional_contact == strategy;
    for (int s = 1; s <= kMaxSeverity; ++s) used = used || by_severity[static_cast<std::size_t>(s)] == strategy;
    return used;
  }
};

template <class Robot, class S = double>
class ReactionManager {
 public:
  using Vector = typename Robot::template Vector<S>;
  using CommandType = Command<Robot, S>;

  struct Params {
    Portfolio portfolio;
    Vector reflex_gain = Vector::Zero();             // K_R (kReflex), > 0 when used
    JointGains<Robot, S> hold_gains;                 // high-gain hold (kStopHold, torque mode)
    Vector collaboration_damping = Vector::Zero();   // D_c >= 0
    S collaboration_quiet_residual_Nm = S(0);        // > 0 when collaboration is used
    S collaboration_quiet_time_s = S(0);             // > 0 when collaboration is used
    Strategy after_collaboration = Strategy::kStopHold;
    TimeScalingMode time_scaling_action = TimeScalingMode::kStop;  // kSlow, kStop or kReverse
    S time_scaling_quiet_time_s = S(0);              // > 0 when time scaling is used
    typename TimeScaling<S>::Params time_scaling;    // always validated (always running)
    bool elastic_joints = false;
    typename ElasticReaction<Robot, S>::Params elastic;
    bool position_controlled = false;
    typename TaskPreservingReflex<Robot, S>::Params task;
    typename ImpedanceReaction<Robot, S>::Params impedance;  // kImpedance
    // A sequence (strategy_sequence.h): when the portfolio latches sequence.phases[0].strategy,
    // the event runs the phases in order (their transitions), the last one until acknowledge().
    StrategySequence<S> sequence;
  };

  // What the manager decided (for logs and the status frame).
  struct State {
    bool latched = false;
    Strategy strategy = Strategy::kNone;
    int severity = 0;                 // of the latched event (0 for collaboration)
    int isolated_link = -1;           // as passed at the latch (-1: unknown)
    int sequence_phase = -1;          // index into Params::sequence while one runs, else -1
    std::uint32_t event_count = 0;    // latches since construction
    S quiet_time_s = S(0);            // time without detection / with a quiet residual
  };

  // One cycle's inputs. Fields a strategy does not use may stay at their defaults.
  struct Inputs {
    Vector q = Vector::Zero();
    Vector qd = Vector::Zero();
    Vector residual_Nm = Vector::Zero();    // r (rigid) — reflex, task preservation, collaboration
    CommandType nominal;                    // the nominal controller's command this cycle
    bool detected = false;                  // CollisionDetector::Output::detected
    int severity = 0;                       // CollisionDetector::Output::severity (0..4)
    bool intentional_contact = false;       // the contact is expected (collaboration)
    int isolated_link = -1;                 // isolation result (body index), -1: unknown
    Vector task_torque_Nm = Vector::Zero(); // τ_task for kTaskPreserving (with g)
    S task_error_m = S(0);                  // ‖e_p‖ for the task supervisor
    ElasticJointState<Robot, S> elastic;    // strategies 2/3/4
  };

  ReactionManager() { set_params(Params{}); }
  explicit ReactionManager(const Params& params) { set_params(params); }

  // kOk or kInvalidParameter with the bits of every part the portfolio uses (kBadGain,
  // kBadThreshold: a strategy not allowed by elastic_joints/position_controlled, or an
  // after_collaboration that is itself kCollaboration/kTimeScaling). Resets the state.
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    params_ = params;
    std::uint32_t bits = 0;
    FaultWord part;
    const Portfolio& p = params.portfolio;
    // used by the portfolio, after a collaboration, or as a phase of the sequence
    auto uses = [&](Strategy strategy) {
      return p.uses(strategy) || (p.uses(Strategy::kCollaboration) && params.after_collaboration == strategy) ||
             params.sequence.uses(strategy);
    };
    part.raw = 0;
    if (params.sequence.validate(&part) != Status::kOk) bits |= part.raw;
    if (params.sequence.active() && !p.uses(params.sequence.phases[0].strategy)) bits |= fault::kBadThreshold;
    for (int s = 0; s < kStrategyCount; ++s) {
      const Strategy strategy = static_cast<Strategy>(s);
      if (!uses(strategy)) continue;
      if (needs_elastic_joints(strategy) && !params.elastic_joints) bits |= fault::kBadThreshold;
      const bool closed_ok = strategy == Strategy::kNone || strategy == Strategy::kStopBrake ||
                             strategy == Strategy::kStopHold || strategy == Strategy::kTimeScaling;
      if (params.position_controlled && !closed_ok) bits |= fault::kBadThreshold;
    }
    if (params.after_collaboration == Strategy::kCollaboration || params.after_collaboration == Strategy::kTimeScaling)
      bits |= fault::kBadThreshold;
    const bool used_hold = uses(Strategy::kStopHold);
    const bool used_reflex = uses(Strategy::kReflex);
    if (used_reflex && !control_detail::all_positive_finite(params.reflex_gain)) bits |= fault::kBadGain;
    if (used_hold && !params.position_controlled) {
      part.raw = 0;
      if (hold_.set_params(params.hold_gains, &part) != Status::kOk) bits |= part.raw;
    }
    if (p.uses(Strategy::kCollaboration)) {
      if (!control_detail::all_non_negative_finite(params.collaboration_damping)) bits |= fault::kBadGain;
      if (!checks::positive_finite(params.collaboration_quiet_residual_Nm) ||
          !checks::positive_finite(params.collaboration_quiet_time_s))
        bits |= fault::kBadThreshold;
    }
    if (p.uses(Strategy::kTimeScaling)) {
      const bool action_ok = params.time_scaling_action == TimeScalingMode::kSlow ||
                             params.time_scaling_action == TimeScalingMode::kStop ||
                             params.time_scaling_action == TimeScalingMode::kReverse;
      if (!action_ok || !checks::positive_finite(params.time_scaling_quiet_time_s)) bits |= fault::kBadThreshold;
    }
    part.raw = 0;
    if (time_scaling_.set_params(params.time_scaling, &part) != Status::kOk) bits |= part.raw;
    if (params.elastic_joints && (uses(Strategy::kFloating) || uses(Strategy::kReflexTorque) ||
                                  uses(Strategy::kAdmittance))) {
      part.raw = 0;
      if (elastic_.set_params(params.elastic, &part) != Status::kOk) bits |= part.raw;
    }
    if (uses(Strategy::kTaskPreserving)) {
      part.raw = 0;
      if (task_.set_params(params.task, &part) != Status::kOk) bits |= part.raw;
    }
    if (uses(Strategy::kImpedance)) {
      part.raw = 0;
      if (impedance_.set_params(params.impedance, &part) != Status::kOk) bits |= part.raw;
    }
    param_bits_ = bits;
    if (faults != nullptr) faults->set(bits);
    state_ = State{};
    return bits == 0u ? Status::kOk : Status::kInvalidParameter;
  }
  const Params& params() const { return params_; }

  // Operator acknowledgment: releases any latched event (the nominal command passes again).
  // The time scaling reprises if it was slowed/stopped/reversed.
  void acknowledge() {
    if (state_.latched && time_scaling_.mode() != TimeScalingMode::kNominal) time_scaling_.reprise();
    state_.latched = false;
    state_.strategy = Strategy::kNone;
    state_.severity = 0;
    state_.quiet_time_s = S(0);
    state_.sequence_phase = -1;
    hold_.release();
    impedance_.release();
    task_.reset();
  }

  const State& state() const { return state_; }
  TimeScaling<S>& time_scaling() { return time_scaling_; }
  const TimeScaling<S>& time_scaling() const { return time_scaling_; }
  const TaskPreservingReflex<Robot, S>& task_preservation() const { return task_; }
  const ImpedanceReaction<Robot, S>& impedance() const { return impedance_; }

  // One cycle: latch/escalate/release, then the command of the active strategy, then one
  // step of the timing law. On any failure: out = brake, status and fault bits.
  Status compute(const Inputs& in, S dt_s, CommandType& out, FaultWord& faults) {
    const Status gate = contract::gate_params_time_finite(param_bits_, dt_s,
                                                          checks::all_finite(in.q) && checks::all_finite(in.qd) &&
                                                              checks::all_finite(in.residual_Nm) &&
                                                              checks::all_finite(in.nominal.value),
                                                          faults);
    if (gate != Status::kOk) {
      out = reaction::brake<Robot, S>();
      return gate;
    }
    update_latch(in, dt_s, faults);
    const Status status = command_for(state_.strategy, in, dt_s, out, faults);
    if (status != Status::kOk && status != Status::kIllConditioned) out = reaction::brake<Robot, S>();
    time_scaling_.step(dt_s, faults);
    return status;
  }

 private:
  void latch(Strategy strategy, const Inputs& in, int severity, FaultWord& faults) {
    state_.latched = strategy != Strategy::kNone;
    state_.strategy = strategy;
    state_.severity = severity;
    state_.isolated_link = in.isolated_link;
    state_.quiet_time_s = S(0);
    state_.sequence_phase = -1;
    if (!state_.latched) return;
    ++state_.event_count;
    if (params_.sequence.active() && strategy == params_.sequence.phases[0].strategy) {
      state_.sequence_phase = 0;
      cursor_.start();
    }
    enter(strategy, in, faults);
    if (strategy == Strategy::kTimeScaling) {
      switch (params_.time_scaling_action) {
        case TimeScalingMode::kSlow: time_scaling_.slow(); break;
        case TimeScalingMode::kReverse: time_scaling_.reverse(); break;
        default: time_scaling_.stop(); break;
      }
    } else if (time_scaling_.mode() != TimeScalingMode::kNominal) {
      time_scaling_.stop();  // escalated from time scaling: the path must not resume underneath
    }
  }

  // What a strategy needs at the cycle it starts (the hold pose, the admittance reference,
  // the impedance's rest pose, a fresh supervisor).
  void enter(Strategy strategy, const Inputs& in, FaultWord& faults) {
    if (strategy == Strategy::kStopHold) hold_.engage(in.q, faults);
    if (strategy == Strategy::kAdmittance) elastic_.start_admittance(in.elastic.theta);
    if (strategy == Strategy::kTaskPreserving) task_.reset();
    if (strategy == Strategy::kImpedance) impedance_.engage(in.q, in.residual_Nm, faults);
  }

  void update_latch(const Inputs& in, S dt_s, FaultWord& faults) {
    const bool detection = in.detected && in.severity > 0;
    const Strategy candidate = detection ? params_.portfolio.select(in.severity, in.intentional_contact) : Strategy::kNone;
    if (!state_.latched) {
      if (detection) latch(candidate, in, in.intentional_contact ? 0 : in.severity, faults);
      return;
    }
    if (detection && !in.intentional_contact && in.severity > state_.severity && candidate != state_.strategy) {
      latch(candidate, in, in.severity, faults);
      return;
    }
    if (detection && !in.intentional_contact && in.severity > state_.severity) state_.severity = in.severity;
    if (state_.sequence_phase >= 0) {
      // the running sequence: the next phase once this one's transition holds
      S r_inf = S(0);
      for (int j = 0; j < Robot::kDof; ++j) r_inf = scalar::max(r_inf, scalar::abs(in.residual_Nm(j)));
      if (cursor_.step(params_.sequence, dt_s, r_inf)) {
        state_.sequence_phase = cursor_.index();
        state_.strategy = params_.sequence.phases[static_cast<std::size_t>(cursor_.index())].strategy;
        enter(state_.strategy, in, faults);
      }
      return;
    }
    if (state_.strategy == Strategy::kTimeScaling) {
      state_.quiet_time_s = detection ? S(0) : state_.quiet_time_s + dt_s;
      if (!(state_.quiet_time_s < params_.time_scaling_quiet_time_s)) {
        time_scaling_.reprise();
        state_.latched = false;
        state_.strategy = Strategy::kNone;
        state_.severity = 0;
        state_.quiet_time_s = S(0);
      }
    } else if (state_.strategy == Strategy::kCollaboration) {
      const bool quiet = checks::any_above(in.residual_Nm, params_.collaboration_quiet_residual_Nm) == false;
      state_.quiet_time_s = quiet ? state_.quiet_time_s + dt_s : S(0);
      if (!(state_.quiet_time_s < params_.collaboration_quiet_time_s)) latch(params_.after_collaboration, in, 0, faults);
    }
  }

  Status command_for(Strategy strategy, const Inputs& in, S dt_s, CommandType& out, FaultWord& faults) {
    switch (strategy) {
      case Strategy::kNone:
      case Strategy::kTimeScaling:
        out = in.nominal;
        return Status::kOk;
      case Strategy::kStopBrake:
        out = reaction::brake<Robot, S>();
        return Status::kOk;
      case Strategy::kStopHold:
        return params_.position_controlled ? hold_.compute_reference(out, faults)
                                           : hold_.compute_torque(in.q, in.qd, out, faults);
      case Strategy::kReflex:
        return reaction::reflex<Robot, S>(in.q, in.residual_Nm, params_.reflex_gain, out, faults);
      case Strategy::kZeroGravity:
        return reaction::zero_gravity<Robot, S>(in.q, out, faults);
      case Strategy::kFloating:
      case Strategy::kReflexTorque:
      case Strategy::kAdmittance:
        return elastic_.compute(strategy, in.elastic, dt_s, out, faults);
      case Strategy::kTaskPreserving:
        return task_.compute(in.q, in.residual_Nm, in.task_torque_Nm, in.task_error_m, out, faults);
      case Strategy::kCollaboration:
        return reaction::collaboration<Robot, S>(in.q, in.qd, params_.collaboration_damping, out, faults);
      case Strategy::kImpedance:
        return impedance_.compute(in.q, in.qd, in.residual_Nm, out, faults);
    }
    faults.set(fault::kBadThreshold);
    return Status::kInvalidParameter;
  }

  Params params_;
  State state_;
  StopHold<Robot, S> hold_;
  ElasticReaction<Robot, S> elastic_;
  TaskPreservingReflex<Robot, S> task_;
  ImpedanceReaction<Robot, S> impedance_;
  SequenceCursor<S> cursor_;
  TimeScaling<S> time_scaling_;
  std::uint32_t param_bits_ = 0;
};

}  // namespace momenta
