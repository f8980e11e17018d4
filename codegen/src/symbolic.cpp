#include "symbolic.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace momenta::codegen::sym {

namespace {
bool commutative(Op op) { return op == Op::kAdd || op == Op::kMul; }
}  // namespace

// Splits a node into coefficient * base: c*x -> (c, x), -x -> (-1, x), x -> (1, x), so
// like terms (2x + (-2)x, x - 3x) combine.
void Graph::split_term(int id, double& coefficient, int& base) const {
  const Node& n = node(id);
  if (n.op == Op::kMul && is_const(n.a)) {
    coefficient = node(n.a).value;
    base = n.b;
  } else if (n.op == Op::kNeg) {
    coefficient = -1.0;
    base = n.a;
  } else {
    coefficient = 1.0;
    base = id;
  }
}

Graph::Graph() {
  zero_ = constant(0.0);
  one_ = constant(1.0);
}

int Graph::constant(double value) {
  if (!std::isfinite(value)) throw std::runtime_error("non-finite constant in expression graph");
  if (value == 0.0) value = 0.0;  // fold -0 into +0
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  auto it = constants_.find(bits);
  if (it != constants_.end()) return it->second;
  Node n;
  n.op = Op::kConst;
  n.value = value;
  nodes_.push_back(n);
  const int id = size() - 1;
  constants_.emplace(bits, id);
  return id;
}

int Graph::variable(const std::string& name) {
  auto it = variables_.find(name);
  if (it != variables_.end()) return it->second;
  const int var = static_cast<int>(var_names_.size());
  if (var >= 64) throw std::runtime_error("expression graph supports at most 64 variables");
  var_names_.push_back(name);
  Node n;
  n.op = Op::kVar;
  n.var = var;
  n.depends = std::uint64_t{1} << var;
  nodes_.push_back(n);
  const int id = size() - 1;
  variables_.emplace(name, id);
  return id;
}

int Graph::intern(Op op, int a, int b) {
  // Canonical operand order for + and *: a constant first, otherwise by id, so a*b and
  // b*a are one node.
  if (commutative(op)) {
    const bool ca = is_const(a), cb = is_const(b);
    if ((cb && !ca) || (ca == cb && b < a)) std::swap(a, b);
  }
  const Key key{op, a, b};
  auto it = interned_.find(key);
  if (it != interned_.end()) return it->second;
  Node n;
  n.op = op;
  n.a = a;
  n.b = b;
  n.depends = node(a).depends | (b >= 0 ? node(b).depends : 0);
  nodes_.push_back(n);
  const int id = size() - 1;
  interned_.emplace(key, id);
  return id;
}

int Graph::find(Op op, int a, int b) const {
  if (commutative(op)) {
    const bool ca = is_const(a), cb = is_const(b);
    if ((cb && !ca) || (ca == cb && b < a)) std::swap(a, b);
  }
  auto it = interned_.find(Key{op, a, b});
  return it == interned_.end() ? -1 : it->second;
}

int Graph::neg(int a) {
  const Node n = node(a);  // copies: building nodes may reallocate
  switch (n.op) {
    case Op::kConst: return constant(-n.value);
    case Op::kNeg: return n.a;
    case Op::kSub: return sub(n.b, n.a);  // -(x - y): sub finds x - y and returns its negation
    case Op::kMul:  // -(c x) with c > 0 stays a negation (mul's sign rule below)
      if (is_const(n.a) && node(n.a).value < 0.0) return mul(constant(-node(n.a).value), n.b);
      break;
    default: break;
  }
  return intern(Op::kNeg, a, -1);
}

int Graph::add(int a, int b) {
  if (is_const(a) && is_const(b)) return constant(node(a).value + node(b).value);
  if (is_const(a, 0.0)) return b;
  if (is_const(b, 0.0)) return a;
  if (node(b).op == Op::kNeg) return sub(a, node(b).a);   // x + (-y) = x - y
  if (node(a).op == Op::kNeg) return sub(b, node(a).a);   // (-x) + y = y - x
  double ca = 0, cb = 0;
  int xa = -1, xb = -1;
  split_term(a, ca, xa);
  split_term(b, cb, xb);
  if (xa == xb) return mul(constant(ca + cb), xa);
  return intern(Op::kAdd, a, b);
}

int Graph::sub(int a, int b) {
  if (is_const(a) && is_const(b)) return constant(node(a).value - node(b).value);
  if (is_const(b, 0.0)) return a;
  if (is_const(a, 0.0)) return neg(b);
  if (a == b) return zero_;
  double ca = 0, cb = 0;
  int xa = -1, xb = -1;
  split_term(a, ca, xa);
  split_term(b, cb, xb);
  if (xa == xb) return mul(constant(ca - cb), xa);
  if (node(b).op == Op::kNeg) return add(a, node(b).a);   // x - (-y) = x + y
  if (node(a).op == Op::kNeg) return neg(add(node(a).a, b));  // -x - y = -(x + y)
  // x - y when y - x exists: -(y - x), one node for both (the negation absorbed as above).
  // The same value up to the sign of an exact zero (x = y: x - y = +0, -(y - x) = -0), as
  // neg's own rule -(x - y) = y - x always was; zeros compare equal and leave every sum with a
  // non-zero term unchanged (tests/codegen/test_sign_sharing.cpp).
  const int mirror = find(Op::kSub, b, a);
  if (mirror >= 0) return intern(Op::kNeg, mirror, -1);
  return intern(Op::kSub, a, b);
}

