// Sign sharing in the expression graph (codegen/src/symbolic.cpp, Graph::sub and Graph::mul):
//  - y - x, built after x - y, is the negation of that one subtraction, and a consumer that
//    adds it subtracts x - y instead (no second subtraction, no negation left);
//  - (-c) x is the negation of c x (products keep positive constants), bit for bit the
//    IEEE 754 product, signed zeros included; like terms still combine through it;
//  - on the Panda's cycle-terms graph (p, g, S^T qd, h = c + g and the LDL^T of M, as
//    cycle_terms builds them) no reachable subtraction has its mirror and no reachable product
//    has a negative constant, and every output evaluated from the graph equals the same
//    algorithm run in plain double (ChainAlgorithms<double>, which no graph rule touches) and
//    a hand-written LDL^T of its M.
#include "chain.h"
#include "dynamics_algorithms.h"
#include "fixed_point_bounds.h"
#include "symbolic.h"

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "panda_chain.h"

#include <CppUTest/TestHarness.h>

namespace cg = momenta::codegen;
namespace sym = momenta::codegen::sym;

namespace {

// Every node of g in double; variables by index (Graph::variable_index).
std::vector<double> evaluate(const sym::Graph& g, const std::vector<double>& vars) {
  std::vector<double> v(static_cast<std::size_t>(g.size()), 0.0);
  for (int id = 0; id < g.size(); ++id) {
    const sym::Node& n = g.node(id);
    const auto a = [&] { return v[static_cast<std::size_t>(n.a)]; };
    const auto b = [&] { return v[static_cast<std::size_t>(n.b)]; };
    double r = 0.0;
    switch (n.op) {
      case sym::Op::kConst: r = n.value; break;
      case sym::Op::kVar: r = vars[static_cast<std::size_t>(n.var)]; break;
      case sym::Op::kAdd: r = a() + b(); break;
      case sym::Op::kSub: r = a() - b(); break;
      case sym::Op::kMul: r = a() * b(); break;
      case sym::Op::kDiv: r = a() / b(); break;
      case sym::Op::kNeg: r = -a(); break;
      case sym::Op::kSin: r = std::sin(a()); break;
      case sym::Op::kCos: r = std::cos(a()); break;
    }
    v[static_cast<std::size_t>(id)] = r;
  }
  return v;
}

// The same double, sign bit included.
bool same_bits(double x, double y) { return x == y && std::signbit(x) == std::signbit(y); }

}  // namespace

TEST_GROUP(SignSharing){};

TEST(SignSharing, MirroredSubtractionIsOneNodeAndItsConsumerSubtracts) {
  sym::Graph g;
  const int x = g.variable("x"), y = g.variable("y"), z = g.variable("z");
  const int d = g.sub(x, y);
  const int m = g.sub(y, x);
  CHECK_TRUE_TEXT(g.node(m).op == sym::Op::kNeg && g.node(m).a == d, "y - x must be -(x - y), not a second subtraction");
  CHECK_EQUAL(-1, g.find(sym::Op::kSub, y, x));
  const int s = g.add(z, m);  // z + (y - x) = z - (x - y)
  CHECK_TRUE(g.node(s).op == sym::Op::kSub && g.node(s).a == z && g.node(s).b == d);
  const int p = g.mul(m, m);  // (-(x - y))^2 = (x - y)^2
  CHECK_TRUE(g.node(p).op == sym::Op::kMul && g.node(p).a == d && g.node(p).b == d);
  // Values as IEEE 754 evaluates the expressions as written; x = y gives a zero whose sign
  // may differ (+0 for y - x, -0 for -(x - y)), which compares equal.
  const double samples[][3] = {{1.5, -0.25, 3.0}, {-2.0, 7.0, 0.5}, {0.1, 0.3, -0.2}, {4.0, 4.0, 1.0}};
  for (const auto& xyz : samples) {
    const std::vector<double> v = evaluate(g, {xyz[0], xyz[1], xyz[2]});
    CHECK_TRUE(v[static_cast<std::size_t>(m)] == xyz[1] - xyz[0]);
    CHECK_TRUE(same_bits(v[static_cast<std::size_t>(s)], xyz[2] + (xyz[1] - xyz[0])));
    CHECK_TRUE(same_bits(v[static_cast<std::size_t>(p)], (xyz[1] - xyz[0]) * (xyz[1] - xyz[0])));
  }
}

