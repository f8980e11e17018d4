// Momenta — impedance-based reaction (seed: "further possible reaction strategies (rigid or
// elastic case) — based on impedance control"; "impose a generalized human-robot impedance
// behavior at the contact").
//
// After a detection the arm behaves as a joint-space impedance around a rest pose q_r,
//     M_d q̈ + D_d q̇ + K_d (q − q_r) = τ_K,                                     (1)
// with M_d, D_d, K_d diagonal, K_d > 0, D_d >= 0. The rest pose is the pose at detection,
// or a retracted one along the collision torque ("joint torque command in the same
// direction of the collision torque", seed "Robot reaction strategy"):
//     q_r = q_det + ρ ⊙ r_det,   ρ >= 0 [rad/Nm] (0: around the pose at detection).
// Two laws, chosen by M_d:
//   M_d = 0 (default): no inertia shaping, no residual in the loop:
//     τ = K_d (q_r − q) − D_d q̇ + g(q)                                            (2)
//     the closed loop is M q̈ + c + D_d q̇ + K_d (q − q_r) = τ_K: passive, and at rest
//     K_d (q − q_r) = τ_K, the spring's deflection q − q_r = K_d⁻¹ τ_K.
//   M_d > 0: the residual r ≈ τ_K (seed: r → τ_K for K_I → ∞) shapes the inertia,
//     τ = M M_d⁻¹ (K_d (q_r − q) − D_d q̇ + r) − r + c(q, q̇) + g(q)              (3)
//     which with r = τ_K gives exactly (1). M_d = (I + K_R)⁻¹-like small values give the
//     reflex's "lighter robot that can be easily pushed away" with a spring to return.
// Both give the same static deflection K_d⁻¹ τ_K (the identity the tests check).
// The torque is clamped to torque_limit_Nm (the drive's), like the other reactions.
//
// Bad input: invalid gains → kInvalidParameter + kBadGain; non-finite inputs → kInvalidInput
// + kNonFiniteInput; compute() before engage() → kNotInitialised.
#pragma once

#include <momenta/contract.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/reaction/strategies.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class ImpedanceReaction {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector stiffness = Vector::Zero();     // K_d [Nm/rad] > 0
    Vector damping = Vector::Zero();       // D_d [Nms/rad] >= 0
    Vector inertia = Vector::Zero();       // M_d [kg m²]: all 0 (law 2) or all > 0 (law 3)
    Vector retract_rad_per_Nm = Vector::Zero();  // ρ >= 0
    Vector torque_limit_Nm = control_detail::model_torque_limit<Robot, S>();
    bool shapes_inertia() const { return S(0) < inertia(0); }
    Status validate(FaultWord* faults = nullptr) const {
      bool ok = control_detail::all_positive_finite(stiffness) && control_detail::all_non_negative_finite(damping) &&
                control_detail::all_non_negative_finite(retract_rad_per_Nm) &&
                control_detail::all_positive_finite(torque_limit_Nm);
      ok = ok && (control_detail::all_positive_finite(inertia) || inertia.isZero());
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  explicit ImpedanceReaction(const Params& params = Params{}) { set_params(params); }
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    engaged_ = false;
    return contract::store_params(params_, param_bits_, params, faults);
  }
  const Params& params() const { return params_; }

  // q_r = q + ρ ⊙ r (the pose and residual at detection).
  Status engage(const Vector& q, const Vector& residual_Nm, FaultWord& faults) {
    if (contract::gate_finite(checks::all_finite(q) && checks::all_finite(residual_Nm), faults) != Status::kOk)
      return Status::kInvalidInput;
    rest_ = q + params_.retract_rad_per_Nm.cwiseProduct(residual_Nm);
    engaged_ = true;
    return Status::kOk;
  }
  void release() { engaged_ = false; }
  bool engaged() const { return engaged_; }
  const Vector& rest_position() const { return rest_; }

  // Law (2) or (3) (header), kTorque.
  Status compute(const Vector& q, const Vector& qd, const Vector& residual_Nm, Command<Robot, S>& out,
                 FaultWord& faults) const {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return Status::kInvalidParameter;
    if (contract::gate_initialised(engaged_, faults) != Status::kOk) return Status::kNotInitialised;
    if (contract::gate_finite(checks::all_finite(q) && checks::all_finite(qd) && checks::all_finite(residual_Nm),
                              faults) != Status::kOk)
      return Status::kInvalidInput;
    const Vector spring = params_.stiffness.cwiseProduct(rest_ - q) - params_.damping.cwiseProduct(qd);
    Vector tau;
    if (params_.shapes_inertia()) {
      Matrix M;
      Robot::mass_matrix(q, M);
      const Vector zero = Vector::Zero();
      Vector h;  // c(q, q̇) + g(q)
      Robot::inverse_dynamics(q, qd, zero, h);
      const Vector shaped = (spring + residual_Nm).cwiseQuotient(params_.inertia);
      tau = M * shaped - residual_Nm + h;
    } else {
      Robot::gravity_torque(q, tau);
      tau += spring;
    }
    control_detail::clamp_symmetric(tau, params_.torque_limit_Nm);
    out.kind = Command<Robot, S>::kTorque;
    out.value = tau;
    return Status::kOk;
  }

 private:
  Params params_;
  Vector rest_ = Vector::Zero();
  bool engaged_ = false;
  std::uint32_t param_bits_ = 0;
};

}  // namespace momenta
