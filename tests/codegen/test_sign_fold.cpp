// Sign folding (codegen/src/sign_fold.h) against independent facts:
//  - small graphs whose operation counts before and after are worked out by hand: a product
//    by -c shares the product by c, a negation disappears into the sum that consumes it, a
//    difference b - a is taken as -(a - b) only in kUpToZeroSign;
//  - every output of the rewritten graph evaluated in IEEE double against the original's, bit
//    for bit (memcmp: -0 and +0 differ), on random inputs, inputs with exact zeros of both
//    signs, and all-zero velocities (a robot at rest): on hand-made graphs and on the Panda's
//    cycle-terms graph (as cycle_terms builds it);
//  - kUpToZeroSign: every output equal as a number (== ; a difference only in the sign of a
//    zero allowed) on the same states;
//  - the same input gives the same graph (node by node).
#include "chain.h"
#include "dynamics_algorithms.h"
#include "fixed_point_bounds.h"
#include "sign_fold.h"
#include "symbolic.h"

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace cg = momenta::codegen;
namespace sym = momenta::codegen::sym;
using sym::Op;

namespace {

// The graph in IEEE double, every node in id order (operands come first).
std::vector<double> evaluate(const sym::Graph& g, const std::vector<double>& var, const std::vector<int>& roots) {
  std::vector<double> v(static_cast<std::size_t>(g.size()), 0.0);
  for (int id = 0; id < g.size(); ++id) {
    const sym::Node& n = g.node(id);
    const auto at = [&](int k) { return v[static_cast<std::size_t>(k)]; };
    double& r = v[static_cast<std::size_t>(id)];
    switch (n.op) {
      case Op::kConst: r = n.value; break;
      case Op::kVar: r = var[static_cast<std::size_t>(n.var)]; break;
      case Op::kAdd: r = at(n.a) + at(n.b); break;
      case Op::kSub: r = at(n.a) - at(n.b); break;
      case Op::kMul: r = at(n.a) * at(n.b); break;
      case Op::kDiv: r = at(n.a) / at(n.b); break;
      case Op::kNeg: r = -at(n.a); break;
      case Op::kSin: r = std::sin(at(n.a)); break;
      case Op::kCos: r = std::cos(at(n.a)); break;
    }
  }
  std::vector<double> out;
  for (int id : roots) out.push_back(v[static_cast<std::size_t>(id)]);
  return out;
}

// Variable values of the folded graph in the original's variable order (by name).
std::vector<double> rename(const sym::Graph& from, const sym::Graph& to, const std::vector<double>& var) {
  std::vector<double> out(var.size(), 0.0);
  for (int id = 0; id < from.size(); ++id)
    if (from.node(id).op == Op::kVar)
      for (int k = 0; k < to.size(); ++k)
        if (to.node(k).op == Op::kVar && to.variable_name(to.node(k).var) == from.variable_name(from.node(id).var))
          out[static_cast<std::size_t>(to.node(k).var)] = var[static_cast<std::size_t>(from.node(id).var)];
  return out;
}

struct Mismatches {
  long bits = 0;    // memcmp differs
  long values = 0;  // differ as numbers (!=)
};

// Random states: uniform, every 5th with every third input exactly +0 or -0, every 7th with
// the inputs from `rest_from` on exactly zero (qd = 0).
Mismatches compare(const sym::Graph& a, const std::vector<int>& ra, const sym::Graph& b, const std::vector<int>& rb,
                   int nvar, int rest_from, int states) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Mismatches m;
  for (int k = 0; k < states; ++k) {
    std::vector<double> var(static_cast<std::size_t>(nvar));
    for (double& x : var) x = u(rng);
    if (k % 5 == 0)
      for (int i = k % 3; i < nvar; i += 3) var[static_cast<std::size_t>(i)] = (k % 2 == 0) ? 0.0 : -0.0;
    if (k % 7 == 0)
      for (int i = rest_from; i < nvar; ++i) var[static_cast<std::size_t>(i)] = 0.0;
    const std::vector<double> x = evaluate(a, var, ra);
    const std::vector<double> y = evaluate(b, rename(a, b, var), rb);
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (std::memcmp(&x[i], &y[i], sizeof(double)) != 0) ++m.bits;
      if (!(x[i] == y[i])) ++m.values;
    }
  }
  return m;
}

