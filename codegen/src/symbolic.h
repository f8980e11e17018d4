// codegen: a small expression graph for generating straight-line code.
//
// Every node is hash-consed (structurally equal expressions share one node, which is
// common-subexpression elimination for free) and simplified as it is built: constants are
// folded, x*0, x*1, x+0, --x and sign patterns are eliminated. The dynamics algorithms in
// dynamics_algorithms.h are written once over a generic scalar and run on `Sym`, so the
// graph that comes out is exactly the algorithm specialised to one robot.
//
// Node ids grow monotonically and children always have smaller ids than their parents, so
// ascending id order is a topological order: the emitter relies on that for deterministic,
// dependency-ordered output.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace momenta::codegen::sym {

enum class Op : std::uint8_t { kConst, kVar, kAdd, kSub, kMul, kDiv, kNeg, kSin, kCos };

struct Node {
  Op op = Op::kConst;
  int a = -1;
  int b = -1;
  double value = 0.0;          // kConst
  int var = -1;                // kVar: index into Graph::variable_names()
  std::uint64_t depends = 0;   // bit v set if the node depends on variable v (v < 64)
};

class Graph {
 public:
  Graph();

  int constant(double value);
  int variable(const std::string& name);  // same name -> same node
  int add(int a, int b);
  int sub(int a, int b);
  int mul(int a, int b);
  int div(int a, int b);
  int neg(int a);
  int sin(int a);
  int cos(int a);

  const Node& node(int id) const { return nodes_[static_cast<std::size_t>(id)]; }
  int size() const { return static_cast<int>(nodes_.size()); }
  const std::string& variable_name(int var) const { return var_names_[static_cast<std::size_t>(var)]; }
  int variable_index(int node_id) const { return node(node_id).var; }

  // The existing node for (op, a, b), or -1 (does not create one).
  int find(Op op, int a, int b = -1) const;
  // The node (op, a, b) exactly as given (hash-consed, operands of + and * in canonical
  // order, which IEEE arithmetic does not see), none of the algebraic simplifications above:
  // for rewrites that must keep every operation's result (sign_fold.h).
  int raw(Op op, int a, int b = -1) { return intern(op, a, b); }

  bool is_const(int id) const { return node(id).op == Op::kConst; }
  bool is_const(int id, double v) const { return is_const(id) && node(id).value == v; }
  int zero() const { return zero_; }
  int one() const { return one_; }

  // d expr / d variable-node `wrt`. Memo is per `wrt` (pass a fresh map per variable).
  int derivative(int expr, int wrt, std::unordered_map<int, int>& memo);
  // Directional derivative sum_k d expr/d x_k * rate_k, where rates maps the node id of
  // each x_k to the node id of its rate. Memo is per `rates`.
  int directional_derivative(int expr, const std::unordered_map<int, int>& rates,
                             std::unordered_map<int, int>& memo);

 private:
  struct Key {
    Op op;
    int a, b;
    bool operator==(const Key& o) const { return op == o.op && a == o.a && b == o.b; }
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return (static_cast<std::size_t>(k.op) * 0x9E3779B97F4A7C15ull) ^
             (static_cast<std::size_t>(static_cast<unsigned>(k.a)) * 0xC2B2AE3D27D4EB4Full) ^
             static_cast<std::size_t>(static_cast<unsigned>(k.b));
    }
  };
  int intern(Op op, int a, int b);
  void split_term(int id, double& coefficient, int& base) const;

  std::vector<Node> nodes_;
  std::unordered_map<Key, int, KeyHash> interned_;
  std::unordered_map<std::uint64_t, int> constants_;  // by bit pattern
  std::unordered_map<std::string, int> variables_;
  std::vector<std::string> var_names_;
  int zero_ = -1;
  int one_ = -1;
};

// A scalar that records into the current graph. Construct from double for constants.
class Sym {
 public:
  Sym() : id_(current().zero()) {}
  Sym(double value) : id_(current().constant(value)) {}  // NOLINT: implicit like a double
  static Sym from_id(int id) { Sym s; s.id_ = id; return s; }
  static Sym variable(const std::string& name) { return from_id(current().variable(name)); }
  int id() const { return id_; }

  // The graph every Sym operation records into; set with GraphScope.
  static Graph& current();

  friend Sym operator+(Sym a, Sym b) { return from_id(current().add(a.id_, b.id_)); }
  friend Sym operator-(Sym a, Sym b) { return from_id(current().sub(a.id_, b.id_)); }
  friend Sym operator*(Sym a, Sym b) { return from_id(current().mul(a.id_, b.id_)); }
  friend Sym operator/(Sym a, Sym b) { return from_id(current().div(a.id_, b.id_)); }
  friend Sym operator-(Sym a) { return from_id(current().neg(a.id_)); }
  Sym& operator+=(Sym b) { return *this = *this + b; }
  Sym& operator-=(Sym b) { return *this = *this - b; }
  Sym& operator*=(Sym b) { return *this = *this * b; }
  friend Sym sin(Sym a) { return from_id(current().sin(a.id_)); }
  friend Sym cos(Sym a) { return from_id(current().cos(a.id_)); }

 private:
  friend class GraphScope;
  static Graph*& current_ptr();
  int id_;
};

// Makes `graph` the one Sym records into while the scope lives.
class GraphScope {
 public:
  explicit GraphScope(Graph& graph) : previous_(Sym::current_ptr()) { Sym::current_ptr() = &graph; }
  ~GraphScope() { Sym::current_ptr() = previous_; }
  GraphScope(const GraphScope&) = delete;
  GraphScope& operator=(const GraphScope&) = delete;

 private:
  Graph* previous_;
};

}  // namespace momenta::codegen::sym
