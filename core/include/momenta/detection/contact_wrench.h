// Momenta — contact force / wrench identification from the momentum residual (seed:
// "Isolation and identification"; r ≈ τ_K = J_Kᵀ(q) F_K).
//
// Given the contact body k (from isolation, or known: e.g. the tool) and a point on it
// (known or assumed, body frame), solve J_Kᵀ F = r for F in the damped least-squares sense
//     F = argmin ‖J_Kᵀ F − r‖² + λ²‖F‖²  =  (J_K J_Kᵀ + λ² I)⁻¹ J_K r
// with J_K the point Jacobian (Robot::point_jacobian) restricted to
//     kForce:  its 3 linear rows       -> F = contact force [N] (a point contact: the usual
//              assumption for link collisions, no moment transmitted)
//     kWrench: all 6 rows              -> F = [force N; moment Nm about the point]
// Its columns after k are zero, so only the joints up to the contact link take part —
// "J_K restricted to the joints up to the link" is automatic.
//
// Computed through the eigen-decomposition J_K J_Kᵀ = V diag(s_i²) Vᵀ (cyclic Jacobi,
// identification/symmetric_eigen.h; 3x3 or 6x6): s_i are the singular values of J_K, and
//     F = V diag(1 / (s_i² + λ²)) Vᵀ J_K r.
// Damping (Nakamura & Hanafusa / Maciejewski & Klein's variable damping):
//     λ² = 0                                   if s_min >= singular_value_floor
//     λ² = λ_max² (1 − (s_min / floor)²)       otherwise
// so a well-conditioned estimate is the exact least-squares solution (no bias), and near a
// singular configuration the damping rises smoothly to λ_max instead of dividing by ~0.
// Units: s in m (kForce; for kWrench the rotational rows are dimensionless, the
// floor/λ_max then mix units — choose them for the force rows' scale).
//
// Conditioning report: s_min, s_max, s_max/s_min (+inf-ish as S's highest() when s_min =
// 0), the λ used, and the fit error ‖J_Kᵀ F − r‖ (large when the assumed point or body is
// wrong). When s_min < singular_value_floor the estimate is damped and meaningless in the
// directions of the small singular values: Status::kIllConditioned + fault::kIllConditioned,
// result still written (the caller decides). A contact on a body with fewer joints up to it
// than unknowns (3 for kForce, 6 for kWrench) is always ill-conditioned (rank of J_K).
//
// Bad input: body out of range -> kInvalidInput + fault::kBadIndex; NaN/Inf in q, r or the
// point -> kInvalidInput + fault::kNonFiniteInput; params invalid (floor or λ_max not finite
// or <= 0) -> kInvalidParameter + fault::kBadGain. The result is held on all of these.
//
// Cost: one point Jacobian, a 3x3 (6x6) product and Jacobi decomposition; no heap.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/fixed_point.h>
#include <momenta/symmetric_eigen.h>
#include <momenta/robot_types.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

#include <cstdint>

namespace momenta {

enum class ContactModel : std::uint8_t { kForce = 0, kWrench = 1 };

template <class Robot, class S = double, ContactModel Model = ContactModel::kForce>
class ContactWrenchEstimator {
 public:
  MOMENTA_ROBOT_TYPES(Robot, S);
  static constexpr int kRows = Model == ContactModel::kForce ? 3 : 6;
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using Wrench = Eigen::Matrix<S, kRows, 1>;
  using RowsJacobian = Eigen::Matrix<S, kRows, kDof>;

  struct Params {
    S singular_value_floor = scalar::from_double<S>(0.02);  // [m]: below -> kIllConditioned
    S max_damping = scalar::from_double<S>(0.02);           // λ_max [m]
    Status validate(FaultWord* faults = nullptr) const {
      const bool ok = scalar::isfinite(singular_value_floor) && S(0) < singular_value_floor &&
                      scalar::isfinite(max_damping) && S(0) < max_damping;
      return contract::report(ok ? 0u : fault::kBadGain, faults);
    }
  };

  struct Result {
    Wrench wrench = Wrench::Zero();  // kForce: F [N]; kWrench: [F N; moment Nm]
    S singular_min = S(0);
    S singular_max = S(0);
    S condition_number = S(0);       // s_max / s_min
    S damping = S(0);                // λ used
    S fit_error = S(0);              // ‖J_Kᵀ F − r‖ [Nm]
    bool well_conditioned = false;   // s_min >= floor
  };

