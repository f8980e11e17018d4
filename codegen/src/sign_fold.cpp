#include "sign_fold.h"

#include <cmath>
#include <cstddef>

namespace momenta::codegen {

using sym::Graph;
using sym::Node;
using sym::Op;

namespace {

std::vector<char> reachable_from(const Graph& g, const std::vector<int>& roots) {
  std::vector<char> seen(static_cast<std::size_t>(g.size()), 0);
  std::vector<int> stack(roots.begin(), roots.end());
  while (!stack.empty()) {
    const int id = stack.back();
    stack.pop_back();
    if (id < 0 || seen[static_cast<std::size_t>(id)]) continue;
    seen[static_cast<std::size_t>(id)] = 1;
    const Node& n = g.node(id);
    stack.push_back(n.a);
    stack.push_back(n.b);
  }
  return seen;
}

bool arithmetic(Op op) { return op != Op::kConst && op != Op::kVar; }

// A value of the original graph as sign * node of the new one.
struct Signed {
  int node = -1;
  bool negated = false;
};

class SignFolder {
 public:
  SignFolder(const Graph& in, Graph& out, SignFoldMode mode)
      : in_(in), out_(out), mode_(mode), s_(static_cast<std::size_t>(in.size())),
        positive_(static_cast<std::size_t>(in.size()), -1) {}

  void fold(int id) {
    const Node& n = in_.node(id);
    Signed& r = s_[static_cast<std::size_t>(id)];
    switch (n.op) {
      case Op::kConst:
        r = {out_.constant(std::fabs(n.value)), n.value < 0.0};
        break;
      case Op::kVar: r = {out_.variable(in_.variable_name(n.var)), false}; break;
      case Op::kNeg: r = {of(n.a).node, !of(n.a).negated}; break;
      case Op::kMul:
      case Op::kDiv: r = {out_.raw(n.op, of(n.a).node, of(n.b).node), of(n.a).negated != of(n.b).negated}; break;
      case Op::kSin:
      case Op::kCos: r = {out_.raw(n.op, positive(n.a)), false}; break;  // no oddness assumed of the kernel
      case Op::kAdd: r = add(id, n); break;
      case Op::kSub: r = sub(id, n); break;
    }
  }

  // The node of the new graph with exactly the value of original node `id`: its signed
  // reference when positive, else the original operation on its operands' positive nodes.
  int positive(int id) {
    const Signed& r = of(id);
    if (!r.negated) return r.node;
    int& p = positive_[static_cast<std::size_t>(id)];
    if (p >= 0) return p;
    const Node& n = in_.node(id);
    if (n.op == Op::kConst) {
      p = out_.constant(n.value);
    } else if (n.op == Op::kNeg) {
      p = out_.raw(Op::kNeg, positive(n.a));
    } else {
      const int a = positive(n.a);
      const int b = positive(n.b);
      p = out_.raw(n.op, a, b);
    }
    return p;
  }

 private:
  const Signed& of(int id) const { return s_[static_cast<std::size_t>(id)]; }
  bool relaxed() const { return mode_ == SignFoldMode::kUpToZeroSign; }

  Signed add(int id, const Node& n) {
    const Signed x = of(n.a), y = of(n.b);
    if (!x.negated && !y.negated) return {out_.raw(Op::kAdd, x.node, y.node), false};
    if (!x.negated) return {out_.raw(Op::kSub, x.node, y.node), false};   // x + (-y) = x - y
    if (!y.negated) return {out_.raw(Op::kSub, y.node, x.node), false};   // (-x) + y = y - x
    if (relaxed()) return {out_.raw(Op::kAdd, x.node, y.node), true};     // (-x) + (-y) ~ -(x + y)
    (void)id;
    return {out_.raw(Op::kSub, positive(n.a), y.node), false};           // (-x) + (-y) = (-x) - y
  }

  Signed sub(int id, const Node& n) {
    const Signed x = of(n.a), y = of(n.b);
    if (!x.negated && !y.negated) {
      if (relaxed()) {  // x - y ~ -(y - x) when y - x is computed already
        const int twin = out_.find(Op::kSub, y.node, x.node);
        if (twin >= 0) return {twin, true};
      }
      return {out_.raw(Op::kSub, x.node, y.node), false};
    }
    if (!x.negated) return {out_.raw(Op::kAdd, x.node, y.node), false};   // x - (-y) = x + y
    if (y.negated) return {out_.raw(Op::kSub, y.node, x.node), false};    // (-x) - (-y) = y - x
    if (relaxed()) return {out_.raw(Op::kAdd, x.node, y.node), true};     // (-x) - y ~ -(x + y)
    (void)id;
    return {out_.raw(Op::kSub, positive(n.a), y.node), false};
  }

  const Graph& in_;
  Graph& out_;
  SignFoldMode mode_;
  std::vector<Signed> s_;
  std::vector<int> positive_;
};

}  // namespace

int count_operations(const Graph& g, const std::vector<int>& roots) {
  const std::vector<char> seen = reachable_from(g, roots);
  int ops = 0;
  for (int id = 0; id < g.size(); ++id)
    if (seen[static_cast<std::size_t>(id)] && arithmetic(g.node(id).op)) ++ops;
  return ops;
}

std::vector<int> fold_signs(const Graph& in, const std::vector<int>& roots, Graph& out, SignFoldMode mode) {
  // Variables first, in their original order, so that they keep their indices.
  for (int id = 0; id < in.size(); ++id)
    if (in.node(id).op == Op::kVar) out.variable(in.variable_name(in.node(id).var));
  const std::vector<char> seen = reachable_from(in, roots);
  SignFolder folder(in, out, mode);
  for (int id = 0; id < in.size(); ++id)  // ascending id: operands before their users
    if (seen[static_cast<std::size_t>(id)]) folder.fold(id);
  std::vector<int> result;
  result.reserve(roots.size());
  for (int r : roots) result.push_back(folder.positive(r));
  return result;
}

}  // namespace momenta::codegen
