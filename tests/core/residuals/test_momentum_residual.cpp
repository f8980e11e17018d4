// MomentumResidual on the shipped 7R (panda), 6R (ur5) and 2R (planar2r): the seed's
// "Momentum-based isolation of collisions" properties, on a plant integrated with RK4 (5
// substeps per 1 kHz sample), the residual fed only sampled q, q̇ and the held torque.
//
// Tolerances (why):
//  - arm clamped at rest, step at a sample instant: the ZOH form is exact, so r_k must equal
//    τ_K (1 − e^{−K k T}) to rounding: 1e-9 relative.
//  - moving / yielding arm: r against the continuous response K/(s + K) of the true τ_K(t)
//    (residual_scenarios.h). The discrete error is O(T²): the trapezoid on Sᵀq̇ − g gives
//    T²/12 β̈ and the interval-mean of τ_K gives K T²/12 τ̇_K. With β̈ of a few 100 Nm/s² on
//    these motions (peak |q̇| ~1–2.5 rad/s) that is a few 1e-5 Nm (measured: up to 3e-5,
//    printed); the bound is 2e-4 Nm, below 1e-4 of the contact torques (2–20 Nm).
//  - noise level (isolation, return to zero after 15/K_I): the same 2e-4 Nm; the contact
//    joint's residual must exceed 1000 times that.
#include <Eigen/Dense>

#include <momenta/residuals/momentum_residual.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "residual_runs.h"
#include "residual_scenarios.h"

#include <CppUTest/TestHarness.h>

using namespace residual_test;
using momenta::robots::panda;
using momenta::robots::planar2r;
using momenta::robots::ur5;

