// Momenta — signal-based collision detection on motor currents for closed control
// architectures (seed slides "pHRI in closed control architectures KUKA KR5 Sixx R650":
// "high-pass filtering of motor currents (a signal-based detection...)", "with both
// high-pass and low-pass filtering of motor currents", "time-varying thresholds based on
// the desired trajectory"; M. Geravand, F. Flacco, A. De Luca, ICRA 2013). No torque
// command and no dynamic model are needed: only motor currents, the desired trajectory
// and (optionally) a nominal current for it.
//
// Per joint i, with d = i_m - i_nom (i_nom: the current expected without contact, e.g.
// from an identified model on the desired trajectory, or 0), two first-order channels:
//   low-pass  (intentional contacts, slow):  l  = w_L / (s + w_L) d
//   high-pass (collisions, fast):            h  = s / (s + w_H) d = d - w_H / (s + w_H) d
// discretised exactly for d held over a sample (ZOH): x_k = a x_{k-1} + (1 - a) d_k,
// a = exp(-w h), and h_k = d_k - x_k (equivalently h_k = a (h_{k-1} + d_k - d_{k-1})).
// A sharp collision makes h jump; a slow push (a hand guiding the robot) leaves h small
// (a ramp of slope m gives h -> m / w_H) while l follows it.
//
// Thresholds vary along the desired trajectory, because following it changes the current
// too (inertial, Coriolis and friction terms, more so when i_nom is only a gravity model):
//   eps_collision,i(t) = c0_i + sum_j Cv_ij |qd_d,j(t)| + sum_j Ca_ij |qdd_d,j(t)|  (on |h_i|)
//   eps_contact,i(t)   = p0_i + sum_j Pv_ij |qd_d,j(t)| + sum_j Pa_ij |qdd_d,j(t)|  (on |l_i|)
// The coefficient matrices allow the coupling of a joint's current to the other joints'
// motion (M_ij qdd_j); diagonal ones give the per-joint form base + k |qdd_d,i| + k |qd_d,i|.
// A natural choice is Pa_ij ~ margin * |M_ij| / k_t,i (inertial current bound) and a
// fraction of it for the high-pass channel, which sees only its changes.
// Classification (collisions take precedence, and stay latched while the contact lasts):
//   kCollision          some |h_i| >= eps_collision,i; latched until every |h_i| and
//                       every |l_i| has been below its threshold for collision_hold_s
//                       (a collision followed by a clamping force stays a collision, it
//                       does not turn "intentional" while the low-pass channel catches up)
//   kIntentionalContact otherwise, some |l_i| >= eps_contact,i
//   kNone               otherwise
// Works with signed currents or with their absolute values (the KR5 gives |i|): a collision
// is a fast change of either.
//
// Failures (outputs held; fault bits only ever set in the caller's FaultWord):
//   parameters invalid          kInvalidParameter; kBadGain (cutoffs) / kBadThreshold
//   dt_s <= 0 or not finite     kInvalidInput;     kBadSampleTime
//   NaN/Inf in any input        kInvalidInput;     kNonFiniteInput
//   |i_m,i| > max_current_A,i   kInvalidInput;     kSensorRange
// The first accepted update after construction/reset() anchors both filters at d (no kick).
#pragma once

#include <cstdint>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here

#include <momenta/estimation/input_checks.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

namespace momenta {

enum class ContactClass : std::uint8_t { kNone = 0, kIntentionalContact = 1, kCollision = 2 };

template <class Robot, class S = double>
class CurrentSignalDetector {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  static_assert(kDof <= 32, "joint masks are 32 bits");

  struct Params {
    Vector high_pass_cutoff_rad_s = Vector::Zero();  // w_H, > 0
    Vector low_pass_cutoff_rad_s = Vector::Zero();   // w_L, > 0
    Vector collision_base_A = Vector::Zero();        // c0 > 0
    Matrix collision_per_velocity_A_s_rad = Matrix::Zero();       // Cv >= 0
    Matrix collision_per_acceleration_A_s2_rad = Matrix::Zero();  // Ca >= 0
    Vector contact_base_A = Vector::Zero();          // p0 > 0
    Matrix contact_per_velocity_A_s_rad = Matrix::Zero();         // Pv >= 0
    Matrix contact_per_acceleration_A_s2_rad = Matrix::Zero();    // Pa >= 0
    Vector max_current_A = Vector::Zero();           // sensor range, > 0
    S collision_hold_s = scalar::from_double<S>(0.2);  // quiet time that ends a collision, >= 0