int Graph::mul(int a, int b) {
  if (is_const(b) && !is_const(a)) std::swap(a, b);  // constant first
  if (is_const(a)) {
    const double c = node(a).value;
    if (is_const(b)) return constant(c * node(b).value);
    if (c == 0.0) return zero_;
    if (c == 1.0) return b;
    if (c == -1.0) return neg(b);
    const Node nb = node(b);
    if (nb.op == Op::kNeg) return mul(constant(-c), nb.a);                 // c (-x) = (-c) x
    if (nb.op == Op::kMul && is_const(nb.a)) return mul(constant(c * node(nb.a).value), nb.b);
    // (-c) x = -(c x), exact in IEEE 754 (the sign of a product is the XOR of the signs, the
    // magnitude rounds alike), zeros included: c x and (-c) x are one node, the negation is
    // absorbed by the consumer (x + (-y) = x - y, c (-x) = (-c) x, (-x)(-y) = xy; all exact).
    if (c < 0.0) return neg(mul(constant(-c), b));
  } else {
    const Node na = node(a);
    const Node nb = node(b);
    if (na.op == Op::kNeg && nb.op == Op::kNeg) return mul(na.a, nb.a);   // (-x)(-y) = xy
    if (na.op == Op::kNeg) return neg(mul(na.a, b));                       // signs outward
    if (nb.op == Op::kNeg) return neg(mul(a, nb.a));
    if (na.op == Op::kMul && is_const(na.a)) return mul(na.a, mul(na.b, b));  // (c x) y = c (x y)
    if (nb.op == Op::kMul && is_const(nb.a)) return mul(nb.a, mul(a, nb.b));
  }
  return intern(Op::kMul, a, b);
}

int Graph::div(int a, int b) {
  if (is_const(b, 0.0)) throw std::runtime_error("division by constant zero in expression graph");
  if (is_const(a) && is_const(b)) return constant(node(a).value / node(b).value);
  if (is_const(a, 0.0)) return zero_;
  if (is_const(b, 1.0)) return a;
  if (is_const(b)) return mul(constant(1.0 / node(b).value), a);
  return intern(Op::kDiv, a, b);
}

int Graph::sin(int a) {
  if (is_const(a)) return constant(std::sin(node(a).value));
  return intern(Op::kSin, a, -1);
}

int Graph::cos(int a) {
  if (is_const(a)) return constant(std::cos(node(a).value));
  return intern(Op::kCos, a, -1);
}

namespace {
// The chain rule at one operator node: its derivative from its operands' derivatives, which
// child(operand) returns (partial ones for Graph::derivative, directional ones for
// Graph::directional_derivative: the rule is the same). Leaves (constants, variables) are
// the caller's; they give zero here.
template <class Child>
int chain_rule(Graph& g, int expr, const Node& n, Child&& child) {
  switch (n.op) {
    case Op::kConst:
    case Op::kVar: break;
    case Op::kAdd: return g.add(child(n.a), child(n.b));
    case Op::kSub: return g.sub(child(n.a), child(n.b));
    case Op::kMul: return g.add(g.mul(child(n.a), n.b), g.mul(n.a, child(n.b)));
    case Op::kDiv: {  // (a/b)' = a'/b - a b'/b^2
      const int da = child(n.a);
      const int db = child(n.b);
      return g.sub(g.div(da, n.b), g.div(g.mul(expr, db), n.b));
    }
    case Op::kNeg: return g.neg(child(n.a));
    case Op::kSin: return g.mul(g.cos(n.a), child(n.a));
    case Op::kCos: return g.neg(g.mul(g.sin(n.a), child(n.a)));
  }
  return g.zero();
}
}  // namespace

int Graph::derivative(int expr, int wrt, std::unordered_map<int, int>& memo) {
  const std::uint64_t bit = node(wrt).depends;
  if ((node(expr).depends & bit) == 0) return zero_;
  if (expr == wrt) return one_;
  auto it = memo.find(expr);
  if (it != memo.end()) return it->second;
  const Node n = node(expr);  // copy: nodes_ may grow below
  // A variable other than wrt (and a constant) has derivative zero: chain_rule's leaves.
  const int d = chain_rule(*this, expr, n, [&](int operand) { return derivative(operand, wrt, memo); });
  memo.emplace(expr, d);
  return d;
}

int Graph::directional_derivative(int expr, const std::unordered_map<int, int>& rates,
                                  std::unordered_map<int, int>& memo) {
  std::uint64_t mask = 0;
  for (const auto& kv : rates) mask |= node(kv.first).depends;
  if ((node(expr).depends & mask) == 0) return zero_;
  auto it = memo.find(expr);
  if (it != memo.end()) return it->second;
  const Node n = node(expr);  // copy: nodes_ may grow below
  int d = zero_;
  if (n.op == Op::kVar) {
    auto r = rates.find(expr);
    d = r == rates.end() ? zero_ : r->second;
  } else {
    d = chain_rule(*this, expr, n, [&](int operand) { return directional_derivative(operand, rates, memo); });
  }
  memo.emplace(expr, d);
  return d;
}

Graph*& Sym::current_ptr() {
  static thread_local Graph* graph = nullptr;
  return graph;
}

Graph& Sym::current() {
  Graph* g = current_ptr();
  if (g == nullptr) throw std::logic_error("Sym used outside a GraphScope");
  return *g;
}

}  // namespace momenta::codegen::sym
