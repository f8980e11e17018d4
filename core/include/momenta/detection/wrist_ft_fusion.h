// Momenta — wrist force/torque sensor fused with a residual (seed slide after "Experiments
// with LWR-III": "include the F/T measures in the expression of the residual: J_EE^T(q) F_m;
// may be used to distinguish intentional contacts vs. unexpected collisions ... but only at
// the end-effector level!").
//
// The momentum residual estimates the total external joint torque (seed: r -> tau_K). A
// contact at the end effector, measured by the wrist sensor as F_m, contributes
//   tau_EE = J_EE^T(q) F_m        (J_EE = generated tip_jacobian, linear rows first)
// so r - tau_EE is what the rest of the robot feels. Two ways to remove it:
//   kCompensated   feed known_external_torque() into the residual as its known external
//                  torque (MomentumResidual::update(..., known_tau_Nm, ...)); its output
//                  then is r_link directly. Exact: the residual treats tau_EE like tau.
//   kUncompensated pass an ordinary residual; this class subtracts tau_EE filtered by the
//                  residual's own first-order dynamics K_I/(s + K_I), discretised as the
//                  residual discretises a sampled known torque (exact ZOH step, trapezoid
//                  of the samples): y_k = a y_{k-1} + (1 - a)(tau_k + tau_{k-1})/2,
//                  a = exp(-K_I h). Matches to O(h^2); needs the residual's gains.
// Classification (per cycle, from the compensated residual r_link and F_m):
//   end-effector contact: |f_m| >= force_threshold or |m_m| >= moment_threshold
//   collision elsewhere:  some |r_link,i| >= residual_threshold_i
//   -> kNone, kEndEffectorContact, kCollisionElsewhere, kBoth.
// An intentional push on the tool then gives kEndEffectorContact and leaves the link
// residuals quiet; a collision on a link gives kCollisionElsewhere (the sensor reads
// nothing); a collision on the tool itself is, by design, an end-effector contact — the
// seed's "only at the end-effector level".
//
// Wrench convention: F_m = (f, m) is the wrench the environment applies ON the robot at
// the tip frame origin, expressed in the root frame (WrenchFrame::kRoot) or in the tip
// frame (kTip; rotated to the root frame with the tip pose). A sensor that reports the
// wrench the robot applies on the environment must be negated by the caller; tool gravity
// and inertia beyond the sensor must be compensated upstream.
//
// Per cycle: update(q, F_m, dt) (then feed known_external_torque() to the residual), then
// classify(residual). Failures (outputs held; bits only ever set in the caller's word):
//   parameters invalid             kInvalidParameter; kBadThreshold / kBadGain
//   dt_s <= 0 or not finite        kInvalidInput;     kBadSampleTime
//   NaN/Inf in q, F_m or residual  kInvalidInput;     kNonFiniteInput
//   |f_m| or |m_m| beyond the sensor range  kInvalidInput; kSensorRange
//   classify() before an accepted update()  kNotInitialised; kNotInitialised
#pragma once

#include <cstdint>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here

#include <momenta/estimation/input_checks.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

namespace momenta {

enum class WrenchFrame : std::uint8_t { kRoot = 0, kTip = 1 };
enum class ResidualInput : std::uint8_t { kCompensated = 0, kUncompensated = 1 };
enum class ContactLocation : std::uint8_t {
  kNone = 0,
  kEndEffectorContact = 1,
  kCollisionElsewhere = 2,
  kBoth = 3,
};

template <class Robot, class S = double>
class WristFtFusion {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  static_assert(kDof <= 32, "joint masks are 32 bits");
  using Wrench = typename Robot::template Vector6<S>;

  struct Params {
    WrenchFrame frame = WrenchFrame::kRoot;
    ResidualInput residual_input = ResidualInput::kCompensated;
    Vector residual_threshold_Nm = Vector::Zero();  // > 0
    S force_threshold_N = S(0);                     // > 0
    S moment_threshold_Nm = S(0);                   // > 0
    S max_force_N = S(0);                           // sensor range, > force_threshold
    S max_moment_Nm = S(0);                         // sensor range, > moment_threshold
    Vector residual_gain_per_s = Vector::Zero();    // K_I of the residual (kUncompensated), > 0

    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0u;
      bool thresholds_ok = checks::all_positive_finite(residual_threshold_Nm);
      thresholds_ok = ordered(force_threshold_N, max_force_N) && thresholds_ok;
      thresholds_ok = ordered(moment_threshold_Nm, max_moment_Nm) && thresholds_ok;
      if (!thresholds_ok) bits |= fault::kBadThreshold;
      if (residual_input == ResidualInput::kUncompensated && !checks::all_positive_finite(residual_gain_per_s)) {
        bits |= fault::kBadGain;
      }
      return contract::report(bits, faults);
    }

