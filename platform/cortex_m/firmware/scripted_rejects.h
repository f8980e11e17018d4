// Momenta firmware — the scripted rejected samples (issue 10 item 5: a rejected sample takes
// the cycle's usual instruction count), applied when an image loads a sample of the scripted
// inputs. The inputs' tables hold the clean trajectory; momenta_firmware_inputs.h lists the
// samples to corrupt (tools/firmware/generate_inputs.cpp): kind 0 makes the torque of one
// joint a quiet NaN (a non-finite sample), kind 1 adds kRejectedJumpRad to one joint's
// position (beyond the observer's and the residual's plausibility limits). The pipeline must
// reject each (the stage that gates it: the observer, or the residual when the velocity is
// given) and hold its outputs; the next sample is accepted again.
//
// Used by the single-core image and its host reference (firmware_main.cpp) and by core 0 of
// the dual-core image (platform/cortex_m/dual). Not by the Q31.32 image: the format has no
// NaN, and its error budget follows a run in which every sample is accepted
// (tools/firmware/README.md).
#pragma once

#include "momenta_firmware_inputs.h"

#include <momenta/faults.h>

#include <cstdint>
#include <limits>

namespace momenta {
namespace firmware {

// Index i of sample k in the inputs' kRejected* lists, or -1 (not a scripted rejection).
inline int scripted_reject(int k) {
  namespace in = momenta_firmware_inputs;
  for (int i = 0; i < in::kRejectedCount; ++i)
    if (in::kRejectedSample[i] == k) return i;
  return -1;
}

// Sample k as loaded (q, tau: kDof values each) with its scripted rejection applied. Outside
// the counted cycle (the images call it when they load the sample).
template <class T>
void apply_scripted_reject(int k, T* q, T* tau) {
  namespace in = momenta_firmware_inputs;
  const int i = scripted_reject(k);
  if (i < 0) return;
  const int j = in::kRejectedJoint[i];
  if (in::kRejectedKind[i] == 0) {
    tau[j] = std::numeric_limits<T>::quiet_NaN();
  } else {
    q[j] = q[j] + static_cast<T>(in::kRejectedJumpRad);
  }
}

// The fault bit the pipeline must report for scripted rejection i.
inline std::uint32_t scripted_reject_fault(int i) {
  return momenta_firmware_inputs::kRejectedKind[i] == 0 ? fault::kNonFiniteInput : fault::kPositionJump;
}

// A cycle's statuses as the script expects: every stage kOk, except on a scripted rejection
// (when `applied`), where the gating stage (the observer; the residual when the velocity is
// given, then the observer does not run) is kInvalidInput with the kind's fault bit and
// every other stage kOk (not run: the detector and isolator hold their outputs).
inline bool as_scripted(int k, bool applied, bool velocity_given, Status observer, Status residual, Status detector,
                        Status isolator, std::uint32_t faults) {
  const int i = applied ? scripted_reject(k) : -1;
  if (i < 0)
    return observer == Status::kOk && residual == Status::kOk && detector == Status::kOk && isolator == Status::kOk;
  const Status gating = velocity_given ? residual : observer;
  const Status other = velocity_given ? observer : residual;
  return gating == Status::kInvalidInput && (faults & scripted_reject_fault(i)) != 0u && other == Status::kOk &&
         detector == Status::kOk && isolator == Status::kOk;
}

}  // namespace firmware
}  // namespace momenta
