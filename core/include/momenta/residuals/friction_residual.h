// Momenta — motor-side friction residual and model-less friction compensation (seed: "Other
// uses of residuals": a residual as a disturbance observer for a missing term).
//
//   motor side (elastic joint):  B θ̈ + τ_J = τ + τ_F,   τ_J = K(θ − q) measured
//   r_F(t) = K_F [ B θ̇(t) − ∫_0^t (τ − τ_J + r_F) ds ]     (seed; θ̇(0) is taken as the
//            anchor, i.e. B θ̇(0) is subtracted, so starting in motion gives no kick)
//   ⇒  ṙ_F = K_F (τ_F − r_F),   r_F,i(s) = τ_F,i(s) / (1 + s/K_F,i)      (seed)
//   model-less compensation:  τ = τ_anycontrol − r_F                      (seed)
//
// Sign: τ_F is the disturbance as it enters the motor equation above; a dissipative
// friction f(θ̇) (acting against θ̇) appears as τ_F = −f(θ̇), and compensating adds f back.
// θ, θ̇, B are on the link side of the gear (motor quantities divided/multiplied by the
// ratio as in JointDriveParameters::motor_inertia). B is diagonal (one rotor per joint).
//
// Discrete time (residual_common.h), a_i = exp(−K_F,i T):
//   r_F,k = a ∘ r_F,k−1 + (1 − a)/T ∘ ( B(θ̇_k − θ̇_{k−1}) − ∫(τ − τ_J) )
//   ∫τ = T τ_held (kHeldOverInterval) or trapezoid (kSampledAtInstant); ∫τ_J trapezoid.
// Exact ZOH form of K_F/(s + K_F) for τ_F constant over a sample, O(T²) otherwise.
// θ enters only the jump check (motor encoder glitches); the recursion needs θ̇ alone.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/residuals/input_gate.h>
#include <momenta/residuals/residual_common.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <cstdint>

namespace momenta {

template <class Robot, class S = double>
class FrictionResidual {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  // gain_per_s = K_F,i, max_position_step on the motor position θ; residual_params.h.
  struct Params : residual_detail::ResidualParams<Params, Vector> {
    using Base = residual_detail::ResidualParams<Params, Vector>;
    Vector motor_inertia = Vector::Zero();      // B_i, link side [kg m^2|kg], > 0 and finite
    TorqueSampling torque_sampling = TorqueSampling::kHeldOverInterval;  // of tau_Nm

    static Params uniform(S gain_per_s, const Vector& motor_inertia,
                          S max_position_step = scalar::from_double<S>(residual_detail::kDefaultMaxPositionStep)) {
      Params p = Base::uniform(gain_per_s, max_position_step);
      p.motor_inertia = motor_inertia;
      return p;
    }
    // kOk, or kInvalidParameter with kBadGain (a gain or a motor inertia <= 0 / not finite)
    // and/or kBadThreshold (jump or velocity limit <= 0 / not finite) in `faults` (if given).
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = this->shared_faults();
      if (!residual_detail::all_positive_finite(motor_inertia)) bits |= fault::kBadGain;
      return contract::report(bits, faults);
    }
  };

  explicit FrictionResidual(const Params& params = Params{}) { set_params(params); }

  // Stores and validates; keeps r_F; the next accepted update re-anchors.
  Status set_params(const Params& params, FaultWord* faults = nullptr) { return input_.set_params(params, faults); }
  const Params& params() const { return input_.params(); }

  // r_F := 0; the next accepted update anchors at its state (no kick). Cannot fail.
  void reset() {
    r_.setZero();
    input_.forget();
  }

  // One sample: motor position theta and velocity theta_dot (link side), motor torque tau_Nm
  // (held or sampled: Params::torque_sampling), measured joint torque tau_J_Nm (sampled now),
  // dt_s. Statuses and faults: residual_common.h "Input gate"; residual() held on failure.
  Status update(const Vector& theta, const Vector& theta_dot, const Vector& tau_Nm, const Vector& tau_J_Nm, S dt_s,
                FaultWord& faults) {
    const auto finite = [&] {  // evaluated by the gate, after the parameter/time checks
      return residual_detail::all_finite(theta) && residual_detail::all_finite(theta_dot) &&
             residual_detail::all_finite(tau_Nm) && residual_detail::all_finite(tau_J_Nm);
    };
    const Status status = input_.check(dt_s, finite, theta, theta_dot, faults);
    if (status != Status::kOk) return status;

    const Params& params = input_.params();
    const bool held = params.torque_sampling == TorqueSampling::kHeldOverInterval;
    Vector momentum = params.motor_inertia.cwiseProduct(theta_dot);
    Vector sampled = -tau_J_Nm;  // trapezoid part of the integrand τ − τ_J
    if (!held) sampled += tau_Nm;
    Vector r_next = r_;
    if (input_.anchored()) {
      const S h = residual_detail::half<S>();
      const S inv_dt = residual_detail::one<S>() / dt_s;
      for (int i = 0; i < kDof; ++i) {
        const S held_part = held ? dt_s * tau_Nm(i) : residual_detail::zero<S>();
        const S integral = held_part + h * dt_s * (sampled(i) + sampled_prev_(i));
        r_next(i) = residual_detail::first_order_step(r_(i), params.gain_per_s(i), dt_s, inv_dt,
                                                      momentum(i) - momentum_prev_(i) - integral);
      }
    }
    const bool result_finite = residual_detail::all_finite(r_next) && residual_detail::all_finite(momentum);
    return input_.commit_if_finite(result_finite, theta, faults, [&] {
      r_ = r_next;
      momentum_prev_ = momentum;
      sampled_prev_ = sampled;
    });
  }

  // r_F [Nm|N]: ≈ τ_F filtered by K_F/(s + K_F). Held on a rejected sample.
  const Vector& residual() const { return r_; }

 private:
  residual_detail::InputGate<Params, Vector> input_;  // parameters, last θ, anchor
  Vector r_ = Vector::Zero();
  Vector momentum_prev_ = Vector::Zero(), sampled_prev_ = Vector::Zero();
};

// Model-less friction compensation (seed): tau_out = tau_any − r_F. r_F is from the sample
// just taken, so the compensation acts with one sample of delay and no algebraic loop. When
// the residual's last update failed its output is held: the caller decides whether to keep
// compensating (check the update's Status). Cannot fail.
template <class Robot, class S>
void compensate_friction(const FrictionResidual<Robot, S>& friction,
                         const typename Robot::template Vector<S>& tau_any_Nm,
                         typename Robot::template Vector<S>& tau_out_Nm) {
  tau_out_Nm = tau_any_Nm - friction.residual();
}

}  // namespace momenta
