// Momenta — joint velocity by numerical differentiation of encoder positions: the
// baseline the seed compares the reduced-order observer with ("numerical differentiation
// of encoders vs. dynamic reduced-order observer", 6 link collisions, ND: two false
// isolations). Same outputs as ReducedOrderVelocityObserver (velocity(), position()),
// so either can feed a residual.
//
//   backward difference   u_k = (q_k - q_{k-1}) / h
//   optional low-pass     v_k = beta v_{k-1} + (1 - beta) u_k,   beta = exp(-w_c h)
// The low-pass is the exact zero-order-hold discretisation of w_c / (s + w_c); without it
// v_k = u_k, which is the velocity at t_{k-1/2} (half a sample late) and carries the full
// quantisation noise (one count per sample = resolution / h). With it the estimate lags
// qd by ~1/w_c, and that lag error M (qd - v) ~ M qdd / (s + w_c) contains the whole
// joint torque (control reaction included), not only the contact torque: the reason a
// momentum residual fed by ND can isolate the wrong link.
//
// Timing and failures as ReducedOrderVelocityObserver (outputs held):
//   parameters invalid (set_params)     kInvalidParameter; kBadGain / kBadThreshold
//   update before reset()               kNotInitialised;   kNotInitialised
//   dt_s <= 0 or not finite             kInvalidInput;     kBadSampleTime
//   NaN/Inf in q                        kInvalidInput;     kNonFiniteInput
//   |q_k - q_{k-1}| > max_joint_speed*h kInvalidInput;     kPositionJump
//   (a rejected sample's dt is carried over; a gap > max_gap_s needs reset():
//    kNotInitialised)
// The caller owns the FaultWord: bits are only ever set.
#pragma once

#include <cstdint>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here

#include <momenta/estimation/estimator_gate.h>
#include <momenta/estimation/input_checks.h>
#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/scalar.h>

namespace momenta {

template <class Robot, class S = double>
class NumericalDifferentiation {
 public:
  static constexpr int kDof = Robot::kDof;
  using Vector = typename Robot::template Vector<S>;

  // Parameters in the scalar type (no double arithmetic at run time).
  struct Params {
    bool low_pass = false;
    S cutoff_rad_s = S(50);  // w_c of the low-pass (used when low_pass)
    S max_joint_speed_rad_s = S(20);
    S max_gap_s = scalar::from_double<S>(0.1);

    // kOk, or kInvalidParameter with kBadGain (cutoff) / kBadThreshold (limits).
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0u;
      if (low_pass && !estimation::detail::positive_finite(cutoff_rad_s)) bits |= fault::kBadGain;
      if (!estimation::detail::positive_finite(max_joint_speed_rad_s) ||
          !estimation::detail::positive_finite(max_gap_s)) {
        bits |= fault::kBadThreshold;
      }
      return contract::report(bits, faults);
    }
  };

  NumericalDifferentiation() { set_params(Params{}); }
  explicit NumericalDifferentiation(const Params& params) { set_params(params); }

  // Validates and stores the parameters (invalid ones: every update fails with
  // kInvalidParameter and their bits). A valid change needs a reset() before the next update.
  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    initialised_ = false;
    return contract::store_params(params_, params_faults_, params, faults);
  }
  const Params& params() const { return params_; }

  // Starts at encoder reading q0 with velocity qd0. Fails (nothing changed) with
  // kInvalidParameter (+ the parameters' bits) or kInvalidInput + kNonFiniteInput.
  Status reset(const Vector& q0_rad, const Vector& qd0_rad_s, FaultWord& faults) {
    const Status st = estimation::detail::estimator_start(params_faults_, q0_rad, qd0_rad_s, q_prev_, qd_, pending_s_,
                                                          initialised_, faults);
    if (st == Status::kOk) difference_ = qd0_rad_s;
    return st;
  }

  // One sample; fault bits are only ever set in `faults`.
  Status update(const Vector& q_rad, S dt_s, FaultWord& faults) {
    S h = S(0);
    const Status gate = estimation::detail::estimator_gate(
        params_faults_, initialised_, pending_s_, params_.max_gap_s, params_.max_joint_speed_rad_s, dt_s,
        [&] { return estimation::detail::all_finite(q_rad); }, q_rad, q_prev_, h, faults);
    if (gate != Status::kOk) return gate;
    const S one = scalar::from_double<S>(1.0);
    const S beta = params_.low_pass ? scalar::exp(-(params_.cutoff_rad_s * h)) : S(0);
    const S inv_h = one / h;
    for (int i = 0; i < kDof; ++i) {
      difference_(i) = (q_rad(i) - q_prev_(i)) * inv_h;
      qd_(i) = beta * qd_(i) + (one - beta) * difference_(i);
    }
    q_prev_ = q_rad;
    pending_s_ = S(0);
    return Status::kOk;
  }
  // Same call as the observer's, so generic code can swap estimators; tau is not used.
  Status update(const Vector& q_rad, const Vector& /*tau_Nm*/, S dt_s, FaultWord& faults) {
    return update(q_rad, dt_s, faults);
  }

  const Vector& velocity() const { return qd_; }                  // filtered (or raw) [rad/s]
  const Vector& backward_difference() const { return difference_; }  // u_k [rad/s]
  const Vector& position() const { return q_prev_; }
  bool initialised() const { return initialised_; }

 private:
  Params params_{};
  std::uint32_t params_faults_ = 0u;
  bool initialised_ = false;
  S pending_s_ = S(0);
  Vector q_prev_ = Vector::Zero();
  Vector qd_ = Vector::Zero();
  Vector difference_ = Vector::Zero();
};

}  // namespace momenta
