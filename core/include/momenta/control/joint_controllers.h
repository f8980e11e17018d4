// Momenta — joint-space controllers (the "nominal" motion controllers the reactions take
// over from; seed: "Robot reaction strategy": "zero-gravity control in any operative mode
// τ = τ′ + g(q)").
//
//   JointPdGravity     τ = K_P e + K_D ė + g(q),  e = q_d − q, ė = q̇_d − q̇.
//                      With q̇_d = 0 the closed loop has the Lyapunov function
//                      V = ½ q̇ᵀMq̇ + ½ eᵀK_P e (V̇ = −q̇ᵀK_D q̇): q → q_d with no steady error
//                      under gravity (g is compensated exactly by the model).
//   ComputedTorque     τ = M(q)(q̈_d + K_D ė + K_P e) + c(q, q̇) + g(q), evaluated as ONE
//                      inverse-dynamics call RNEA(q, q̇, q̈_ref). Closed loop (exact model):
//                      ë + K_D ė + K_P e = 0 per joint (decoupled, linear).
//   ElasticJointPd     motor side of an elastic joint (seed: "Control of DLR LWR-III"):
//                      τ_m = K_P(θ_d − θ) − K_D θ̇ + g(q_d),  θ_d = q_d + K⁻¹g(q_d)
//                      (control/elastic_gravity.h): the equilibrium of the motor loop is
//                      (θ_d, q_d) ∈ Ω, i.e. the link sits at q_d under gravity.
//   PositionReference  closed architecture (industrial controller: only joint position
//                      references in, motor currents out): the output is q_ref, following
//                      the desired q_d with a per-joint rate limit; freeze() holds it (the
//                      seed's strategy 1 "stop the motion reference generator").
//
// Every compute() returns a Status and writes the command only on kOk; on bad input it
// returns kInvalidInput/kInvalidParameter with fault bits and leaves the output untouched
// (the caller keeps its last command or brakes). Torque limits: each controller clamps
// |τ_j| to Params::torque_limit_Nm(j) (default: the model's kDrive[j].torque_limit_Nm) and
// reports the clamped joints in saturated_joints() (a bit mask): saturation is a state of the
// loop, not a fault.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/control/elastic_gravity.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

namespace control_detail {

template <class Robot, class S>
typename Robot::template Vector<S> model_torque_limit() {
  typename Robot::template Vector<S> limit;
  if constexpr (std::is_floating_point<S>::value) {  // converted at compile time (scalar.h)
    static constexpr auto kLimit = scalar::converted<S, static_cast<std::size_t>(Robot::kDof)>(
        Robot::kDrive, [](const JointDriveParameters& d) { return d.torque_limit_Nm; });
    for (int j = 0; j < Robot::kDof; ++j) limit(j) = kLimit.v[static_cast<std::size_t>(j)];
  } else {
    for (int j = 0; j < Robot::kDof; ++j)
      limit(j) = scalar::from_double<S>(Robot::kDrive[static_cast<std::size_t>(j)].torque_limit_Nm);
  }
  return limit;
}

// Shared with the rest of core/ (momenta/input_checks.h).
using checks::all_non_negative_finite;
using checks::all_positive_finite;

// Clamps v into [−limit, limit] per entry; returns the mask of clamped entries.
template <class V>
std::uint32_t clamp_symmetric(V& v, const V& limit) {
  std::uint32_t mask = 0u;
  for (int i = 0; i < static_cast<int>(V::RowsAtCompileTime); ++i) {
    const bool high = limit(i) < v(i);
    const bool low = v(i) < -limit(i);
    v(i) = high ? limit(i) : (low ? -limit(i) : v(i));
    mask |= (high || low ? 1u : 0u) << static_cast<std::uint32_t>(i);
  }
  return mask;
}

}  // namespace control_detail

// Gains shared by the PD-type controllers: K_P > 0 and K_D > 0 (a PD with a
// zero gain is not the controller these classes promise), torque_limit_Nm > 0.
template <class Robot, class S = double>
struct JointGains {
  using Vector = typename Robot::template Vector<S>;
  Vector kp = Vector::Zero();  // [Nm/rad] (PD+g, elastic PD) or [1/s²] (computed torque)
  Vector kd = Vector::Zero();  // [Nms/rad] or [1/s]
  Vector torque_limit_Nm = control_detail::model_torque_limit<Robot, S>();

  static JointGains uniform(S kp, S kd) {
    JointGains g;
    g.kp = Vector::Constant(kp);
    g.kd = Vector::Constant(kd);
    return g;
  }
  // kOk or kInvalidParameter with kBadGain set in *faults.
  Status validate(FaultWord* faults = nullptr) const {
    const bool ok = control_detail::all_positive_finite(kp) && control_detail::all_positive_finite(kd) &&
                    control_detail::all_positive_finite(torque_limit_Nm);
    return contract::report(ok ? 0u : fault::kBadGain, faults);
  }
};

