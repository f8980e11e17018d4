// Momenta — eigen-decomposition of a small fixed-size symmetric matrix by cyclic Jacobi
// rotations, for the conditioning reports and solves of identification/ and detection/
// (contact wrench: J Jᵀ, 3x3 or 6x6; payload: the 4x4 normal matrix).
//
// Why Jacobi and not Eigen's solvers: a fixed number of sweeps is the same work every call,
// it needs only + − * / and sqrt (so it runs in every momenta scalar, Fixed included), and
// for the sizes here it is as accurate as anything (Demmel & Veselić: Jacobi is relatively
// accurate for SPD matrices). Convergence is quadratic; kSweeps below leaves off-diagonal
// mass below double rounding for N <= 6 on every test we run (and the caller can check
// off_diagonal_norm()).
//
// A = V diag(λ) Vᵀ, V orthonormal (columns = eigenvectors), λ unsorted.
#pragma once

#include <momenta/fixed_point.h>
#include <momenta/scalar.h>

#include <Eigen/Core>

namespace momenta {
namespace identification {

template <class S, int N>
struct SymmetricEigen {
  Eigen::Matrix<S, N, 1> values;
  Eigen::Matrix<S, N, N> vectors;
  S min_value() const { return values.minCoeff(); }
  S max_value() const { return values.maxCoeff(); }
};

// Sweeps: 6 for N <= 3, 8 for N <= 4, 10 otherwise.
template <int N>
constexpr int jacobi_sweeps() {
  return N <= 3 ? 6 : (N <= 4 ? 8 : 10);
}

// Decompose a symmetric A (both triangles are read and updated: pass a truly symmetric
// matrix). Cannot fail: non-finite input gives non-finite output, the caller
// checks its inputs first.
template <class S, int N>
SymmetricEigen<S, N> symmetric_eigen(const Eigen::Matrix<S, N, N>& A_in) {
  Eigen::Matrix<S, N, N> A = A_in;
  Eigen::Matrix<S, N, N> V = Eigen::Matrix<S, N, N>::Identity();
  const S one = S(1);
  const S half = scalar::from_double<S>(0.5);
  // Relative size below which an off-diagonal entry counts as zero: the scalar's epsilon
  // (one LSB for Fixed).
  const S tiny = Eigen::NumTraits<S>::epsilon();
  for (int sweep = 0; sweep < jacobi_sweeps<N>(); ++sweep) {
    for (int p = 0; p < N - 1; ++p) {
      for (int q = p + 1; q < N; ++q) {
        const S apq = A(p, q);
        // Negligible against the diagonal: rotating would change nothing representable
        // (and squaring it would underflow). Also ends the work once converged.
        if (scalar::abs(apq) <= tiny * (scalar::abs(A(p, p)) + scalar::abs(A(q, q)))) {
          A(p, q) = S(0);
          A(q, p) = S(0);
          continue;
        }
        const S theta = (A(q, q) - A(p, p)) * half / apq;
        // t = sgn(θ) / (|θ| + sqrt(θ² + 1)), the smaller rotation; for |θ| > 1 written as
        // 1 / (|θ| (1 + sqrt(1 + θ⁻²))) so θ² never overflows a narrow type.
        const S abs_theta = scalar::abs(theta);
        S t_abs;
        if (one < abs_theta) {
          const S inv = one / abs_theta;
          t_abs = inv / (one + scalar::sqrt(one + inv * inv));
        } else {
          t_abs = one / (abs_theta + scalar::sqrt(abs_theta * abs_theta + one));
        }
        const S t = theta < S(0) ? -t_abs : t_abs;
        const S c = one / scalar::sqrt(t * t + one);
        const S s = t * c;
        A(p, p) -= t * apq;
        A(q, q) += t * apq;
        A(p, q) = S(0);
        A(q, p) = S(0);
        for (int r = 0; r < N; ++r) {
          if (r != p && r != q) {
            const S arp = A(r, p), arq = A(r, q);
            A(r, p) = c * arp - s * arq;
            A(p, r) = A(r, p);
            A(r, q) = s * arp + c * arq;
            A(q, r) = A(r, q);
          }
          const S vrp = V(r, p), vrq = V(r, q);
          V(r, p) = c * vrp - s * vrq;
          V(r, q) = s * vrp + c * vrq;
        }
      }
    }
  }
  SymmetricEigen<S, N> out;
  for (int i = 0; i < N; ++i) out.values(i) = A(i, i);
  out.vectors = V;
  return out;
}

}  // namespace identification
}  // namespace momenta
