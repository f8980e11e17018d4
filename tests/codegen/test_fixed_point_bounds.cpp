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
//    factors also respect (a numerical check of the theorems behind them, including
//    lambda_min(M) >= min_i lambda_min(I_c,i) / 4).
#include <momenta/fixed_point.h>

#include "chain.h"
#include "dynamics_algorithms.h"
#include "fixed_point_bounds.h"
#include "symbolic.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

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
  std::vector<cg::SolveFact> solve_facts;
  cg::SolveContext solve_context;
  cg::Chain chain;
};

void build(Built& b) {
  cg::ChainRequest req;
  req.urdf_path = MOMENTA_PANDA_URDF;
  req.root_link = "panda_link0";
  req.tip_link = "panda_link8";
  cg::InputError err;
  CHECK_TRUE_TEXT(cg::load_chain(req, b.chain, err), "the Panda URDF must load");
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
  const std::vector<sym::Sym> x = cg::symbolic_solve(f, tau, h, &b.solve_facts);
  for (int i = 0; i < n; ++i) {
    b.solve_outputs.push_back(x[static_cast<std::size_t>(i)].id());
    b.solve_context.m_diag.push_back(M[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)].id());
    b.solve_context.h.push_back(h[static_cast<std::size_t>(i)].id());
    b.solve_context.tau_max.push_back(b.chain.joints[static_cast<std::size_t>(i)].effort_limit);
  }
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
  const double lambda_lo = cg::inertia_lambda_lower_bound(b.chain);
  // a quarter of the smallest eigenvalue of the Panda bodies' URDF inertias (link 6: 1.25e-3 kg m^2)
  CHECK_TRUE(lambda_lo > 2e-4 && lambda_lo < 4e-4);
  const auto refined = cg::interval_bounds(b.g, var, cg::ldl_refinement(b.facts, lambda_lo));
  const std::vector<char> used = cg::reachable_nodes(b.g, b.ldl_outputs);
  for (int id = 0; id < b.g.size(); ++id)
    if (used[static_cast<std::size_t>(id)]) CHECK_TRUE(refined[static_cast<std::size_t>(id)].bounded());
  // the sampled factors (every node of the factorisation) respect the refined enclosures
  CHECK_EQUAL(0, violations(b, refined, 400, &b.ldl_outputs));
}

TEST(FixedPointBounds, SolveFactsHoldAtAndWithinTheLimits) {
  // forward_dynamics_from_terms' solve: plain intervals explode (products of L enclosures),
  // the norm facts bound every node; sampled states (tau at +-the effort limits too) stay inside
  const auto var = [&](const std::string& n) { return box(b.chain, n, 1.0); };
  const double lambda_lo = cg::inertia_lambda_lower_bound(b.chain);
  const auto refined = cg::interval_bounds(
      b.g, var, cg::both(cg::ldl_refinement(b.facts, lambda_lo), cg::solve_refinement(b.solve_facts, b.solve_context, lambda_lo)));
  const std::vector<char> used = cg::reachable_nodes(b.g, b.solve_outputs);
  for (int id = 0; id < b.g.size(); ++id)
    if (used[static_cast<std::size_t>(id)]) CHECK_TRUE(refined[static_cast<std::size_t>(id)].bounded());
  CHECK_EQUAL(0, violations(b, refined, 400, &b.solve_outputs));
  // ... and a fact made 10^6 times too tight (lambda_lo 1e6 too large) is caught
  const auto wrong = cg::interval_bounds(
      b.g, var, cg::solve_refinement(b.solve_facts, b.solve_context, 1e6 * lambda_lo));
  CHECK_TRUE(violations(b, wrong, 400, &b.solve_outputs) > 0);
}

TEST(FixedPointBounds, TheSamplingCatchesAWrongSpdFact) {
  // a lambda_lo 1000 times too large makes 1/D_j's enclosure too small: states must leave it
  const auto var = [&](const std::string& n) { return box(b.chain, n, 1.0); };
  const auto wrong = cg::interval_bounds(b.g, var, cg::ldl_refinement(b.facts, 1000.0 * cg::inertia_lambda_lower_bound(b.chain)));
  CHECK_TRUE(violations(b, wrong, 400, &b.ldl_outputs) > 0);
}

TEST(FixedPointBounds, Q31EvaluationWithinTheRoundingBound) {
  // over the whole box, the LDL^T factors through the SPD facts: every node of the residual
  // terms and of the factorisation
  const auto bounds = cg::interval_bounds(b.g, [&](const std::string& n) { return box(b.chain, n, 1.0); },
                                          cg::ldl_refinement(b.facts, cg::inertia_lambda_lower_bound(b.chain)));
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
