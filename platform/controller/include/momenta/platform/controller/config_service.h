// Momenta — the controller node's config service: ConfigWrite frames in, ConfigAck out
// (controller_node.h; the parameters and their units in protocol/README.md).
//
// Writes received during a cycle are queued (at most kMaxPending; one more is answered
// kNotAllowed at once) and applied at the end of the cycle, so they take effect from the next
// cycle. Each is checked first against the catalogue's table (can::check_config_write: id,
// joint, range, integer), then against this node's rules (no change but the heartbeat while
// a reaction holds the arm; the energy gain only while the energy residual is on); the component then validates the new
// parameters itself and a refusal leaves the old ones in place (kRejected), so the node never
// runs with a half-applied configuration. Every write is answered with the value in effect
// after it. No heap, no exceptions, no RTTI.
#pragma once

#include <momenta/protocol/catalogue.h>
#include <momenta/platform/controller/collision_stage.h>
#include <momenta/platform/controller/node_config.h>
#include <momenta/platform/controller/report_scheduler.h>

#include <cstddef>
#include <cstdint>

namespace momenta {
namespace controller {

template <class Robot, class S = double>
class ConfigService {
 public:
  static constexpr int kDof = Robot::kDof;
  static constexpr int kMaxPending = 4;
  using Vector = typename Robot::template Vector<S>;
  using Config = NodeConfig<Robot, S>;
  using Stage = CollisionStage<Robot, S>;
  using Reports = ReportScheduler<Robot, S>;

  // All must outlive the service (the node owns them).
  ConfigService(Config& config, Stage& stage, Reports& reports, BudgetSummary& budget)
      : config_(config), stage_(stage), reports_(reports), budget_(budget) {}

  // A ConfigWrite frame received this cycle (already identified as one).
  void receive(const platform::CanFrame& f) {
    can::ConfigWrite w;
    if (!can::decode(f, w, config_.ids).ok()) {
      reports_.send_malformed_ack(f);
      return;
    }
    if (pending_count_ >= kMaxPending) {
      reports_.send_ack(can::make_config_ack(w, can::ConfigResult::kNotAllowed, current_value(config_, w)));
      return;
    }
    pending_[pending_count_++] = w;
  }

  // End of the cycle: every queued write applied and answered, in the order received.
  // port_fd: the port sends FD frames (a heartbeat change's bus budget counts the frames
  // really sent).
  void apply_pending(bool port_fd) {
    for (int i = 0; i < pending_count_; ++i) {
      const can::ConfigWrite& w = pending_[i];
      const can::ConfigResult r = apply(w, port_fd);
      reports_.send_ack(can::make_config_ack(w, r, current_value(config_, w)));
    }
    pending_count_ = 0;
  }

  // The value a ConfigAck reports for w's parameter (joint 0 for kAllJoints and for a joint
  // this robot has not got; 0 for the σ thresholds: this node detects on the momentum residual only).
  static double current_value(const Config& c, const can::ConfigWrite& w) {
    const int j = w.joint == can::kAllJoints ? 0 : (w.joint < kDof ? w.joint : 0);
    switch (static_cast<can::ConfigParameter>(w.parameter)) {
      case can::ConfigParameter::kMomentumGain: return static_cast<double>(c.residual.gain_per_s(j));
      case can::ConfigParameter::kContactThreshold: return static_cast<double>(c.detector.cruising.contact(j));
      case can::ConfigParameter::kCollisionThreshold: return static_cast<double>(c.detector.cruising.collision(j));
      case can::ConfigParameter::kHysteresisRatio: return static_cast<double>(c.detector.hysteresis_ratio);
      case can::ConfigParameter::kDebounceOnSamples: return c.detector.debounce_on_samples;
      case can::ConfigParameter::kDebounceOffSamples: return c.detector.debounce_off_samples;
      case can::ConfigParameter::kResidualCombination: return static_cast<double>(c.detector.combination);
      case can::ConfigParameter::kReactionStrategy: return static_cast<double>(c.reaction.portfolio.by_severity[2]);
      case can::ConfigParameter::kReflexGain: return static_cast<double>(c.reaction.reflex_gain(0));
      case can::ConfigParameter::kHeartbeatPeriod:
        return static_cast<double>(c.heartbeat_period_cycles) * static_cast<double>(c.period_s) * 1e3;
      case can::ConfigParameter::kEnergyGain: return static_cast<double>(c.energy.gain_per_s);
      default: return 0.0;  // σ thresholds: this node detects on the momentum residual only
    }
  }

  // One write: the table's verdict, then this node's rules and the component's own check.
  can::ConfigResult apply(const can::ConfigWrite& w, bool port_fd) {
    const can::ConfigResult table = can::check_config_write(w, kDof);
    if (table != can::ConfigResult::kApplied) return table;
    const auto param = static_cast<can::ConfigParameter>(w.parameter);
    if (stage_.reaction_state().latched && param != can::ConfigParameter::kHeartbeatPeriod) {
      return can::ConfigResult::kNotAllowed;  // not while a reaction holds the arm
    }
    switch (param) {
      case can::ConfigParameter::kMomentumGain: return apply_gain(w);
      case can::ConfigParameter::kContactThreshold:
      case can::ConfigParameter::kCollisionThreshold:
      case can::ConfigParameter::kHysteresisRatio:
      case can::ConfigParameter::kDebounceOnSamples:
      case can::ConfigParameter::kDebounceOffSamples:
      case can::ConfigParameter::kResidualCombination: return apply_detection(w, param);
      case can::ConfigParameter::kReactionStrategy:
      case can::ConfigParameter::kReflexGain: return apply_reaction(w, param);
      case can::ConfigParameter::kHeartbeatPeriod: return apply_heartbeat(w, port_fd);
      case can::ConfigParameter::kEnergyGain: return apply_energy_gain(w);
      default: return can::ConfigResult::kRejected;  // σ thresholds: this node detects on the momentum residual only
    }
  }

