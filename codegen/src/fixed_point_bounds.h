// codegen: interval analysis and worst-case rounding error of a generated expression graph,
// for running the generated model in Q-format fixed point (core/include/momenta/fixed_point.h).
//
// Given an interval for every variable (joint positions within their limits, velocities
// within their velocity limits), interval_bounds() gives an enclosure of every node's exact
// value over the whole box: forward propagation in ascending node id order (a topological
// order, symbolic.h) with the textbook interval rules (Moore 1966), each bound rounded
// outwards by one ulp so the double arithmetic of the analysis cannot make it too tight;
// sin/cos take their exact range over the interval (extrema at the critical points inside
// it). A division whose denominator interval contains 0 has no bound: [-inf, +inf], and so
// does everything computed from it. Interval enclosures are sound but pessimistic (the
// dependency problem: x - x gives [-2w, 2w], not 0), so a proven bound may be far above the
// values any state reaches; it is never below them.
//
// error_bounds() gives, per node, a bound on |value computed in Q-format - exact value| for
// a format with resolution u (one LSB), from the node intervals and the input errors:
//   constant        0.5 u (the constant's rounding to the format)
//   variable        the caller's input error (quantisation of the input)
//   a + b, a - b    e_a + e_b            (exact in Q-format unless it saturates)
//   -a              e_a
//   a * b           (|a| + e_a) e_b + |b| e_a + 0.5 u          (round to nearest)
//   a / b           (e_a |b| + |a| e_b) / (|b|min (|b|min - e_b)) + 0.5 u, |b|min > e_b
//   sin a, cos a    e_a + 4 u  (|sin'| <= 1; Fixed's sin is within 3 LSB, fixed_point.h, and
//                               cos(x) = sin(x + pi/2) adds pi/2's 0.5 LSB)
// with |a| the largest magnitude of a's interval. The bound holds as long as no node
// saturates, which the intervals prove when every |node| + error is below the format's range.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "chain.h"
#include "symbolic.h"

namespace momenta::codegen {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool bounded() const { return std::isfinite(lo) && std::isfinite(hi); }
  double magnitude() const { return std::fmax(std::fabs(lo), std::fabs(hi)); }
};

// Called after each node's enclosure is computed (ascending id): may narrow b[id] by facts
// the interval rules cannot see (ldl_refinement below). Must only ever intersect.
using Refinement = std::function<void(int id, std::vector<Interval>& b)>;

// The enclosure of every node of g (index = node id); var_interval(name) for each variable.
std::vector<Interval> interval_bounds(const sym::Graph& g,
                                      const std::function<Interval(const std::string&)>& var_interval,
                                      const Refinement& refine = nullptr);

// ---- the LDL^T factors of the mass matrix (M = L D L^T, L unit lower triangular) ----
// Plain intervals cannot bound them: each pivot D_j = M_jj - sum_k L_jk^2 D_k is a difference
// of overestimated enclosures, which contains 0, so 1/D_j is unbounded. Theorems about a
// symmetric positive definite M do bound them, given lambda_lo <= lambda_min(M(q)) for every q:
//   pivots and their partial sums  S_jj^(k) in [lambda_lo, M_jj]   (Schur complements of M:
//       D_j = 1/[(M_0..j)^-1]_jj >= lambda_min(M_0..j) >= lambda_min(M), Cauchy interlacing;
//       each subtracted term L_jk^2 D_k >= 0)
//   1/D_j in [1/M_jj, 1/lambda_lo]
//   off-diagonal partial sums S_ij^(k): |.| <= sqrt(M_ii M_jj)  (a Schur complement is SPD)
//   L_ij = S_ij^(j) / D_j:              |.| <= sqrt(M_ii / lambda_lo)
//   L_ik L_jk:                          |.| <= sqrt(M_ii M_jj) / lambda_lo
//   L_ik L_jk D_k = S_ik S_jk / S_kk:   |.| <= sqrt(M_ii M_jj)
// with M_ii the upper end of M_ii's own enclosure. lambda_lo (inertia_lambda_lower_bound):
// for an all-revolute chain, 2T = qd^T M qd >= sum_i w_i^T I_c,i w_i >= mu sum_i |w_i|^2 with
// w_i the angular velocity of body i and mu = min_i lambda_min(I_c,i) (the bodies' rotational
// energy alone); qd_i = a_i . (w_i - w_i-1) (unit axes, w_-1 = 0 for the fixed base) gives
// |qd|^2 <= 4 sum_i |w_i|^2, so lambda_min(M(q)) >= mu / 4 for every q.
struct LdlFact {
  enum class Kind { kPivotPartial, kPivotInverse, kOffPartial, kL, kLL, kLLD };
  int node = -1;
  Kind kind = Kind::kPivotPartial;
  int m_ii = -1;  // node of M_ii (row)
  int m_jj = -1;  // node of M_jj (column)
};

