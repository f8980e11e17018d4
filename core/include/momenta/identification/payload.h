// Momenta — payload identification on the last link and its compensation in the residual
// (seed: "Need for a good dynamic model …": "~10 small motions are sufficient to capture
// the mass and CoM of a payload (becoming part of dynamic parameters of the last link)";
// Gaz & De Luca, IROS 2017).
//
// Model. A payload of mass m with centre of mass c (in the frame of body b, normally the
// tip body) is, in a static pose q, held by the extra joint torque
//     y(q) = τ − g(q) = −J_pᵀ(q) m g₀,       J_p: linear Jacobian of the point c on body b
//          = −J_oᵀ g₀ · m + J_ωᵀ [g₀]× R_b · (m c)
// (J_o, J_ω: linear and angular rows of the Jacobian at the body origin, R_b its rotation,
// g₀ = Robot::kGravity) — linear in θ = (m, m c_x, m c_y, m c_z):  y = Y(q) θ,  Y: N x 4.
// The momentum residual of the model without payload sees exactly τ_K = −y in a static
// pose (add_residual_sample takes r and uses y = −r).
//
// Estimation: least squares over all samples, accumulated as the 4x4 normal equations
// (A = Σ YᵀY, b = Σ Yᵀy, Σ yᵀy), so memory is fixed whatever the number of samples; solved
// through the Jacobi eigen-decomposition of A (identification/symmetric_eigen.h). c = (m c)/m.
// Samples should come from poses that are static (|q̇_j| <= max_static_speed, enforced) and
// varied in the wrist orientation: with gravity alone, the component of m c along the
// gravity direction is only observable when the last body is tilted (poor excitation is
// reported, not hidden).
//
// Checks (estimate()):
//   fewer than min_samples samples       -> kNotInitialised + fault::kNotInitialised
//   λ_min(A)/λ_max(A) < min_excitation    -> kIllConditioned + fault::kIllConditioned +
//                                            fault::kEstimateRejected
//   m outside [min_mass, max_mass], ‖c‖ > max_com_distance, or the fit's RMS torque error
//   > max_fit_rms                         -> kIllConditioned + fault::kEstimateRejected
//   (the estimate is still reported, flagged, for diagnosis; it must not be applied)
//
// Compensation (PayloadCompensation): the payload's gravity as a known external joint
// torque, τ_known = J_pᵀ m g₀, to pass as the residual's known_tau_Nm input, so the model
// "no longer trips the detector". What is neglected, and when that is valid:
//   - the payload's inertial force −m a_p (a_p its CoM acceleration) and, since the payload
//     is treated as a point mass, its rotational inertia (I_c ω̇ + ω × I_c ω): the residual
//     then sees τ_K = −J_pᵀ m a_p − J_ωᵀ(…). This is small against the gravity term while
//     |a_p| << g₀ and the wrist's angular acceleration is moderate; the rule: a residual
//     error of m |a_p| ‖J_p‖ must stay below the contact threshold (e.g. 1 kg at 1 m/s²
//     gives ~1 N at the tip, ≈ 0.5–0.8 Nm on the first joints of a Panda);
//   - the overload with a reference acceleration (desired q̈_d of the trajectory) adds the
//     translational inertial term −m J_pᵀ (J_p q̈_d + J̇_p q̇): valid while the tracking error
//     in q̈ is small; the rotational inertia stays neglected (it is not identified).
#pragma once

