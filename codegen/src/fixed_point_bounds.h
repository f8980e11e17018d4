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
#include <utility>
#include <vector>

#include <Eigen/Core>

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
// symmetric positive definite M do bound them, given lambda_j <= lambda_min(M_0..j(q)) (the
// leading (j+1) x (j+1) block) for every q. With R = D^1/2 L^T (upper triangular, R^T R = M,
// so column k of R has |R_.k|^2 = M_kk and R_kk^2 = D_k):
//   pivots and their partial sums  S_jj^(k) in [lambda_j, M_jj]   (D_j = 1/[(M_0..j)^-1]_jj
//       >= lambda_min(M_0..j); each subtracted term L_jk^2 D_k >= 0)
//   1/D_j in [1/M_jj, 1/lambda_j]
//   off-diagonal partial sums S_ij^(k): |.| <= sqrt(M_ii M_jj)  (entries of a Schur complement
//       of M, which is SPD with a diagonal <= M's)
//   L_ij = R_ji / sqrt(D_j):            |.| <= sqrt(M_ii / lambda_j)
//   L_ik L_jk D_k = R_ki R_kj:          |.| <= sqrt(M_ii M_jj)
// with M_ii the upper end of M_ii's own enclosure. lambda_j (leading_lambda_lower_bounds), for
// an all-revolute chain: with joints > j locked, 2T = qd^T M_0..j qd >= sum_{i<j} mu_i |w_i|^2 +
// mu~_j |w_j|^2, w_i the angular velocity of body i, mu_i = lambda_min(I_c,i) (each body's
// kinetic energy is at least its rotational energy about its centre of mass) and mu~_j =
// sum_{k>=j} mu_k (bodies j..n-1 all turn at w_j; the eigenvalues of a sum of SPD matrices are
// at least the sum of their smallest). qd_i = |w_i - w_i-1| exactly (w_i - w_i-1 = a_i qd_i, a
// unit axis; w_-1 = 0 for the fixed base), so |qd|^2 = sum_c w_c^T K w_c over the three
// components c, K = tridiag(-1, 2, -1) with K_jj = 1 (a path graph's Laplacian pinned at the
// base), and |qd|^2 <= C 2T for C = lambda_max(diag(mu~)^-1/2 K diag(mu~)^-1/2) (a relaxation:
// the w_i are treated as free, which only enlarges the maximum): lambda_min(M_0..j) >= 1/C.
// (The former rule min_i mu_i / 4 is the special case lambda_max(K) < 4 with all mu_i at their
// minimum.) C from Eigen's symmetric eigensolver, raised by 1e-9 of |S|_F for its rounding.
struct LdlFact {
  enum class Kind { kPivotPartial, kPivotInverse, kOffPartial, kL, kLLD };
  int node = -1;
  Kind kind = Kind::kPivotPartial;
  int m_ii = -1;  // node of M_ii (row)
  int m_jj = -1;  // node of M_jj (column)
  int pivot = 0;  // the index j whose lambda_j enters (kPivot*, kL: the column)
  // the fact bounds coefficient * (this node's value): the generator's simplifier may build
  // a quantity as c * x or -x (symbolic.h), and x is then evaluated too (fact_targets)
  double coefficient = 1.0;
};

// lambda_j <= lambda_min(M_0..j(q)) for every q, j = 0..n-1 (the rule above; nonincreasing in
// j, the last one bounds lambda_min(M)); all 0 (no bound) unless every joint is revolute and
// every body's rotational inertia is positive definite (eigenvalues lowered by 1e-9 of the
// trace for their rounding).
std::vector<double> leading_lambda_lower_bounds(const Chain& chain);
// lambda_min(M(q)) >= this for every q: the last of the above (0: none).
double inertia_lambda_lower_bound(const Chain& chain);

// The refinement that applies facts with lambda_j = lambdas[pivot] (nothing when any is <= 0).
Refinement ldl_refinement(std::vector<LdlFact> facts, std::vector<double> lambdas);
// The same with one lambda for every block (valid when lambda <= lambda_min(M), by interlacing).
Refinement ldl_refinement(std::vector<LdlFact> facts, double lambda);

