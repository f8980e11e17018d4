// Momenta residuals — motor currents of a priori UNKNOWN SIGN (seed: "Collision detection and
// isolation KUKA KR5 Sixx R650", "use of extra residuals for motor currents of a priori
// unknown signs"; "Dynamic modeling KUKA KR5 Sixx R650": sign retrieval, M. Pennese,
// C. Gaz, M. Capotondi, V. Modugno, A. De Luca, I-RIM 2021).
//
// The KR5's controller gives |i_j| only, so the motor torque's magnitude |τ_m,j| =
// k_t,j gear_j |i_j| is known and its sign is not: the momentum residual, which integrates
// τ_m, cannot be formed. Two extra filters with the residual's gain K_I and its
// discretisation (residual_common.h) replace it:
//   (1) w = K_I [ p − ∫(Sᵀq̇ − g + τ_known + w) ds − p(0) ]  — the momentum residual with
//       the motor torque left out: ẇ = K_I(d − w), d = ṗ − Sᵀq̇ + g − τ_known = τ_m + τ_ext
//       (rigid arm: ṗ = τ_m + τ_ext + Sᵀq̇ − g; τ_known = −τ̂_F(q̇) removes modelled friction),
//       i.e. w is the filtered TOTAL joint torque, from the model and the encoders only;
//   (2) m = K_I/(s + K_I) |τ_m|, the filtered magnitude (held over the interval: exact);
//   (3) r_u = |w| − m   (the sign-free residual, [Nm] per joint).
// Why it works (per joint; filters and |·| commute while the signs are constant over the
// filter memory 1/K_I):
//   no contact:  d = τ_m, so r_u = 0 (up to model error and the commutation error near a
//                zero crossing of τ_m, ≤ |τ̇_m|/K_I);
//   contact:     r_u = |τ_m + τ_ext| − |τ_m|, hence |r_u| ≤ |τ_ext| (triangle inequality:
//                no false alarm beyond the signed residual's), |r_u| = |τ_ext| whenever the
//                contact does not flip the sign of τ_m + τ_ext, and otherwise
//                |r_u| ≥ |τ_ext| − 2|τ_m|: detection is guaranteed once |τ_ext,j| exceeds
//                the threshold + 2|τ_m,j| (at worst), at the threshold alone without a flip;
//   isolation:   τ_ext = J_kᵀ F has zero entries beyond the contact link k, so r_u,j = 0
//                for j > k: the highest joint over its threshold is the link (the seed's
//                momentum-based isolation), from |i| alone.
// The sign itself, for identification, is retrieved per segment by current_sign_retrieval.h
// from the same w.
//
// No heap; status and fault bits as MomentumResidual (residual_common.h gate).
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class UnsignedCurrentResidual {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    typename MomentumResidual<Robot, S>::Params residual;  // K_I, input gate (held torque)
    Vector threshold_Nm = Vector::Zero();                  // |r_u,j| above it: contact on j, > 0

    Status validate(FaultWord* faults = nullptr) const {
      Status s = residual.validate(faults);
      if (residual.torque_sampling != TorqueSampling::kHeldOverInterval) {
        if (faults != nullptr) faults->set(fault::kBadGain);
        s = Status::kInvalidParameter;
      }
      for (int j = 0; j < kDof; ++j)
        if (!checks::positive_finite(threshold_Nm(j))) {
          if (faults != nullptr) faults->set(fault::kBadThreshold);
          s = Status::kInvalidParameter;
        }
      return s;
    }
  };

  explicit UnsignedCurrentResidual(const Params& p = Params{}) { set_params(p); }

  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    status_ = contract::store_params(params_, param_bits_, p, faults);
    total_.set_params(p.residual);
    return status_;
  }
  const Params& params() const { return params_; }
  void reset() {
    total_.reset();
    anchored_ = false;
    magnitude_.setZero();
    r_.setZero();
  }

  // One sample: q, q̇ (any velocity source), |τ_m| = k_t gear |i| held over the interval
  // just ended, τ_known (e.g. −τ̂_F(q̇); zero if none), dt since the previous sample.
  Status update(const Vector& q, const Vector& qd, const Vector& abs_tau_m, const Vector& known_tau, S dt_s,
                FaultWord& faults) {
    if (contract::gate_params(param_bits_, faults) != Status::kOk) return status_;
    if (contract::gate_finite(checks::all_finite(abs_tau_m), faults) != Status::kOk) return Status::kInvalidInput;
    const Status s = total_.update(q, qd, Vector::Zero(), known_tau, dt_s, faults);  // (1): τ left out
    if (s != Status::kOk) {
      anchored_ = false;  // the residual re-anchors at the next accepted sample: so does m
      return s;
    }
    if (anchored_) {
      for (int j = 0; j < kDof; ++j) {
        const S a = scalar::exp(-params_.residual.gain_per_s(j) * dt_s);
        magnitude_(j) = a * magnitude_(j) + (S(1) - a) * scalar::abs(abs_tau_m(j));  // (2)
      }
    }
    anchored_ = true;
    const Vector& w = total_.residual();
    for (int j = 0; j < kDof; ++j) r_(j) = scalar::abs(w(j)) - magnitude_(j);  // (3)
    return Status::kOk;
  }

  const Vector& residual() const { return r_; }              // r_u (3)
  const Vector& total_torque() const { return total_.residual(); }  // w (1) ≈ τ_m + τ_ext
  const Vector& filtered_magnitude() const { return magnitude_; }   // m (2)
  // Bit j: |r_u,j| > threshold_j.
  std::uint32_t joints_over_threshold() const {
    std::uint32_t bits = 0u;
    for (int j = 0; j < kDof; ++j)
      if (scalar::abs(r_(j)) > params_.threshold_Nm(j)) bits |= 1u << j;
    return bits;
  }
  bool detected() const { return joints_over_threshold() != 0u; }
  // The highest joint over its threshold (0-based body index), −1 when none.
  int isolated_body() const {
    const std::uint32_t bits = joints_over_threshold();
    for (int j = kDof - 1; j >= 0; --j)
      if ((bits >> j) & 1u) return j;
    return -1;
  }

 private:
  Params params_;
  Status status_ = Status::kInvalidParameter;
  std::uint32_t param_bits_ = fault::kBadGain;
  MomentumResidual<Robot, S> total_;
  Vector magnitude_ = Vector::Zero();
  bool anchored_ = false;
  Vector r_ = Vector::Zero();
};

}  // namespace momenta