void panda_cycle_terms(sym::Graph& g, std::vector<int>& roots, int& n) {
  cg::ChainRequest req;
  req.urdf_path = MOMENTA_PANDA_URDF;
  req.root_link = "panda_link0";
  req.tip_link = "panda_link8";
  cg::Chain chain;
  cg::InputError err;
  CHECK_TRUE_TEXT(cg::load_chain(req, chain, err), "the Panda URDF must load");
  sym::GraphScope scope(g);
  n = static_cast<int>(chain.joints.size());
  std::vector<sym::Sym> q, qd;
  for (int i = 0; i < n; ++i) q.push_back(sym::Sym::variable("q(" + std::to_string(i) + ")"));
  for (int i = 0; i < n; ++i) qd.push_back(sym::Sym::variable("qd(" + std::to_string(i) + ")"));
  cg::ChainAlgorithms<sym::Sym> alg(chain, q);
  const auto t = alg.cycle_quantities(qd, Eigen::Vector3d(0.0, 0.0, -9.81));
  const cg::SymbolicLdl f = cg::symbolic_ldlt(t.M);
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    for (const sym::Sym& s : {t.p[k], t.g[k], t.STqd[k], t.h[k], f.Dinv[k]}) roots.push_back(s.id());
    for (std::size_t j = 0; j < k; ++j) roots.push_back(f.L[k][j].id());
  }
}

}  // namespace

TEST_GROUP(SignFold){};

TEST(SignFold, AProductByMinusCSharesTheProductByC) {
  // u = (-2) t and v = 2 t with t = a b, outputs u + c and v + c: 5 operations (t, u, v and the
  // two sums); folded u = -(2 t), so u + c = c - 2 t: t, 2 t, c - 2 t, 2 t + c = 4.
  sym::Graph g;
  const int a = g.variable("a"), b = g.variable("b"), c = g.variable("c");
  const int t = g.mul(a, b);
  const int u = g.mul(g.constant(-2.0), t);
  const int v = g.mul(g.constant(2.0), t);
  const std::vector<int> roots{g.add(u, c), g.add(v, c)};
  CHECK_EQUAL(5, cg::count_operations(g, roots));
  sym::Graph f;
  const std::vector<int> fr = cg::fold_signs(g, roots, f, cg::SignFoldMode::kExact);
  CHECK_EQUAL(4, cg::count_operations(f, fr));
  const Mismatches m = compare(g, roots, f, fr, 3, 3, 4000);
  CHECK_EQUAL(0, m.bits);
}

TEST(SignFold, ANegationDisappearsIntoItsSumAndThroughProducts) {
  // (-(a b)) * c + d as written (raw: the builder itself would move the sign): neg, two
  // products, a sum = 4; folded d - (a b) c = 3. And -(-(a b)) * c: a second neg and product
  // on top (6 before); folded the two signs cancel and (a b) c is the first output's: 3.
  sym::Graph g;
  const int a = g.variable("a"), b = g.variable("b"), c = g.variable("c"), d = g.variable("d");
  const int ab = g.raw(Op::kMul, a, b);
  const int n1 = g.raw(Op::kNeg, ab);
  const int p1 = g.raw(Op::kMul, n1, c);
  const int out1 = g.raw(Op::kAdd, p1, d);
  const int n2 = g.raw(Op::kNeg, n1);
  const int out2 = g.raw(Op::kMul, n2, c);
  {
    const std::vector<int> roots{out1};
    CHECK_EQUAL(4, cg::count_operations(g, roots));
    sym::Graph f;
    const std::vector<int> fr = cg::fold_signs(g, roots, f, cg::SignFoldMode::kExact);
    CHECK_EQUAL(3, cg::count_operations(f, fr));
    CHECK_EQUAL(0, compare(g, roots, f, fr, 4, 4, 4000).bits);
  }
  const std::vector<int> roots{out1, out2};
  CHECK_EQUAL(6, cg::count_operations(g, roots));
  sym::Graph f;
  const std::vector<int> fr = cg::fold_signs(g, roots, f, cg::SignFoldMode::kExact);
  CHECK_EQUAL(3, cg::count_operations(f, fr));
  CHECK_EQUAL(0, compare(g, roots, f, fr, 4, 4, 4000).bits);
}

