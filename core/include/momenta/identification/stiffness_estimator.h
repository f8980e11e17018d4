// Momenta — residual-based estimation of a variable-stiffness joint's elastic torque and
// stiffness (seed: "Other uses of residuals": "the design concept of a residual can be used
// also to estimate online any 'missing' dynamic term in the model … we have used it to
// estimate (and control) at run time the time-varying nonlinear stiffness of a VSA device
// (which cannot be directly measured …)").
//
// Missing term. On the motor side of a flexible (VSA) transmission
//     B θ̈ + τ_e(δ, t) = τ_m,        δ = θ − q  (motor minus link position, link side units)
// the controller knows B and τ_m but not τ_e (no joint torque sensor, unknown k(·)). The
// motor-side residual with NO elastic term in its model (seed's r_F with τ_J,model = 0,
// residuals/friction_residual.h)
//     r = K [ B θ̇ − ∫ (τ_m + r) ds ]   ⇒   ṙ = K (−τ_e − r),   r(s) = −τ_e(s) K/(s + K)
// so τ̂_e := −r is τ_e through the first-order filter F(s) = K/(s + K) (a motor-side
// friction would be estimated with it: the plant must have none, or its model is added to
// τ_m by the caller).
//
// Stiffness. Spring model  τ_e = k δ + k₃ δ³  (k₃ = 0 unless Params::cubic), tangent
// stiffness σ = ∂τ_e/∂δ = k + 3 k₃ δ². Because τ̂_e is F[τ_e], the regressors go through the
// SAME filter F, discretised the same way (residuals/residual_common.h: exact ZOH step,
// trapezoidal integral):  δ_f = F[δ], c_f = F[δ³/δ_s²]  (δ_s = deflection_scale_rad keeps
// both columns in Nm/rad), and for constant k, k₃
//     τ̂_e = k δ_f + (k₃ δ_s²) c_f                       exactly, up to the trapezoid's
//                                                        T³/12 |δ̈| per step
// — no lag error, unlike the ratio −r/δ, which starts at k(1 − e^{−K t}) from an anchored
// residual. Per joint, recursive least squares with exponential forgetting
// λ = e^{−T/T_f} (T_f = forgetting_time_s, the memory):
//     e = τ̂_e − φᵀ ϑ,  g = P φ / (λ + φᵀ P φ),  ϑ += g e,  P = (P − g φᵀ P)/λ
// with φ = (δ_f [, c_f]), ϑ = (k [, k₃ δ_s²]).
//
// Time-varying k (the VSA preset moving): to first order F[k δ] − k F[δ] = −k̇ δ / K, and a
// window of memory T_f averages a ramp with lag k̇ T_f, so the estimate lags by
//     k − k̂ ≈ k̇ (1/K + T_f)          (tests/core/detection/test_stiffness_estimator.cpp)
// — the bound a scenario derives its tolerance from.
//
// Persistence guard: a joint updates only while |δ_f| ≥ min_deflection_rad (no information
// in an unloaded spring: ϑ and P are held, excited() false). P is clamped to its initial
// diagonal (a congruence with a diagonal matrix, so it stays positive definite): directions
// the data do not excite (e.g. k₃ while δ stays constant) cannot wind up under forgetting.
//
// Checks (update): invalid Params -> kInvalidParameter (+ the validate() bits); dt_s <= 0 or
// not finite -> kInvalidInput + kBadSampleTime (faults.h contract); NaN/Inf input -> kInvalidInput +
// kNonFiniteInput; |θ − q| > max_deflection_rad, or the residual's own gate (motor position
// jump, motor speed) -> kInvalidInput + kSensorRange / kPositionJump. k̂, k̂₃, P held then; the
// residual (r := 0, so τ̂_e restarts too) and the regressor filters re-anchor together at the
// next accepted sample.
// Fixed size, no heap; scalar::-only math (double / float).
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/residuals/friction_residual.h>
#include <momenta/residuals/residual_common.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class StiffnessEstimator {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  struct Params {
    Vector residual_gain_per_s = Vector::Zero();  // K [1/s] of r (and of the regressor filter), > 0
    Vector motor_inertia = Vector::Zero();        // B_i, link side [kg m^2], > 0
    Vector forgetting_time_s = Vector::Zero();    // T_f [s], > 0 (λ = e^{−T/T_f})
    Vector initial_stiffness = Vector::Zero();    // k̂(0) [Nm/rad], finite, >= 0
    Vector initial_stiffness_std = Vector::Zero();  // prior std of k [Nm/rad], > 0 (P(0) = std²)
    Vector min_deflection_rad = Vector::Zero();   // guard on |δ_f| [rad], > 0
    Vector max_deflection_rad = Vector::Zero();   // plausibility of |θ − q| [rad], > min_deflection_rad
    bool cubic = false;                           // τ_e = k δ + k₃ δ³ (else k₃ = 0)
    S deflection_scale_rad = scalar::from_double<S>(0.01);  // δ_s > 0: c = δ³/δ_s²
    S initial_cubic_std = scalar::from_double<S>(1e3);      // prior std of k₃ δ_s² [Nm/rad], > 0
    Vector max_position_step = Vector::Constant(scalar::from_double<S>(residual_detail::kDefaultMaxPositionStep));
    Vector max_velocity = Vector::Constant(scalar::from_double<S>(residual_detail::kDefaultMaxVelocity));

    // kOk, or kInvalidParameter with kBadGain (K, B, T_f, a prior std not > 0 / finite, k̂(0)
    // < 0) and/or kBadThreshold (deflection limits, δ_s, jump/speed limits) in `faults`.
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0;
      using residual_detail::all_positive_finite;
      if (!all_positive_finite(residual_gain_per_s) || !all_positive_finite(motor_inertia) ||
          !all_positive_finite(forgetting_time_s) || !all_positive_finite(initial_stiffness_std) ||
          !checks::positive_finite(initial_cubic_std)) {
        bits |= fault::kBadGain;
      }
      for (int i = 0; i < kDof; ++i) {
        if (!checks::non_negative_finite(initial_stiffness(i))) bits |= fault::kBadGain;
      }
      if (!all_positive_finite(min_deflection_rad) || !all_positive_finite(max_deflection_rad) ||
          !checks::positive_finite(deflection_scale_rad) || !all_positive_finite(max_position_step) ||
          !all_positive_finite(max_velocity)) {
        bits |= fault::kBadThreshold;
      } else {
        for (int i = 0; i < kDof; ++i) {
          if (!(min_deflection_rad(i) < max_deflection_rad(i))) bits |= fault::kBadThreshold;
        }
      }
      return contract::report(bits, faults);
    }
  };

  explicit StiffnessEstimator(const Params& p = Params{}) { set_params(p); }

  // Stores and validates; restarts the estimate from the prior (reset()).
  Status set_params(const Params& p, FaultWord* faults = nullptr) {
    const Status status = contract::store_params(params_, params_faults_, p, faults);
    typename FrictionResidual<Robot, S>::Params rp;
    rp.gain_per_s = p.residual_gain_per_s;
    rp.motor_inertia = p.motor_inertia;
    rp.max_position_step = p.max_position_step;
    rp.max_velocity = p.max_velocity;
    rp.torque_sampling = TorqueSampling::kHeldOverInterval;
    residual_.set_params(rp);  // its own faults are the same fields, reported above
    reset();
    return status;
  }
  const Params& params() const { return params_; }

  // ϑ := prior, P := prior variances, r := 0; the next accepted update anchors. Cannot fail.
  void reset() {
    residual_.reset();
    for (int i = 0; i < kDof; ++i) {
      k_(i) = params_.initial_stiffness(i);
      kc_(i) = residual_detail::zero<S>();
      p11_(i) = params_.initial_stiffness_std(i) * params_.initial_stiffness_std(i);
      p22_(i) = params_.initial_cubic_std * params_.initial_cubic_std;
      p12_(i) = residual_detail::zero<S>();
    }
    p11_max_ = p11_;
    p22_max_ = p22_;
    delta_f_.setZero();
    cubic_f_.setZero();
    delta_.setZero();
    excited_.setZero();
    updates_.setZero();
    anchored_ = false;
  }

  // One sample: motor position theta and velocity theta_dot, link position q (link side
  // units), the motor torque tau_m_Nm HELD over the interval that ends now (the previous
  // command: no algebraic loop), dt_s. See the header for statuses; outputs held on failure.
  Status update(const Vector& theta, const Vector& theta_dot, const Vector& q, const Vector& tau_m_Nm, S dt_s,
                FaultWord& faults) {
    Status status = residual_detail::gate_parameters_and_time(params_faults_, dt_s, faults);
    if (status != Status::kOk) {
      anchored_ = false;
      return status;
    }
    if (contract::gate_finite(residual_detail::all_finite(q), faults) != Status::kOk) {
      anchored_ = false;
      return Status::kInvalidInput;
    }
    // Re-anchoring (first sample, or after a rejected one): the residual restarts at r = 0
    // with the regressor filters, so that τ̂_e and φ keep passing through the same F.
    if (!anchored_) residual_.reset();
    // the residual's own gate (θ, θ̇, τ_m finite, motor jump / speed), with τ_J,model = 0
    const Status rs = residual_.update(theta, theta_dot, tau_m_Nm, Vector::Zero(), dt_s, faults);
    if (rs != Status::kOk) {
      anchored_ = false;
      return rs;
    }
    const Vector delta = theta - q;
    bool plausible = true;
    for (int i = 0; i < kDof; ++i) plausible = plausible && !(params_.max_deflection_rad(i) < scalar::abs(delta(i)));
    if (!plausible) {
      faults.set(fault::kSensorRange);
      anchored_ = false;
      return Status::kInvalidInput;
    }
    const S inv_s2 = residual_detail::one<S>() / (params_.deflection_scale_rad * params_.deflection_scale_rad);
    Vector cubic;
    for (int i = 0; i < kDof; ++i) cubic(i) = delta(i) * delta(i) * delta(i) * inv_s2;
    if (!anchored_) {
      // the residual anchored at r = 0 on this sample: the regressor filters start with it
      delta_f_.setZero();
      cubic_f_.setZero();
      delta_ = delta;
      cubic_prev_ = cubic;
      anchored_ = true;
      return Status::kOk;
    }
    const S h = residual_detail::half<S>();
    const S inv_dt = residual_detail::one<S>() / dt_s;
    for (int i = 0; i < kDof; ++i) {
      // the residual's filter step on the trapezoidal integral (residual_common.h)
      delta_f_(i) = residual_detail::first_order_step(delta_f_(i), params_.residual_gain_per_s(i), dt_s, inv_dt,
                                                      h * dt_s * (delta(i) + delta_(i)));
      cubic_f_(i) = residual_detail::first_order_step(cubic_f_(i), params_.residual_gain_per_s(i), dt_s, inv_dt,
                                                      h * dt_s * (cubic(i) + cubic_prev_(i)));
    }
    delta_ = delta;
    cubic_prev_ = cubic;
    const Vector& r = residual_.residual();
    for (int i = 0; i < kDof; ++i) {
      excited_(i) = !(scalar::abs(delta_f_(i)) < params_.min_deflection_rad(i)) ? 1 : 0;
      if (excited_(i) == 0) continue;
      const S lambda = scalar::exp(-(dt_s / params_.forgetting_time_s(i)));
      const S y = -r(i);  // τ̂_e
      const S x1 = delta_f_(i);
      if (!params_.cubic) {
        const S pphi = p11_(i) * x1;
        const S den = lambda + x1 * pphi;
        const S g = pphi / den;
        k_(i) += g * (y - x1 * k_(i));
        p11_(i) = scalar::min((p11_(i) - g * pphi) / lambda, p11_max_(i));
      } else {
        const S x2 = cubic_f_(i);
        const S pp1 = p11_(i) * x1 + p12_(i) * x2;
        const S pp2 = p12_(i) * x1 + p22_(i) * x2;
        const S den = lambda + x1 * pp1 + x2 * pp2;
        const S g1 = pp1 / den, g2 = pp2 / den;
        const S e = y - x1 * k_(i) - x2 * kc_(i);
        k_(i) += g1 * e;
        kc_(i) += g2 * e;
        S n11 = (p11_(i) - g1 * pp1) / lambda;
        S n12 = (p12_(i) - g1 * pp2) / lambda;
        S n22 = (p22_(i) - g2 * pp2) / lambda;
        // clamp the diagonal to the prior: P := D P D, D = diag(min(1, sqrt(max/p)))
        const S d1 = n11 > p11_max_(i) ? scalar::sqrt(p11_max_(i) / n11) : residual_detail::one<S>();
        const S d2 = n22 > p22_max_(i) ? scalar::sqrt(p22_max_(i) / n22) : residual_detail::one<S>();
        p11_(i) = d1 * d1 * n11;
        p12_(i) = d1 * d2 * n12;
        p22_(i) = d2 * d2 * n22;
      }
      ++updates_(i);
    }
    return status;
  }

  // τ̂_e = −r [Nm]: the elastic torque through F(s) = K/(s + K).
  Vector elastic_torque() const { return -residual_.residual(); }
  // k̂ [Nm/rad] (the linear coefficient), k̂₃ [Nm/rad³], and σ̂ = k̂ + 3 k̂₃ δ² at the last
  // accepted deflection δ.
  const Vector& stiffness() const { return k_; }
  Vector cubic_coefficient() const {
    const S inv_s2 = residual_detail::one<S>() / (params_.deflection_scale_rad * params_.deflection_scale_rad);
    return kc_ * inv_s2;
  }
  Vector tangent_stiffness() const {
    const Vector k3 = cubic_coefficient();
    Vector s;
    for (int i = 0; i < kDof; ++i) s(i) = k_(i) + scalar::from_double<S>(3.0) * k3(i) * delta_(i) * delta_(i);
    return s;
  }
  // Per joint: 1 when the last accepted sample passed the persistence guard; accepted RLS
  // updates since reset(); the variance of k̂ (P₁₁).
  bool excited(int joint) const { return excited_(joint) != 0; }
  long updates(int joint) const { return updates_(joint); }
  S stiffness_variance(int joint) const { return p11_(joint); }

 private:
  Params params_;
  std::uint32_t params_faults_ = 0;
  FrictionResidual<Robot, S> residual_;
  Vector k_ = Vector::Zero(), kc_ = Vector::Zero();
  Vector p11_ = Vector::Zero(), p12_ = Vector::Zero(), p22_ = Vector::Zero();
  Vector p11_max_ = Vector::Zero(), p22_max_ = Vector::Zero();
  Vector delta_f_ = Vector::Zero(), cubic_f_ = Vector::Zero(), delta_ = Vector::Zero(), cubic_prev_ = Vector::Zero();
  Eigen::Matrix<std::uint8_t, kDof, 1> excited_ = Eigen::Matrix<std::uint8_t, kDof, 1>::Zero();
  Eigen::Matrix<long, kDof, 1> updates_ = Eigen::Matrix<long, kDof, 1>::Zero();
  bool anchored_ = false;
};

}  // namespace momenta