    Status validate(FaultWord* faults = nullptr) const {
      using checks::all_non_negative_finite;
      using checks::all_positive_finite;
      std::uint32_t bits = 0u;
      if (!all_positive_finite(high_pass_cutoff_rad_s) || !all_positive_finite(low_pass_cutoff_rad_s)) {
        bits |= fault::kBadGain;
      }
      if (!all_positive_finite(collision_base_A) || !all_positive_finite(contact_base_A) ||
          !all_positive_finite(max_current_A) || !all_non_negative_finite(collision_per_velocity_A_s_rad) ||
          !all_non_negative_finite(collision_per_acceleration_A_s2_rad) ||
          !all_non_negative_finite(contact_per_velocity_A_s_rad) ||
          !all_non_negative_finite(contact_per_acceleration_A_s2_rad) || !checks::non_negative_finite(collision_hold_s)) {
        bits |= fault::kBadThreshold;
      }
      return contract::report(bits, faults);
    }
  };

  CurrentSignalDetector() { set_params(Params{}); }
  explicit CurrentSignalDetector(const Params& p) { set_params(p); }
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    const Status st = contract::store_params(params_, params_faults_, p, faults);
    anchored_ = false;
    return st;
  }
  void reset() {
    anchored_ = false;
    latched_ = false;
    quiet_s_ = S(0);
    high_.setZero();
    low_.setZero();
    collision_mask_ = contact_mask_ = 0u;
    class_ = ContactClass::kNone;
  }

  // i_A: motor currents now; i_nominal_A: expected currents (or zero); qd_d, qdd_d: the
  // desired joint velocity and acceleration now (the reference the controller follows).
  Status update(const Vector& i_A, const Vector& i_nominal_A, const Vector& qd_d, const Vector& qdd_d,
                S dt_s, FaultWord& faults) {
    using estimation::detail::all_finite;
    const Status gate = contract::gate_params_time_finite(
        params_faults_, dt_s, all_finite(i_A) && all_finite(i_nominal_A) && all_finite(qd_d) && all_finite(qdd_d),
        faults);
    if (gate != Status::kOk) return gate;
    bool outside = false;
    for (int i = 0; i < Robot::kDof; ++i) outside = params_.max_current_A(i) < scalar::abs(i_A(i)) || outside;
    if (outside) {
      faults.set(fault::kSensorRange);
      return Status::kInvalidInput;
    }
    const S one = scalar::from_double<S>(1.0);
    const Vector speed = qd_d.cwiseAbs();
    const Vector accel = qdd_d.cwiseAbs();
    collision_threshold_ = params_.collision_base_A + params_.collision_per_velocity_A_s_rad * speed +
                           params_.collision_per_acceleration_A_s2_rad * accel;
    contact_threshold_ = params_.contact_base_A + params_.contact_per_velocity_A_s_rad * speed +
                         params_.contact_per_acceleration_A_s2_rad * accel;
    for (int i = 0; i < Robot::kDof; ++i) {
      const S d = i_A(i) - i_nominal_A(i);
      if (!anchored_) {
        high_state_(i) = d;
        low_(i) = d;
      } else {
        const S a_h = scalar::exp(-(params_.high_pass_cutoff_rad_s(i) * dt_s));
        const S a_l = scalar::exp(-(params_.low_pass_cutoff_rad_s(i) * dt_s));
        high_state_(i) = a_h * high_state_(i) + (one - a_h) * d;
        low_(i) = a_l * low_(i) + (one - a_l) * d;
      }
      high_(i) = d - high_state_(i);
    }
    anchored_ = true;
    collision_mask_ = estimation::detail::exceed_mask(high_, collision_threshold_);
    contact_mask_ = estimation::detail::exceed_mask(low_, contact_threshold_);
    const bool quiet = collision_mask_ == 0u && contact_mask_ == 0u;
    quiet_s_ = quiet ? quiet_s_ + dt_s : S(0);
    latched_ = collision_mask_ != 0u || (latched_ && quiet_s_ < params_.collision_hold_s);
    class_ = latched_ ? ContactClass::kCollision
                      : (contact_mask_ != 0u ? ContactClass::kIntentionalContact : ContactClass::kNone);
    return Status::kOk;
  }

  const Vector& high_pass() const { return high_; }  // h [A]
  const Vector& low_pass() const { return low_; }    // l [A]
  const Vector& collision_threshold() const { return collision_threshold_; }
  const Vector& contact_threshold() const { return contact_threshold_; }
  std::uint32_t collision_joints() const { return collision_mask_; }  // |h_i| >= eps_collision,i
  std::uint32_t contact_joints() const { return contact_mask_; }      // |l_i| >= eps_contact,i
  ContactClass classification() const { return class_; }

 private:
  Params params_{};
  std::uint32_t params_faults_ = 0u;
  bool anchored_ = false;
  bool latched_ = false;
  S quiet_s_ = S(0);
  Vector high_state_ = Vector::Zero();  // the low-pass of d inside the high-pass channel
  Vector high_ = Vector::Zero(), low_ = Vector::Zero();
  Vector collision_threshold_ = Vector::Zero(), contact_threshold_ = Vector::Zero();
  std::uint32_t collision_mask_ = 0u, contact_mask_ = 0u;
  ContactClass class_ = ContactClass::kNone;
};

}  // namespace momenta