   private:
    static bool ordered(S threshold, S range) {
      return scalar::isfinite(threshold) && scalar::isfinite(range) && S(0) < threshold && threshold < range;
    }
  };

  WristFtFusion() { set_params(Params{}); }
  explicit WristFtFusion(const Params& p) { set_params(p); }
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    const Status st = contract::store_params(params_, params_faults_, p, faults);
    return st;
  }
  void reset() {
    anchored_ = false;
    tau_ee_.setZero();
    tau_ee_filtered_.setZero();
    residual_link_.setZero();
    ee_contact_ = false;
    mask_ = 0u;
    location_ = ContactLocation::kNone;
  }

  // tau_EE = J_EE^T(q) F_m (and its residual-matched filtered copy).
  Status update(const Vector& q, const Wrench& wrench_m, S dt_s, FaultWord& faults) {
    using estimation::detail::all_finite;
    const Status gate =
        contract::gate_params_time_finite(params_faults_, dt_s, all_finite(q) && all_finite(wrench_m), faults);
    if (gate != Status::kOk) return gate;
    const S f_sq = wrench_m.template head<3>().squaredNorm();
    const S m_sq = wrench_m.template tail<3>().squaredNorm();
    if (params_.max_force_N * params_.max_force_N < f_sq ||
        params_.max_moment_Nm * params_.max_moment_Nm < m_sq) {
      faults.set(fault::kSensorRange);
      return Status::kInvalidInput;
    }
    typename Robot::template Pose<S> tip;
    typename Robot::template Jacobian<S> J;
    Robot::tip_pose_and_jacobian(q, tip, J);
    Wrench w_root = wrench_m;
    if (params_.frame == WrenchFrame::kTip) {
      w_root.template head<3>() = tip.R * wrench_m.template head<3>();
      w_root.template tail<3>() = tip.R * wrench_m.template tail<3>();
    }
    const Vector tau_now = J.transpose() * w_root;
    if (!anchored_ || params_.residual_input == ResidualInput::kCompensated) {
      tau_ee_filtered_.setZero();
    } else {
      const S half = scalar::from_double<S>(0.5);
      const S one = scalar::from_double<S>(1.0);
      for (int i = 0; i < Robot::kDof; ++i) {
        const S a = scalar::exp(-(params_.residual_gain_per_s(i) * dt_s));
        tau_ee_filtered_(i) = a * tau_ee_filtered_(i) + (one - a) * half * (tau_now(i) + tau_ee_(i));
      }
    }
    tau_ee_ = tau_now;
    ee_contact_ = !(f_sq < params_.force_threshold_N * params_.force_threshold_N) ||
                  !(m_sq < params_.moment_threshold_Nm * params_.moment_threshold_Nm);
    anchored_ = true;
    return Status::kOk;
  }

  // The torque to give the momentum residual as known external torque (kCompensated).
  const Vector& known_external_torque() const { return tau_ee_; }

  // residual: the compensated residual (kCompensated) or an ordinary one (kUncompensated).
  Status classify(const Vector& residual_Nm, FaultWord& faults) {
    if (contract::gate_params(params_faults_, faults) != Status::kOk) return Status::kInvalidParameter;
    if (!anchored_) {
      faults.set(fault::kNotInitialised);
      return Status::kNotInitialised;
    }
    if (contract::gate_finite(estimation::detail::all_finite(residual_Nm), faults) != Status::kOk)
      return Status::kInvalidInput;
    residual_link_ = residual_Nm - tau_ee_filtered_;  // filtered part is zero when compensated
    mask_ = estimation::detail::exceed_mask(residual_link_, params_.residual_threshold_Nm);
    const bool elsewhere = mask_ != 0u;
    location_ = ee_contact_ ? (elsewhere ? ContactLocation::kBoth : ContactLocation::kEndEffectorContact)
                            : (elsewhere ? ContactLocation::kCollisionElsewhere : ContactLocation::kNone);
    return Status::kOk;
  }

  const Vector& link_residual() const { return residual_link_; }  // r with the EE contact removed
  std::uint32_t link_joints() const { return mask_; }             // joints over threshold
  bool end_effector_contact() const { return ee_contact_; }
  ContactLocation location() const { return location_; }

 private:
  Params params_{};
  std::uint32_t params_faults_ = 0u;
  bool anchored_ = false;
  Vector tau_ee_ = Vector::Zero(), tau_ee_filtered_ = Vector::Zero();
  Vector residual_link_ = Vector::Zero();
  bool ee_contact_ = false;
  std::uint32_t mask_ = 0u;
  ContactLocation location_ = ContactLocation::kNone;
};

}  // namespace momenta