TEST(SignSharing, NegativeConstantProductIsTheNegatedPositiveOneBitForBit) {
  sym::Graph g;
  const int x = g.variable("x"), z = g.variable("z");
  const int pos = g.mul(g.constant(2.5), x);
  const int negc = g.mul(g.constant(-2.5), x);
  CHECK_TRUE_TEXT(g.node(negc).op == sym::Op::kNeg && g.node(negc).a == pos, "(-2.5) x must be -(2.5 x)");
  CHECK_EQUAL(-1, g.find(sym::Op::kMul, g.constant(-2.5), x));
  const int s = g.add(z, negc);  // z + (-2.5) x = z - 2.5 x
  CHECK_TRUE(g.node(s).op == sym::Op::kSub && g.node(s).a == z && g.node(s).b == pos);
  const int back = g.neg(negc);  // -(-(2.5 x)) = 2.5 x
  CHECK_EQUAL(pos, back);
  const int back2 = g.mul(g.constant(-1.0), negc);
  CHECK_EQUAL(pos, back2);
  // Like terms combine through the negation: (-2) x + 5 x = 3 x, 3 x - (-3) x = 6 x.
  const int l1 = g.add(g.mul(g.constant(-2.0), x), g.mul(g.constant(5.0), x));
  CHECK_TRUE(g.node(l1).op == sym::Op::kMul && g.is_const(g.node(l1).a, 3.0) && g.node(l1).b == x);
  const int l2 = g.sub(g.mul(g.constant(3.0), x), g.mul(g.constant(-3.0), x));
  CHECK_TRUE(g.node(l2).op == sym::Op::kMul && g.is_const(g.node(l2).a, 6.0) && g.node(l2).b == x);
  const int l3 = g.add(g.mul(g.constant(-4.0), x), g.mul(g.constant(4.0), x));
  CHECK_EQUAL(g.zero(), l3);
  // The product of a negative constant is exact under negation, zeros included.
  for (const double xv : {0.7, -1.3, 0.0, -0.0, 1e-300, 3.0e5}) {
    const std::vector<double> v = evaluate(g, {xv, 1.25});
    CHECK_TRUE(same_bits(v[static_cast<std::size_t>(negc)], -2.5 * xv));
    CHECK_TRUE(same_bits(v[static_cast<std::size_t>(s)], 1.25 + (-2.5 * xv)));
  }
}

