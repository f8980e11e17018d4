// Momenta — the collision detectors of industrial controllers (seed slide "Collision
// detection in industrial robots"): detection only, no isolation; each flags joint i when
// its monitored signal reaches the threshold eps_i ("for at least one joint i").
//
//   TorqueVariationDetector     |tau_i(t_k) - tau_i(t_{k-1})| >= eps_i
//   NominalTorqueDetector       |tau_i - tau_d,i| >= eps_i,
//                               tau_d = M(q_d) qdd_d + S(q_d, qd_d) qd_d + g(q_d) + f(qd_d)
//   ModelTorqueDetector         |tau_i - tau_N,i| >= eps_i,  qdd_N = d/dt qd (numerical),
//                               tau_N = M(q) qdd_N + S(q, qd) qd + g(q) + f(qd)
//   ParallelSimulationDetector  qdd_C = M^-1(q) [tau - S(q, qd) qd - g(q) - f(qd)],
//                               |qd_i - qd_C,i| >= eps_qd,i  or  |q_i - q_C,i| >= eps_q,i
//
// Their weaknesses (seed: "sensitive to the actual control law and reference trajectory",
// "require noisy acceleration estimates or on-line inversion of the robot inertia
// matrix"), shown in tests/core/estimation/test_industrial_baselines.cpp:
//   - torque variation trips on any fast change of the command (a reference step) and
//     misses slowly rising contact forces;
//   - the nominal torque sees every tracking error as a collision (tau - tau_d contains the
//     feedback part of the control law);
//   - the model torque differentiates a velocity estimate: its noise floor is the encoder
//     resolution / h^2 scaled by M, unless filtered (which delays detection);
//   - the parallel simulation integrates model errors (unmodelled friction, payload): it
//     drifts and must be re-synchronised to the measurement every resync_period_s, and a
//     collision that started just before a re-synchronisation is partly forgotten.
//
// Timing: tau is the torque applied over the interval that ends at this update (ZOH), as
// for the residuals and the velocity observer. Thresholds are per joint, > 0.
// Failures (outputs held, fault bits only ever set in the caller's FaultWord):
//   parameters invalid              kInvalidParameter; kBadThreshold / kBadGain
//   dt_s <= 0 or not finite         kInvalidInput;     kBadSampleTime
//   NaN/Inf in any input            kInvalidInput;     kNonFiniteInput
//   |q_k - q_{k-1}| > max_joint_speed * dt   kInvalidInput; kPositionJump
// The first accepted update after construction/reset() anchors the memory (differences,
// simulation state) at that sample and flags nothing.
#pragma once

#include <cstdint>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here

#include <momenta/estimation/drive_friction.h>
#include <momenta/estimation/input_checks.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

namespace momenta {

namespace baseline_detail {

// kBadGain when the drive friction model is asked for and the robot has no valid data.
template <class Robot, class S>
std::uint32_t friction_data_bits(FrictionCompensation mode) {
  return mode == FrictionCompensation::kDriveModel && !estimation::DriveFriction<Robot, S>::kParametersValid
             ? fault::kBadGain
             : 0u;
}

template <class Robot, class S>
void friction_torque(FrictionCompensation mode, const typename Robot::template Vector<S>& qd,
                     typename Robot::template Vector<S>& tau_F) {
  if (mode == FrictionCompensation::kDriveModel) {
    estimation::DriveFriction<Robot, S>::torque(qd, tau_F);
  } else {
    tau_F.setZero();
  }
}

// The last accepted sample (q, q̇) of the state-based baselines (model torque, parallel
// simulation) and their update gate, in the order of the header's failure table:
// parameters -> dt_s -> NaN/Inf in q, q̇, τ -> a jump of q beyond max_joint_speed * dt_s from
// that sample. Not anchored after construction, set_params() and reset(): the next accepted
// sample is the first one again.
template <class Robot, class S>
struct SampleMemory {
  MOMENTA_ROBOT_TYPES(Robot, S);
  bool anchored = false;
  Vector q = Vector::Zero(), qd = Vector::Zero();