  ContactWrenchEstimator() { set_params(Params{}); }
  explicit ContactWrenchEstimator(const Params& params) { set_params(params); }

  Status set_params(const Params& params, FaultWord* faults = nullptr) {
    const Status status = contract::store_params(params_, params_faults_, params, faults);
    return status;
  }

  // r: momentum residual [Nm|N]; body: contact body index (0..kDof-1); point_in_body [m];
  // q [rad|m]. Returns kOk, kIllConditioned (result written, see header) or a bad-input
  // status (result held).
  Status estimate(const Vector& r, int body, const Vector3& point_in_body, const Vector& q,
                  FaultWord& faults) {
    Status status = Status::kOk;
    if (params_faults_ != 0u) {
      faults.set(params_faults_);
      status = Status::kInvalidParameter;
    }
    bool finite = true;
    for (int j = 0; j < kDof; ++j) finite = finite && scalar::isfinite(r(j)) && scalar::isfinite(q(j));
    for (int i = 0; i < 3; ++i) finite = finite && scalar::isfinite(point_in_body(i));
    if (!finite) {
      faults.set(fault::kNonFiniteInput);
      if (status == Status::kOk) status = Status::kInvalidInput;
    }
    if (body < 0 || body >= kDof) {
      faults.set(fault::kBadIndex);
      if (status == Status::kOk) status = Status::kInvalidInput;
    }
    if (status != Status::kOk) return status;

    typename Robot::template Jacobian<S> J;
    Robot::point_jacobian(body, point_in_body, q, J);
    const RowsJacobian JK = J.template topRows<kRows>();
    Eigen::Matrix<S, kRows, kRows> A;
    A.noalias() = JK * JK.transpose();
    const identification::SymmetricEigen<S, kRows> eig = identification::symmetric_eigen<S, kRows>(A);

    Result res;
    S lambda_min = eig.values(0), lambda_max = eig.values(0);
    for (int i = 1; i < kRows; ++i) {
      lambda_min = eig.values(i) < lambda_min ? eig.values(i) : lambda_min;
      lambda_max = lambda_max < eig.values(i) ? eig.values(i) : lambda_max;
    }
    if (lambda_min < S(0)) lambda_min = S(0);  // rounding of a rank-deficient J Jᵀ
    res.singular_min = scalar::sqrt(lambda_min);
    res.singular_max = scalar::sqrt(lambda_max);
    // s_max/s_min, or highest() when s_min is below s_max·epsilon (rank deficient: the
    // quotient would overflow or mean nothing).
    res.condition_number = res.singular_max * Eigen::NumTraits<S>::epsilon() < res.singular_min
                               ? res.singular_max / res.singular_min
                               : Eigen::NumTraits<S>::highest();
    const S floor = params_.singular_value_floor;
    res.well_conditioned = !(res.singular_min < floor);
    S lambda2 = S(0);
    if (!res.well_conditioned) {
      const S ratio = res.singular_min / floor;
      lambda2 = params_.max_damping * params_.max_damping * (S(1) - ratio * ratio);
    }
    res.damping = scalar::sqrt(lambda2);

    // F = V diag(1/(s_i² + λ²)) Vᵀ J_K r
    Wrench b;
    b.noalias() = JK * r;
    Wrench c;
    c.noalias() = eig.vectors.transpose() * b;
    for (int i = 0; i < kRows; ++i) {
      const S denom = (eig.values(i) < S(0) ? S(0) : eig.values(i)) + lambda2;
      c(i) = S(0) < denom ? c(i) / denom : S(0);
    }
    res.wrench.noalias() = eig.vectors * c;
    Vector fit;
    fit.noalias() = JK.transpose() * res.wrench;
    fit -= r;
    res.fit_error = fit.norm();
    result_ = res;
    faults.set(fixed_point::take_saturation_fault_for<S>());
    if (!res.well_conditioned) {
      faults.set(fault::kIllConditioned);
      return Status::kIllConditioned;
    }
    return Status::kOk;
  }

  const Result& result() const { return result_; }

 private:
  Params params_;
  std::uint32_t params_faults_ = 0;
  Result result_;
};

}  // namespace momenta
