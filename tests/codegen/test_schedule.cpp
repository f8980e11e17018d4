// The emission order (codegen/src/schedule.h) against independent facts:
//  - on the Panda's cycle-terms graph (p, g, S^T qd, h and the LDL^T of M, as cycle_terms
//    builds it) the order is a topological order of exactly the nodes the outputs need,
//    each once, with every sin next to the cos of the same angle (what the emitter's one
//    sincos per angle requires), and the same order on a second build of the same graph;
//  - the spill estimate on small graphs worked out by hand (Belady's furthest-next-use
//    eviction, counted below statement by statement);
//  - on a graph where a product is made early and first used late (its operands stay live
//    for other uses anyway), register_schedule sinks it and the estimate drops by the spill
//    store and reload worked out by hand;
//  - the chosen order never costs more than creation order (it is one of the candidates),
//    for 16 registers (M7 doubles) and for 32 (M4F floats: the float body's order).
#include "chain.h"
#include "dynamics_algorithms.h"
#include "fixed_point_bounds.h"
#include "schedule.h"
#include "symbolic.h"

#include <algorithm>
#include <string>
#include <vector>

#include "panda_chain.h"

#include <CppUTest/TestHarness.h>

namespace cg = momenta::codegen;
namespace sym = momenta::codegen::sym;

namespace {

void build_cycle_terms(sym::Graph& g, std::vector<int>& roots) {
  const cg::Chain chain = codegen_test::load_panda_chain();
  sym::GraphScope scope(g);
  const int n = static_cast<int>(chain.joints.size());
  std::vector<sym::Sym> q, qd;
  for (int i = 0; i < n; ++i) q.push_back(sym::Sym::variable("q(" + std::to_string(i) + ")"));
  for (int i = 0; i < n; ++i) qd.push_back(sym::Sym::variable("qd(" + std::to_string(i) + ")"));
  cg::ChainAlgorithms<sym::Sym> alg(chain, q);
  std::vector<sym::Sym> p, stqd;
  alg.momentum_and_christoffel_transpose_qd(qd, p, stqd);
  const std::vector<sym::Sym> zero(static_cast<std::size_t>(n), sym::Sym(0.0));
  const Eigen::Vector3d gravity(0.0, 0.0, -9.81);
  const std::vector<sym::Sym> grav = alg.inverse_dynamics(zero, zero, gravity);
  const std::vector<sym::Sym> h = alg.inverse_dynamics(qd, zero, gravity);
  const cg::SymbolicLdl f = cg::symbolic_ldlt(alg.mass_matrix());
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    for (const sym::Sym& s : {p[k], grav[k], stqd[k], h[k], f.Dinv[k]}) roots.push_back(s.id());
    for (std::size_t j = 0; j < k; ++j) roots.push_back(f.L[k][j].id());
  }
}

bool leaf(const sym::Graph& g, int id) {
  return g.node(id).op == sym::Op::kConst || g.node(id).op == sym::Op::kVar;
}

}  // namespace

TEST_GROUP(Schedule){};

namespace {
void check_complete_topological_order(const sym::Graph& g, const std::vector<int>& roots, const std::vector<int>& order) {

  // The nodes the outputs need, found here by our own walk.
  std::vector<char> needed(static_cast<std::size_t>(g.size()), 0);
  std::vector<int> stack = roots;
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    if (needed[static_cast<std::size_t>(id)]) continue;
    needed[static_cast<std::size_t>(id)] = 1;
    if (g.node(id).a >= 0) stack.push_back(g.node(id).a);
    if (g.node(id).b >= 0) stack.push_back(g.node(id).b);
  }
  std::size_t computed = 0;
  for (int id = 0; id < g.size(); ++id)
    if (needed[static_cast<std::size_t>(id)] && !leaf(g, id)) ++computed;
  CHECK_TRUE(computed > 1000);  // the Panda's cycle terms: about 2,000 operations
  LONGS_EQUAL(computed, order.size());

  std::vector<int> position(static_cast<std::size_t>(g.size()), -1);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const int id = order[i];
    CHECK_TRUE_TEXT(needed[static_cast<std::size_t>(id)] && !leaf(g, id), "only needed computed nodes");
    CHECK_TRUE_TEXT(position[static_cast<std::size_t>(id)] < 0, "each node once");
    position[static_cast<std::size_t>(id)] = static_cast<int>(i);
  }
  for (std::size_t i = 0; i < order.size(); ++i) {
    const sym::Node& n = g.node(order[i]);
    for (int op : {n.a, n.b})
      if (op >= 0 && !leaf(g, op)) CHECK_TRUE_TEXT(position[static_cast<std::size_t>(op)] < static_cast<int>(i),
                                                   "every operand before its user");
    if (n.op == sym::Op::kSin || n.op == sym::Op::kCos) {
      const int partner = g.find(n.op == sym::Op::kSin ? sym::Op::kCos : sym::Op::kSin, n.a);
      if (partner >= 0 && needed[static_cast<std::size_t>(partner)])
        LONGS_EQUAL(1, std::abs(position[static_cast<std::size_t>(partner)] - static_cast<int>(i)));
    }
  }
}

}  // namespace

