// The fixed-point proof of the generator (codegen/src/fixed_point_bounds.h) against
// independent evaluations of the same expression graph:
//  - enclosures: every node's exact value (the graph evaluated in double) at states on the
//    boundary of the box (each joint at a limit, each velocity at +-its limit) and inside it
//    lies within its interval; and the same check, given a box half as wide in qd, is seen to
//    fail (so the sampling does reach the limits and the check is not blind);
//  - rounding: the graph evaluated in momenta::Q31_32 (core's Fixed, the firmware's
//    arithmetic) differs from the double evaluation by at most the node's error bound;
//  - the Panda's momentum-residual terms (p, g, S^T qd: what residual_terms evaluates) are
//    bounded; the LDL^T factors of M are unbounded by plain intervals (the pivots' enclosures
//    contain 0) and bounded with the SPD facts (ldl_refinement), whose enclosures the sampled
//    factors also respect (a numerical check of the theorems behind them, including the
//    leading blocks' lambda_min(M_0..j) bounds, checked against Eigen's eigenvalues of M(q));
//  - the observer's solve (forward_dynamics_from_terms): every node below 2^30 with the norm
//    facts and the Newton-Euler bound on |h|, sampled values inside, and a lambda or an |h|
//    bound made too tight is seen to fail.
#include <momenta/fixed_point.h>

#include "chain.h"
#include "dynamics_algorithms.h"
#include "fixed_point_bounds.h"
#include "symbolic.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "panda_chain.h"

#include <CppUTest/TestHarness.h>

namespace cg = momenta::codegen;
namespace sym = momenta::codegen::sym;
using momenta::Q31_32;

namespace {

struct Built {
  sym::Graph g;
  std::vector<int> residual_outputs;  // p, g, S^T qd
  std::vector<int> ldl_outputs;       // D^-1 and L of the LDL^T of M
  std::vector<cg::LdlFact> facts;     // as codegen's ldlt() records them
  std::vector<int> solve_outputs;     // qdd = M^-1 (tau - h) by forward_dynamics_from_terms' solve
  int solve_first_node = 0;           // the solve's nodes are those from here on
  std::vector<cg::SolveFact> solve_facts;
  cg::SolveContext solve_context;
  cg::Chain chain;
};

void build(Built& b) {
  b.chain = codegen_test::load_panda_chain();
  sym::GraphScope scope(b.g);
  const int n = static_cast<int>(b.chain.joints.size());
  std::vector<sym::Sym> q, qd;
  for (int i = 0; i < n; ++i) q.push_back(sym::Sym::variable("q(" + std::to_string(i) + ")"));
  for (int i = 0; i < n; ++i) qd.push_back(sym::Sym::variable("qd(" + std::to_string(i) + ")"));
  cg::ChainAlgorithms<sym::Sym> alg(b.chain, q);
  std::vector<sym::Sym> p, stqd;
  alg.momentum_and_christoffel_transpose_qd(qd, p, stqd);
  const std::vector<sym::Sym> zero(static_cast<std::size_t>(n), sym::Sym(0.0));
  const std::vector<sym::Sym> grav = alg.inverse_dynamics(zero, zero, Eigen::Vector3d(0.0, 0.0, -9.81));
  for (int i = 0; i < n; ++i) {
    b.residual_outputs.push_back(p[static_cast<std::size_t>(i)].id());
    b.residual_outputs.push_back(grav[static_cast<std::size_t>(i)].id());
    b.residual_outputs.push_back(stqd[static_cast<std::size_t>(i)].id());
  }
  // The LDL^T factors of M as the generator forms them (symbolic_ldlt), with their facts.
  const auto M = alg.mass_matrix();
  const cg::SymbolicLdl f = cg::symbolic_ldlt(M, &b.facts);
  for (std::size_t i = 0; i < f.Dinv.size(); ++i) {
    b.ldl_outputs.push_back(f.Dinv[i].id());
    for (std::size_t k = 0; k < i; ++k) b.ldl_outputs.push_back(f.L[i][k].id());
  }
  // the observer's solve with |tau| within the effort limits
  const std::vector<sym::Sym> h = alg.inverse_dynamics(qd, zero, Eigen::Vector3d(0.0, 0.0, -9.81));
  std::vector<sym::Sym> tau;
  for (int i = 0; i < n; ++i) tau.push_back(sym::Sym::variable("tau(" + std::to_string(i) + ")"));
  b.solve_first_node = b.g.size();
  const std::vector<sym::Sym> x = cg::symbolic_solve(f, tau, h, &b.solve_facts);
  for (int i = 0; i < n; ++i) {
    b.solve_outputs.push_back(x[static_cast<std::size_t>(i)].id());
    b.solve_context.m_diag.push_back(M[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)].id());
    b.solve_context.h.push_back(h[static_cast<std::size_t>(i)].id());
    b.solve_context.tau_max.push_back(b.chain.joints[static_cast<std::size_t>(i)].effort_limit);
  }
  b.solve_context.lambdas = cg::leading_lambda_lower_bounds(b.chain);
  b.solve_context.h_max = cg::bias_norm_bounds(b.chain, Eigen::Vector3d(0.0, 0.0, -9.81));
}

