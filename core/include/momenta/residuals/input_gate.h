// Momenta residuals — the input side of a residual that keeps its own previous sample
// (energy, friction): its stored parameters, the last accepted position and the two anchor
// flags, with the input gate of residual_common.h and what a rejected or an accepted sample
// does to them. (The momentum and elastic-joint residuals keep the same three in their
// MomentumFilter, next to the double-buffered momentum.)
//
// The anchor rules (residual_common.h "Input gate"): a rejected sample — by the gate or by
// the overflow row — unanchors, so the next accepted one re-anchors at its own state
// without a kick; set_params() unanchors too (a change of form or torque sampling is then
// safe); reset() also forgets the position, so the first sample after it has no jump to be
// checked against. Each residual's update() is these steps around its own recursion.
#pragma once

#include <momenta/contract.h>
#include <momenta/faults.h>
#include <momenta/residuals/residual_common.h>

#include <cstdint>

namespace momenta {
namespace residual_detail {

// P: the residual's Params (ResidualParams: max_position_step, max_velocity); V: the joint vector.
template <class P, class V>
class InputGate {
 public:
  // set_params (faults.h): stores and validates; keeps the output; the next accepted update re-anchors.
  Status set_params(const P& params, FaultWord* faults) {
    const Status status = contract::store_params(params_, params_faults_, params, faults);
    anchored_ = false;
    return status;
  }
  const P& params() const { return params_; }

  // reset(): nothing to integrate from and no position to check a jump against.
  void forget() {
    anchored_ = false;
    has_position_ = false;
  }

  // The input gate (residual_common.h) on position q and velocity qd with the stored
  // limits; `finite()`: every input of the update is finite. A rejected sample unanchors.
  template <class S, class Finite>
  Status check(S dt_s, const Finite& finite, const V& q, const V& qd, FaultWord& faults) {
    const Status status = gate(params_faults_, dt_s, finite, q, has_position_, q_prev_, params_.max_position_step, qd,
                               params_.max_velocity, faults);
    if (status != Status::kOk) anchored_ = false;
    return status;
  }
  // The end of an update: the overflow row for finite inputs, then the commit. With
  // `result_finite` false: kInvalidInput + kResultOverflow, unanchored, and `commit` is not
  // called (the residual's output and memory are held). Otherwise `commit()` stores the
  // residual's new output and memory, and the sample at position q is accepted: the next
  // update integrates from here.
  template <class Commit>
  Status commit_if_finite(bool result_finite, const V& q, FaultWord& faults, const Commit& commit) {
    const Status status = contract::gate_result(result_finite, faults);
    if (status != Status::kOk) {
      anchored_ = false;
      return status;
    }
    commit();
    q_prev_ = q;
    anchored_ = true;
    has_position_ = true;
    return Status::kOk;
  }

  bool anchored() const { return anchored_; }           // the previous sample is the integral's start
  const V& last_position() const { return q_prev_; }   // of the last accepted sample

 private:
  P params_{};
  std::uint32_t params_faults_ = 0u;
  V q_prev_ = V::Zero();
  bool anchored_ = false;
  bool has_position_ = false;
};

}  // namespace residual_detail
}  // namespace momenta
