// Momenta residuals — the parameters every residual class shares, stated once: its filter
// gain K (residual_common.h: ẏ = −K y + K d) and the two limits of the input gate
// (residual_common.h "Input gate"), with their validate() rows and uniform()'s defaults.
//
//   template <class Robot, class S = double>
//   class MomentumResidual {
//    public:
//     MOMENTA_ROBOT_TYPES(Robot, S);
//     struct Params : residual_detail::ResidualParams<Params, Vector> {
//       TorqueSampling torque_sampling = ...;        // the class's own fields
//       Status validate(FaultWord* faults = nullptr) const {
//         return contract::report(this->shared_faults() | own bits, faults);
//       }
//     };
//
// Why a base: the gain and the limits mean the same in every residual (momentum, elastic
// joint, friction, energy), are checked by the same rows (kBadGain, kBadThreshold) and get
// the same uniform() defaults, so each class adding them by hand repeated the same fields,
// the same rows and the same uniform(). The gain is one per joint (K_I, K_F) or, for the
// scalar energy residual, one number (k_D): kPerJointGain.
#pragma once

#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/scalar.h>

#include <cstdint>
#include <type_traits>

namespace momenta {
namespace residual_detail {

// Default plausibility limits of the Params::uniform() helpers: 0.1 rad per update (100 rad/s
// at 1 kHz) and 100 rad/s; far beyond any arm, so they only catch sensor faults.
constexpr double kDefaultMaxPositionStep = 0.1;
constexpr double kDefaultMaxVelocity = 100.0;

// Derived: the class's own Params (CRTP: uniform() returns it). V: the joint vector.
template <class Derived, class V, bool kPerJointGain = true>
struct ResidualParams {
  using S = typename V::Scalar;
  using Gain = std::conditional_t<kPerJointGain, V, S>;

  Gain gain_per_s = zero_gain();      // K [1/s] (per joint, or the one k_D), > 0 and finite
  V max_position_step = V::Zero();    // per update [rad|m], > 0: a larger |Δq| is a jump
  V max_velocity = V::Zero();         // |velocity| plausibility limit [rad/s|m/s], > 0

  // The same gain on every joint; jump limit default kDefaultMaxPositionStep per update,
  // velocity limit kDefaultMaxVelocity, both far beyond any arm. The class's other fields
  // keep their defaults (a class with more to give states its own uniform() on top of this).
  static Derived uniform(S gain, S max_position_step = scalar::from_double<S>(kDefaultMaxPositionStep)) {
    Derived p;
    if constexpr (kPerJointGain) {
      p.gain_per_s.setConstant(gain);
    } else {
      p.gain_per_s = gain;
    }
    p.max_position_step.setConstant(max_position_step);
    p.max_velocity.setConstant(scalar::from_double<S>(kDefaultMaxVelocity));
    return p;
  }

  // validate()'s rows for these fields: kBadGain for a gain <= 0 or not finite, kBadThreshold
  // for a jump or velocity limit <= 0 or not finite (0 when all are valid). Configuration
  // code (faults.h): compiled for size, as the validate() that calls it.
  MOMENTA_CONFIGURATION std::uint32_t shared_faults() const {
    std::uint32_t bits = 0u;
    if constexpr (kPerJointGain) {
      if (!checks::all_positive_finite(gain_per_s)) bits |= fault::kBadGain;
    } else {
      if (!checks::positive_finite(gain_per_s)) bits |= fault::kBadGain;
    }
    if (!checks::all_positive_finite(max_position_step) || !checks::all_positive_finite(max_velocity)) {
      bits |= fault::kBadThreshold;
    }
    return bits;
  }

 private:
  static Gain zero_gain() {
    if constexpr (kPerJointGain) {
      return V::Zero();
    } else {
      return scalar::from_double<S>(0.0);
    }
  }
};

}  // namespace residual_detail
}  // namespace momenta