  Status gate(std::uint32_t params_faults, S max_joint_speed_rad_s, const Vector& q_now, const Vector& qd_now,
              const Vector& tau_Nm, S dt_s, FaultWord& faults) const {
    using estimation::detail::all_finite;
    const Status st = contract::gate_params_time_finite(
        params_faults, dt_s, all_finite(q_now) && all_finite(qd_now) && all_finite(tau_Nm), faults);
    if (st != Status::kOk) return st;
    return contract::gate_position_jump(
        anchored && estimation::detail::position_jump(q_now, q, max_joint_speed_rad_s * dt_s), faults);
  }
  void remember(const Vector& q_now, const Vector& qd_now) {
    q = q_now;
    qd = qd_now;
    anchored = true;
  }
};

}  // namespace baseline_detail

// |tau_i(t_k) - tau_i(t_{k-1})| >= eps_i. tau may be commanded torques or motor currents.
template <class Robot, class S = double>
class TorqueVariationDetector {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector threshold = Vector::Zero();  // eps_i per sample [Nm or A], > 0
    Status validate(FaultWord* faults = nullptr) const {
      return contract::report(checks::all_positive_finite(threshold) ? 0u : fault::kBadThreshold, faults);
    }
  };

  explicit TorqueVariationDetector(const Params& p = Params{}) { set_params(p); }
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    return contract::store_params(params_, params_faults_, p, faults);
  }
  void reset() {
    anchored_ = false;
    variation_.setZero();
    mask_ = 0u;
  }

  Status update(const Vector& tau, FaultWord& faults) {
    const Status gate = contract::gate_params_finite(params_faults_, estimation::detail::all_finite(tau), faults);
    if (gate != Status::kOk) return gate;
    variation_ = anchored_ ? Vector(tau - tau_prev_) : Vector(Vector::Zero());
    mask_ = estimation::detail::exceed_mask(variation_, params_.threshold);
    tau_prev_ = tau;
    anchored_ = true;
    return Status::kOk;
  }

  const Vector& variation() const { return variation_; }
  std::uint32_t exceeded() const { return mask_; }  // bit i: joint i at/over eps_i
  bool detected() const { return mask_ != 0u; }

 private:
  Params params_{};
  std::uint32_t params_faults_ = 0u;
  bool anchored_ = false;
  Vector tau_prev_ = Vector::Zero();
  Vector variation_ = Vector::Zero();
  std::uint32_t mask_ = 0u;
};

// |tau - tau_d| >= eps with tau_d the inverse dynamics on the desired trajectory. Stateless.
template <class Robot, class S = double>
class NominalTorqueDetector {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector threshold_Nm = Vector::Zero();  // > 0
    FrictionCompensation friction = FrictionCompensation::kNone;
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0u;
      if (!checks::all_positive_finite(threshold_Nm)) bits |= fault::kBadThreshold;
      bits |= baseline_detail::friction_data_bits<Robot, S>(friction);
      return contract::report(bits, faults);
    }
  };

  explicit NominalTorqueDetector(const Params& p = Params{}) { set_params(p); }
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    return contract::store_params(params_, params_faults_, p, faults);
  }

  Status update(const Vector& tau_Nm, const Vector& q_d, const Vector& qd_d, const Vector& qdd_d,
                FaultWord& faults) {
    using estimation::detail::all_finite;
    const Status gate = contract::gate_params_finite(
        params_faults_, all_finite(tau_Nm) && all_finite(q_d) && all_finite(qd_d) && all_finite(qdd_d), faults);
    if (gate != Status::kOk) return gate;
    Vector tau_F;
    baseline_detail::friction_torque<Robot, S>(params_.friction, qd_d, tau_F);
    Robot::inverse_dynamics(q_d, qd_d, qdd_d, tau_d_);
    tau_d_ += tau_F;
    error_ = tau_Nm - tau_d_;
    mask_ = estimation::detail::exceed_mask(error_, params_.threshold_Nm);
    return Status::kOk;
  }

  const Vector& nominal_torque() const { return tau_d_; }
  const Vector& error() const { return error_; }  // tau - tau_d
  std::uint32_t exceeded() const { return mask_; }
  bool detected() const { return mask_ != 0u; }

 private:
  Params params_{};
  std::uint32_t params_faults_ = 0u;
  Vector tau_d_ = Vector::Zero();
  Vector error_ = Vector::Zero();
  std::uint32_t mask_ = 0u;
};