namespace control_detail {

// What the JointGains controllers share: their parameters with the fault bits of the
// contract (faults.h, momenta/contract.h), and the mask of the joints the last command
// clamped. The control laws are the derived classes' compute().
template <class Robot, class S>
class JointGainsController {
 public:
  using Vector = typename Robot::template Vector<S>;
  using Params = JointGains<Robot, S>;

  JointGainsController() { set_params(Params{}); }
  explicit JointGainsController(const Params& params) { set_params(params); }
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    return contract::store_params(params_, param_bits_, params, faults);
  }
  const Params& params() const { return params_; }
  std::uint32_t saturated_joints() const { return saturated_; }

 protected:
  // The command's tail: clamp to the torque limit, remember which joints were clamped.
  void clamp(Vector& tau_Nm) { saturated_ = clamp_symmetric(tau_Nm, params_.torque_limit_Nm); }

  Params params_;
  std::uint32_t param_bits_ = 0;
  std::uint32_t saturated_ = 0;
};

}  // namespace control_detail

template <class Robot, class S = double>
class JointPdGravity : public control_detail::JointGainsController<Robot, S> {
  using Base = control_detail::JointGainsController<Robot, S>;

 public:
  using typename Base::Params;
  using typename Base::Vector;
  using Base::Base;

  // τ = K_P(q_d − q) + K_D(q̇_d − q̇) + g(q), clamped.
  Status compute(const Vector& q, const Vector& qd, const Vector& q_d, const Vector& qd_d, Vector& tau_Nm,
                 FaultWord& faults) {
    const Status gate = contract::gate_params_finite(
        this->param_bits_,
        checks::all_finite(q) && checks::all_finite(qd) && checks::all_finite(q_d) && checks::all_finite(qd_d), faults);
    if (gate != Status::kOk) return gate;
    Vector g;
    Robot::gravity_torque(q, g);
    tau_Nm = this->params_.kp.cwiseProduct(q_d - q) + this->params_.kd.cwiseProduct(qd_d - qd) + g;
    this->clamp(tau_Nm);
    return Status::kOk;
  }
};

// Params: kp [1/s²], kd [1/s]: ë + K_D ė + K_P e = 0.
template <class Robot, class S = double>
class ComputedTorque : public control_detail::JointGainsController<Robot, S> {
  using Base = control_detail::JointGainsController<Robot, S>;

 public:
  using typename Base::Params;
  using typename Base::Vector;
  using Base::Base;

  // τ = M(q)(q̈_d + K_D ė + K_P e) + c(q, q̇) + g(q) = RNEA(q, q̇, q̈_ref), clamped.
  Status compute(const Vector& q, const Vector& qd, const Vector& q_d, const Vector& qd_d, const Vector& qdd_d,
                 Vector& tau_Nm, FaultWord& faults) {
    const Status gate =
        contract::gate_params_finite(this->param_bits_,
                                     checks::all_finite(q) && checks::all_finite(qd) && checks::all_finite(q_d) &&
                                         checks::all_finite(qd_d) && checks::all_finite(qdd_d),
                                     faults);
    if (gate != Status::kOk) return gate;
    const Vector qdd_ref = qdd_d + this->params_.kd.cwiseProduct(qd_d - qd) + this->params_.kp.cwiseProduct(q_d - q);
    Robot::inverse_dynamics(q, qd, qdd_ref, tau_Nm);
    this->clamp(tau_Nm);
    return Status::kOk;
  }
};

template <class Robot, class S = double>
class ElasticJointPd {
 public:
  using Vector = typename Robot::template Vector<S>;
  struct Params {
    JointGains<Robot, S> gains;                                  // motor-side K_P, K_D, limit
    typename ElasticGravity<Robot, S>::Params elastic;          // joint stiffness K
    // kOk, or kInvalidParameter with the bits of both parts (kBadGain, ...). The
    // contraction condition of ElasticGravity is not needed here (θ_d is explicit), so only
    // its stiffness must be valid.
    Status validate(FaultWord* faults = nullptr) const {
      FaultWord bits;
      const Status gains_status = gains.validate(&bits);
      const Status elastic_status = elastic.validate(&bits);
      if (faults != nullptr) faults->set(bits.raw);
      return gains_status != Status::kOk ? gains_status : elastic_status;
    }
  };

