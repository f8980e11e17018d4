// What both velocity estimators (reduced-order observer, numerical differentiation) share:
// the input gate they run before a step, in the order of their failure tables and of
// faults.h (parameters -> initialisation -> dt_s -> the gap to bridge -> NaN -> jump), and
// the start of their reset().
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>

namespace momenta {
namespace estimation {
namespace detail {

// The rows both gates below start with (parameters -> initialisation -> dt_s -> the gap to
// bridge); on kOk, h = pending_s + dt_s is the interval this step spans. Inlined: each gate's
// code is the same as with the rows written in place.
template <class S>
[[gnu::always_inline]] inline Status estimator_time_rows(std::uint32_t params_faults, bool& initialised, S pending_s,
                                                         S max_gap_s, S dt_s, S& h, FaultWord& faults) {
  if (params_faults != 0u) return contract::fail(params_faults, Status::kInvalidParameter, faults);
  if (!initialised) return contract::fail(fault::kNotInitialised, Status::kNotInitialised, faults);
  if (!checks::sample_time_ok(dt_s)) return contract::fail(fault::kBadSampleTime, Status::kInvalidInput, faults);
  h = pending_s + dt_s;
  if (max_gap_s < h) {
    initialised = false;
    return contract::fail(fault::kNotInitialised, Status::kNotInitialised, faults);
  }
  return Status::kOk;
}

// pending_s: the time of the rejected samples carried over (the next good sample spans it);
// on kOk, h is the interval this step spans (pending_s + dt_s). A gap longer than
// max_gap_s cannot be bridged: initialised := false, kNotInitialised (reset() needed).
// `finite()`: every input of the step is finite (evaluated after the gap check, as the
// estimators' tables order it). Rejected samples add their dt_s to pending_s.
// check_sample = false: the caller has screened the sample itself (q and the inputs finite,
// no jump: CollisionPipeline's constant-time form), so those two rows are left out.
template <class V, class S, class Finite>
Status estimator_gate(std::uint32_t params_faults, bool& initialised, S& pending_s, S max_gap_s,
                      S max_joint_speed_rad_s, S dt_s, const Finite& finite, const V& q, const V& q_prev, S& h,
                      FaultWord& faults, bool check_sample = true) {
  // One row of the table per line (contract.h), early returns as before: the cycle's code
  // does not change.
  const Status time_rows = estimator_time_rows(params_faults, initialised, pending_s, max_gap_s, dt_s, h, faults);
  if (time_rows != Status::kOk) return time_rows;
  if (!check_sample) return Status::kOk;
  if (!finite()) {
    pending_s = h;
    return contract::fail(fault::kNonFiniteInput, Status::kInvalidInput, faults);
  }
  if (checks::position_jump(q, q_prev, max_joint_speed_rad_s * h)) {
    pending_s = h;
    return contract::fail(fault::kPositionJump, Status::kInvalidInput, faults);
  }
  return Status::kOk;
}

// estimator_gate with q's finiteness row and the jump row decided by one quiet comparison
// per joint on the accepted path (S double or float; the caller ensures that
// max_joint_speed_rad_s * max_gap_s is finite, so every bound max_joint_speed_rad_s * h with
// h <= max_gap_s is finite too: rounding is monotone). With q_prev finite (it is an accepted
// or a reset position), |q_j - q_prev_j| <= bound (islessequal: false for a NaN, no
// FE_INVALID) holds exactly when q_j is finite and within the bound, i.e. neither row fails
// for q_j; `finite_rest()` covers the other inputs. Only when that fails are the rows told
// apart, in the table's order (NaN/Inf first), so statuses, bits and side effects are
// estimator_gate's; the accepted path skips the separate finiteness pass over q.
template <class V, class S, class FiniteRest>
Status estimator_gate_folded(std::uint32_t params_faults, bool& initialised, S& pending_s, S max_gap_s,
                             S max_joint_speed_rad_s, S dt_s, const FiniteRest& finite_rest, const V& q,
                             const V& q_prev, S& h, FaultWord& faults) {
  static_assert(std::is_floating_point<S>::value, "the folded gate is for IEEE scalars");
  const Status time_rows = estimator_time_rows(params_faults, initialised, pending_s, max_gap_s, dt_s, h, faults);
  if (time_rows != Status::kOk) return time_rows;
  const S bound = max_joint_speed_rad_s * h;
  bool steps_ok = true;
  for (int i = 0; i < static_cast<int>(V::RowsAtCompileTime); ++i) {
    steps_ok = steps_ok && std::islessequal(scalar::abs(q(i) - q_prev(i)), bound);
  }
  if (steps_ok && finite_rest()) return Status::kOk;
  pending_s = h;
  if (!(checks::all_finite(q) && finite_rest())) {
    return contract::fail(fault::kNonFiniteInput, Status::kInvalidInput, faults);
  }
  return contract::fail(fault::kPositionJump, Status::kInvalidInput, faults);
}

// reset()'s common part: refuse invalid parameters (kInvalidParameter + their bits) or a
// non-finite start (kInvalidInput + kNonFiniteInput) with nothing changed; otherwise the
// estimator starts at encoder reading q0 with velocity qd0, no rejected time carried over,
// initialised. The caller then resets its own state (ND's difference, the observer's
// gain ladder); nothing between this and its return can fail.
template <class V, class S>
Status estimator_start(std::uint32_t params_faults, const V& q0, const V& qd0, V& q_prev, V& qd, S& pending_s,
                       bool& initialised, FaultWord& faults) {
  const Status gate = contract::gate_params_finite(params_faults, checks::all_finite(q0) && checks::all_finite(qd0), faults);
  if (gate != Status::kOk) return gate;
  q_prev = q0;
  qd = qd0;
  pending_s = S(0);
  initialised = true;
  return Status::kOk;
}

}  // namespace detail
}  // namespace estimation
}  // namespace momenta
