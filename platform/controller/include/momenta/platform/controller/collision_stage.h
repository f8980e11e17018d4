// Momenta — the controller node's collision stage: one validated sample in, one command out
// (controller_node.h).
//
//   CollisionPipeline (core/include/momenta/pipeline/collision_pipeline.h):
//     ReducedOrderVelocityObserver (q, τ -> q̇̂)              seed: reduced-order observer
//     -> MomentumResidual (ṙ = −K_I r + K_I τ_K)              seed: momentum residual
//     -> CollisionDetector (contact/collision, hysteresis, debounce)
//     -> CollisionIsolator (last significant joint)          seed: momentum-based isolation
//   (+ EnergyResidual σ on the observer velocity when Config::energy_residual: reported, not
//    used for detection; seed: energy-based scalar residual)
//   -> isolation OR-ed over the event (below)
//   -> nominal command (joint PD + g(q) holding the first measured pose)
//   -> ReactionManager (portfolio, latch)                      seed: reaction strategies
//
// The first sample after a (re-)initialisation starts the observer at the measured state
// (q, q̇ as sent; q̇ = 0 when the drives send none) and anchors the residual there (r = 0, no
// kick). No heap, no exceptions, no RTTI.
#pragma once

#include <momenta/control/joint_controllers.h>
#include <momenta/platform/controller/node_config.h>
#include <momenta/faults.h>
#include <momenta/pipeline/collision_pipeline.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/residuals/energy_residual.h>

#include <cstdint>

namespace momenta {
namespace controller {

template <class Robot, class S = double>
class CollisionStage {
 public:
  using Vector = typename Robot::template Vector<S>;
  using Config = NodeConfig<Robot, S>;
  using Sample = JointSample<Robot, S>;
  using Pipeline = CollisionPipeline<Robot, S>;
  using Detector = CollisionDetector<Robot, S>;
  using Isolator = CollisionIsolator<Robot, S>;
  using Manager = ReactionManager<Robot, S>;
  using CommandType = Command<Robot, S>;
  using Energy = EnergyResidual<Robot, S>;

  // What an operator acknowledge did (the node counts it).
  enum class Ack : std::uint8_t { kApplied, kRefused, kIgnored };

  // Installs the parameters of every part; kInvalidParameter with the refusing parts' bits
  // in bits (the pipeline's own bits are not reported: the node reports kBadThreshold for
  // any bad configuration). The next step() re-initialises.
  Status configure(const Config& c, FaultWord& bits) {
    Status st = Status::kOk;
    FaultWord pipeline_bits;
    if (pipeline_.set_params(c.pipeline_params(), &pipeline_bits) != Status::kOk) st = Status::kInvalidParameter;
    if (manager_.set_params(c.reaction, &bits) != Status::kOk) st = Status::kInvalidParameter;
    if (hold_.set_params(c.hold_gains, &bits) != Status::kOk) st = Status::kInvalidParameter;
    energy_on_ = c.energy_residual;
    if (energy_on_ && energy_.set_params(c.energy) != Status::kOk) {
      c.energy.validate(&bits);
      st = Status::kInvalidParameter;
    }
    energy_.reset();
    sigma_W_ = S(0);
    ready_ = false;
    return st;
  }