// |tau - tau_N| >= eps, tau_N the inverse dynamics with a numerically differentiated
// acceleration. Discretisation: qdd_N = (qd_k - qd_{k-1}) / h is the mean acceleration
// over the interval, so tau_N is evaluated at the interval midpoint state
// ((q_k + q_{k-1})/2, (qd_k + qd_{k-1})/2), where the held torque applies. Optional
// first-order low-pass on e = tau - tau_N (exact ZOH form, y = a y + (1 - a) e,
// a = exp(-w_c h)), the usual cure for the noisy acceleration.
template <class Robot, class S = double>
class ModelTorqueDetector {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector threshold_Nm = Vector::Zero();  // > 0
    bool low_pass = false;
    S cutoff_rad_s = S(50);                // w_c, > 0 when low_pass
    S max_joint_speed_rad_s = S(20);       // jump check on q, > 0
    FrictionCompensation friction = FrictionCompensation::kNone;
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0u;
      if (!checks::all_positive_finite(threshold_Nm)) bits |= fault::kBadThreshold;
      if (!checks::positive_finite(max_joint_speed_rad_s)) bits |= fault::kBadThreshold;
      if (low_pass && !(scalar::isfinite(cutoff_rad_s) && S(0) < cutoff_rad_s)) bits |= fault::kBadGain;
      bits |= baseline_detail::friction_data_bits<Robot, S>(friction);
      return contract::report(bits, faults);
    }
  };

  explicit ModelTorqueDetector(const Params& p = Params{}) { set_params(p); }
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    last_.anchored = false;
    return contract::store_params(params_, params_faults_, p, faults);
  }
  void reset() {
    last_.anchored = false;
    error_.setZero();
    filtered_.setZero();
    mask_ = 0u;
  }

  // q, qd: measured position and a velocity estimate at t_k; tau: held over the interval.
  Status update(const Vector& q, const Vector& qd, const Vector& tau_Nm, S dt_s, FaultWord& faults) {
    const Status gate = last_.gate(params_faults_, params_.max_joint_speed_rad_s, q, qd, tau_Nm, dt_s, faults);
    if (gate != Status::kOk) return gate;
    if (last_.anchored) {
      const S half = scalar::from_double<S>(0.5);
      const Vector q_mid = half * (q + last_.q);
      const Vector qd_mid = half * (qd + last_.qd);
      const Vector qdd_N = (qd - last_.qd) / dt_s;
      Vector tau_N, tau_F;
      Robot::inverse_dynamics(q_mid, qd_mid, qdd_N, tau_N);
      baseline_detail::friction_torque<Robot, S>(params_.friction, qd_mid, tau_F);
      error_ = tau_Nm - tau_N - tau_F;
      const S a = params_.low_pass ? scalar::exp(-(params_.cutoff_rad_s * dt_s)) : S(0);
      filtered_ = a * filtered_ + (scalar::from_double<S>(1.0) - a) * error_;
    }
    mask_ = estimation::detail::exceed_mask(filtered_, params_.threshold_Nm);
    last_.remember(q, qd);
    return Status::kOk;
  }

  const Vector& error() const { return filtered_; }  // (filtered) tau - tau_N
  const Vector& raw_error() const { return error_; }
  std::uint32_t exceeded() const { return mask_; }
  bool detected() const { return mask_ != 0u; }

 private:
  Params params_{};
  std::uint32_t params_faults_ = 0u;
  baseline_detail::SampleMemory<Robot, S> last_;
  Vector error_ = Vector::Zero(), filtered_ = Vector::Zero();
  std::uint32_t mask_ = 0u;
};