int joint_of(const std::string& name, const std::string& base) {
  if (name.compare(0, base.size() + 1, base + "(") != 0) return -1;
  return std::stoi(name.substr(base.size() + 1));
}

// Every node of g evaluated in T at (q, qd).
template <class T>
std::vector<T> evaluate(const sym::Graph& g, const std::vector<double>& q, const std::vector<double>& qd,
                        const std::vector<double>& tau) {
  std::vector<T> v(static_cast<std::size_t>(g.size()));
  for (int id = 0; id < g.size(); ++id) {
    const sym::Node& n = g.node(id);
    const T a = n.a >= 0 ? v[static_cast<std::size_t>(n.a)] : T();
    const T b = n.b >= 0 ? v[static_cast<std::size_t>(n.b)] : T();
    T r{};
    switch (n.op) {
      case sym::Op::kConst: r = T(n.value); break;
      case sym::Op::kVar: {
        const std::string& name = g.variable_name(n.var);
        const int jq = joint_of(name, "q"), jv = joint_of(name, "qd"), jt = joint_of(name, "tau");
        r = T(jq >= 0 ? q[static_cast<std::size_t>(jq)] : jv >= 0 ? qd[static_cast<std::size_t>(jv)] : tau[static_cast<std::size_t>(jt)]);
        break;
      }
      case sym::Op::kAdd: r = a + b; break;
      case sym::Op::kSub: r = a - b; break;
      case sym::Op::kMul: r = a * b; break;
      case sym::Op::kDiv: r = a / b; break;
      case sym::Op::kNeg: r = -a; break;
      case sym::Op::kSin: { using std::sin; using momenta::sin; r = sin(a); break; }
      case sym::Op::kCos: { using std::cos; using momenta::cos; r = cos(a); break; }
    }
    v[static_cast<std::size_t>(id)] = r;
  }
  return v;
}

double to_double(Q31_32 x) { return x.to_double(); }

struct Sampler {
  std::uint64_t s = 12345u;
  double uniform() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};

// States: every fourth one inside the box, the others with each coordinate at a limit.
void state(const cg::Chain& c, Sampler& rng, int k, std::vector<double>& q, std::vector<double>& qd,
           std::vector<double>& tau) {
  const std::size_t n = c.joints.size();
  q.assign(n, 0.0);
  qd.assign(n, 0.0);
  tau.assign(n, 0.0);
  for (std::size_t j = 0; j < n; ++j) {
    const cg::ChainJoint& cj = c.joints[j];
    const double u = rng.uniform(), w = rng.uniform();
    const double t = rng.uniform();
    if (k % 4 == 0) {
      q[j] = cj.lower + u * (cj.upper - cj.lower);
      qd[j] = (2.0 * w - 1.0) * cj.velocity_limit;
      tau[j] = (2.0 * t - 1.0) * cj.effort_limit;
    } else {
      q[j] = u < 0.5 ? cj.lower : cj.upper;
      qd[j] = w < 0.5 ? -cj.velocity_limit : cj.velocity_limit;
      tau[j] = t < 0.5 ? -cj.effort_limit : cj.effort_limit;
    }
  }
}