// ---- |h| = |c(q, qd) + g(q)| by norms (bias_norm_bounds) ----
// The interval enclosure of the RNEA's h grows with every rotation matrix it passes (each
// interval product forgets that R is orthogonal: Panda |h_0| <= 12,537 Nm by intervals, where
// h_0 never exceeds ~35 Nm). Norms are kept exactly by rotations, so the Newton-Euler recursion
// (Luh, Walker, Paul 1980; Featherstone 2008 ch. 5) with qdd = 0, in norms, bounds h for every
// state with |qd_i| <= v_i (revolute joints; body i's frame origin o_i on joint i's axis,
// p_i = o_i - o_i-1 fixed in body i-1, c_i the centre of mass offset from o_i):
//   |w_i|  <= W_i  = W_i-1 + v_i                      w_i  = w_i-1 + a_i qd_i
//   |w'_i| <= W'_i = W'_i-1 + W_i-1 v_i               w'_i = w'_i-1 + (w_i-1 x a_i) qd_i
//   |o''_i| <= A_i = A_i-1 + (W'_i-1 + W_i-1^2)|p_i|, A_-1 = |gravity| (base accelerated up by -g)
//   |c''_i| <= A_i + (W'_i + W_i^2)|c_i|
//   |N_i| <= l_max,i W'_i + (l_max,i - l_min,i)/2 W_i^2     N_i = I_i w'_i + w_i x (I_i - s 1) w_i
//   |f_i| <= F_i = m_i |c''_i| + F_i+1,  |n_i| <= |N_i| + |c_i| m_i |c''_i| + N_i+1 + |p_i+1| F_i+1
//   |h_i| = |a_i . n_i| <= |n_i|
// (s = (l_max + l_min)/2 for body i's inertia eigenvalues; the w x s w part is 0.) One entry per
// joint; +inf for a chain with a prismatic joint or without velocity limits.
std::vector<double> bias_norm_bounds(const Chain& chain, const Eigen::Vector3d& gravity);

// ---- the solve qdd = M^-1 (tau - h) with those factors (forward_dynamics_from_terms) ----
// L y = b (b = tau - h), then x = D^-1 y - L^T x. With R as above, u = D^-1/2 y = R^-T b (L =
// R^T D^-1/2), so u_0..k = (R_0..k)^-T b_0..k and |u_0..k|^2 = b_0..k^T (M_0..k)^-1 b_0..k
// <= beta_k^2 / lambda_k, beta_k >= |b_0..k|_2 from |b_i| <= tau_max,i + |h_i| (|tau_i| <= the
// effort limit, |h_i| <= min(its enclosure, bias_norm_bounds)); x = M^-1 b, |x|_2 <= B / lambda
// (B = beta_n-1, lambda = lambda_n-1):
//   y_i = sqrt(D_i) u_i:               |.| <= sqrt(M_ii / lambda_i) beta_i
//   z_i = y_i D_i^-1 = u_i / sqrt(D_i): |.| <= beta_i / lambda_i
//   L_ik y_k = R_ki u_k (k < i):       |.| <= sqrt(M_ii / lambda_k) beta_k
//   forward partial sums of row i after m terms, b_i - sum_{k<m} R_ki u_k:
//                                      |.| <= |b_i| + sqrt(M_ii / lambda_m-1) beta_m-1
//                                      (Cauchy-Schwarz: sum_{k<m} R_ki^2 <= M_ii)
//   L_ki x_k = R_ik x_k / sqrt(D_i) (k > i):  |.| <= sqrt(M_kk / lambda_i) B / lambda
//   backward partial sums of row i after the terms k <= m, z_i - sum_{i<k<=m} L_ki x_k
//     = x_i + sum_{k>m} L_ki x_k = D_i^-1/2 (R_ii x_i + sum_{k>m} R_ik x_k):
//                                      |.| <= sqrt(1 + sum_{k>m} M_kk / lambda_i) B / lambda
//                                      (Cauchy-Schwarz, R_ii^2 = D_i), and also
//                                      |.| <= beta_i / lambda_i + sqrt(sum_{i<k<=m} M_kk / lambda_i) B / lambda
//   x_i:                               |.| <= B / lambda
struct SolveFact {
  enum class Kind { kX, kY, kYD, kLY, kForward, kLX, kBackward };
  int node = -1;
  Kind kind = Kind::kX;
  int i = 0;  // row
  int k = 0;  // kLY: column of L; kLX: row of L; kForward: terms subtracted so far (m);
              // kBackward: the last index subtracted (m)
  double coefficient = 1.0;  // as LdlFact::coefficient
};
struct SolveContext {
  std::vector<int> m_diag;       // node of M_ii per joint
  std::vector<int> h;            // node of h_i per joint
  std::vector<double> tau_max;   // effort limits (0: none -> no facts)
  std::vector<double> h_max;     // bias_norm_bounds (empty or +inf: the enclosure alone)
  std::vector<double> lambdas;   // leading_lambda_lower_bounds (any <= 0: no facts)
};
// Also narrows each h_i's own enclosure to +-h_max,i.
Refinement solve_refinement(std::vector<SolveFact> facts, SolveContext context);

