// Momenta — Theorem 1's gain condition of the reduced-order velocity observer (seed, last
// slide; A. Cristofaro, A. De Luca, IEEE Control Systems Letters 7, 2023):
//   if |qd| <= v_max, then for any fixed eta > 0 the gain
//       k0 >= (c0 v_max + eta) / lambda_min(M(q))
//   gives local exponential stability of e = qd - qd_hat,
// with c0 the bound of the Christoffel-form Coriolis matrix, |S(q, x)| <= c0 |x| (2-norms),
// over the configurations the arm visits. Where it comes from (reduced_order_velocity_
// observer.h): d/dt (1/2 eᵀ M e) = -k0 eᵀ M e - eᵀ S(q, qd) e + eᵀ S(q, e) e, so the M-norm
// of e decays at least at k0 - c0 (|qd| + |e|) / lambda_min(M) > 0 while |e| < eta / c0.
//
// What is computed here, per configuration q (on the generated model only):
//   S(q, x) is linear in x: S(q, x) = sum_i x_i S_i(q), S_i = S(q, e_i), and with the
//   Christoffel form S(q, a) b = S(q, b) a, so the quadratic form c(q, x) = S(q, x) x
//   (Robot::coriolis_torque) gives every column by polarisation:
//       S_i e_j = (c(q, e_i + e_j) - c(q, e_i) - c(q, e_j)) / 2.
//   |S(q, x)|_2 <= |S(q, x)|_F <= sum_i |x_i| |S_i|_F <= |x| sqrt(sum_i |S_i|_F^2)
//   (Cauchy-Schwarz), so c0(q) = sqrt(sum_i |S_i(q)|_F^2) is a valid (conservative) bound.
//   lambda_min(M(q)) from the cyclic Jacobi eigenvalues of M (identification/symmetric_eigen.h).
// Over a set of configurations (the caller's: e.g. the poses of the planned motion, or a grid
// of the joint ranges) the bound takes max c0 and min lambda_min; a set that misses the worst
// configuration under-estimates the gain (the sup over the workspace is the caller's to cover).
// The speed a given gain k handles (the switching observer's velocity_bound_rad_s for its
// lowest level): v(k) = (k lambda_min - eta) / c0.
//
// Host or configuration-time code: N(N+1)/2 + N Coriolis evaluations and one N x N Jacobi
// decomposition per configuration, no heap.
// Failures (result held, fault bits only ever set): count < 1, v_max < 0, eta <= 0 or any
// input non-finite -> kInvalidInput + kNonFiniteInput/kBadGain; M not positive definite at
// some q (lambda_min <= 0: a model error) -> kIllConditioned + kIllConditioned.
#pragma once

#include <momenta/faults.h>
#include <momenta/symmetric_eigen.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cmath>

namespace momenta::estimation {

struct ObserverGainBound {
  double c0 = 0.0;          // max over the configurations of sqrt(sum_i |S_i(q)|_F^2)
  double lambda_min = 0.0;  // min over the configurations of lambda_min(M(q)) [kg m^2]
  double lambda_max = 0.0;  // max over the configurations of lambda_max(M(q)) (|e| <= sqrt(kappa) |e|_M-decay)
  double k0_min = 0.0;      // (c0 v_max + eta) / lambda_min [1/s]
};

// c0(q) = sqrt(sum_i |S(q, e_i)|_F^2) at one configuration (header comment).
template <class Robot>
double christoffel_bound(const typename Robot::template Vector<double>& q) {
  using V = typename Robot::template Vector<double>;
  constexpr int n = Robot::kDof;
  V c_unit[n];
  for (int i = 0; i < n; ++i) {
    V e = V::Zero();
    e(i) = 1.0;
    Robot::coriolis_torque(q, e, c_unit[i]);
  }
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      V col;
      if (i == j) {
        col = c_unit[i];  // S_i e_i = c(q, e_i)
      } else {
        V e = V::Zero();
        e(i) = 1.0;
        e(j) = 1.0;
        V c_ij;
        Robot::coriolis_torque(q, e, c_ij);
        col = 0.5 * (c_ij - c_unit[i] - c_unit[j]);  // S_i e_j = S_j e_i
      }
      // column j of S_i and column i of S_j are the same vector
      sum += (i == j ? 1.0 : 2.0) * col.squaredNorm();
    }
  }
  return std::sqrt(sum);
}

// lambda_min and lambda_max of M(q) at one configuration.
template <class Robot>
void mass_eigen_range(const typename Robot::template Vector<double>& q, double& lo, double& hi) {
  typename Robot::template Matrix<double> M;
  Robot::mass_matrix(q, M);
  const auto eig = identification::symmetric_eigen<double, Robot::kDof>(M);
  lo = hi = eig.values(0);
  for (int i = 1; i < Robot::kDof; ++i) {
    lo = eig.values(i) < lo ? eig.values(i) : lo;
    hi = hi < eig.values(i) ? eig.values(i) : hi;
  }
}
template <class Robot>
double mass_lambda_min(const typename Robot::template Vector<double>& q) {
  double lo = 0.0, hi = 0.0;
  mass_eigen_range<Robot>(q, lo, hi);
  return lo;
}

// Theorem 1's gain over `count` configurations: out.c0, out.lambda_min and out.k0_min.
template <class Robot>
Status theorem1_gain(const typename Robot::template Vector<double>* poses, int count, double v_max, double eta,
                     ObserverGainBound& out, FaultWord& faults) {
  if (poses == nullptr || count < 1 || !std::isfinite(v_max) || v_max < 0.0 || !std::isfinite(eta) || !(eta > 0.0)) {
    faults.set(fault::kBadGain);
    return Status::kInvalidInput;
  }
  ObserverGainBound b;
  b.lambda_min = 0.0;
  for (int k = 0; k < count; ++k) {
    if (!poses[k].allFinite()) {
      faults.set(fault::kNonFiniteInput);
      return Status::kInvalidInput;
    }
    const double c0 = christoffel_bound<Robot>(poses[k]);
    double lm = 0.0, lM = 0.0;
    mass_eigen_range<Robot>(poses[k], lm, lM);
    b.c0 = c0 > b.c0 ? c0 : b.c0;
    b.lambda_min = (k == 0 || lm < b.lambda_min) ? lm : b.lambda_min;
    b.lambda_max = lM > b.lambda_max ? lM : b.lambda_max;
  }
  if (!(b.lambda_min > 0.0) || !std::isfinite(b.c0)) {
    faults.set(fault::kIllConditioned);
    return Status::kIllConditioned;
  }
  b.k0_min = (b.c0 * v_max + eta) / b.lambda_min;
  out = b;
  return Status::kOk;
}

// The speed a gain k handles by Theorem 1 (0 when k lambda_min <= eta): v = (k lambda_min - eta) / c0.
inline double theorem1_speed(const ObserverGainBound& b, double k, double eta) {
  const double v = (k * b.lambda_min - eta) / b.c0;
  return b.c0 > 0.0 && v > 0.0 ? v : 0.0;
}

}  // namespace momenta::estimation