// mu / 4 of the rule above for an all-revolute chain whose bodies all have a positive
// definite rotational inertia (eigenvalues from Eigen, lowered by a relative 1e-9 of the
// trace for their rounding); 0 (no bound) otherwise.
double inertia_lambda_lower_bound(const Chain& chain);

// The refinement that applies facts (nothing when lambda_lo <= 0).
Refinement ldl_refinement(std::vector<LdlFact> facts, double lambda_lo);

// ---- the solve qdd = M^-1 (tau - h) with those factors (forward_dynamics_from_terms) ----
// L y = b (b = tau - h), then x = D^-1 y - L^T x. With B >= |b|_2 (|tau_i| <= the effort
// limit, |h_i| <= its enclosure), R = D^1/2 L^T (R^T R = M), lambda = lambda_lo:
//   x = M^-1 b:                       |x_i| <= B / lambda
//   y = L^-1 b = D^1/2 R^-T b:        |y_i| <= sqrt(D_i / lambda) B <= sqrt(M_ii / lambda) B
//   y_i D_i^-1:                       |.| <= B / sqrt(lambda D_i) <= B / lambda
//   L_ik y_k:                         |.| <= sqrt(M_ii M_kk) / lambda B
//   forward partial sums of row i:    b_i - L_i,<m y_<m = b_i - M_i,<m M_<m^-1 b_<m:
//                                     |.| <= |b_i| + sqrt(M_ii tr M) / lambda B
//   L_ki x_k:                         |.| <= sqrt(M_kk / lambda) B / lambda
//   backward partial sums of row i:   x_i + sum_{k >= m} L_ki x_k = D_i^-1/2 (R z)_i for the
//                                     part z of x: |.| <= sqrt(tr M / D_i) |x| <= sqrt(tr M / lambda) B / lambda
struct SolveFact {
  enum class Kind { kX, kY, kYD, kLY, kForward, kLX, kBackward };
  int node = -1;
  Kind kind = Kind::kX;
  int i = 0;  // row
  int k = 0;  // the other index (kLY: column of L, kLX: row of L)
};
struct SolveContext {
  std::vector<int> m_diag;       // node of M_ii per joint
  std::vector<int> h;            // node of h_i per joint
  std::vector<double> tau_max;   // effort limits (0: none -> no facts)
};
Refinement solve_refinement(std::vector<SolveFact> facts, SolveContext context, double lambda_lo);

// Both refinements, one after the other (each only intersects).
Refinement both(Refinement a, Refinement b);

