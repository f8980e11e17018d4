// Momenta — energy-based scalar residual (seed: "Monitoring collisions", "Block diagram of
// residual generator energy-based scalar signal").
//
// Total-energy form (EnergyForm::kTotalEnergy), E = T + U = ½q̇ᵀM(q)q̇ + U_g(q), Ė = q̇ᵀτ_tot:
//   σ(t) = k_D [ E(t) − ∫_0^t (q̇ᵀτ + σ) ds − E(0) ],   σ(0) = 0,  k_D > 0
// Kinetic-energy form (EnergyForm::kKineticEnergy; seed: "replacing total energy E with T
// and adding −q̇ᵀg(q) in the integral"; needs g but no potential energy):
//   σ(t) = k_D [ T(t) − ∫_0^t (q̇ᵀτ − q̇ᵀg + σ) ds − T(0) ]
// Both ⇒  σ̇ = −k_D σ + k_D q̇ᵀτ_K  (seed): a first-order filter of the power of the
// external torque, q̇ᵀτ_K = V_Kᵀ F_K. Hence the seed's blind spots, by construction:
//   - robot at rest (q̇ = 0): σ stays 0 whatever the force (seed phases B, C, E);
//   - force ⟂ contact velocity (V_K ⟂ F_K): σ stays 0 (seed phase F: "poor detection");
//   - force against the motion: negative power, detected (seed phases A, D).
// A scalar, so it detects but cannot isolate; the seed pairs it with the momentum residual.
//
// Discrete time (residual_common.h), a = exp(−k_D T):
//   σ_k = a σ_{k−1} + (1 − a)/T · ( E_k − E_{k−1} − ∫ q̇ᵀ(τ + τ_known) ds [+ ∫ q̇ᵀg ds] )
//   held τ (kHeldOverInterval):  ∫ q̇ᵀτ ds = τᵀ(q_k − q_{k−1})   exact for a held torque
//   sampled τ, τ_known, q̇ᵀg:     trapezoid  T/2 (·_k + ·_{k−1})
// E is a function of the sampled state, so E_k − E_{k−1} is exact; exact ZOH form of
// k_D/(s + k_D) for constant power, O(T²) otherwise (ramp lag k_D T²/12 · d(q̇ᵀτ_K)/dt,
// trapezoid T²/12 of the power's second derivative). The kinetic form's ∫q̇ᵀg is
// trapezoidal where the total form's U_k − U_{k−1} is exact, so the two differ by O(T²).
// Anchors without a kick. Per cycle: T(q,q̇) and U(q) (total) or g(q) (kinetic), one exp().
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/residuals/input_gate.h>
#include <momenta/residuals/residual_common.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <cstdint>

namespace momenta {

enum class EnergyForm : std::uint8_t {
  kTotalEnergy = 0,    // E = T + U
  kKineticEnergy = 1,  // T, with −q̇ᵀg in the integral
};

template <class Robot, class S = double>
class EnergyResidual {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);

  // gain_per_s = k_D, one scalar (σ is one number); the limits: residual_params.h.
  struct Params : residual_detail::ResidualParams<Params, Vector, false> {
    using Base = residual_detail::ResidualParams<Params, Vector, false>;
    TorqueSampling torque_sampling = TorqueSampling::kHeldOverInterval;  // of tau_Nm
    EnergyForm form = EnergyForm::kTotalEnergy;

    static Params uniform(S gain_per_s, S max_position_step = scalar::from_double<S>(residual_detail::kDefaultMaxPositionStep),
                          EnergyForm form = EnergyForm::kTotalEnergy) {
      Params p = Base::uniform(gain_per_s, max_position_step);
      p.form = form;
      return p;
    }
    // kOk, or kInvalidParameter with kBadGain (k_D <= 0 / not finite) and/or kBadThreshold
    // (jump or velocity limit <= 0 / not finite) in `faults` (if given).
    Status validate(FaultWord* faults = nullptr) const { return contract::report(this->shared_faults(), faults); }
  };

  explicit EnergyResidual(const Params& params = Params{}) { set_params(params); }

  // Stores and validates; keeps σ; the next accepted update re-anchors (so a change of form
  // or torque_sampling is safe).
  Status set_params(const Params& params, FaultWord* faults = nullptr) { return input_.set_params(params, faults); }
  const Params& params() const { return input_.params(); }

  // σ := 0; the next accepted update anchors at its state (no kick). Cannot fail.
  void reset() {
    sigma_ = residual_detail::zero<S>();
    input_.forget();
  }

  // One sample (same inputs as MomentumResidual::update). Statuses and faults:
  // residual_common.h "Input gate"; residual() is held on failure.
  Status update(const Vector& q, const Vector& qd, const Vector& tau_Nm, S dt_s, FaultWord& faults) {
    return update(q, qd, tau_Nm, Vector::Zero(), dt_s, faults);
  }
  Status update(const Vector& q, const Vector& qd, const Vector& tau_Nm, const Vector& known_tau_Nm, S dt_s,
                FaultWord& faults) {
    const auto finite = [&] {  // evaluated by the gate, after the parameter/time checks
      return residual_detail::all_finite(q) && residual_detail::all_finite(qd) && residual_detail::all_finite(tau_Nm) &&
             residual_detail::all_finite(known_tau_Nm);
    };
    const Status status = input_.check(dt_s, finite, q, qd, faults);
    if (status != Status::kOk) return status;

    const Params& params = input_.params();
    const bool held = params.torque_sampling == TorqueSampling::kHeldOverInterval;
    const bool kinetic = params.form == EnergyForm::kKineticEnergy;
    // Energy and the power sampled at this instant (trapezoid part of the integral).
    S energy = Robot::kinetic_energy(q, qd);
    S power = qd.dot(known_tau_Nm);
    if (kinetic) {
      Vector g;
      Robot::gravity_torque(q, g);
      power -= qd.dot(g);
    } else {
      energy += Robot::potential_energy(q);
    }
    if (!held) power += qd.dot(tau_Nm);

    S sigma_next = sigma_;
    if (input_.anchored()) {
      const S held_work = held ? tau_Nm.dot(q - input_.last_position()) : residual_detail::zero<S>();
      const S work = held_work + residual_detail::half<S>() * dt_s * (power + power_prev_);
      sigma_next = residual_detail::first_order_step(sigma_, params.gain_per_s, dt_s,
                                                     residual_detail::one<S>() / dt_s, energy - energy_prev_ - work);
    }
    const bool result_finite = scalar::isfinite(sigma_next) && scalar::isfinite(energy) && scalar::isfinite(power);
    return input_.commit_if_finite(result_finite, q, faults, [&] {
      sigma_ = sigma_next;
      energy_prev_ = energy;
      power_prev_ = power;
    });
  }

  // σ [W]: ≈ q̇ᵀτ_K filtered by k_D/(s + k_D). Held on a rejected sample.
  S residual() const { return sigma_; }

 private:
  residual_detail::InputGate<Params, Vector> input_;  // parameters, last position, anchor
  S sigma_ = residual_detail::zero<S>();
  S energy_prev_ = residual_detail::zero<S>();
  S power_prev_ = residual_detail::zero<S>();
};

}  // namespace momenta