// Both refinements, one after the other (each only intersects).
Refinement both(Refinement a, Refinement b);

// The nodes a fact about quantity x must be recorded on: x itself, and when the simplifier
// built x as c * y or -y (symbolic.h: constants are pulled out of products, signs outwards),
// y with coefficient c (-1), which the emitted code evaluates as well.
inline std::vector<std::pair<int, double>> fact_targets(const sym::Sym& x) {
  std::vector<std::pair<int, double>> t{{x.id(), 1.0}};
  const sym::Graph& g = sym::Sym::current();
  const sym::Node& n = g.node(x.id());
  if (n.op == sym::Op::kNeg) t.emplace_back(n.a, -1.0);
  if (n.op == sym::Op::kMul && g.is_const(n.a) && !g.is_const(n.b)) t.emplace_back(n.b, g.node(n.a).value);
  return t;
}

// M = L D L^T (L unit lower triangular) of a symbolic M, unrolled, D^-1 kept (one division
// per joint): the generator's factorisation (cycle_terms, forward_dynamics), here so that the
// proof's tests and the firmware's error budget build the very same graph. facts
// (optional): what each factor node is (LdlFact); the expressions are the same without.
// Each term L_ik L_jk D_k is formed as L_ik W_jk with W_jk = L_jk D_k, the off-diagonal
// partial sum S_jk^(k) before its scaling by D_k^-1 (the "LD" form: one multiplication per
// term instead of two; Golub & Van Loan, Matrix Computations, alg. 4.1.2).
struct SymbolicLdl {
  std::vector<std::vector<sym::Sym>> L;
  std::vector<sym::Sym> D, Dinv;
};
inline SymbolicLdl symbolic_ldlt(const std::vector<std::vector<sym::Sym>>& M, std::vector<LdlFact>* facts = nullptr) {
  const std::size_t n = M.size();
  SymbolicLdl f;
  f.L.assign(n, std::vector<sym::Sym>(n, sym::Sym(0.0)));
  std::vector<std::vector<sym::Sym>> W(n, std::vector<sym::Sym>(n, sym::Sym(0.0)));  // W_ij = L_ij D_j
  f.D.resize(n);
  f.Dinv.resize(n);
  using K = LdlFact::Kind;
  auto fact = [&](const sym::Sym& x, K kind, std::size_t i, std::size_t j, std::size_t pivot) {
    if (!facts) return;
    for (const auto& t : fact_targets(x))
      facts->push_back({t.first, kind, M[i][i].id(), M[j][j].id(), static_cast<int>(pivot), t.second});
  };
  // Entry (i, j), i >= j, with the first j columns eliminated: M_ij - sum_{k<j} L_ik W_jk.
  // The pivot D_j is the case i == j (L_jk W_jk = L_jk^2 D_k), the entries below it give
  // W_ij; `partial` is what each running sum is (kPivotPartial on the diagonal, else
  // kOffPartial).
  auto eliminated = [&](std::size_t i, std::size_t j, K partial) {
    sym::Sym s = M[i][j];
    fact(s, partial, i, j, j);
    for (std::size_t k = 0; k < j; ++k) {
      const sym::Sym lld = f.L[i][k] * W[j][k];
      s = s - lld;
      fact(lld, K::kLLD, i, j, k);
      fact(s, partial, i, j, j);
    }
    return s;
  };
  for (std::size_t j = 0; j < n; ++j) {
    const sym::Sym d = eliminated(j, j, K::kPivotPartial);
    f.D[j] = d;
    f.Dinv[j] = sym::Sym(1.0) / d;
    fact(f.Dinv[j], K::kPivotInverse, j, j, j);
    for (std::size_t i = j + 1; i < n; ++i) {
      const sym::Sym s = eliminated(i, j, K::kOffPartial);
      W[i][j] = s;
      f.L[i][j] = s * f.Dinv[j];
      fact(f.L[i][j], K::kL, i, j, j);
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
    if (!facts) return;
    for (const auto& t : fact_targets(v))
      facts->push_back({t.first, kind, static_cast<int>(i), static_cast<int>(k), t.second});
  };
  for (std::size_t i = 0; i < n; ++i) {
    sym::Sym s = tau[i] - h[i];
    sf(s, SK::kForward, i, 0);
    for (std::size_t k = 0; k < i; ++k) {
      const sym::Sym ly = f.L[i][k] * y[k];
      s = s - ly;
      sf(ly, SK::kLY, i, k);
      sf(s, SK::kForward, i, k + 1);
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
      sf(s, SK::kBackward, i, k);
    }
    x[i] = s;
    sf(s, SK::kX, i, i);
  }
  return x;
}

}  // namespace momenta::codegen
