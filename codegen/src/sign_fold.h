// codegen: sign folding, a rewrite of a finished expression graph that removes operations
// which only change a sign.
//
// The graph builder (symbolic.h) hash-conses each expression, but x and -x are two nodes:
// `a - b` and `b - a`, `(-c) * t` and `c * t`, `-y`. Every value v is rewritten here as a
// signed reference s * u (u a node of the new graph, s = +-1), and the sign is moved into
// the operation that consumes v, where IEEE 754 arithmetic absorbs it exactly:
//   x + (-y) = x - y        (-x) + y = y - x        (the definition of subtraction)
//   x - (-y) = x + y        (-x) - (-y) = y - x
//   (s x) * (t y) = (s t) (x y),  (s x) / (t y) = (s t) (x / y)
//                          (the sign of a product or quotient is the exclusive or of the
//                           operands' signs; rounding to nearest is symmetric)
//   -(-x) = x
// so `b - a` becomes -(a - b) and disappears into its consumers when `a - b` is computed
// anyway, `(-c) t` shares `c t`, and a negation costs nothing once absorbed. A value needed
// with its own sign where no consumer can absorb it (an output, the argument of sin/cos) is
// computed in its original form from its operands.
//
// Two rules hold only up to the sign of an exact zero (SignFoldMode::kUpToZeroSign):
//   b - a = -(a - b)        (-x) + (-y) = -(x + y)       (-x) - y = -(x + y)
// both sides are the same number except when the result is exactly zero (a == b, x == -y),
// where rounding to nearest gives +0 on the left and -0 on the right. A signed zero only
// shows in a later result when every term added to it is zero too (a sum with a non-zero
// term ignores it; a product keeps it zero). kExact uses only the rules above them, so
// every output is bit for bit the original's, zeros included.
#pragma once

#include <vector>

#include "symbolic.h"

namespace momenta::codegen {

enum class SignFoldMode { kExact, kUpToZeroSign };

// The arithmetic operations (add, sub, mul, div, neg, sin, cos) reachable from roots: what
// the emitted code evaluates.
int count_operations(const sym::Graph& g, const std::vector<int>& roots);

// Rewrites the part of `in` reachable from `roots` into `out` (a new graph): returns the
// roots' nodes in `out`, in the same order, each with the value of the original root (bit
// for bit in kExact; up to the sign of an exact zero in kUpToZeroSign). Variables keep
// their names. Deterministic: the result depends only on the reachable part of `in`.
std::vector<int> fold_signs(const sym::Graph& in, const std::vector<int>& roots, sym::Graph& out, SignFoldMode mode);

}  // namespace momenta::codegen