// Nodes whose double value left their enclosure over `samples` states (the box of `bounds`).
int violations(const Built& b, const std::vector<cg::Interval>& bounds, int samples,
               const std::vector<int>* roots = nullptr) {
  Sampler rng;
  const std::vector<char> used = cg::reachable_nodes(b.g, roots ? *roots : b.residual_outputs);
  int bad = 0;
  std::vector<double> q, qd, tau;
  for (int k = 0; k < samples; ++k) {
    state(b.chain, rng, k, q, qd, tau);
    const std::vector<double> v = evaluate<double>(b.g, q, qd, tau);
    for (int id = 0; id < b.g.size(); ++id) {
      if (!used[static_cast<std::size_t>(id)]) continue;
      const cg::Interval& iv = bounds[static_cast<std::size_t>(id)];
      // the double evaluation itself rounds: 1e-12 relative slack of the node's magnitude
      const double slack = 1e-12 * (1.0 + iv.magnitude());
      if (v[static_cast<std::size_t>(id)] < iv.lo - slack || v[static_cast<std::size_t>(id)] > iv.hi + slack) ++bad;
    }
  }
  return bad;
}

cg::Interval box(const cg::Chain& c, const std::string& name, double qd_scale) {
  const int jq = joint_of(name, "q"), jv = joint_of(name, "qd"), jt = joint_of(name, "tau");
  if (jt >= 0) return {-c.joints[static_cast<std::size_t>(jt)].effort_limit, c.joints[static_cast<std::size_t>(jt)].effort_limit};
  if (jq >= 0) return {c.joints[static_cast<std::size_t>(jq)].lower, c.joints[static_cast<std::size_t>(jq)].upper};
  const double v = c.joints[static_cast<std::size_t>(jv)].velocity_limit * qd_scale;
  return {-v, v};
}

}  // namespace

TEST_GROUP(FixedPointBounds) {
  Built b;
  void setup() override { build(b); }
};

TEST(FixedPointBounds, EveryIntermediateStaysInItsEnclosureAtAndWithinTheLimits) {
  const auto bounds = cg::interval_bounds(b.g, [&](const std::string& n) { return box(b.chain, n, 1.0); });
  CHECK_EQUAL(0, violations(b, bounds, 400));
}

TEST(FixedPointBounds, TheSamplingCatchesATooNarrowEnclosure) {
  // enclosures for |qd| <= half the limit: states at the full limit must leave some of them
  const auto narrow = cg::interval_bounds(b.g, [&](const std::string& n) { return box(b.chain, n, 0.5); });
  CHECK_TRUE(violations(b, narrow, 400) > 0);
}

TEST(FixedPointBounds, ResidualTermsAreBoundedFarBelowTheQ31Range) {
  const auto bounds = cg::interval_bounds(b.g, [&](const std::string& n) { return box(b.chain, n, 1.0); });
  const std::vector<char> used = cg::reachable_nodes(b.g, b.residual_outputs);
  double worst = 0.0;
  for (int id = 0; id < b.g.size(); ++id) {
    if (!used[static_cast<std::size_t>(id)]) continue;
    CHECK_TRUE(bounds[static_cast<std::size_t>(id)].bounded());
    worst = std::fmax(worst, bounds[static_cast<std::size_t>(id)].magnitude());
  }
  // Q31.32 holds |x| < 2^31; the proof leaves a margin of 2^10 (the header's kMaxAbs)
  CHECK_TRUE(worst < std::ldexp(1.0, 21));
}

