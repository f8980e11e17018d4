// Momenta — the least-squares part both payload identifications share (payload.h: mass and
// CoM from static poses, 4 parameters; payload_dynamic.h: the 10 inertial parameters from
// small motions): the normal equations they accumulate and the checks their estimate() makes.
//
// Normal equations of y = Y θ over all samples (Y: rows x N regressor, y: rows):
//   A = Σ YᵀY,  b = Σ Yᵀy,  yy = Σ yᵀy
// fixed N x N memory whatever the number of samples, and for any θ the residual sum of squares
//   SSR(θ) = Σ‖y − Yθ‖² = yy − 2θᵀb + θᵀAθ
// (clamped at 0: rounding can take the difference of large sums below it).
//
// Checks of estimate(), in this order (both headers' "Checks"):
//   fewer than min_samples samples            -> kNotInitialised + fault::kNotInitialised
//   excitation < min_excitation                -> kIllConditioned + fault::kIllConditioned +
//                                                 fault::kEstimateRejected
//   not plausible (mass, CoM, fit; the caller's -> kIllConditioned + fault::kEstimateRejected
//   own extra conditions)
#pragma once

#include <momenta/faults.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

namespace momenta {
namespace identification {

template <int N, class S>
struct NormalEquations {
  using Matrix = Eigen::Matrix<S, N, N>;
  using Vector = Eigen::Matrix<S, N, 1>;

  Matrix A = Matrix::Zero();
  Vector b = Vector::Zero();
  S yy = S(0);
  int count = 0;  // samples accumulated

  void reset() {
    A.setZero();
    b.setZero();
    yy = S(0);
    count = 0;
  }
  // One sample: Y (rows x N) and y (rows).
  template <class Regressor, class Measured>
  void add(const Regressor& Y, const Measured& y) {
    A.noalias() += Y.transpose() * Y;
    b.noalias() += Y.transpose() * y;
    yy += y.squaredNorm();
    ++count;
  }
  // SSR(θ) of the header comment, >= 0.
  S residual_sum_of_squares(const Vector& theta) const {
    S ssr = yy - S(2) * theta.dot(b) + theta.dot(A * theta);
    if (ssr < S(0)) ssr = S(0);
    return ssr;
  }
};

// First check: true (and kNotInitialised set) when fewer than min_samples were accumulated.
inline bool too_few_samples(int count, int min_samples, FaultWord& faults) {
  if (!(count < min_samples)) return false;
  faults.set(fault::kNotInitialised);
  return true;
}

// The plausibility both estimators require of an estimate: mass within [min_mass,
// max_mass], CoM within max_com_distance of the body origin, fit RMS within max_fit_rms
// (P: either estimator's Params, which name these limits alike).
template <class P, class S, class V3>
bool plausible_payload(const P& params, S mass, const V3& com, S fit_rms) {
  return !(mass < params.min_mass) && !(params.max_mass < mass) && !(params.max_com_distance < com.norm()) &&
         !(params.max_fit_rms < fit_rms);
}

// The last two checks: kOk when the estimate may be applied, otherwise the status to
// return with its fault bits set.
template <class S>
Status judge_estimate(S excitation, S min_excitation, bool plausible, FaultWord& faults) {
  if (excitation < min_excitation) {
    faults.set(fault::kIllConditioned | fault::kEstimateRejected);
    return Status::kIllConditioned;
  }
  if (!plausible) {
    faults.set(fault::kEstimateRejected);
    return Status::kIllConditioned;
  }
  return Status::kOk;
}

}  // namespace identification
}  // namespace momenta