namespace {

constexpr double kT = 1e-3;
constexpr double kDiscretisationBound_Nm = 2e-4;

// Step of a contact force at a sample instant on an arm held exactly at rest (seed phases
// B/C: robot at rest, force applied): the residual is the sampled step response exactly,
// joints beyond the contact body see nothing, and detection with threshold γ happens at
// the first sample at or after t_d = −ln(1 − γ/τ_K)/K_I.
template <class Robot>
void step_on_clamped_arm() {
  using V = typename Robot::template Vector<double>;
  const V q0 = Setup<Robot>::q0();
  const V K = test_gains<Robot>();
  const PointContact<Robot> contact = setup_contact<Robot>(15.0);
  RunConfig cfg;
  cfg.samples = 500;
  cfg.contact_on = 100;
  cfg.contact_off = 300;
  ClampController<Robot> clamp;
  clamp.contact = &contact;
  const auto trace = simulate_rigid<Robot>(q0, K, cfg, clamp, contact);
  const auto run = run_momentum<Robot>(trace, momentum_params<Robot>());
  LONGS_EQUAL(0, run.failures());
  CHECK_FALSE(run.faults.any());

  const V tau_K = contact.torque(0.0, q0, V::Zero());
  const double scale = tau_K.cwiseAbs().maxCoeff();
  CHECK(scale > 1.0);
  const double t_on = cfg.contact_on * kT, t_off = cfg.contact_off * kT;
  double max_err = 0.0;
  for (int k = 0; k < cfg.samples; ++k) {
    const double t = k * kT;
    for (int j = 0; j < Robot::kDof; ++j) {
      double expected = 0.0;
      if (t > t_on) expected = tau_K(j) * (1.0 - std::exp(-K(j) * (std::min(t, t_off) - t_on)));
      if (t > t_off) expected *= std::exp(-K(j) * (t - t_off));
      max_err = std::max(max_err, std::abs(run.out[static_cast<size_t>(k)](j) - expected));
    }
  }
  std::printf("\n  [%s] clamped step: max |r - tau_K(1-e^{-Kt})| = %.2e Nm (|tau_K| = %.2f Nm)", Robot::kName,
              max_err, scale);
  CHECK(max_err <= 1e-9 * scale);
  // The plant really stayed at rest.
  CHECK((trace.back().q - q0).cwiseAbs().maxCoeff() < 1e-9);
  // Isolation: exactly nothing beyond the contact body (J_K has zero columns there).
  for (int j = Setup<Robot>::kContactBody + 1; j < Robot::kDof; ++j) DOUBLES_EQUAL(0.0, tau_K(j), 0.0);

  // Detection time, per joint feeling the contact and for several thresholds.
  for (int j = 0; j < Robot::kDof; ++j) {
    if (std::abs(tau_K(j)) < 0.05 * scale) continue;
    for (double fraction : {0.1, 0.5, 0.9}) {
      const double gamma = fraction * std::abs(tau_K(j));
      const double t_d = -std::log(1.0 - gamma / std::abs(tau_K(j))) / K(j);
      double t_detect = -1.0;
      for (int k = 0; k < cfg.samples && t_detect < 0.0; ++k)
        if (std::abs(run.out[static_cast<size_t>(k)](j)) >= gamma) t_detect = k * kT - t_on;
      CHECK(t_detect >= t_d - 1e-12);
      CHECK(t_detect < t_d + kT);
    }
  }
}

// Step of a contact force on an arm held by a computed-torque controller: the arm yields,
// τ_K(t) = J_K(q(t))ᵀF drifts a little; r follows K/(s + K) of the true τ_K(t) within the
// discretisation bound, the closed-form step response within that plus the drift, and
// detection is within one sample of t_d.
template <class Robot>
void step_on_yielding_arm() {
  using V = typename Robot::template Vector<double>;
  const V q0 = Setup<Robot>::q0();
  const V K = test_gains<Robot>();
  const PointContact<Robot> contact = setup_contact<Robot>(15.0);
  RunConfig cfg;
  cfg.samples = 800;
  cfg.contact_on = 100;
  cfg.contact_off = 400;
  TrackingController<Robot> hold;
  hold.ct.ref.q0 = q0;
  const auto trace = simulate_rigid<Robot>(q0, K, cfg, hold, contact);
  const auto run = run_momentum<Robot>(trace, momentum_params<Robot>());
  LONGS_EQUAL(0, run.failures());
  const auto ref = reference_of(trace);
  const double err_ref = max_abs_diff(run.out, &ref, 0, cfg.samples, 0, Robot::kDof);

  const V tau_K0 = contact.torque(0.0, q0, V::Zero());
  double drift = 0.0, err_closed = 0.0;
  for (int k = cfg.contact_on + 1; k <= cfg.contact_off; ++k) {
    const auto& s = trace[static_cast<size_t>(k)];
    drift = std::max(drift, (s.tau_K - tau_K0).cwiseAbs().maxCoeff());
    for (int j = 0; j < Robot::kDof; ++j) {
      const double expected = tau_K0(j) * (1.0 - std::exp(-K(j) * (s.t - cfg.contact_on * kT)));
      err_closed = std::max(err_closed, std::abs(run.out[static_cast<size_t>(k)](j) - expected));
    }
  }
  std::printf("\n  [%s] yielding step: max |r - r_ref| = %.2e Nm, |r - closed form| = %.2e Nm, tau_K drift %.2e Nm",
              Robot::kName, err_ref, err_closed, drift);
  CHECK(err_ref <= kDiscretisationBound_Nm);
  CHECK(err_closed <= drift + kDiscretisationBound_Nm);

  int j_max = 0;
  tau_K0.cwiseAbs().maxCoeff(&j_max);
  const double gamma = 0.5 * std::abs(tau_K0(j_max));
  const double t_d = -std::log(1.0 - gamma / std::abs(tau_K0(j_max))) / K(j_max);
  double t_detect = -1.0;
  for (int k = 0; k < cfg.samples && t_detect < 0.0; ++k)
    if (std::abs(run.out[static_cast<size_t>(k)](j_max)) >= gamma) t_detect = k * kT - cfg.contact_on * kT;
  std::printf(", t_d = %.4f s, detected after %.4f s", t_d, t_detect);
  CHECK(std::abs(t_detect - t_d) <= kT);
  // Everything back to zero after the contact.
  const int settled = cfg.contact_off + static_cast<int>(15.0 / K.minCoeff() / kT);
  CHECK(max_abs_diff(run.out, static_cast<decltype(&ref)>(nullptr), settled, cfg.samples, 0, Robot::kDof) <=
        kDiscretisationBound_Nm);
}

// The arm tracks a motion (Sᵀq̇, Coriolis and inertial terms all active) and a contact acts
// on a middle link for 0.4 s (peak |q̇| ~1 rad/s, 2.5 at the end): r matches the continuous filter of τ_K(t); residuals of the
// joints beyond the contact link stay at the noise level (isolation); the contact joint's
// residual is far above it; every residual returns to zero after the contact.
template <class Robot>
std::vector<Sample<Robot>> moving_contact_trace(const PointContact<Robot>& contact) {
  RunConfig cfg;
  cfg.samples = 1200;
  cfg.contact_on = 300;
  cfg.contact_off = 700;
  TrackingController<Robot> track;
  track.ct.ref.q0 = Setup<Robot>::q0();
  track.ct.ref.amplitude = Setup<Robot>::amplitude();
  return simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, track, contact);
}