// M = L D L^T (L unit lower triangular) of a symbolic M, unrolled, D^-1 kept (one division
// per joint): the generator's factorisation (cycle_terms, forward_dynamics), here so that the
// proof's tests and the firmware's error budget build the very same graph. facts
// (optional): what each factor node is (LdlFact); the expressions are the same without.
struct SymbolicLdl {
  std::vector<std::vector<sym::Sym>> L;
  std::vector<sym::Sym> D, Dinv;
};
inline SymbolicLdl symbolic_ldlt(const std::vector<std::vector<sym::Sym>>& M, std::vector<LdlFact>* facts = nullptr) {
  const std::size_t n = M.size();
  SymbolicLdl f;
  f.L.assign(n, std::vector<sym::Sym>(n, sym::Sym(0.0)));
  f.D.resize(n);
  f.Dinv.resize(n);
  using K = LdlFact::Kind;
  auto fact = [&](const sym::Sym& x, K kind, std::size_t i, std::size_t j) {
    if (facts) facts->push_back({x.id(), kind, M[i][i].id(), M[j][j].id()});
  };
  for (std::size_t j = 0; j < n; ++j) {
    sym::Sym d = M[j][j];
    fact(d, K::kPivotPartial, j, j);
    for (std::size_t k = 0; k < j; ++k) {
      const sym::Sym ll = f.L[j][k] * f.L[j][k];
      const sym::Sym lld = ll * f.D[k];
      d = d - lld;
      fact(ll, K::kLL, j, j);
      fact(lld, K::kLLD, j, j);
      fact(d, K::kPivotPartial, j, j);
    }
    f.D[j] = d;
    f.Dinv[j] = sym::Sym(1.0) / d;
    fact(f.Dinv[j], K::kPivotInverse, j, j);
    for (std::size_t i = j + 1; i < n; ++i) {
      sym::Sym s = M[i][j];
      fact(s, K::kOffPartial, i, j);
      for (std::size_t k = 0; k < j; ++k) {
        const sym::Sym ll = f.L[i][k] * f.L[j][k];
        const sym::Sym lld = ll * f.D[k];
        s = s - lld;
        fact(ll, K::kLL, i, j);
        fact(lld, K::kLLD, i, j);
        fact(s, K::kOffPartial, i, j);
      }
      f.L[i][j] = s * f.Dinv[j];
      fact(f.L[i][j], K::kL, i, j);
    }
  }
  return f;
}

// Worst-case |Q-format value - exact value| per node (index = node id), +inf where a node is
// unbounded or a divisor's interval comes within its error of 0.
std::vector<double> error_bounds(const sym::Graph& g, const std::vector<Interval>& bounds, double lsb,
                                 const std::function<double(const std::string&)>& var_error);

// The nodes the outputs are computed from (what the emitted code evaluates): flags by id.
std::vector<char> reachable_nodes(const sym::Graph& g, const std::vector<int>& outputs);

// forward_dynamics_from_terms' solve in its operation order (codegen emits it as text),
// x = M^-1 (tau - h) from symbolic_ldlt's factors; facts (optional) as SolveFact.
inline std::vector<sym::Sym> symbolic_solve(const SymbolicLdl& f, const std::vector<sym::Sym>& tau,
                                            const std::vector<sym::Sym>& h, std::vector<SolveFact>* facts = nullptr) {
  const std::size_t n = tau.size();
  std::vector<sym::Sym> y(n), x(n);
  using SK = SolveFact::Kind;
  auto sf = [&](const sym::Sym& v, SK kind, std::size_t i, std::size_t k) {
    if (facts) facts->push_back({v.id(), kind, static_cast<int>(i), static_cast<int>(k)});
  };
  for (std::size_t i = 0; i < n; ++i) {
    sym::Sym s = tau[i] - h[i];
    sf(s, SK::kForward, i, i);
    for (std::size_t k = 0; k < i; ++k) {
      const sym::Sym ly = f.L[i][k] * y[k];
      s = s - ly;
      sf(ly, SK::kLY, i, k);
      sf(s, SK::kForward, i, i);
    }
    y[i] = s;
    sf(s, SK::kY, i, i);
  }
  for (std::size_t i = n; i-- > 0;) {
    sym::Sym s = y[i] * f.Dinv[i];
    sf(s, SK::kYD, i, i);
    for (std::size_t k = i + 1; k < n; ++k) {
      const sym::Sym lx = f.L[k][i] * x[k];
      s = s - lx;
      sf(lx, SK::kLX, i, k);
      sf(s, SK::kBackward, i, i);
    }
    x[i] = s;
    sf(s, SK::kX, i, i);
  }
  return x;
}

}  // namespace momenta::codegen