TEST(FixedPointBounds, LdlFactorsUnboundedByPlainIntervalsBoundedByTheSpdFacts) {
  const auto var = [&](const std::string& n) { return box(b.chain, n, 1.0); };
  const auto plain = cg::interval_bounds(b.g, var);
  int unbounded = 0;
  for (int id : b.ldl_outputs) unbounded += plain[static_cast<std::size_t>(id)].bounded() ? 0 : 1;
  CHECK_TRUE(unbounded > 0);
  const std::vector<double> lambdas = cg::leading_lambda_lower_bounds(b.chain);
  const auto refined = cg::interval_bounds(b.g, var, cg::ldl_refinement(b.facts, lambdas));
  const std::vector<char> used = cg::reachable_nodes(b.g, b.ldl_outputs);
  for (int id = 0; id < b.g.size(); ++id)
    if (used[static_cast<std::size_t>(id)]) CHECK_TRUE(refined[static_cast<std::size_t>(id)].bounded());
  // the sampled factors (every node of the factorisation) respect the refined enclosures
  CHECK_EQUAL(0, violations(b, refined, 400, &b.ldl_outputs));
}

TEST(FixedPointBounds, LeadingBlockLambdaBoundsHoldOverTheJointRange) {
  // lambda_j <= lambda_min(M_0..j(q)): Eigen's eigenvalues of the numeric M (ChainAlgorithms in
  // double, not the expression graph) at 2000 positions, every fourth inside the box, the others
  // at the limits
  const std::vector<double> lambdas = cg::leading_lambda_lower_bounds(b.chain);
  const std::size_t n = b.chain.joints.size();
  CHECK_EQUAL(n, lambdas.size());
  Sampler rng;
  std::vector<double> q, qd, tau, sampled(n, 1e300);
  for (int k = 0; k < 2000; ++k) {
    state(b.chain, rng, k, q, qd, tau);
    cg::ChainAlgorithms<double> alg(b.chain, q);
    const auto M = alg.mass_matrix();
    Eigen::MatrixXd E(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) E(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = M[i][j];
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Index m = static_cast<Eigen::Index>(j + 1);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(E.topLeftCorner(m, m), Eigen::EigenvaluesOnly);
      sampled[j] = std::fmin(sampled[j], es.eigenvalues()(0));
    }
  }
  double mu_min = 1e300;  // the former rule min_i lambda_min(I_c,i) / 4 (URDF inertias, Eigen)
  for (const cg::ChainJoint& j : b.chain.joints) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(j.body.inertia_com, Eigen::EigenvaluesOnly);
    mu_min = std::fmin(mu_min, es.eigenvalues()(0));
  }
  for (std::size_t j = 0; j < n; ++j) {
    CHECK_TRUE(lambdas[j] > 0.0);
    CHECK_TRUE(lambdas[j] <= sampled[j]);  // the theorem, on samples
    if (j > 0) CHECK_TRUE(lambdas[j] <= lambdas[j - 1]);  // interlacing
  }
  // the whole M: never weaker than the quarter rule it generalises (lambda_max(K) < 4), and on
  // the Panda 1.7x stronger (the bodies' mu differ: 1.25e-3 for link 3, 8.5e-3 for link 1)
  CHECK_TRUE(lambdas[n - 1] >= mu_min / 4.0);
  CHECK_TRUE(lambdas[n - 1] > 1.5 * mu_min / 4.0);
  // block 0..0 is joint 1 turning every body: at least the sum of all mu
  double mu_sum = 0.0;
  for (const cg::ChainJoint& j : b.chain.joints) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(j.body.inertia_com, Eigen::EigenvaluesOnly);
    mu_sum += es.eigenvalues()(0);
  }
  CHECK_TRUE(lambdas[0] > 0.99 * mu_sum);
}