TEST(SignSharing, PandaCycleTermsHaveNoMirroredPairAndEqualThePlainDoubleAlgorithm) {
  const cg::Chain chain = codegen_test::load_panda_chain();
  const int n = static_cast<int>(chain.joints.size());
  const Eigen::Vector3d gravity(0.0, 0.0, -9.81);
  sym::Graph g;
  std::vector<int> roots;
  struct Out {
    std::vector<int> p, gr, stqd, h, dinv;
    std::vector<std::vector<int>> L;
  } out;
  {
    sym::GraphScope scope(g);
    std::vector<sym::Sym> q, qd;
    for (int i = 0; i < n; ++i) q.push_back(sym::Sym::variable("q(" + std::to_string(i) + ")"));
    for (int i = 0; i < n; ++i) qd.push_back(sym::Sym::variable("qd(" + std::to_string(i) + ")"));
    cg::ChainAlgorithms<sym::Sym> alg(chain, q);
    const auto terms = alg.cycle_quantities(qd, gravity);
    const cg::SymbolicLdl f = cg::symbolic_ldlt(terms.M);
    out.L.assign(static_cast<std::size_t>(n), std::vector<int>(static_cast<std::size_t>(n), -1));
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      out.p.push_back(terms.p[i].id());
      out.gr.push_back(terms.g[i].id());
      out.stqd.push_back(terms.STqd[i].id());
      out.h.push_back(terms.h[i].id());
      out.dinv.push_back(f.Dinv[i].id());
      for (std::size_t k = 0; k < i; ++k) out.L[i][k] = f.L[i][k].id();
    }
  }
  for (const auto* v : {&out.p, &out.gr, &out.stqd, &out.h, &out.dinv}) roots.insert(roots.end(), v->begin(), v->end());
  for (const auto& row : out.L)
    for (int id : row)
      if (id >= 0) roots.push_back(id);

  // Structure: over the nodes the outputs reach, no x - y next to y - x, no (-c) x.
  std::vector<bool> reach(static_cast<std::size_t>(g.size()), false);
  std::vector<int> stack = roots;
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    if (reach[static_cast<std::size_t>(id)]) continue;
    reach[static_cast<std::size_t>(id)] = true;
    const sym::Node& nd = g.node(id);
    if (nd.a >= 0) stack.push_back(nd.a);
    if (nd.b >= 0) stack.push_back(nd.b);
  }
  int subs = 0;
  for (int id = 0; id < g.size(); ++id) {
    if (!reach[static_cast<std::size_t>(id)]) continue;
    const sym::Node& nd = g.node(id);
    if (nd.op == sym::Op::kSub) {
      ++subs;
      const int mirror = g.find(sym::Op::kSub, nd.b, nd.a);
      CHECK_TRUE_TEXT(mirror < 0 || !reach[static_cast<std::size_t>(mirror)], "a subtraction and its mirror both reached");
    }
    if (nd.op == sym::Op::kMul && g.is_const(nd.a)) CHECK_TRUE_TEXT(g.node(nd.a).value > 0.0, "a product with a negative constant");
  }
  CHECK_TRUE(subs > 100);  // the check above looked at the graph's subtractions, not at none

  // Values against the plain double algorithm at three states (one at rest: exact zeros).
  const double states[3][2] = {{0.3, 0.7}, {-1.1, -0.4}, {0.0, 0.0}};
  for (int st = 0; st < 3; ++st) {
    std::vector<double> vars(static_cast<std::size_t>(2 * n)), qv(static_cast<std::size_t>(n)), qdv(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      qv[static_cast<std::size_t>(i)] = states[st][0] + 0.31 * i - 0.05 * i * i;
      qdv[static_cast<std::size_t>(i)] = states[st][1] == 0.0 ? 0.0 : states[st][1] * std::cos(1.7 * i) + 0.2;
    }
    for (int id = 0; id < g.size(); ++id)
      if (g.node(id).op == sym::Op::kVar) {
        const std::string& name = g.variable_name(g.node(id).var);
        const int j = std::stoi(name.substr(name.find('(') + 1));
        vars[static_cast<std::size_t>(g.node(id).var)] = name[1] == 'd' ? qdv[static_cast<std::size_t>(j)] : qv[static_cast<std::size_t>(j)];
      }
    const std::vector<double> v = evaluate(g, vars);
    cg::ChainAlgorithms<double> ref(chain, qv);
    const auto r = ref.cycle_quantities(qdv, gravity);
    // LDL^T of the reference M by hand: D_j = M_jj - sum_k L_jk^2 D_k,
    // L_ij = (M_ij - sum_k L_ik L_jk D_k) / D_j.
    std::vector<std::vector<double>> L(static_cast<std::size_t>(n), std::vector<double>(static_cast<std::size_t>(n), 0.0));
    std::vector<double> D(static_cast<std::size_t>(n), 0.0);
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      double dj = r.M[j][j];
      for (std::size_t k = 0; k < j; ++k) dj -= L[j][k] * L[j][k] * D[k];
      D[j] = dj;
      for (std::size_t i = j + 1; i < static_cast<std::size_t>(n); ++i) {
        double w = r.M[i][j];
        for (std::size_t k = 0; k < j; ++k) w -= L[i][k] * L[j][k] * D[k];
        L[i][j] = w / dj;
      }
    }
    // Bound: the graph and the double run differ only by the builder's folding of constants
    // (c1 (c2 x) -> (c1 c2) x, c1 x + c2 x -> (c1 + c2) x: one rounding of ~1.1e-16 relative
    // each) and the order of sums; over ~1,400 operations on values of at most ~10^2 (Nm,
    // kg m^2) that stays far below 1e-11 (1 + |value|). A wrong sign is off by 2|value|.
    const auto close = [](double a, double b) { return std::fabs(a - b) <= 1e-11 * (1.0 + std::fabs(b)); };
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      CHECK_TRUE_TEXT(close(v[static_cast<std::size_t>(out.p[i])], r.p[i]), "p");
      CHECK_TRUE_TEXT(close(v[static_cast<std::size_t>(out.gr[i])], r.g[i]), "g");
      CHECK_TRUE_TEXT(close(v[static_cast<std::size_t>(out.stqd[i])], r.STqd[i]), "S^T qd");
      CHECK_TRUE_TEXT(close(v[static_cast<std::size_t>(out.h[i])], r.h[i]), "h");
      CHECK_TRUE_TEXT(close(v[static_cast<std::size_t>(out.dinv[i])], 1.0 / D[i]), "D^-1");
      for (std::size_t k = 0; k < i; ++k) CHECK_TRUE_TEXT(close(v[static_cast<std::size_t>(out.L[i][k])], L[i][k]), "L");
    }
  }
}
