// Momenta — the reaction strategies after a detected collision (seed: "Robot reaction
// strategy", "Analysis of the reflex strategy", "Reaction strategies specific for elastic
// joint robots", "'Portfolio' of reaction strategies").
//
// Every strategy is a small pure function (or a class with a little memory) that produces a
// Command: a torque for the link-side (rigid) loop, a motor torque for an elastic-joint
// drive, a position reference for a closed-architecture drive, or "brake".
//
//   kNone (0)        the nominal command passes unchanged (robot continues its motion)
//   kStopBrake (1)   engage the brakes (Command::kBrake, value 0)
//   kStopHold (1)    freeze the reference at the detection and hold it with a high-gain
//                    law τ = K_P,h(q_h − q) − K_D,h q̇ + g(q) (or, closed architecture, send
//                    the frozen q_h as position reference)
//   kReflex          τ = K_R r + g(q), K_R > 0 diagonal: "joint torque command in the same
//                    direction as the collision torque"; in ideal conditions
//                    (I + K_R)⁻¹(M q̈ + S q̇) = τ_K, a lighter robot pushed away easily
//   kZeroGravity     τ = g(q) (τ′ = 0): the arm floats, only pushes move it
//   elastic joints (τ_J,d is the desired joint torque of the DLR loop
//     τ_m = K_P(θ_d − θ) − K_D θ̇ + K_Pτ(τ_J,d − τ_J) − K_Dτ τ̇_J + τ_J,d, with K_P = 0):
//   kFloating (2)    τ_J,d = ḡ(θ)
//   kReflexTorque(3) τ_J,d = K_R r_EJ + ḡ(θ)
//   kAdmittance (4)  τ_J,d = ḡ(θ), θ̇_d = K_R,θ r_EJ integrated into θ_d, with
//                    τ_m = K_P(θ_d − θ) + K_D(θ̇_d − θ̇) + K_Pτ(τ_J,d − τ_J) − K_Dτ τ̇_J + τ_J,d
//   kTimeScaling     the nominal command evaluated on the time-scaled path
//                    (reaction/time_scaling.h; the manager slows/stops/reverses s)
//   kTaskPreserving  τ = τ_task + N K_R r (reaction/task_preservation.h)
//   kCollaboration   manual guidance after an intentional contact: τ = g(q) − D_c q̇
//   kImpedance       M_d q̈ + D_d q̇ + K_d (q − q_r) = τ_K around the pose at detection or a
//                    retracted one (reaction/impedance_reaction.h)
//
// The ḡ(θ) of the elastic strategies comes from control/elastic_gravity.h.
#pragma once

#include <momenta/control/joint_controllers.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/control/elastic_gravity.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

enum class Strategy : std::uint8_t {
  kNone = 0,
  kStopBrake,
  kStopHold,
  kReflex,
  kZeroGravity,
  kFloating,
  kReflexTorque,
  kAdmittance,
  kTimeScaling,
  kTaskPreserving,
  kCollaboration,
  kImpedance,  // appended: the values above are on the wire/trace (reaction/impedance_reaction.h)
};
constexpr int kStrategyCount = 12;

inline const char* to_string(Strategy s) {
  switch (s) {
    case Strategy::kNone: return "none";
    case Strategy::kStopBrake: return "stop_brake";
    case Strategy::kStopHold: return "stop_hold";
    case Strategy::kReflex: return "reflex";
    case Strategy::kZeroGravity: return "zero_gravity";
    case Strategy::kFloating: return "floating";
    case Strategy::kReflexTorque: return "reflex_torque";
    case Strategy::kAdmittance: return "admittance";
    case Strategy::kTimeScaling: return "time_scaling";
    case Strategy::kTaskPreserving: return "task_preserving";
    case Strategy::kCollaboration: return "collaboration";
    case Strategy::kImpedance: return "impedance";
  }
  return "invalid";
}

