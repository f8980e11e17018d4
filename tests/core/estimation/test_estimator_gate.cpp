// The folded input gate of the velocity observer (estimator_gate_folded: q's NaN/Inf row and
// the jump row decided by one comparison per joint) against the table-order gate
// (estimator_gate), input by input: the same status, the same fault word (exactly, not only
// "has"), the same carried-over time and initialisation, for double and float. The cases
// are the rows of the observer's failure table, alone and together (priority), at every
// joint, and at the jump bound itself (|dq| == bound is accepted, the next value above is not).
#include <momenta/estimation/estimator_gate.h>
#include <momenta/robots/panda.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace {
using Panda = momenta::robots::panda;
using momenta::FaultWord;
using momenta::Status;

template <class S>
struct GateCase {
  Panda::Vector<S> q, q_prev, tau;
  S dt, pending;
  bool initialised;
};

template <class S>
void check_same(const GateCase<S>& c) {
  using momenta::checks::all_finite;
  const S speed = S(20), max_gap = S(0.1f);
  bool init_a = c.initialised, init_b = c.initialised;
  S pend_a = c.pending, pend_b = c.pending, h_a = S(-1), h_b = S(-1);
  FaultWord f_a, f_b;
  const Status a = momenta::estimation::detail::estimator_gate(
      0u, init_a, pend_a, max_gap, speed, c.dt, [&] { return all_finite(c.q) && all_finite(c.tau); }, c.q, c.q_prev,
      h_a, f_a);
  const Status b = momenta::estimation::detail::estimator_gate_folded(
      0u, init_b, pend_b, max_gap, speed, c.dt, [&] { return all_finite(c.tau); }, c.q, c.q_prev, h_b, f_b);
  LONGS_EQUAL(static_cast<int>(a), static_cast<int>(b));
  LONGS_EQUAL(f_a.raw, f_b.raw);
  CHECK_EQUAL(init_a, init_b);
  CHECK(pend_a == pend_b);
  if (a == Status::kOk) CHECK(h_a == h_b);
}

template <class S>
void run_cases() {
  using V = Panda::Vector<S>;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  const S dt = S(1e-3f);
  V q_prev;
  for (int j = 0; j < Panda::kDof; ++j) q_prev(j) = S(0.1f) * static_cast<S>(j) - S(0.3f);
  const V tau = V::Constant(S(1.5f));
  const S bound = S(20) * (S(0) + dt);  // the gate's bound for h = 0 + dt
  std::vector<GateCase<S>> cases;
  cases.push_back({q_prev, q_prev, tau, dt, S(0), true});               // accepted
  cases.push_back({q_prev, q_prev, tau, dt, S(0), false});              // not initialised
  cases.push_back({q_prev, q_prev, tau, S(0), S(0), true});             // bad dt
  cases.push_back({q_prev, q_prev, tau, dt, S(0.1f), true});            // gap too long
  for (int j = 0; j < Panda::kDof; ++j) {
    for (const S bad : {nan, inf, -inf}) {
      GateCase<S> c{q_prev, q_prev, tau, dt, S(0), true};
      c.q(j) = bad;
      cases.push_back(c);                                                // NaN/Inf position
      c.q((j + 1) % Panda::kDof) += S(1);
      cases.push_back(c);                                                // with a jump elsewhere
      GateCase<S> t{q_prev, q_prev, tau, dt, S(0), true};
      t.tau(j) = bad;
      cases.push_back(t);                                                // NaN/Inf torque
      t.q((j + 3) % Panda::kDof) -= S(1);
      cases.push_back(t);                                                // torque and a jump
    }
    GateCase<S> at{q_prev, V::Zero(), tau, dt, S(0), true};
    at.q = V::Zero();
    at.q(j) = bound;  // |q - 0| == bound exactly: not a jump
    cases.push_back(at);
    at.q(j) = -bound;
    cases.push_back(at);
    at.q(j) = std::nextafter(bound, inf);  // just over: a jump
    cases.push_back(at);
  }
  for (const GateCase<S>& c : cases) check_same(c);
  // the boundary case really is accepted and the one above really is a jump (not only "the
  // same as the reference")
  GateCase<S> c{V::Zero(), V::Zero(), tau, dt, S(0), true};
  c.q(4) = bound;
  bool init = true;
  S pend = S(0), h = S(0);
  FaultWord f;
  CHECK(momenta::estimation::detail::estimator_gate_folded(0u, init, pend, S(0.1f), S(20), dt, [] { return true; },
                                                          c.q, c.q_prev, h, f) == Status::kOk);
  c.q(4) = std::nextafter(bound, inf);
  CHECK(momenta::estimation::detail::estimator_gate_folded(0u, init, pend, S(0.1f), S(20), dt, [] { return true; },
                                                          c.q, c.q_prev, h, f) == Status::kInvalidInput);
  CHECK(f.has(momenta::fault::kPositionJump));
}
}  // namespace

TEST_GROUP(EstimatorGateFolded){};

TEST(EstimatorGateFolded, SameStatusBitsAndStateAsTheTableOrderGateDouble) { run_cases<double>(); }

TEST(EstimatorGateFolded, SameStatusBitsAndStateAsTheTableOrderGateFloat) { run_cases<float>(); }