TEST(SignFold, AnOutputThatIsNegatedKeepsItsOwnForm) {
  // outputs (-3) a (a product by a negative constant, nothing to share it with) and -(a b)
  // (raw neg): nothing to absorb the signs, so the same 3 operations, the same values.
  sym::Graph g;
  const int a = g.variable("a"), b = g.variable("b");
  const std::vector<int> roots{g.mul(g.constant(-3.0), a), g.raw(Op::kNeg, g.mul(a, b))};
  CHECK_EQUAL(3, cg::count_operations(g, roots));
  sym::Graph f;
  const std::vector<int> fr = cg::fold_signs(g, roots, f, cg::SignFoldMode::kExact);
  CHECK_EQUAL(3, cg::count_operations(f, fr));
  CHECK_EQUAL(0, compare(g, roots, f, fr, 2, 2, 4000).bits);
}

TEST(SignFold, BMinusAIsMinusAMinusBOnlyUpToTheSignOfZero) {
  // x = a - b, y = b - a, outputs c + y and x c: 4 operations; kExact keeps them (y and -x
  // differ when a == b: +0 against -0), kUpToZeroSign takes y = -x: c - x and x c, 3. The
  // outputs are the same numbers, and differ in their bits exactly where a == b and c = -0:
  // c + (b - a) = -0 + +0 = +0, c - (a - b) = -0 - +0 = -0.
  sym::Graph g;
  const int a = g.variable("a"), b = g.variable("b"), c = g.variable("c");
  const int x = g.sub(a, b);
  const int y = g.sub(b, a);
  const std::vector<int> roots{g.add(c, y), g.mul(x, c)};
  CHECK_EQUAL(4, cg::count_operations(g, roots));
  sym::Graph e;
  const std::vector<int> er = cg::fold_signs(g, roots, e, cg::SignFoldMode::kExact);
  CHECK_EQUAL(4, cg::count_operations(e, er));
  CHECK_EQUAL(0, compare(g, roots, e, er, 3, 0, 4000).bits);
  sym::Graph r;
  const std::vector<int> rr = cg::fold_signs(g, roots, r, cg::SignFoldMode::kUpToZeroSign);
  CHECK_EQUAL(3, cg::count_operations(r, rr));
  CHECK_EQUAL(0, compare(g, roots, r, rr, 3, 0, 4000).values);
  const std::vector<double> at{1.5, 1.5, -0.0};
  const double original = evaluate(g, at, roots)[0];
  const double folded = evaluate(r, rename(g, r, at), rr)[0];
  CHECK_TRUE(original == 0.0 && !std::signbit(original));
  CHECK_TRUE(folded == 0.0 && std::signbit(folded));
  CHECK_TRUE(!std::signbit(evaluate(e, rename(g, e, at), er)[0]));  // kExact keeps +0
}

TEST(SignFold, PandaCycleTermsBitForBitWithFewerOperations) {
  sym::Graph g;
  std::vector<int> roots;
  int n = 0;
  panda_cycle_terms(g, roots, n);
  const int before = cg::count_operations(g, roots);
  sym::Graph f;
  const std::vector<int> fr = cg::fold_signs(g, roots, f, cg::SignFoldMode::kExact);
  const int after = cg::count_operations(f, fr);
  CHECK_TRUE(after < before);
  const Mismatches m = compare(g, roots, f, fr, 2 * n, n, 3000);
  CHECK_EQUAL(0, m.bits);
  // kUpToZeroSign: fewer still, every output the same number
  sym::Graph r;
  const std::vector<int> rr = cg::fold_signs(g, roots, r, cg::SignFoldMode::kUpToZeroSign);
  CHECK_TRUE(cg::count_operations(r, rr) < after);
  CHECK_EQUAL(0, compare(g, roots, r, rr, 2 * n, n, 3000).values);
  // deterministic: the same graph node by node
  sym::Graph f2;
  const std::vector<int> fr2 = cg::fold_signs(g, roots, f2, cg::SignFoldMode::kExact);
  CHECK_EQUAL(f.size(), f2.size());
  CHECK_TRUE(fr == fr2);
  for (int id = 0; id < f.size(); ++id) {
    const sym::Node& x = f.node(id);
    const sym::Node& y = f2.node(id);
    CHECK_TRUE(x.op == y.op && x.a == y.a && x.b == y.b && std::memcmp(&x.value, &y.value, sizeof x.value) == 0);
  }
}
