// Momenta — EXACT gravity cancellation for arms with elastic joints (seed: "Exact gravity
// cancellation in robots with elastic joints"; A. De Luca, F. Flacco, IEEE CDC 2010).
// The quasi-static ḡ(θ) of elastic_gravity.h is exact only at rest; this law is exact along
// any motion, at the price of full state feedback.
//
// Model (the seed's, with link and motor viscous damping D_q, D_θ; K, B, D_θ diagonal):
//   (1)  M(q)q̈ + c(q, q̇) + g(q) + D_q q̇ + K(q − θ) = 0          link
//   (2)  B θ̈ + D_θ θ̇ + K(θ − q) = τ                                motor
// Goal: q(t) = q₀(t) for all t, q₀ the link motion of the SAME robot WITHOUT gravity under a
// control τ₀ (designed for the gravity-free robot), with τ = τ_g + τ₀.
// Derivation. Write θ = θ₀ + K⁻¹ g(q)                                            (3)
//   (1) becomes M q̈ + c + D_q q̇ + K(q − θ₀) = 0: the gravity-free link equation in θ₀.
//   (3) twice differentiated: θ̇ = θ̇₀ + K⁻¹ ġ, θ̈ = θ̈₀ + K⁻¹ g̈; into (2):
//   B θ̈₀ + D_θ θ̇₀ + K(θ₀ − q) = τ − g(q) − D_θ K⁻¹ ġ − B K⁻¹ g̈,
// the gravity-free motor equation in θ₀ with the input τ₀ when
//   (4)  τ_g = g(q) + D_θ K⁻¹ ġ(q) + B K⁻¹ g̈(q)
//   (5)  ġ = (∂g/∂q) q̇
//   (6)  g̈ = (∂g/∂q) q̈ + Σ_i (∂²g/∂q∂q_i) q̇ q̇_i,
//   (7)  q̈ = M⁻¹(q) (K(θ − q) − c(q, q̇) − g(q) − D_q q̇)    (from (1): no algebraic loop)
// and (θ₀, q) then obey exactly the gravity-free dynamics from the same initial state when
// θ₀(0) = θ(0) − K⁻¹ g(q(0)), θ̇₀(0) = θ̇(0) − K⁻¹ ġ(0). τ₀ must be computed on the
// gravity-free state: θ₀ = θ − K⁻¹ g(q), θ̇₀ = θ̇ − K⁻¹ ġ (compute() returns both).
// The generated model provides ∂g/∂q, ġ and the product term g2 = Σ_i (∂²g/∂q∂q_i) q̇ q̇_i
// (Robot::gravity_rate_terms, symbolic), so g̈ = G q̈ + g2.
//
// What the controller must measure or estimate ("it requires full state feedback"): link
// position q and velocity q̇, motor position θ (θ̇ for τ₀); q̈ by (7) from K(θ − q) (or from a
// joint torque sensor τ_J = K(θ − q)). An external torque τ_ext on the link is not in (7):
// during a contact q̈ by (7) misses M⁻¹τ_ext and the cancellation is exact for the free robot
// only (pass the measured q̈ instead, compute_with_acceleration). Exactness needs the model's
// g, M, c, K, B, D_θ, D_q to be the plant's; the plant's relative joint damping
// D(θ̇ − q̇) of sim/plant is not in (1)-(2) (it couples (3) dynamically): set it to zero
// for the identity.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/model_types.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class ElasticGravityCancellation {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector stiffness_Nm_per_rad = Vector::Zero();     // K_i > 0
    Vector motor_inertia_kgm2 = Vector::Zero();       // B_i > 0
    Vector motor_damping_Nms_per_rad = Vector::Zero();  // D_θ,i >= 0 (motor viscous friction)
    Vector link_damping_Nms_per_rad = Vector::Zero();   // D_q,i >= 0 (link viscous friction)
    // The generated model's kDrive stiffness / motor inertia (0 for the shipped rigid robots:
    // invalid until set), no damping.
    static Params from_model() {
      Params p;
      for (int j = 0; j < kDof; ++j) {
        p.stiffness_Nm_per_rad(j) = scalar::from_double<S>(Robot::kDrive[static_cast<std::size_t>(j)].stiffness);
        p.motor_inertia_kgm2(j) = scalar::from_double<S>(Robot::kDrive[static_cast<std::size_t>(j)].motor_inertia);
      }
      return p;
    }
    // kOk, or kInvalidParameter + kBadGain (K or B not > 0 and finite, a damping < 0).
    Status validate(FaultWord* faults = nullptr) const {
      const bool ok = checks::all_positive_finite(stiffness_Nm_per_rad) &&
                      checks::all_positive_finite(motor_inertia_kgm2) &&
                      checks::all_non_negative_finite(motor_damping_Nms_per_rad) &&
                      checks::all_non_negative_finite(link_damping_Nms_per_rad);
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  // What one evaluation gives: τ_g (4), the gravity-free motor state θ₀, θ̇₀ for τ₀, and the
  // intermediate ġ, g̈, q̈ (for logging and tests).
  struct Output {
    Vector tau_g = Vector::Zero();
    Vector theta0 = Vector::Zero();
    Vector theta0_dot = Vector::Zero();
    Vector g = Vector::Zero();
    Vector g_dot = Vector::Zero();
    Vector g_ddot = Vector::Zero();
    Vector q_ddot = Vector::Zero();
  };

  explicit ElasticGravityCancellation(const Params& params = Params{}) { set_params(params); }

  // kOk; kInvalidParameter + kBadGain when K or B is not > 0 and finite or a damping is
  // negative / not finite (stored either way; compute then fails with the same status).
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    status_ = contract::store_params(params_, param_bits_, params, faults);
    if (status_ == Status::kOk) inv_stiffness_ = params.stiffness_Nm_per_rad.cwiseInverse();
    return status_;
  }
  const Params& params() const { return params_; }

  // (4)-(7) at the state (q, q̇, θ, θ̇), q̈ from the link model (7).
  Status compute(const Vector& q, const Vector& qd, const Vector& theta, const Vector& theta_dot, Output& out,
                 FaultWord& faults) const {
    const Status s = check(q, qd, theta, theta_dot, faults);
    if (s != Status::kOk) return s;
    const Vector tau_link = params_.stiffness_Nm_per_rad.cwiseProduct(theta - q) - params_.link_damping_Nms_per_rad.cwiseProduct(qd);
    Robot::forward_dynamics(q, qd, tau_link, out.q_ddot);  // M⁻¹(τ − c − g), (7)
    finish(q, qd, theta, theta_dot, out);
    return Status::kOk;
  }

  // (4)-(6) with a measured / estimated link acceleration q̈ instead of (7).
  Status compute_with_acceleration(const Vector& q, const Vector& qd, const Vector& qdd, const Vector& theta,
                                   const Vector& theta_dot, Output& out, FaultWord& faults) const {
    const Status s = check(q, qd, theta, theta_dot, faults);
    if (s != Status::kOk) return s;
    if (contract::gate_finite(checks::all_finite(qdd), faults) != Status::kOk) return Status::kInvalidInput;
    out.q_ddot = qdd;
    finish(q, qd, theta, theta_dot, out);
    return Status::kOk;
  }

 private:
  Status check(const Vector& q, const Vector& qd, const Vector& theta, const Vector& theta_dot, FaultWord& faults) const {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return status_;
    if (contract::gate_finite(checks::all_finite(q) && checks::all_finite(qd) && checks::all_finite(theta) &&
                                  checks::all_finite(theta_dot),
                              faults) != Status::kOk)
      return Status::kInvalidInput;
    return Status::kOk;
  }

  void finish(const Vector& q, const Vector& qd, const Vector& theta, const Vector& theta_dot, Output& out) const {
    Matrix G;
    Vector g2;
    Robot::gravity_rate_terms(q, qd, G, out.g_dot, g2);  // (5) and the product term of (6)
    Robot::gravity_torque(q, out.g);
    out.g_ddot = G * out.q_ddot + g2;  // (6)
    out.tau_g = out.g + params_.motor_damping_Nms_per_rad.cwiseProduct(inv_stiffness_.cwiseProduct(out.g_dot)) +
                params_.motor_inertia_kgm2.cwiseProduct(inv_stiffness_.cwiseProduct(out.g_ddot));  // (4)
    out.theta0 = theta - inv_stiffness_.cwiseProduct(out.g);           // (3)
    out.theta0_dot = theta_dot - inv_stiffness_.cwiseProduct(out.g_dot);
  }

  Params params_;
  Vector inv_stiffness_ = Vector::Zero();
  Status status_ = Status::kInvalidParameter;
  std::uint32_t param_bits_ = fault::kBadGain;
};

}  // namespace momenta