 private:
  // target(j) = value for w's joint, or for every joint.
  static void set_joint(const can::ConfigWrite& w, Vector& target) {
    for (int j = 0; j < kDof; ++j) {
      if (w.joint == can::kAllJoints || j == w.joint) target(j) = static_cast<S>(w.value);
    }
  }

  can::ConfigResult apply_gain(const can::ConfigWrite& w) {
    typename MomentumResidual<Robot, S>::Params p = config_.residual;
    set_joint(w, p.gain_per_s);
    FaultWord refused;  // the write is answered "rejected"; the old gains stay
    if (stage_.set_residual_params(p, refused) != Status::kOk) return can::ConfigResult::kRejected;
    config_.residual = p;
    return can::ConfigResult::kApplied;
  }

  can::ConfigResult apply_detection(const can::ConfigWrite& w, can::ConfigParameter param) {
    typename CollisionDetector<Robot, S>::Params p = config_.detector;
    if (param == can::ConfigParameter::kContactThreshold) {
      set_joint(w, p.cruising.contact);
      set_joint(w, p.accelerating.contact);
    } else if (param == can::ConfigParameter::kCollisionThreshold) {
      set_joint(w, p.cruising.collision);
      set_joint(w, p.accelerating.collision);
    } else if (param == can::ConfigParameter::kHysteresisRatio) {
      p.hysteresis_ratio = static_cast<S>(w.value);
    } else if (param == can::ConfigParameter::kDebounceOnSamples) {
      p.debounce_on_samples = static_cast<int>(w.value);
    } else if (param == can::ConfigParameter::kDebounceOffSamples) {
      p.debounce_off_samples = static_cast<int>(w.value);
    } else {
      // Only "momentum only": σ (Config::energy_residual) is computed and reported but the
      // detector combines no energy residual, so another combination is refused (README).
      if (static_cast<int>(w.value) != 0) return can::ConfigResult::kRejected;
      p.combination = ResidualCombination::kMomentumOnly;
    }
    if (p.validate() != Status::kOk) return can::ConfigResult::kRejected;  // e.g. γ_contact >= γ_collision
    config_.detector = p;
    FaultWord ignored;  // validated above
    stage_.set_detection_params(config_, ignored);  // restarts the debounce state: no event is active here
    return can::ConfigResult::kApplied;
  }

  can::ConfigResult apply_reaction(const can::ConfigWrite& w, can::ConfigParameter param) {
    typename ReactionManager<Robot, S>::Params p = config_.reaction;
    if (param == can::ConfigParameter::kReactionStrategy) {
      const Strategy s = static_cast<Strategy>(static_cast<int>(w.value));
      for (int k = 2; k <= Portfolio::kMaxSeverity; ++k) p.portfolio.by_severity[static_cast<std::size_t>(k)] = s;
      if (s == Strategy::kStopHold) p.hold_gains = config_.hold_gains;
    } else {
      p.reflex_gain = Vector::Constant(static_cast<S>(w.value));
    }
    if (stage_.set_reaction_params(p) != Status::kOk) {
      stage_.set_reaction_params(config_.reaction);
      return can::ConfigResult::kRejected;
    }
    config_.reaction = p;
    return can::ConfigResult::kApplied;
  }

  can::ConfigResult apply_energy_gain(const can::ConfigWrite& w) {
    if (!config_.energy_residual) return can::ConfigResult::kRejected;  // σ is off in this node
    typename EnergyResidual<Robot, S>::Params p = config_.energy;
    p.gain_per_s = static_cast<S>(w.value);
    if (p.validate() != Status::kOk) return can::ConfigResult::kRejected;
    config_.energy = p;
    stage_.set_energy_params(p);  // keeps σ, re-anchors at the next sample
    return can::ConfigResult::kApplied;
  }

  can::ConfigResult apply_heartbeat(const can::ConfigWrite& w, bool port_fd) {
    const double cycles = w.value * 1e-3 / static_cast<double>(config_.period_s);
    const int n = static_cast<int>(cycles + 0.5);
    if (n < 1 || cycles - static_cast<double>(n) > 1e-6 || static_cast<double>(n) - cycles > 1e-6) {
      return can::ConfigResult::kRejected;  // not a whole number of control periods
    }
    BudgetSummary with_new;
    if (!evaluate_budget(config_, n, port_fd, with_new)) return can::ConfigResult::kOverBudget;  // e.g. a faster heartbeat
    config_.heartbeat_period_cycles = n;
    budget_ = with_new;
    return can::ConfigResult::kApplied;
  }

  Config& config_;
  Stage& stage_;
  Reports& reports_;
  BudgetSummary& budget_;
  can::ConfigWrite pending_[kMaxPending];
  int pending_count_ = 0;
};

}  // namespace controller
}  // namespace momenta
