// Momenta — dynamically consistent null-space projection (seed: "Dynamically consistent
// solution, inertia-weighted pseudoinverse").
//
//   Λ = (J M⁻¹ Jᵀ)⁻¹            effective Cartesian inertia of the task
//   H_M = Λ J M⁻¹               dynamically consistent generalised inverse of Jᵀ
//   N = I − Jᵀ H_M = I − Jᵀ Λ J M⁻¹
//
// Any torque τ₀ projected as N τ₀ produces no task acceleration: ẍ = J M⁻¹ (N τ₀) + … and
// J M⁻¹ N = J M⁻¹ − (J M⁻¹ Jᵀ) Λ (J M⁻¹) = 0. So a reaction (reflex) torque N K_R r can move
// the arm in its self-motions while the Cartesian task is kept (seed: "Cartesian task
// preservation").
//
// Task rows: a 6-bit mask picks the task coordinates (bits 0..2 linear x y z, 3..5 angular,
// root frame, the generated Jacobian's row order). Dropped rows are zeroed in J and given a
// unit diagonal in J M⁻¹ Jᵀ, so the 6x6 solve stays regular and the dropped rows contribute
// nothing (fixed-size, same work whatever the mask). Dropping the orientation rows is the
// supervisor's "relax" (reaction/task_preservation.h).
//
// Damping: Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹ with λ >= 0 (λ = 0: exact). Near a singularity the undamped
// Λ blows up; with λ > 0 the identity J M⁻¹ N = λ² Λ J M⁻¹ holds instead of 0. When the
// smallest pivot of the LDLᵀ of J M⁻¹ Jᵀ + λ² I is below min_pivot the projection is reported
// kIllConditioned (+ fault::kIllConditioned) and N = 0 is written (project nothing: safe).
//
// Cost: one M, one LDLᵀ of M (N×N) and one 6×6 LDLᵀ. No heap.
#pragma once

#include <momenta/faults.h>
#include <momenta/input_checks.h>
#include <momenta/scalar.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cstdint>

namespace momenta {

namespace task_rows {
constexpr std::uint8_t kLinear = 0x07u;   // x y z
constexpr std::uint8_t kAngular = 0x38u;  // ωx ωy ωz
constexpr std::uint8_t kFull = 0x3Fu;
}  // namespace task_rows

template <class Robot, class S = double>
struct DynamicallyConsistentProjection {
  using Vector = typename Robot::template Vector<S>;
  using Matrix = typename Robot::template Matrix<S>;
  using Jacobian = typename Robot::template Jacobian<S>;
  using Matrix6 = Eigen::Matrix<S, 6, 6>;

  Matrix projector = Matrix::Zero();  // N = I − Jᵀ Λ J M⁻¹ (applied as N τ₀)
  Matrix6 lambda = Matrix6::Zero();   // Λ (dropped rows: identity block)
  Jacobian masked_jacobian = Jacobian::Zero();
  Matrix mass_matrix = Matrix::Zero();

  // N from the state's M(q) and the task Jacobian J (rows per row_mask). damping >= 0,
  // min_pivot > 0. Returns kOk, kInvalidParameter (+kBadGain: damping < 0 / min_pivot <= 0 /
  // not finite), kInvalidInput (+kNonFiniteInput) or kIllConditioned (+kIllConditioned, N = 0).
  Status compute(const Vector& q, const Jacobian& J, std::uint8_t row_mask, S damping, S min_pivot,
                 FaultWord& faults) {
    if (!checks::non_negative_finite(damping) || !checks::positive_finite(min_pivot)) {
      faults.set(fault::kBadGain);
      projector.setZero();
      return Status::kInvalidParameter;
    }
    bool finite = checks::all_finite(q);
    for (int c = 0; c < Robot::kDof; ++c) finite = checks::all_finite(typename Robot::template Vector6<S>(J.col(c))) && finite;
    if (!finite) {
      faults.set(fault::kNonFiniteInput);
      projector.setZero();
      return Status::kInvalidInput;
    }
    Robot::mass_matrix(q, mass_matrix);
    masked_jacobian = J;
    for (int row = 0; row < 6; ++row) {
      if ((row_mask & (1u << row)) == 0u) masked_jacobian.row(row).setZero();
    }
    const Eigen::LDLT<Matrix> mass_ldlt(mass_matrix);
    // M⁻¹ Jᵀ (N×6)
    // Column by column: a matrix right-hand side goes through Eigen's blocked triangular
    // solver, which takes a scratch buffer from the heap where alloca is unavailable
    // (bare-metal newlib); vector solves never allocate.
    Eigen::Matrix<S, Robot::kDof, 6> minv_jt;
    for (int c = 0; c < 6; ++c) {
      const typename Robot::template Vector<S> column = masked_jacobian.row(c).transpose();
      minv_jt.col(c) = mass_ldlt.solve(column);
    }
    Matrix6 a = masked_jacobian * minv_jt;
    for (int row = 0; row < 6; ++row) {
      if ((row_mask & (1u << row)) == 0u) {
        a.row(row).setZero();
        a.col(row).setZero();
        a(row, row) = S(1);
      } else {
        a(row, row) += damping * damping;
      }
    }
    const Eigen::LDLT<Matrix6> task_ldlt(a);
    S smallest = task_ldlt.vectorD()(0);
    for (int i = 1; i < 6; ++i) smallest = scalar::min(smallest, task_ldlt.vectorD()(i));
    if (!(min_pivot < smallest)) {
      faults.set(fault::kIllConditioned);
      projector.setZero();
      return Status::kIllConditioned;
    }
    for (int c = 0; c < 6; ++c) {
      const typename Robot::template Vector6<S> unit = Robot::template Vector6<S>::Unit(c);
      lambda.col(c) = task_ldlt.solve(unit);
    }
    // N = I − Jᵀ Λ (J M⁻¹) ; J M⁻¹ = (M⁻¹ Jᵀ)ᵀ since M is symmetric.
    projector = Matrix::Identity() - masked_jacobian.transpose() * lambda * minv_jt.transpose();
    return Status::kOk;
  }
};

}  // namespace momenta