TEST(FixedPointBounds, LeadingBlockLambdaBoundsAreExactForACoaxialChain) {
  // Where the relaxation is tight, the bound must equal the eigenvalue: coaxial joints (z axes
  // through one point), every centre of mass on the axis, isotropic inertias mu_i. Then w_i =
  // s_i z with s_i = qd_0 + ... + qd_i, 2T = sum_i mu_i s_i^2 and |qd|^2 = s^T K s, so
  // lambda_min(M_0..j) = 1 / lambda_max(diag(mu~)^-1/2 K diag(mu~)^-1/2) exactly (M from
  // ChainAlgorithms in double, eigenvalues by Eigen). A wrong K or mu~ (e.g. K_ii = 1 for every
  // joint, not only the last) moves the bound away from the eigenvalue and is caught here,
  // where on the Panda it would stay below the sampled eigenvalues.
  cg::Chain c;
  const double mu[4] = {0.5, 0.02, 0.3, 0.001};
  for (int i = 0; i < 4; ++i) {
    cg::ChainJoint j;
    j.name = "j" + std::to_string(i);
    j.child_link = "l" + std::to_string(i);
    j.axis = Eigen::Vector3d::UnitZ();
    j.has_position_limits = true;
    j.lower = -1.0;
    j.upper = 1.0;
    j.velocity_limit = 1.0;
    j.effort_limit = 1.0;
    j.body.mass = 1.0;
    j.body.inertia_com = mu[i] * Eigen::Matrix3d::Identity();
    c.joints.push_back(j);
  }
  const std::vector<double> lambdas = cg::leading_lambda_lower_bounds(c);
  cg::ChainAlgorithms<double> alg(c, std::vector<double>{0.3, -0.2, 0.7, 0.1});
  const auto M = alg.mass_matrix();
  Eigen::Matrix4d E;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) E(i, j) = M[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  for (int j = 0; j < 4; ++j) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(E.topLeftCorner(j + 1, j + 1), Eigen::EigenvaluesOnly);
    const double exact = es.eigenvalues()(0);
    CHECK_TRUE(lambdas[static_cast<std::size_t>(j)] <= exact);
    // the bound's own margins: 1e-9 relative slack on mu and on C
    CHECK_TRUE(lambdas[static_cast<std::size_t>(j)] >= exact * (1.0 - 1e-6));
  }
}

TEST(FixedPointBounds, BiasNormBoundsHoldAtTheCornersAndBeatTheEnclosure) {
  // |h_i(q, qd)| <= bias_norm_bounds_i: h by the expression graph in double at states at and
  // within the limits (each qd at +-its limit in three of four states)
  const std::vector<double> hmax = cg::bias_norm_bounds(b.chain, Eigen::Vector3d(0.0, 0.0, -9.81));
  const std::size_t n = b.chain.joints.size();
  Sampler rng;
  std::vector<double> q, qd, tau, seen(n, 0.0);
  for (int k = 0; k < 2000; ++k) {
    state(b.chain, rng, k, q, qd, tau);
    cg::ChainAlgorithms<double> alg(b.chain, q);
    const std::vector<double> h = alg.inverse_dynamics(qd, std::vector<double>(n, 0.0), Eigen::Vector3d(0.0, 0.0, -9.81));
    for (std::size_t i = 0; i < n; ++i) seen[i] = std::fmax(seen[i], std::fabs(h[i]));
  }
  const auto plain = cg::interval_bounds(b.g, [&](const std::string& nm) { return box(b.chain, nm, 1.0); });
  for (std::size_t i = 0; i < n; ++i) {
    CHECK_TRUE(seen[i] <= hmax[i]);
    // the reason for the rule: below the interval enclosure of h_i (Panda h_0: 373 vs 12,537 Nm)
    CHECK_TRUE(hmax[i] < plain[static_cast<std::size_t>(b.solve_context.h[i])].magnitude());
  }
  // at rest (velocity limits ~0) the rule is the static moment bound sum m |g| (lever arms); the
  // sampled |g_i| at the limits come within a factor 2 of it: the same rule with half the
  // gravity is caught
  cg::Chain still = b.chain;
  for (cg::ChainJoint& j : still.joints) j.velocity_limit = 1e-9;
  const std::vector<double> g_full = cg::bias_norm_bounds(still, Eigen::Vector3d(0.0, 0.0, -9.81));
  const std::vector<double> g_half = cg::bias_norm_bounds(still, Eigen::Vector3d(0.0, 0.0, -4.905));
  std::vector<double> g_seen(n, 0.0);
  for (int k = 0; k < 2000; ++k) {
    state(b.chain, rng, k, q, qd, tau);
    cg::ChainAlgorithms<double> alg(b.chain, q);
    const std::vector<double> zero(n, 0.0);
    const std::vector<double> g = alg.inverse_dynamics(zero, zero, Eigen::Vector3d(0.0, 0.0, -9.81));
    for (std::size_t i = 0; i < n; ++i) g_seen[i] = std::fmax(g_seen[i], std::fabs(g[i]));
  }
  bool caught = false;
  for (std::size_t i = 0; i < n; ++i) {
    CHECK_TRUE(g_seen[i] <= g_full[i]);
    caught = caught || g_seen[i] > g_half[i];
  }
  CHECK_TRUE(caught);
}

