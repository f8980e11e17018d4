// Momenta — the failure contract of faults.h as code: the set_params block and the update
// gates every core class shares, written once (issue 10 item 2).
//
//   store_params      set_params' common part: keep the parameters (invalid ones too),
//                     validate them, remember their fault bits, OR the bits into *faults.
//   fail              what every failing row does: set its bits, return its Status.
//   gate_params       first gate of every update: stored parameters invalid ->
//                     kInvalidParameter + their bits.
//   gate_initialised  an update before reset/engage (or with too few samples) ->
//                     kNotInitialised + kNotInitialised.
//   gate_sample_time  the dt_s argument <= 0 or not finite -> kInvalidInput + kBadSampleTime.
//   gate_finite       NaN/Inf in an input -> kInvalidInput + kNonFiniteInput.
//   gate_position_jump, gate_result  the jump and the overflow rows (kPositionJump,
//                     kResultOverflow; both kInvalidInput).
//   gate_params_time_finite  the three in the table's priority order (parameters -> dt_s ->
//                     inputs), returning at the first failure.
// Each returns kOk when the update may go on, otherwise the Status to report (the caller
// returns it at once, outputs held). All inline, branch on plain flags: the same code the
// classes had written out, so the cycle's instruction count does not change.
#pragma once

#include <cstdint>

#include <momenta/faults.h>
#include <momenta/input_checks.h>

namespace momenta {
namespace contract {

// set_params (faults.h): stored := p; stored_bits := the bits p.validate() reports (0 when
// valid); they are OR-ed into *faults when given. Returns validate()'s Status.
template <class P>
MOMENTA_CONFIGURATION Status store_params(P& stored, std::uint32_t& stored_bits, const P& p, FaultWord* faults) {
  stored = p;
  FaultWord bits;
  const Status status = p.validate(&bits);
  stored_bits = bits.raw;  // validate() names a reason for every failure (faults.h)
  if (faults != nullptr) faults->set(bits.raw);
  return status;
}

// validate()'s ending (faults.h): OR the reasons into *faults when given; kOk when none.
inline Status report(std::uint32_t bits, FaultWord* faults) {
  if (faults != nullptr) faults->set(bits);
  return bits == 0u ? Status::kOk : Status::kInvalidParameter;
}

// Every failing row of the table: OR its bits into the faults word and report its Status
// (the caller returns it at once, outputs held). The gates below are this with the row's
// condition, bits and Status filled in.
inline Status fail(std::uint32_t bits, Status status, FaultWord& faults) {
  faults.set(bits);
  return status;
}

// Row "every update while the stored parameters are invalid".
inline Status gate_params(std::uint32_t stored_bits, FaultWord& faults) {
  return stored_bits == 0u ? Status::kOk : fail(stored_bits, Status::kInvalidParameter, faults);
}

// Row "an update before the state it needs exists" (reset/engage/enough samples first).
inline Status gate_initialised(bool initialised, FaultWord& faults) {
  return initialised ? Status::kOk : fail(fault::kNotInitialised, Status::kNotInitialised, faults);
}

// Row "the dt_s argument of an update <= 0 / NaN".
template <class S>
Status gate_sample_time(S dt_s, FaultWord& faults) {
  return checks::sample_time_ok(dt_s) ? Status::kOk : fail(fault::kBadSampleTime, Status::kInvalidInput, faults);
}

// Row "NaN/Inf in an input"; `finite`: every input of the update is finite.
inline Status gate_finite(bool finite, FaultWord& faults) {
  return finite ? Status::kOk : fail(fault::kNonFiniteInput, Status::kInvalidInput, faults);
}

// Row "|q_k - q_{k-1}| beyond the jump limit"; `jump`: the class's jump test.
inline Status gate_position_jump(bool jump, FaultWord& faults) {
  return jump ? fail(fault::kPositionJump, Status::kInvalidInput, faults) : Status::kOk;
}

// Row "finite inputs whose result overflows"; `finite`: the result is finite.
inline Status gate_result(bool finite, FaultWord& faults) {
  return finite ? Status::kOk : fail(fault::kResultOverflow, Status::kInvalidInput, faults);
}

// The three gates in the table's order, stopping at the first failure.
template <class S>
Status gate_params_time_finite(std::uint32_t stored_bits, S dt_s, bool finite, FaultWord& faults) {
  Status st = gate_params(stored_bits, faults);
  if (st == Status::kOk) st = gate_sample_time(dt_s, faults);
  if (st == Status::kOk) st = gate_finite(finite, faults);
  return st;
}
inline Status gate_params_finite(std::uint32_t stored_bits, bool finite, FaultWord& faults) {
  const Status st = gate_params(stored_bits, faults);
  return st == Status::kOk ? gate_finite(finite, faults) : st;
}

}  // namespace contract
}  // namespace momenta