// The elastic strategies need a drive with motor position and joint torque.
constexpr bool needs_elastic_joints(Strategy s) {
  return s == Strategy::kFloating || s == Strategy::kReflexTorque || s == Strategy::kAdmittance;
}

template <class Robot, class S = double>
struct Command {
  using Vector = typename Robot::template Vector<S>;
  enum Kind : std::uint8_t { kTorque = 0, kMotorTorque = 1, kPositionReference = 2, kBrake = 3 };
  Kind kind = kBrake;             // safe default: nothing computed yet
  Vector value = Vector::Zero();  // τ [Nm] (kTorque/kMotorTorque), q_ref [rad], 0 (kBrake)
};

inline const char* to_string(std::uint8_t command_kind) {
  switch (command_kind) {
    case 0: return "torque";
    case 1: return "motor_torque";
    case 2: return "position_reference";
    case 3: return "brake";
    default: return "invalid";
  }
}

namespace reaction {

template <class Robot, class S>
Command<Robot, S> brake() {
  Command<Robot, S> c;
  c.kind = Command<Robot, S>::kBrake;
  c.value.setZero();
  return c;
}

namespace detail {
// The gravity-based strategies below share their checks and their form τ = law(g(q)): a
// gain vector refused (`gains_ok` false: kInvalidParameter + kBadGain), then an input not
// finite (kInvalidInput + kNonFiniteInput); otherwise the torque command law(g).
template <class Robot, class S, class Law>
Status gravity_based(bool gains_ok, bool inputs_finite, const typename Robot::template Vector<S>& q,
                     Command<Robot, S>& out, FaultWord& faults, const Law& law) {
  if (!gains_ok) {
    faults.set(fault::kBadGain);
    return Status::kInvalidParameter;
  }
  if (contract::gate_finite(inputs_finite, faults) != Status::kOk) return Status::kInvalidInput;
  typename Robot::template Vector<S> g;
  Robot::gravity_torque(q, g);
  out.kind = Command<Robot, S>::kTorque;
  out.value = law(g);
  return Status::kOk;
}
}  // namespace detail

// τ = g(q). Cannot fail for finite q (the caller gates q); kInvalidInput otherwise.
template <class Robot, class S>
Status zero_gravity(const typename Robot::template Vector<S>& q, Command<Robot, S>& out, FaultWord& faults) {
  using Vector = typename Robot::template Vector<S>;
  return detail::gravity_based<Robot, S>(true, checks::all_finite(q), q, out, faults,
                                         [](const Vector& g) -> Vector { return g; });
}

// τ = K_R r + g(q).
template <class Robot, class S>
Status reflex(const typename Robot::template Vector<S>& q, const typename Robot::template Vector<S>& residual_Nm,
              const typename Robot::template Vector<S>& reflex_gain, Command<Robot, S>& out, FaultWord& faults) {
  using Vector = typename Robot::template Vector<S>;
  return detail::gravity_based<Robot, S>(
      control_detail::all_positive_finite(reflex_gain), checks::all_finite(q) && checks::all_finite(residual_Nm), q,
      out, faults, [&](const Vector& g) -> Vector { return reflex_gain.cwiseProduct(residual_Nm) + g; });
}

// τ = g(q) − D_c q̇ (D_c >= 0): manual guidance, the damping keeps a released arm from
// drifting on.
template <class Robot, class S>
Status collaboration(const typename Robot::template Vector<S>& q, const typename Robot::template Vector<S>& qd,
                     const typename Robot::template Vector<S>& damping, Command<Robot, S>& out, FaultWord& faults) {
  using Vector = typename Robot::template Vector<S>;
  return detail::gravity_based<Robot, S>(control_detail::all_non_negative_finite(damping),
                                         checks::all_finite(q) && checks::all_finite(qd), q, out, faults,
                                         [&](const Vector& g) -> Vector { return g - damping.cwiseProduct(qd); });
}

}  // namespace reaction