#include <momenta/identification/payload_least_squares.h>

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/fixed_point.h>
#include <momenta/robot_types.h>
#include <momenta/symmetric_eigen.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class PayloadEstimator {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using Vector4 = Eigen::Matrix<S, 4, 1>;
  using Matrix4 = Eigen::Matrix<S, 4, 4>;
  using Regressor = Eigen::Matrix<S, kDof, 4>;

  struct Params {
    int body = Robot::kTipBody;                               // 0..kDof-1
    int min_samples = 10;                                     // >= 4
    S max_static_speed = scalar::from_double<S>(0.01);         // [rad/s] per joint, > 0
    S min_mass = scalar::from_double<S>(0.05);                 // [kg] >= 0
    S max_mass = scalar::from_double<S>(5.0);                  // [kg] > min_mass
    S max_com_distance = scalar::from_double<S>(0.3);          // [m] > 0
    S max_fit_rms = scalar::from_double<S>(0.3);               // [Nm] > 0
    S min_excitation = scalar::from_double<S>(1e-4);           // λ_min/λ_max of A, > 0
    // kOk or kInvalidParameter + fault::kBadThreshold.
    Status validate(FaultWord* faults = nullptr) const {
      bool ok = body >= 0 && body < kDof && min_samples >= 4;
      ok = ok && positive(max_static_speed) && scalar::isfinite(min_mass) && S(0) <= min_mass;
      ok = ok && scalar::isfinite(max_mass) && min_mass < max_mass;
      ok = ok && positive(max_com_distance) && positive(max_fit_rms) && positive(min_excitation);
      return contract::report(ok ? 0u : fault::kBadThreshold, faults);
    }

   private:
    static bool positive(S x) { return scalar::isfinite(x) && S(0) < x; }
  };

  struct Estimate {
    S mass = S(0);                     // [kg]
    Vector3 com = Vector3::Zero();     // [m], body frame of Params::body
    Vector4 theta = Vector4::Zero();   // (m, m c) as solved
    S excitation = S(0);               // λ_min/λ_max of the normal matrix
    S fit_rms = S(0);                  // [Nm] RMS of y − Yθ over all samples and joints
    int samples = 0;
    bool accepted = false;             // passed every check of estimate()
  };

  explicit PayloadEstimator(const Params& params = Params{}) { set_params(params); }

  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    const Status status = contract::store_params(params_, params_faults_, params, faults);
    reset();
    return status;
  }
  const Params& params() const { return params_; }

  // Drop all samples. Cannot fail.
  void reset() {
    normal_.reset();
    estimate_ = Estimate{};
  }

  // One static sample: torque_excess = τ − g(q) [Nm] (motor torque beyond the model's
  // gravity, averaged over the sample if you like). kOk, or: kInvalidParameter; NaN/Inf ->
  // kInvalidInput + kNonFiniteInput; moving (|q̇_j| > max_static_speed) -> kInvalidInput +
  // fault::kEstimateRejected (sample not used).
  Status add_static_sample(const Vector& q, const Vector& qd, const Vector& torque_excess,
                           FaultWord& faults) {
    Status status = Status::kOk;
    if (params_faults_ != 0u) {
      faults.set(params_faults_);
      status = Status::kInvalidParameter;
    }
    bool finite = true, moving = false;
    for (int j = 0; j < kDof; ++j) {
      finite = finite && scalar::isfinite(q(j)) && scalar::isfinite(qd(j)) && scalar::isfinite(torque_excess(j));
    }
    if (!finite) {
      faults.set(fault::kNonFiniteInput);
      if (status == Status::kOk) status = Status::kInvalidInput;
    } else {
      for (int j = 0; j < kDof; ++j) moving = moving || params_.max_static_speed < scalar::abs(qd(j));
      if (moving) {
        faults.set(fault::kEstimateRejected);
        if (status == Status::kOk) status = Status::kInvalidInput;
      }
    }
    if (status != Status::kOk) return status;
    Regressor Y;
    regressor(params_.body, q, Y);
    normal_.add(Y, torque_excess);
    return Status::kOk;
  }
  // The same from the momentum residual of the payload-free model: torque_excess = −r.
  Status add_residual_sample(const Vector& q, const Vector& qd, const Vector& r, FaultWord& faults) {
    return add_static_sample(q, qd, Vector(-r), faults);
  }

  // Solve and check (header comment). The estimate is stored in every case but
  // "accepted" only on kOk.
  Status estimate(FaultWord& faults) {
    if (contract::gate_params(params_faults_, faults) != Status::kOk) return Status::kInvalidParameter;
    Estimate e;
    e.samples = normal_.count;
    if (identification::too_few_samples(normal_.count, params_.min_samples, faults)) {
      estimate_ = e;
      return Status::kNotInitialised;
    }
    const identification::SymmetricEigen<S, 4> eig = identification::symmetric_eigen<S, 4>(normal_.A);
    const S lmin = eig.min_value(), lmax = eig.max_value();
    e.excitation = S(0) < lmax ? lmin / lmax : S(0);
    Vector4 c = eig.vectors.transpose() * normal_.b;
    for (int i = 0; i < 4; ++i) c(i) = S(0) < eig.values(i) ? c(i) / eig.values(i) : S(0);
    e.theta = eig.vectors * c;
    e.mass = e.theta(0);
    if (S(0) < e.mass) e.com = e.theta.template tail<3>() / e.mass;
    e.fit_rms = scalar::sqrt(normal_.residual_sum_of_squares(e.theta) / S(normal_.count * kDof));
    faults.set(fixed_point::take_saturation_fault_for<S>());
    estimate_ = e;
    const Status verdict = identification::judge_estimate(
        e.excitation, params_.min_excitation, identification::plausible_payload(params_, e.mass, e.com, e.fit_rms),
        faults);
    estimate_.accepted = verdict == Status::kOk;
    return verdict;
  }

  const Estimate& last_estimate() const { return estimate_; }
  int samples() const { return normal_.count; }

  // Y(q) of the header comment (N x 4) for body `body`. Cannot fail for a valid body.
  static void regressor(int body, const Vector& q, Regressor& Y) {
    typename Robot::template Jacobian<S> J;
    const Vector3 origin = Vector3::Zero();
    Robot::point_jacobian(body, origin, q, J);
    typename Robot::template BodyPoses<S> poses;
    Robot::forward_kinematics(q, poses);
    const Eigen::Matrix<S, 3, 3>& R = poses[static_cast<std::size_t>(body)].R;
    const Vector3 g0 = gravity();
    Eigen::Matrix<S, 3, 3> g_cross;
    g_cross << S(0), -g0(2), g0(1), g0(2), S(0), -g0(0), -g0(1), g0(0), S(0);
    Y.col(0).noalias() = -(J.template topRows<3>().transpose() * g0);
    const Eigen::Matrix<S, 3, 3> GR = g_cross * R;
    Y.template rightCols<3>().noalias() = J.template bottomRows<3>().transpose() * GR;
  }

  static Vector3 gravity() {
    return Vector3(scalar::from_double<S>(Robot::kGravity[0]), scalar::from_double<S>(Robot::kGravity[1]),
                   scalar::from_double<S>(Robot::kGravity[2]));
  }

 private:
  Params params_;
  std::uint32_t params_faults_ = 0;
  identification::NormalEquations<4, S> normal_;  // A = Σ YᵀY, b = Σ Yᵀy, Σ yᵀy
  Estimate estimate_;
};

