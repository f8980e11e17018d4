// momenta-sil — the solve step at apply_at_s that both payload identification methods share
// (payload_id_monitor.h: static samples, core PayloadEstimator; payload_dynamic_id.h: small
// motions, core PayloadInertialEstimator). Both estimates carry mass, CoM, excitation, fit RMS
// and the accepted flag, and both are reported against the spec's truth the same way, so the
// report is written once here; each method adds what only it has (the inertia, the ten
// parameters) and its own model update.
#pragma once

#include <momenta/faults.h>
#include <momenta/sim/runner/payload_id.h>

#include <Eigen/Dense>

#include <cmath>

namespace momenta::sil_runner {

// Solves `estimator` once (result.solved from then on) and reports its estimate in `result`:
// mass and CoM with their errors against spec's truth (|m̂ − m| [kg], |ĉ − c| [mm]), the
// excitation, the fit RMS, the accepted flag and the status line. Returns the estimator's
// status: the caller applies the model update on kOk.
template <class Estimator>
Status solve_payload(Estimator& estimator, const PayloadSpec& spec, FaultWord& faults, PayloadResult& result) {
  result.solved = true;
  const Status st = estimator.estimate(faults);
  const auto& e = estimator.last_estimate();
  result.mass_kg = e.mass;
  result.com_m = {{e.com(0), e.com(1), e.com(2)}};
  result.excitation = e.excitation;
  result.fit_rms_Nm = e.fit_rms;
  result.accepted = e.accepted;
  const Eigen::Vector3d c_true(spec.com_m[0], spec.com_m[1], spec.com_m[2]);
  result.mass_error_kg = std::fabs(e.mass - spec.mass_kg);
  result.com_error_mm = 1e3 * (e.com - c_true).norm();
  result.status = st == Status::kOk               ? "accepted"
                  : st == Status::kNotInitialised ? "too few samples"
                                                  : "rejected (ill-conditioned or implausible)";
  return st;
}

// What the run's update passes on of a solve: a rejected estimate is a result of the
// experiment (reported, checked by expect), not a broken run; only a parameter error is.
inline Status passed_on(Status solve_status) {
  return solve_status == Status::kInvalidParameter ? solve_status : Status::kOk;
}

}  // namespace momenta::sil_runner
