// Momenta — Cartesian impedance control of the tip, with gravity compensation and an
// optional null-space posture (seed: "Dynamic redundancy resolution", "Dynamically
// consistent solution"; the reaction strategies' "based on impedance control").
//
//   e = [ p_d − p ; e_o ],  e_o = ½ Σ_c R_c × R_d,c   (c = columns; = sin(angle)·axis, so
//                                                       e_o ≈ rotation vector for small errors)
//   F = K_x e − D_x J q̇                                (6D wrench at the tip, root frame)
//   τ = Jᵀ F + g(q) + N τ₀,   τ₀ = K_n(q_n − q) − D_n q̇,  N = I − Jᵀ Λ J M⁻¹
//
// Static behaviour: with an external tip wrench F_ext at rest, Jᵀ(K_x e + F_ext) + N τ₀ = 0;
// multiplying by J M⁻¹ removes the null-space term (J M⁻¹ N = 0), so when J M⁻¹ Jᵀ is
// invertible K_x e = −F_ext exactly: the tip is displaced by x − x_d = K_x⁻¹ F_ext, a spring
// of stiffness K_x whatever the posture torque (dynamically consistent projection,
// control/null_space.h). Without the null-space term a redundant arm's self-motion is
// undamped only by D_x's task part: enable the posture on 7R arms.
//
// Per cycle: tip pose + Jacobian, gravity, and with the posture M, LDLᵀ(M), 6×6 LDLᵀ.
#pragma once

#include <momenta/control/joint_controllers.h>
#include <momenta/control/null_space.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class CartesianImpedance {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  using Vector3 = typename Robot::template Vector3<S>;
  using Vector6 = typename Robot::template Vector6<S>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  using Jacobian = typename Robot::template Jacobian<S>;

  struct Params {
    Vector6 stiffness = Vector6::Zero();  // K_x diagonal: [N/m]x3, [Nm/rad]x3, > 0
    Vector6 damping = Vector6::Zero();    // D_x diagonal: [Ns/m]x3, [Nms/rad]x3, >= 0
    bool use_null_space_posture = false;
    Vector posture = Vector::Zero();              // q_n
    Vector null_stiffness = Vector::Zero();       // K_n >= 0 [Nm/rad]
    Vector null_damping = Vector::Zero();         // D_n >= 0 [Nms/rad]
    S projection_damping = S(0);                  // λ >= 0 (null_space.h)
    S min_pivot = scalar::from_double<S>(1e-9);   // > 0
    Vector torque_limit_Nm = control_detail::model_torque_limit<Robot, S>();

    static Params uniform(S translational_stiffness, S rotational_stiffness, S translational_damping,
                          S rotational_damping) {
      Params p;
      p.stiffness << translational_stiffness, translational_stiffness, translational_stiffness, rotational_stiffness,
          rotational_stiffness, rotational_stiffness;
      p.damping << translational_damping, translational_damping, translational_damping, rotational_damping,
          rotational_damping, rotational_damping;
      return p;
    }
    // kOk or kInvalidParameter with kBadGain.
    Status validate(FaultWord* faults = nullptr) const {
      bool ok = control_detail::all_positive_finite(stiffness) && control_detail::all_non_negative_finite(damping) &&
                control_detail::all_positive_finite(torque_limit_Nm) && checks::non_negative_finite(projection_damping) &&
                checks::positive_finite(min_pivot);
      if (use_null_space_posture) {
        ok = ok && checks::all_finite(posture) && control_detail::all_non_negative_finite(null_stiffness) &&
             control_detail::all_non_negative_finite(null_damping);
      }
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  explicit CartesianImpedance(const Params& params = Params{}) { set_params(params); }
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    return contract::store_params(params_, param_bits_, params, faults);
  }
  const Params& params() const { return params_; }

  // Tip pose error e (header) of the pose (p, R) against (p_d, R_d). Cannot fail.
  static Vector6 pose_error(const Vector3& p, const Matrix3& R, const Vector3& p_d, const Matrix3& R_d) {
    Vector6 e;
    e.template head<3>() = p_d - p;
    Vector3 eo = Vector3::Zero();
    for (int c = 0; c < 3; ++c) eo += Vector3(R.col(c)).cross(Vector3(R_d.col(c)));
    e.template tail<3>() = scalar::from_double<S>(0.5) * eo;
    return e;
  }

  // τ for the desired tip pose (p_d, R_d) (root frame) and desired tip twist v_d (linear,
  // angular; zero for regulation). kOk, kInvalidParameter, kInvalidInput, or
  // kIllConditioned from the projection (then τ is written WITHOUT the posture term, so the
  // task still holds; fault::kIllConditioned set).
  Status compute(const Vector& q, const Vector& qd, const Vector3& p_d, const Matrix3& R_d, const Vector6& v_d,
                 Vector& tau_Nm, FaultWord& faults) {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return Status::kInvalidParameter;
    bool finite = checks::all_finite(q) && checks::all_finite(qd) && checks::all_finite(p_d) && checks::all_finite(v_d);
    for (int c = 0; c < 3; ++c) finite = checks::all_finite(Vector3(R_d.col(c))) && finite;
    if (contract::gate_finite(finite, faults) != Status::kOk) return Status::kInvalidInput;
    typename Robot::template Pose<S> tip;
    Jacobian J;
    Robot::tip_pose_and_jacobian(q, tip, J);
    error_ = pose_error(tip.p, tip.R, p_d, R_d);
    const Vector6 twist_error = v_d - J * qd;
    wrench_ = params_.stiffness.cwiseProduct(error_) + params_.damping.cwiseProduct(twist_error);
    Vector g;
    Robot::gravity_torque(q, g);
    tau_Nm = J.transpose() * wrench_ + g;
    Status status = Status::kOk;
    if (params_.use_null_space_posture) {
      const Status projection = projection_.compute(q, J, task_rows::kFull, params_.projection_damping,
                                                    params_.min_pivot, faults);
      if (projection == Status::kOk) {
        const Vector tau0 =
            params_.null_stiffness.cwiseProduct(params_.posture - q) - params_.null_damping.cwiseProduct(qd);
        tau_Nm += projection_.projector * tau0;
      } else {
        status = projection;
      }
    }
    saturated_ = control_detail::clamp_symmetric(tau_Nm, params_.torque_limit_Nm);
    return status;
  }
  // e and F = K_x e + D_x(v_d − J q̇) of the last compute().
  const Vector6& pose_error() const { return error_; }
  const Vector6& wrench() const { return wrench_; }
  std::uint32_t saturated_joints() const { return saturated_; }

 private:
  Params params_;
  DynamicallyConsistentProjection<Robot, S> projection_;
  Vector6 error_ = Vector6::Zero(), wrench_ = Vector6::Zero();
  std::uint32_t param_bits_ = 0;
  std::uint32_t saturated_ = 0;
};

}  // namespace momenta