TEST(FixedPointBounds, SolveFactsHoldAtAndWithinTheLimits) {
  // forward_dynamics_from_terms' solve: plain intervals explode (products of L enclosures),
  // the norm facts bound every node; sampled states (tau at +-the effort limits too) stay inside
  const auto var = [&](const std::string& n) { return box(b.chain, n, 1.0); };
  const std::vector<double> lambdas = cg::leading_lambda_lower_bounds(b.chain);
  const auto refined = cg::interval_bounds(
      b.g, var, cg::both(cg::ldl_refinement(b.facts, lambdas), cg::solve_refinement(b.solve_facts, b.solve_context)));
  const std::vector<char> used = cg::reachable_nodes(b.g, b.solve_outputs);
  double worst = 0.0;
  for (int id = 0; id < b.g.size(); ++id) {
    if (!used[static_cast<std::size_t>(id)]) continue;
    CHECK_TRUE(refined[static_cast<std::size_t>(id)].bounded());
    worst = std::fmax(worst, refined[static_cast<std::size_t>(id)].magnitude());
  }
  // the proof: every node of the solve (and of cycle_terms before it) below 2^30, what the
  // Q31.32 image static_asserts (the rounding errors stay orders below the remaining 2^30)
  CHECK_TRUE(worst < std::ldexp(1.0, 30));
  CHECK_EQUAL(0, violations(b, refined, 400, &b.solve_outputs));
}

TEST(FixedPointBounds, EveryNodeOfTheSolveCarriesAFact) {
  // the simplifier builds some products as c * (x y) or -(x y) (symbolic.h); the inner x y is
  // evaluated as well, and a fact only on the outer node would leave it to plain intervals
  // (on the Panda 1.6e12 with the former bounds): fact_targets records it on both
  std::vector<char> tagged(static_cast<std::size_t>(b.g.size()), 0);
  for (const cg::SolveFact& f : b.solve_facts) tagged[static_cast<std::size_t>(f.node)] = 1;
  const std::vector<char> used = cg::reachable_nodes(b.g, b.solve_outputs);
  int untagged = 0, inner = 0;
  for (int id = b.solve_first_node; id < b.g.size(); ++id) {
    const sym::Op op = b.g.node(id).op;
    if (!used[static_cast<std::size_t>(id)] || op == sym::Op::kConst || op == sym::Op::kVar) continue;
    if (!tagged[static_cast<std::size_t>(id)]) ++untagged;
    for (const cg::SolveFact& f : b.solve_facts) inner += (f.node == id && f.coefficient != 1.0) ? 1 : 0;
  }
  CHECK_EQUAL(0, untagged);
  CHECK_TRUE(inner > 0);  // the Panda's solve does have such nodes
}