TEST(Schedule, PandaCycleTermsOrdersAreTopologicalCompleteAndDeterministic) {
  sym::Graph g;
  std::vector<int> roots;
  build_cycle_terms(g, roots);
  check_complete_topological_order(g, roots, cg::creation_order(g, roots));
  check_complete_topological_order(g, roots, cg::sunk_order(g, roots));
  check_complete_topological_order(g, roots, cg::reverse_greedy_order(g, roots));
  const std::vector<int> order = cg::register_schedule(g, roots, 16);
  check_complete_topological_order(g, roots, order);

  sym::Graph g2;
  std::vector<int> roots2;
  build_cycle_terms(g2, roots2);
  CHECK_TRUE_TEXT(cg::register_schedule(g2, roots2, 16) == order, "same graph, same order");

  // One of the candidates is creation order, so the choice is never estimated worse.
  const int chosen = cg::schedule_cost(g, order, roots, 16).total();
  const int creation = cg::schedule_cost(g, cg::creation_order(g, roots), roots, 16).total();
  CHECK_TRUE(chosen <= creation);

  // The order for 32 registers (the float body of the per-cycle functions, emit_header.cpp):
  // the same requirements, and never estimated worse than creation order at 32 either.
  const std::vector<int> order32 = cg::register_schedule(g, roots, 32);
  check_complete_topological_order(g, roots, order32);
  CHECK_TRUE_TEXT(cg::register_schedule(g2, roots2, 32) == order32, "same graph, same order (32)");
  CHECK_TRUE(cg::schedule_cost(g, order32, roots, 32).total() <=
             cg::schedule_cost(g, cg::creation_order(g, roots), roots, 32).total());
}

// x, y inputs; a = x*y, b = a+x, c = a*b; output c. Two registers.
//   a = x*y : load x, load y (2 loads), a defined; x still used by b, y dead -> regs {x, a}
//   b = a+x : both in registers; a still used by c, x dead -> regs {a, b}
//   c = a*b : both in registers; c stored (output) -> done
// 2 loads, no spill; at most 2 computed values live (a and b).
TEST(Schedule, CostOfASmallChainByHand) {
  sym::Graph g;
  const int x = g.variable("x"), y = g.variable("y");
  const int a = g.mul(x, y), b = g.add(a, x), c = g.mul(a, b);
  const std::vector<int> roots{c};
  const std::vector<int> order{a, b, c};
  const cg::ScheduleCost cost = cg::schedule_cost(g, order, roots, 2);
  LONGS_EQUAL(2, cost.loads);
  LONGS_EQUAL(0, cost.spill_stores);
  LONGS_EQUAL(2, cost.max_live);
}

// Inputs x0..x3; e = x0*x1 made first and used last; s1 = x2*x3, s2 = s1*x2, s3 = s2*x3
// (x2, x3 live until s2, s3), then out = e + s3. With 3 registers in creation order e must survive s1..s3 next to x2 and x3 and the
// running product: one register short, so e (the furthest next use) is spilled and
// reloaded. Sunk to just before its user (x0 and x1 are inputs: reloads, no live range
// to lengthen), e holds no register during s1..s3.
TEST(Schedule, SinkingALateUsedProductSavesItsSpillByHand) {
  sym::Graph g;
  const int x0 = g.variable("x0"), x1 = g.variable("x1"), x2 = g.variable("x2"), x3 = g.variable("x3");
  const int e = g.mul(x0, x1);
  const int s1 = g.mul(x2, x3);
  const int s2 = g.mul(s1, x2);
  const int s3 = g.mul(s2, x3);
  const int out = g.add(e, s3);
  const std::vector<int> roots{out};
  // Creation order, 3 registers:
  //   e  = x0*x1 : load x0, x1 (2); both dead -> {e}
  //   s1 = x2*x3 : load x2, x3 (2): {e, x2, x3} full; s1 needs a register: evict the value
  //                used furthest ahead among e (at out), x2 (at s2), x3 (at s3): e, a spill
  //                store -> {x2, x3, s1}
  //   s2 = s1*x2 : in registers; s1, x2 dead -> {x3, s2}
  //   s3 = s2*x3 : in registers -> {s3}
  //   out = e+s3 : reload e (1) -> 5 loads, 1 spill store
  const std::vector<int> creation{e, s1, s2, s3, out};
  const cg::ScheduleCost c0 = cg::schedule_cost(g, creation, roots, 3);
  LONGS_EQUAL(5, c0.loads);
  LONGS_EQUAL(1, c0.spill_stores);
  // Sunk: s1, s2, s3 as above with x2, x3 (2 loads), then e = x0*x1 (2 loads), out: 4, 0.
  const std::vector<int> sunk{s1, s2, s3, e, out};
  const cg::ScheduleCost c1 = cg::schedule_cost(g, sunk, roots, 3);
  LONGS_EQUAL(4, c1.loads);
  LONGS_EQUAL(0, c1.spill_stores);
  CHECK_TRUE_TEXT(cg::sunk_order(g, roots) == sunk, "sunk_order defers e to its user");
  const std::vector<int> chosen = cg::register_schedule(g, roots, 3);
  CHECK_TRUE_TEXT(cg::schedule_cost(g, chosen, roots, 3).total() == c1.total(), "the spill-free order is chosen");
  CHECK_TRUE(std::find(chosen.begin(), chosen.end(), e) > std::find(chosen.begin(), chosen.end(), s3));
}