template <class Robot>
void isolation_while_moving() {
  const PointContact<Robot> contact = setup_contact<Robot>(15.0);
  const auto trace = moving_contact_trace<Robot>(contact);
  const auto run = run_momentum<Robot>(trace, momentum_params<Robot>());
  LONGS_EQUAL(0, run.failures());
  const auto ref = reference_of(trace);
  const int n = static_cast<int>(trace.size()), on = 300, off = 700, body = Setup<Robot>::kContactBody;
  const double err_ref = max_abs_diff(run.out, &ref, 0, n, 0, Robot::kDof);
  const double before = max_abs_diff(run.out, static_cast<decltype(&ref)>(nullptr), 0, on + 1, 0, Robot::kDof);
  const double beyond = max_abs_diff(run.out, static_cast<decltype(&ref)>(nullptr), 0, n, body + 1, Robot::kDof);
  const double contact_joint = max_abs_diff(run.out, static_cast<decltype(&ref)>(nullptr), on, off + 1, body, body + 1);
  const int settled = off + static_cast<int>(15.0 / test_gains<Robot>().minCoeff() / kT);
  const double after = max_abs_diff(run.out, static_cast<decltype(&ref)>(nullptr), settled, n, 0, Robot::kDof);
  double peak_qd = 0.0;
  for (const auto& s : trace) peak_qd = std::max(peak_qd, s.qd.cwiseAbs().maxCoeff());
  std::printf("\n  [%s] moving: |r - r_ref| %.2e, before contact %.2e, beyond link %.2e, contact joint %.2f, "
              "after %.2e Nm (peak |qd| %.2f rad/s)",
              Robot::kName, err_ref, before, beyond, contact_joint, after, peak_qd);
  CHECK(peak_qd > 0.5);
  CHECK(err_ref <= kDiscretisationBound_Nm);
  CHECK(before <= kDiscretisationBound_Nm);
  CHECK(beyond <= kDiscretisationBound_Nm);
  CHECK(contact_joint >= 1000.0 * kDiscretisationBound_Nm);
  CHECK(after <= kDiscretisationBound_Nm);
}

// reset() in the middle of a fast motion and of a contact: r restarts at 0 and then follows
// the continuous filter started from 0 at that instant, r_ref(t) − r_ref(t_r) e^{−K(t−t_r)}
// (linearity): no kick.
template <class Robot>
void reset_has_no_kick() {
  using V = typename Robot::template Vector<double>;
  const PointContact<Robot> contact = setup_contact<Robot>(15.0);
  const auto trace = moving_contact_trace<Robot>(contact);
  const V K = test_gains<Robot>();
  for (int reset_at : {150, 450}) {  // fast motion without contact; in contact
    const auto run = run_momentum<Robot>(trace, momentum_params<Robot>(), reset_at);
    LONGS_EQUAL(0, run.failures());
    const auto& rs = trace[static_cast<size_t>(reset_at)];
    CHECK(run.out[static_cast<size_t>(reset_at)].cwiseAbs().maxCoeff() == 0.0);
    double err = 0.0;
    for (size_t k = static_cast<size_t>(reset_at); k < trace.size(); ++k) {
      const V expected = trace[k].r_ref - rs.r_ref.cwiseProduct(V((-K * (trace[k].t - rs.t)).array().exp()));
      err = std::max(err, (run.out[k] - expected).cwiseAbs().maxCoeff());
    }
    std::printf("\n  [%s] reset at sample %d (|qd| %.2f rad/s): max deviation from the restarted filter %.2e Nm",
                Robot::kName, reset_at, rs.qd.norm(), err);
    CHECK(err <= kDiscretisationBound_Nm);
  }
}