TEST(FixedPointBounds, TheSamplingCatchesATooTightSolveFact) {
  const auto var = [&](const std::string& n) { return box(b.chain, n, 1.0); };
  const std::vector<double> lambdas = cg::leading_lambda_lower_bounds(b.chain);
  // lambda_j 100 times too large (an eigenvalue bound that is not one): states must leave
  // the solve's enclosures
  cg::SolveContext wrong_lambda = b.solve_context;
  for (double& l : wrong_lambda.lambdas) l *= 100.0;
  const auto wl = cg::interval_bounds(
      b.g, var, cg::both(cg::ldl_refinement(b.facts, lambdas), cg::solve_refinement(b.solve_facts, wrong_lambda)));
  CHECK_TRUE(violations(b, wl, 400, &b.solve_outputs) > 0);
  // |h| bounded by a tenth of the Newton-Euler bound: h_i's own enclosure is left
  cg::SolveContext wrong_h = b.solve_context;
  for (double& h : wrong_h.h_max) h *= 0.1;
  const auto wh = cg::interval_bounds(
      b.g, var, cg::both(cg::ldl_refinement(b.facts, lambdas), cg::solve_refinement(b.solve_facts, wrong_h)));
  std::vector<int> h_nodes = b.solve_context.h;
  CHECK_TRUE(violations(b, wh, 400, &h_nodes) > 0);
}

TEST(FixedPointBounds, TheSamplingCatchesAWrongSpdFact) {
  // a lambda_lo 1000 times too large makes 1/D_j's enclosure too small: states must leave it
  const auto var = [&](const std::string& n) { return box(b.chain, n, 1.0); };
  std::vector<double> wrong_lambdas = cg::leading_lambda_lower_bounds(b.chain);
  for (double& l : wrong_lambdas) l *= 1000.0;
  const auto wrong = cg::interval_bounds(b.g, var, cg::ldl_refinement(b.facts, wrong_lambdas));
  CHECK_TRUE(violations(b, wrong, 400, &b.ldl_outputs) > 0);
}

TEST(FixedPointBounds, Q31EvaluationWithinTheRoundingBound) {
  // over the whole box, the LDL^T factors through the SPD facts: every node of the residual
  // terms and of the factorisation
  const auto bounds = cg::interval_bounds(b.g, [&](const std::string& n) { return box(b.chain, n, 1.0); },
                                          cg::ldl_refinement(b.facts, cg::leading_lambda_lower_bounds(b.chain)));
  constexpr double kLsb = 1.0 / 4294967296.0;
  const auto err = cg::error_bounds(b.g, bounds, kLsb, [&](const std::string&) { return 0.5 * kLsb; });
  std::vector<int> roots = b.residual_outputs;
  roots.insert(roots.end(), b.ldl_outputs.begin(), b.ldl_outputs.end());
  const std::vector<char> used = cg::reachable_nodes(b.g, roots);
  Sampler rng;
  std::vector<double> q, qd, tau;
  int bad = 0;
  double worst_ratio = 0.0;
  momenta::fixed_point::clear_saturation();
  for (int k = 0; k < 100; ++k) {
    state(b.chain, rng, k, q, qd, tau);
    const auto vd = evaluate<double>(b.g, q, qd, tau);
    const auto vq = evaluate<Q31_32>(b.g, q, qd, tau);
    for (int id = 0; id < b.g.size(); ++id) {
      if (!used[static_cast<std::size_t>(id)]) continue;
      const double d = std::fabs(to_double(vq[static_cast<std::size_t>(id)]) - vd[static_cast<std::size_t>(id)]);
      // + the double evaluation's own rounding (1e-13 relative)
      const double bound = err[static_cast<std::size_t>(id)] + 1e-13 * (1.0 + std::fabs(vd[static_cast<std::size_t>(id)]));
      if (d > bound) ++bad;
      if (err[static_cast<std::size_t>(id)] > 0.0) worst_ratio = std::fmax(worst_ratio, d / bound);
    }
  }
  CHECK_FALSE(momenta::fixed_point::saturation_occurred());
  CHECK_EQUAL(0, bad);
  // the bound is not vacuous: some node uses a visible part of it
  CHECK_TRUE(worst_ratio > 1e-3);
}