  // One sample (already validated) that bridges `steps` periods of dt_s each. true: command()
  // holds a fresh command. false: a stage failed, the node must stop (stop_reason::kPipeline);
  // the bits of every stage are in faults either way.
  bool step(const Sample& s, std::uint32_t steps, S dt_s, FaultWord& faults) {
    sample_ = s;
    const bool first = !ready_;
    if (first) pipeline_.reset(s.qd_rad_s);
    if (first) energy_.reset();
    pipeline_.step(s.q_rad, s.tau_Nm, out_, faults, steps);
    if (out_.observer != Status::kOk || out_.residual != Status::kOk) {
      ready_ = false;
      return false;
    }
    if (first && !home_set_) {
      q_home_ = s.q_rad;
      home_set_ = true;
    }
    ready_ = true;
    if (energy_on_) {
      // σ on the observer's velocity, the same q̇ the momentum residual's Sᵀq̇ uses; its input
      // gate (position jump, velocity plausibility) reports through the fault word.
      if (energy_.update(s.q_rad, pipeline_.velocity(), s.tau_Nm, dt_s, faults) == Status::kOk) {
        sigma_W_ = energy_.residual();
      }
    }
    if (out_.detector != Status::kOk) return false;
    const Vector& r = pipeline_.residual();
    const typename Detector::Output& d = pipeline_.detection();
    // Isolation on the OR of the significant joints since the event began: joints cross
    // their thresholds at different times while r rises, and the seed's rule needs the
    // last significant joint, which may be the slowest to rise.
    if (out_.isolator == Status::kOk && d.detected) event_mask_ |= out_.isolation.joint_mask;
    if (!d.detected) event_mask_ = 0;
    event_body_ = Isolator::isolate_from_mask(event_mask_).body;

    Vector tau_nominal;
    if (hold_.compute(s.q_rad, pipeline_.velocity(), q_home_, Vector::Zero(), tau_nominal, faults) != Status::kOk) {
      return false;
    }
    typename Manager::Inputs in;
    in.q = s.q_rad;
    in.qd = pipeline_.velocity();
    in.residual_Nm = r;
    in.nominal.kind = CommandType::kTorque;
    in.nominal.value = tau_nominal;
    in.detected = d.detected;
    in.severity = d.severity;
    in.isolated_link = event_body_;
    const Status st = manager_.compute(in, dt_s, computed_, faults);
    return st == Status::kOk || st == Status::kIllConditioned;
  }

  // The next step() re-initialises observer and residual at its sample (after a timeout, a
  // rejected sample, a new configuration).
  void invalidate() { ready_ = false; }
  // After a fault stop is released: re-initialise and hold where the arm stopped (the last
  // valid sample), not where it started.
  void resume_here() {
    ready_ = false;
    q_home_ = sample_.q_rad;
  }

  // Run-time parameter changes (ConfigWrite), each validated by its component.
  Status set_residual_params(const typename MomentumResidual<Robot, S>::Params& p, FaultWord& refused) {
    return pipeline_.set_residual_params(p, &refused);
  }
  // Restarts the debounce state: call when no event is active.
  Status set_detection_params(const Config& c, FaultWord& refused) {
    const Status st = pipeline_.set_detector_params(c.detector, &refused);
    pipeline_.set_isolator_params(c.isolation_params(), &refused);
    return st;
  }
  Status set_reaction_params(const typename Manager::Params& p) { return manager_.set_params(p); }
  // Keeps σ, re-anchors at the next sample (EnergyResidual::set_params).
  Status set_energy_params(const typename Energy::Params& p) { return energy_.set_params(p); }

  // Operator acknowledge: releases a latched reaction (ReactionManager::acknowledge; the
  // robot does not resume by itself after a collision, seed "Robot reaction strategies") once
  // the detector no longer asserts. While it still does, the ack is refused and the reaction
  // stays latched: acknowledging must not drive the arm back into the obstacle.
  Ack operator_ack() {
    if (!manager_.state().latched) return Ack::kIgnored;
    if (pipeline_.detection().detected) return Ack::kRefused;
    manager_.acknowledge();
    q_home_ = sample_.q_rad;  // resume by holding where the arm stopped, not where it started
    return Ack::kApplied;
  }

  const CommandType& command() const { return computed_; }
  const Vector& residual() const { return pipeline_.residual(); }
  const Vector& velocity() const { return pipeline_.velocity(); }
  S energy_residual() const { return sigma_W_; }  // σ [W]; 0 while Config::energy_residual is off
  const typename Detector::Output& detection() const { return pipeline_.detection(); }
  int isolated_body() const { return event_body_; }
  const typename Manager::State& reaction_state() const { return manager_.state(); }

 private:
  Pipeline pipeline_;
  typename Pipeline::Output out_;
  Energy energy_;
  S sigma_W_ = S(0);
  bool energy_on_ = false;
  Manager manager_;
  JointPdGravity<Robot, S> hold_;
  Sample sample_;  // the last valid sample
  bool ready_ = false;
  bool home_set_ = false;
  Vector q_home_ = Vector::Zero();
  CommandType computed_;
  std::uint32_t event_mask_ = 0;
  int event_body_ = -1;
};

}  // namespace controller
}  // namespace momenta