// Strategy 1, hold variant: freezes q_h at engage() and holds it with a high-gain PD + g, or
// (closed architecture) outputs q_h as the position reference.
template <class Robot, class S = double>
class StopHold {
 public:
  using Vector = typename Robot::template Vector<S>;
  using Params = JointGains<Robot, S>;  // the high hold gains K_P,h, K_D,h

  StopHold() { set_params(Params{}); }
  explicit StopHold(const Params& params) { set_params(params); }
  Status set_params(const Params& params, FaultWord* faults = nullptr) { return pd_.set_params(params, faults); }

  Status engage(const Vector& q_hold, FaultWord& faults) {
    if (contract::gate_finite(checks::all_finite(q_hold), faults) != Status::kOk) return Status::kInvalidInput;
    hold_ = q_hold;
    engaged_ = true;
    return Status::kOk;
  }
  void release() { engaged_ = false; }
  bool engaged() const { return engaged_; }
  const Vector& hold_position() const { return hold_; }

  // τ = K_P,h(q_h − q) − K_D,h q̇ + g(q) (kTorque). kNotInitialised before engage().
  Status compute_torque(const Vector& q, const Vector& qd, Command<Robot, S>& out, FaultWord& faults) {
    if (!engaged_) {
      faults.set(fault::kNotInitialised);
      return Status::kNotInitialised;
    }
    Vector tau;
    const Status status = pd_.compute(q, qd, hold_, Vector::Zero(), tau, faults);
    if (status != Status::kOk) return status;
    out.kind = Command<Robot, S>::kTorque;
    out.value = tau;
    return Status::kOk;
  }
  // q_ref = q_h (kPositionReference).
  Status compute_reference(Command<Robot, S>& out, FaultWord& faults) const {
    if (!engaged_) {
      faults.set(fault::kNotInitialised);
      return Status::kNotInitialised;
    }
    out.kind = Command<Robot, S>::kPositionReference;
    out.value = hold_;
    return Status::kOk;
  }

 private:
  JointPdGravity<Robot, S> pd_;
  Vector hold_ = Vector::Zero();
  bool engaged_ = false;
};

// Measured state of an elastic-joint arm (all on the link side of the gears).
template <class Robot, class S = double>
struct ElasticJointState {
  using Vector = typename Robot::template Vector<S>;
  Vector theta = Vector::Zero();          // motor position [rad]
  Vector theta_dot = Vector::Zero();      // motor velocity [rad/s]
  Vector tau_J = Vector::Zero();          // measured joint (elastic) torque [Nm]
  Vector tau_J_dot = Vector::Zero();      // its derivative [Nm/s] (0 if not available)
  Vector residual_EJ = Vector::Zero();    // r_EJ [Nm] (residuals/elastic_joint_residual.h)
};

