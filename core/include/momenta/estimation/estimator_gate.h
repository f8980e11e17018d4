// The input gate both velocity estimators (reduced-order observer, numerical
// differentiation) run before a step, in the order of their failure tables and of
// faults.h: parameters -> initialisation -> dt_s -> the gap to bridge -> NaN -> jump.
#pragma once

#include <cstdint>

#include <momenta/fixed_point.h>  // first: Fixed's scalar:: overloads bind here

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/input_checks.h>

namespace momenta {
namespace estimation {
namespace detail {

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
  if (params_faults != 0u) return contract::fail(params_faults, Status::kInvalidParameter, faults);
  if (!initialised) return contract::fail(fault::kNotInitialised, Status::kNotInitialised, faults);
  if (!checks::sample_time_ok(dt_s)) return contract::fail(fault::kBadSampleTime, Status::kInvalidInput, faults);
  h = pending_s + dt_s;
  if (max_gap_s < h) {
    initialised = false;
    return contract::fail(fault::kNotInitialised, Status::kNotInitialised, faults);
  }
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

}  // namespace detail
}  // namespace estimation
}  // namespace momenta