// The payload's effect as a known external joint torque for the residual (header comment).
template <class Robot, class S = double>
class PayloadCompensation {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  using Vector3 = Eigen::Matrix<S, 3, 1>;

  // No payload: every torque is zero.
  PayloadCompensation() = default;

  // mass >= 0 [kg], com [m] in body `body`'s frame. kOk, or kInvalidParameter +
  // fault::kBadThreshold (non-finite, negative mass, body out of range): then the
  // compensation is disabled (zero torques).
  Status set(S mass, const Vector3& com, int body, FaultWord& faults) {
    bool ok = scalar::isfinite(mass) && !(mass < S(0)) && body >= 0 && body < kDof;
    for (int i = 0; i < 3; ++i) ok = ok && scalar::isfinite(com(i));
    if (!ok) {
      faults.set(fault::kBadThreshold);
      mass_ = S(0);
      com_.setZero();
      body_ = -1;
      return Status::kInvalidParameter;
    }
    mass_ = mass;
    com_ = com;
    body_ = body;
    return Status::kOk;
  }
  // From an accepted estimate; a non-accepted one is refused (kIllConditioned +
  // fault::kEstimateRejected, compensation unchanged).
  Status set(const typename PayloadEstimator<Robot, S>::Estimate& e, int body, FaultWord& faults) {
    if (!e.accepted) {
      faults.set(fault::kEstimateRejected);
      return Status::kIllConditioned;
    }
    return set(e.mass, e.com, body, faults);
  }

  // Gravity only: τ_known = J_pᵀ m g₀. Cannot fail.
  void known_torque(const Vector& q, Vector& tau_known_Nm) const {
    if (body_ < 0) {
      tau_known_Nm.setZero();
      return;
    }
    typename Robot::template Jacobian<S> J;
    Robot::point_jacobian(body_, com_, q, J);
    tau_known_Nm.noalias() = J.template topRows<3>().transpose() * (PayloadEstimator<Robot, S>::gravity() * mass_);
  }
  // Gravity and the translational inertial force at a reference acceleration:
  // τ_known = J_pᵀ m (g₀ − J_p q̈_ref − J̇_p q̇). Cannot fail.
  void known_torque(const Vector& q, const Vector& qd, const Vector& qdd_ref, Vector& tau_known_Nm) const {
    if (body_ < 0) {
      tau_known_Nm.setZero();
      return;
    }
    typename Robot::template Jacobian<S> J;
    typename Robot::template Vector6<S> Jdot_qd;
    Robot::point_jacobian(body_, com_, q, J);
    Robot::point_jacobian_dot_qd(body_, com_, q, qd, Jdot_qd);
    const Vector3 a = J.template topRows<3>() * qdd_ref + Jdot_qd.template head<3>();
    tau_known_Nm.noalias() =
        J.template topRows<3>().transpose() * ((PayloadEstimator<Robot, S>::gravity() - a) * mass_);
  }
  // The extra motor torque the payload needs when static (gravity compensation): −J_pᵀ m g₀.
  void holding_torque(const Vector& q, Vector& tau_Nm) const {
    known_torque(q, tau_Nm);
    tau_Nm = -tau_Nm;
  }

  S mass() const { return mass_; }
  const Vector3& com() const { return com_; }
  int body() const { return body_; }

 private:
  S mass_ = S(0);
  Vector3 com_ = Vector3::Zero();
  int body_ = -1;
};

}  // namespace momenta