// Strategies 2, 3, 4 on the DLR joint-torque loop (header) with K_P = 0 (2, 3) or the
// admittance reference (4).
template <class Robot, class S = double>
class ElasticReaction {
 public:
  using Vector = typename Robot::template Vector<S>;
  using State = ElasticJointState<Robot, S>;
  struct Params {
    typename ElasticGravity<Robot, S>::Params gravity;  // K and the iteration count of ḡ(θ)
    Vector kd = Vector::Zero();                          // K_D > 0 (motor velocity damping)
    Vector kp_admittance = Vector::Zero();               // K_P of strategy 4, > 0
    Vector kp_torque = Vector::Zero();                   // K_Pτ >= 0
    Vector kd_torque = Vector::Zero();                   // K_Dτ >= 0
    Vector reflex_gain = Vector::Zero();                 // K_R of strategy 3, > 0
    Vector admittance_gain = Vector::Zero();             // K_R,θ of strategy 4 [rad/(s Nm)], > 0
    Vector torque_limit_Nm = control_detail::model_torque_limit<Robot, S>();
    Status validate(FaultWord* faults = nullptr) const {
      const bool ok = control_detail::all_positive_finite(kd) && control_detail::all_positive_finite(kp_admittance) &&
                      control_detail::all_non_negative_finite(kp_torque) &&
                      control_detail::all_non_negative_finite(kd_torque) &&
                      control_detail::all_positive_finite(reflex_gain) &&
                      control_detail::all_positive_finite(admittance_gain) &&
                      control_detail::all_positive_finite(torque_limit_Nm);
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  ElasticReaction() { set_params(Params{}); }
  explicit ElasticReaction(const Params& params) { set_params(params); }
  // kOk, kInvalidParameter (+kBadGain) or kIllConditioned (contraction condition of ḡ).
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    params_ = params;
    FaultWord bits;
    Status status = params.validate(&bits);
    const Status gravity_status = gravity_.set_params(params.gravity, &bits);
    if (status == Status::kOk) status = gravity_status;
    param_bits_ = bits.raw;
    if (faults != nullptr) faults->set(bits.raw);
    return status;
  }
  const Params& params() const { return params_; }
  const ElasticGravity<Robot, S>& gravity() const { return gravity_; }

  // Strategy 4 starts its motor reference at the current θ.
  void start_admittance(const Vector& theta) { theta_d_ = theta; }

  // One cycle of strategy kFloating, kReflexTorque or kAdmittance (dt_s used by 4 only).
  // Any other strategy: kInvalidParameter + kBadThreshold.
  Status compute(Strategy strategy, const State& x, S dt_s, Command<Robot, S>& out, FaultWord& faults) {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return Status::kInvalidParameter;
    if (!needs_elastic_joints(strategy)) {
      faults.set(fault::kBadThreshold);
      return Status::kInvalidParameter;
    }
    if (contract::gate_sample_time(dt_s, faults) != Status::kOk) return Status::kInvalidInput;
    const bool finite = checks::all_finite(x.theta) && checks::all_finite(x.theta_dot) && checks::all_finite(x.tau_J) &&
                        checks::all_finite(x.tau_J_dot) && checks::all_finite(x.residual_EJ);
    if (contract::gate_finite(finite, faults) != Status::kOk) return Status::kInvalidInput;
    Vector g_bar;
    const Status status = gravity_.gravity_bar(x.theta, g_bar, faults);
    if (status != Status::kOk) return status;
    Vector tau_J_d = g_bar;
    if (strategy == Strategy::kReflexTorque) tau_J_d += params_.reflex_gain.cwiseProduct(x.residual_EJ);
    Vector tau = params_.kp_torque.cwiseProduct(tau_J_d - x.tau_J) - params_.kd_torque.cwiseProduct(x.tau_J_dot) + tau_J_d;
    if (strategy == Strategy::kAdmittance) {
      const Vector theta_dot_d = params_.admittance_gain.cwiseProduct(x.residual_EJ);
      theta_d_ += dt_s * theta_dot_d;
      tau += params_.kp_admittance.cwiseProduct(theta_d_ - x.theta) + params_.kd.cwiseProduct(theta_dot_d - x.theta_dot);
    } else {
      tau -= params_.kd.cwiseProduct(x.theta_dot);
    }
    control_detail::clamp_symmetric(tau, params_.torque_limit_Nm);
    out.kind = Command<Robot, S>::kMotorTorque;
    out.value = tau;
    tau_J_desired_ = tau_J_d;
    return Status::kOk;
  }
  const Vector& desired_joint_torque() const { return tau_J_desired_; }
  const Vector& admittance_reference() const { return theta_d_; }

 private:
  Params params_;
  ElasticGravity<Robot, S> gravity_;
  Vector theta_d_ = Vector::Zero(), tau_J_desired_ = Vector::Zero();
  std::uint32_t param_bits_ = 0;
};

}  // namespace momenta
