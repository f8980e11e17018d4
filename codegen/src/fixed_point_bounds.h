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
#include <vector>

#include "symbolic.h"

namespace momenta::codegen {

struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool bounded() const { return std::isfinite(lo) && std::isfinite(hi); }
  double magnitude() const { return std::fmax(std::fabs(lo), std::fabs(hi)); }
};

// The enclosure of every node of g (index = node id); var_interval(name) for each variable.
std::vector<Interval> interval_bounds(const sym::Graph& g,
                                      const std::function<Interval(const std::string&)>& var_interval);

// Worst-case |Q-format value - exact value| per node (index = node id), +inf where a node is
// unbounded or a divisor's interval comes within its error of 0.
std::vector<double> error_bounds(const sym::Graph& g, const std::vector<Interval>& bounds, double lsb,
                                 const std::function<double(const std::string&)>& var_error);

// The nodes the outputs are computed from (what the emitted code evaluates): flags by id.
std::vector<char> reachable_nodes(const sym::Graph& g, const std::vector<int>& outputs);

}  // namespace momenta::codegen