// A force on the end effector that is MEASURED (a wrist F/T sensor: known torque
// J_EEᵀF_m, sampled) is not a collision: with it as known_tau the residual stays at noise
// level; without it, the residual sees it.
template <class Robot>
void known_external_torque_is_excluded() {
  using V = typename Robot::template Vector<double>;
  PointContact<Robot> tool;
  tool.body = Robot::kTipBody;
  tool.point = Vec3(Robot::kTipOffset.p[0], Robot::kTipOffset.p[1], Robot::kTipOffset.p[2]);
  tool.direction = Vec3(0.3, -0.5, -0.8).normalized();
  tool.magnitude = 20.0;
  tool.t_ramp_start = 0.3;
  tool.ramp_s = 0.1;  // the hand pushes in over 0.1 s
  RunConfig cfg;
  cfg.samples = 800;
  cfg.contact_on = 300;
  cfg.contact_off = 800;
  TrackingController<Robot> track;
  track.ct.ref.q0 = Setup<Robot>::q0();
  track.ct.ref.amplitude = Setup<Robot>::amplitude();
  const auto trace = simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, track, tool);
  // The F/T reading at sample k: the force acting at t_k.
  auto measured = [&](int k) -> V {
    const auto& s = trace[static_cast<size_t>(k)];
    return cfg.contact_active(k) || s.contact ? tool.torque(s.t, s.q, s.qd) : V(V::Zero());
  };
  const auto with = run_momentum_with_known<Robot>(trace, momentum_params<Robot>(), measured);
  const auto without = run_momentum<Robot>(trace, momentum_params<Robot>());
  LONGS_EQUAL(0, with.failures());
  const auto* none = static_cast<const std::vector<V>*>(nullptr);
  const double excluded = max_abs_diff(with.out, none, 0, cfg.samples, 0, Robot::kDof);
  const double seen = max_abs_diff(without.out, none, 0, cfg.samples, 0, Robot::kDof);
  std::printf("\n  [%s] F/T force as known torque: max |r| %.2e Nm (without: %.2f Nm)", Robot::kName, excluded, seen);
  CHECK(excluded <= kDiscretisationBound_Nm);
  CHECK(seen >= 1000.0 * kDiscretisationBound_Nm);
}

}  // namespace

TEST_GROUP(MomentumResidual){};

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(MomentumResidual, StepOnClampedArmIsExactSampledStepResponse_panda) { step_on_clamped_arm<panda>(); }
TEST(MomentumResidual, StepOnClampedArmIsExactSampledStepResponse_ur5) { step_on_clamped_arm<ur5>(); }
#endif
TEST(MomentumResidual, StepOnClampedArmIsExactSampledStepResponse_planar2r) { step_on_clamped_arm<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(MomentumResidual, StepOnYieldingArmMatchesFirstOrderFilter_panda) { step_on_yielding_arm<panda>(); }
TEST(MomentumResidual, StepOnYieldingArmMatchesFirstOrderFilter_ur5) { step_on_yielding_arm<ur5>(); }
#endif
TEST(MomentumResidual, StepOnYieldingArmMatchesFirstOrderFilter_planar2r) { step_on_yielding_arm<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(MomentumResidual, IsolatesContactLinkWhileMovingAndReturnsToZero_panda) { isolation_while_moving<panda>(); }
TEST(MomentumResidual, IsolatesContactLinkWhileMovingAndReturnsToZero_ur5) { isolation_while_moving<ur5>(); }
#endif
TEST(MomentumResidual, IsolatesContactLinkWhileMovingAndReturnsToZero_planar2r) { isolation_while_moving<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(MomentumResidual, ResetHasNoKick_panda) { reset_has_no_kick<panda>(); }
TEST(MomentumResidual, ResetHasNoKick_ur5) { reset_has_no_kick<ur5>(); }
#endif
TEST(MomentumResidual, ResetHasNoKick_planar2r) { reset_has_no_kick<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(MomentumResidual, KnownExternalTorqueIsExcluded_panda) { known_external_torque_is_excluded<panda>(); }
TEST(MomentumResidual, KnownExternalTorqueIsExcluded_ur5) { known_external_torque_is_excluded<ur5>(); }
#endif
TEST(MomentumResidual, KnownExternalTorqueIsExcluded_planar2r) { known_external_torque_is_excluded<planar2r>(); }