  ElasticJointPd() { set_params(Params{}); }
  explicit ElasticJointPd(const Params& params) { set_params(params); }
  // Stores and validates (Params::validate); installs the stiffness in the gravity part
  // (whose contraction status is not needed here, see Params::validate).
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    gravity_.set_params(params.elastic);
    return contract::store_params(params_, param_bits_, params, faults);
  }
  const Params& params() const { return params_; }

  // τ_m = K_P(θ_d − θ) − K_D θ̇ + g(q_d), θ_d = q_d + K⁻¹g(q_d); theta/theta_dot: motor
  // position/velocity on the link side of the gear [rad, rad/s]. Clamped.
  Status compute(const Vector& theta, const Vector& theta_dot, const Vector& q_d, Vector& tau_motor_Nm,
                 FaultWord& faults) {
    const Status gate = contract::gate_params_finite(
        param_bits_, checks::all_finite(theta) && checks::all_finite(theta_dot) && checks::all_finite(q_d), faults);
    if (gate != Status::kOk) return gate;
    Vector theta_d = Vector::Zero();
    const Status status = gravity_.motor_reference(q_d, theta_d, faults);
    if (status != Status::kOk) return status;
    Vector g;
    Robot::gravity_torque(q_d, g);
    tau_motor_Nm = params_.gains.kp.cwiseProduct(theta_d - theta) - params_.gains.kd.cwiseProduct(theta_dot) + g;
    theta_d_ = theta_d;
    saturated_ = control_detail::clamp_symmetric(tau_motor_Nm, params_.gains.torque_limit_Nm);
    return Status::kOk;
  }
  // θ_d of the last accepted compute().
  const Vector& motor_reference() const { return theta_d_; }
  std::uint32_t saturated_joints() const { return saturated_; }

 private:
  Params params_;
  ElasticGravity<Robot, S> gravity_;
  Vector theta_d_ = Vector::Zero();
  std::uint32_t param_bits_ = 0;
  std::uint32_t saturated_ = 0;
};

// Closed architecture: the drive runs its own (high-gain) position loop; we only send q_ref.
// q_ref tracks the target (q_d, or the held position while frozen) with |Δq_ref_j| <=
// max_velocity_j · dt per cycle, so freezing, unfreezing or a jump in q_d never makes the
// reference jump. The first compute() after construction/reset() starts at q_d itself.
template <class Robot, class S = double>
class PositionReference {
 public:
  using Vector = typename Robot::template Vector<S>;
  struct Params {
    Vector max_velocity = Vector::Zero();  // [rad/s] > 0
    static Params from_model() {
      Params p;
      if constexpr (std::is_floating_point<S>::value) {  // converted at compile time (scalar.h)
        static constexpr auto kLimit = scalar::converted<S, static_cast<std::size_t>(Robot::kDof)>(
            Robot::kVelocityLimit, [](double v) { return v; });
        for (int j = 0; j < Robot::kDof; ++j) p.max_velocity(j) = kLimit.v[static_cast<std::size_t>(j)];
      } else {
        for (int j = 0; j < Robot::kDof; ++j)
          p.max_velocity(j) = scalar::from_double<S>(Robot::kVelocityLimit[static_cast<std::size_t>(j)]);
      }
      return p;
    }
    Status validate(FaultWord* faults = nullptr) const {
      const bool ok = control_detail::all_positive_finite(max_velocity);
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  PositionReference() { set_params(Params{}); }
  explicit PositionReference(const Params& params) { set_params(params); }
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    return contract::store_params(params_, param_bits_, params, faults);
  }
  void reset() {
    started_ = false;
    frozen_ = false;
  }
  // Hold the current reference (strategy 1, closed architecture). Idempotent.
  void freeze() {
    if (!frozen_) hold_ = q_ref_;
    frozen_ = true;
  }
  // Hold a given position instead (e.g. the measured q at detection): q_ref moves to it
  // rate-limited. Non-finite: ignored (returns kInvalidInput + kNonFiniteInput).
  Status freeze_at(const Vector& q_hold, FaultWord& faults) {
    const Status gate = contract::gate_finite(checks::all_finite(q_hold), faults);
    if (gate != Status::kOk) return gate;
    hold_ = q_hold;
    frozen_ = true;
    return Status::kOk;
  }
  void unfreeze() { frozen_ = false; }
  bool frozen() const { return frozen_; }

  Status compute(const Vector& q_d, S dt_s, Vector& q_ref, FaultWord& faults) {
    const Status gate = contract::gate_params_time_finite(param_bits_, dt_s, checks::all_finite(q_d), faults);
    if (gate != Status::kOk) return gate;
    if (!started_) {
      q_ref_ = q_d;
      hold_ = q_d;
      started_ = true;
    }
    const Vector target = frozen_ ? hold_ : q_d;
    Vector step = target - q_ref_;
    const Vector max_step = params_.max_velocity * dt_s;
    control_detail::clamp_symmetric(step, max_step);
    q_ref_ += step;
    q_ref = q_ref_;
    return Status::kOk;
  }
  const Vector& reference() const { return q_ref_; }

 private:
  Params params_;
  Vector q_ref_ = Vector::Zero(), hold_ = Vector::Zero();
  std::uint32_t param_bits_ = 0;
  bool started_ = false;
  bool frozen_ = false;
};

}  // namespace momenta