// Parallel simulation (seed): qdd_C from the model on the measured state, integrated into
// qd_C, q_C. Discretisation: qdd_C over (t_{k-1}, t_k] is evaluated at the measured state
// at t_{k-1} with the held torque (explicit Euler for qd_C, as the drive holds tau),
// q_C by the trapezoid of qd_C. Re-synchronised (q_C = q, qd_C = qd) every
// resync_period_s (0 = never): without it the model error integrates without bound.
template <class Robot, class S = double>
class ParallelSimulationDetector {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector velocity_threshold_rad_s = Vector::Zero();  // eps_qd, > 0
    Vector position_threshold_rad = Vector::Zero();    // eps_q, > 0
    S resync_period_s = S(0);                          // >= 0; 0 = never
    S max_joint_speed_rad_s = S(20);
    FrictionCompensation friction = FrictionCompensation::kNone;
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0u;
      if (!checks::all_positive_finite(velocity_threshold_rad_s) ||
          !checks::all_positive_finite(position_threshold_rad)) {
        bits |= fault::kBadThreshold;
      }
      if (!(scalar::isfinite(resync_period_s) && !(resync_period_s < S(0)))) bits |= fault::kBadThreshold;
      if (!checks::positive_finite(max_joint_speed_rad_s)) bits |= fault::kBadThreshold;
      bits |= baseline_detail::friction_data_bits<Robot, S>(friction);
      return contract::report(bits, faults);
    }
  };

  explicit ParallelSimulationDetector(const Params& p = Params{}) { set_params(p); }
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    last_.anchored = false;
    return contract::store_params(params_, params_faults_, p, faults);
  }
  void reset() {
    last_.anchored = false;
    velocity_error_.setZero();
    position_error_.setZero();
    velocity_mask_ = position_mask_ = 0u;
  }

  Status update(const Vector& q, const Vector& qd, const Vector& tau_Nm, S dt_s, FaultWord& faults) {
    const Status gate = last_.gate(params_faults_, params_.max_joint_speed_rad_s, q, qd, tau_Nm, dt_s, faults);
    if (gate != Status::kOk) return gate;
    if (!last_.anchored) {
      resync(q, qd);
    } else {
      Vector tau_F, qdd_C;
      baseline_detail::friction_torque<Robot, S>(params_.friction, last_.qd, tau_F);
      Robot::forward_dynamics(last_.q, last_.qd, Vector(tau_Nm - tau_F), qdd_C);
      const Vector qd_C_next = qd_C_ + dt_s * qdd_C;
      q_C_ += (scalar::from_double<S>(0.5) * dt_s) * (qd_C_ + qd_C_next);
      qd_C_ = qd_C_next;
      since_resync_s_ += dt_s;
    }
    velocity_error_ = qd - qd_C_;
    position_error_ = q - q_C_;
    velocity_mask_ = estimation::detail::exceed_mask(velocity_error_, params_.velocity_threshold_rad_s);
    position_mask_ = estimation::detail::exceed_mask(position_error_, params_.position_threshold_rad);
    if (S(0) < params_.resync_period_s && !(since_resync_s_ < params_.resync_period_s)) resync(q, qd);
    last_.remember(q, qd);
    return Status::kOk;
  }

  const Vector& velocity_error() const { return velocity_error_; }  // qd - qd_C
  const Vector& position_error() const { return position_error_; }  // q - q_C
  const Vector& simulated_velocity() const { return qd_C_; }
  std::uint32_t exceeded() const { return velocity_mask_ | position_mask_; }
  std::uint32_t velocity_exceeded() const { return velocity_mask_; }
  std::uint32_t position_exceeded() const { return position_mask_; }
  bool detected() const { return exceeded() != 0u; }

 private:
  void resync(const Vector& q, const Vector& qd) {
    q_C_ = q;
    qd_C_ = qd;
    since_resync_s_ = S(0);
  }

  Params params_{};
  std::uint32_t params_faults_ = 0u;
  baseline_detail::SampleMemory<Robot, S> last_;
  Vector q_C_ = Vector::Zero(), qd_C_ = Vector::Zero();
  S since_resync_s_ = S(0);
  Vector velocity_error_ = Vector::Zero(), position_error_ = Vector::Zero();
  std::uint32_t velocity_mask_ = 0u, position_mask_ = 0u;
};

}  // namespace momenta
