// EnergyResidual (total- and kinetic-energy forms) on panda, ur5, planar2r: it is the
// first-order filter of the contact power q̇ᵀτ_K = V_Kᵀ F_K, and so has the seed's blind
// spots (experiment with a 6R robot, phases A–F), shown here next to the momentum residual
// that does detect:
//   at rest, force applied (B, C, E)          -> σ stays 0
//   force increasing slowly on a held arm (C) -> σ stays below threshold
//   force ⟂ contact velocity (F)              -> σ stays below threshold
//   force against the motion (A, D)           -> σ detects
// Threshold γ_σ = 0.5 W (k_D = 50/s), γ_r = 0.5 Nm for the momentum residual.
// Tolerances: σ against k_D/(s + k_D) of the true power, same O(T²) reasoning as the
// momentum residual (test_momentum_residual.cpp): bound 1e-3 W for powers of 1–10 W;
// the kinetic form's trapezoid on q̇ᵀg adds T²/12 d²(q̇ᵀg)/dt², same order.
#include <Eigen/Dense>

#include <momenta/residuals/energy_residual.h>
#include <momenta/residuals/momentum_residual.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "residual_runs.h"
#include "residual_scenarios.h"

#include <CppUTest/TestHarness.h>

using namespace residual_test;
using momenta::EnergyForm;
using momenta::robots::panda;
using momenta::robots::planar2r;
using momenta::robots::ur5;

namespace {

constexpr double kGammaSigma_W = 0.5;
constexpr double kGammaR_Nm = 0.5;
constexpr double kPowerBound_W = 1e-3;

double max_abs(const std::vector<double>& v, int k0 = 0, int k1 = -1) {
  double m = 0.0;
  if (k1 < 0) k1 = static_cast<int>(v.size());
  for (int k = k0; k < k1; ++k) m = std::max(m, std::abs(v[static_cast<size_t>(k)]));
  return m;
}
double most_negative(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

template <class Robot>
double momentum_peak(const std::vector<Sample<Robot>>& trace) {
  const auto r = run_momentum<Robot>(trace, momentum_params<Robot>());
  double m = 0.0;
  for (const auto& x : r.out) m = std::max(m, x.cwiseAbs().maxCoeff());
  return m;
}

template <class Robot>
std::vector<Sample<Robot>> moving_trace(const PointContact<Robot>& contact) {
  RunConfig cfg;
  cfg.samples = 900;
  cfg.contact_on = 300;
  cfg.contact_off = 700;
  TrackingController<Robot> track;
  track.ct.ref.q0 = Setup<Robot>::q0();
  track.ct.ref.amplitude = Setup<Robot>::amplitude();
  return simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, track, contact);
}

template <class Robot>
void check_against_reference(const std::vector<Sample<Robot>>& trace, const char* what) {
  const auto total = run_energy<Robot>(trace, energy_params<Robot>(EnergyForm::kTotalEnergy));
  const auto kinetic = run_energy<Robot>(trace, energy_params<Robot>(EnergyForm::kKineticEnergy));
  LONGS_EQUAL(0, total.failures());
  LONGS_EQUAL(0, kinetic.failures());
  double e_total = 0.0, e_kinetic = 0.0, peak_ref = 0.0;
  for (size_t k = 0; k < trace.size(); ++k) {
    e_total = std::max(e_total, std::abs(total.out[k] - trace[k].sigma_ref));
    e_kinetic = std::max(e_kinetic, std::abs(kinetic.out[k] - trace[k].sigma_ref));
    peak_ref = std::max(peak_ref, std::abs(trace[k].sigma_ref));
  }
  std::printf("\n  [%s] %s: |sigma - sigma_ref| total form %.2e W, kinetic form %.2e W (peak |sigma_ref| %.3f W)",
              Robot::kName, what, e_total, e_kinetic, peak_ref);
  CHECK(e_total <= kPowerBound_W);
  CHECK(e_kinetic <= kPowerBound_W);
}

// Seed phases A/D: a force against the motion does negative work: detected.
template <class Robot>
void detects_force_against_motion() {
  PointContact<Robot> contact = setup_contact<Robot>(15.0);
  contact.mode = PointContact<Robot>::Mode::kAgainstVelocity;
  const auto trace = moving_trace<Robot>(contact);
  check_against_reference(trace, "against motion");
  const auto sigma = run_energy<Robot>(trace, energy_params<Robot>(EnergyForm::kTotalEnergy));
  std::printf(", min sigma %.3f W", most_negative(sigma.out));
  CHECK(most_negative(sigma.out) < -kGammaSigma_W);
  CHECK(max_abs(sigma.out, 0, 301) <= kPowerBound_W);  // nothing before the contact
}

// Seed phase F: the force is kept orthogonal to the contact point's velocity at every
// instant, V_Kᵀ F_K = 0: the energy residual sees nothing, the momentum residual does.
// The contact is on the tip body: on a body moved by a single joint (e.g. the 2R's first
// link) a force ⟂ v_K gives no joint torque at all, and both residuals are rightly blind.
template <class Robot>
void blind_to_force_orthogonal_to_velocity() {
  PointContact<Robot> contact;
  contact.body = Robot::kTipBody;
  contact.point = Vec3(Robot::kTipOffset.p[0], Robot::kTipOffset.p[1], Robot::kTipOffset.p[2]);
  contact.direction = Vec3(0.3, -0.5, -0.8).normalized();
  contact.magnitude = 15.0;
  contact.mode = PointContact<Robot>::Mode::kOrthogonalToVelocity;
  const auto trace = moving_trace<Robot>(contact);
  check_against_reference(trace, "force orthogonal to velocity");
  const auto sigma = run_energy<Robot>(trace, energy_params<Robot>(EnergyForm::kTotalEnergy));
  const double r_peak = momentum_peak(trace);
  std::printf(", max |sigma| %.2e W, momentum residual peak %.2f Nm", max_abs(sigma.out), r_peak);
  CHECK(max_abs(sigma.out) < 0.01 * kGammaSigma_W);
  CHECK(r_peak > kGammaR_Nm);
}

// Seed phases B/C/E: the arm stands still (its controller balances the force exactly):
// q̇ = 0, so σ is exactly zero however large the force, while r = τ_K.
template <class Robot>
void blind_while_arm_at_rest() {
  const PointContact<Robot> contact = setup_contact<Robot>(30.0);
  RunConfig cfg;
  cfg.samples = 500;
  cfg.contact_on = 100;
  cfg.contact_off = 500;
  ClampController<Robot> clamp;
  clamp.contact = &contact;
  const auto trace = simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, clamp, contact);
  double sigma_peak = 0.0;
  for (EnergyForm form : {EnergyForm::kTotalEnergy, EnergyForm::kKineticEnergy}) {
    const auto sigma = run_energy<Robot>(trace, energy_params<Robot>(form));
    sigma_peak = std::max(sigma_peak, max_abs(sigma.out));
  }
  const double r_peak = momentum_peak(trace);
  std::printf("\n  [%s] at rest, 30 N: max |sigma| %.1e W (both forms), momentum residual peak %.2f Nm", Robot::kName,
              sigma_peak, r_peak);
  CHECK(sigma_peak <= 1e-9);
  CHECK(r_peak > kGammaR_Nm);
}

// Seed phase C on a real (yielding) controller: the force grows over 1 s on an arm held by
// its position controller; the arm barely moves, the power stays a fraction of γ_σ (the
// yield of the 2R under its stiff controller makes it the largest: 0.08 W).
template <class Robot>
void blind_to_slowly_increasing_force_on_held_arm() {
  PointContact<Robot> contact = setup_contact<Robot>(15.0);
  contact.t_ramp_start = 0.1;
  contact.ramp_s = 1.0;
  RunConfig cfg;
  cfg.samples = 1300;
  cfg.contact_on = 100;
  cfg.contact_off = 1300;
  TrackingController<Robot> hold;
  hold.ct.ref.q0 = Setup<Robot>::q0();
  const auto trace = simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, hold, contact);
  check_against_reference(trace, "slow force ramp, held arm");
  const auto sigma = run_energy<Robot>(trace, energy_params<Robot>(EnergyForm::kTotalEnergy));
  const double r_peak = momentum_peak(trace);
  std::printf(", max |sigma| %.2e W, momentum residual peak %.2f Nm", max_abs(sigma.out), r_peak);
  CHECK(max_abs(sigma.out) < 0.2 * kGammaSigma_W);
  CHECK(r_peak > kGammaR_Nm);
}

// A measured end-effector force (wrist F/T: known torque J_EEᵀF_m) is not a collision:
// with it as known_tau, σ stays at the discretisation level in both forms; without, it
// is seen. The hand pushes in over 0.1 s while the arm moves.
template <class Robot>
void known_external_torque_is_excluded() {
  using V = typename Robot::template Vector<double>;
  PointContact<Robot> tool;
  tool.body = Robot::kTipBody;
  tool.point = Vec3(Robot::kTipOffset.p[0], Robot::kTipOffset.p[1], Robot::kTipOffset.p[2]);
  tool.direction = Vec3(0.3, -0.5, -0.8).normalized();
  tool.magnitude = 20.0;
  tool.t_ramp_start = 0.3;
  tool.ramp_s = 0.1;
  RunConfig cfg;
  cfg.samples = 800;
  cfg.contact_on = 300;
  cfg.contact_off = 800;
  TrackingController<Robot> track;
  track.ct.ref.q0 = Setup<Robot>::q0();
  track.ct.ref.amplitude = Setup<Robot>::amplitude();
  const auto trace = simulate_rigid<Robot>(Setup<Robot>::q0(), test_gains<Robot>(), cfg, track, tool);
  auto measured = [&](int k) -> V {
    const auto& s = trace[static_cast<size_t>(k)];
    return cfg.contact_active(k) ? tool.torque(s.t, s.q, s.qd) : V(V::Zero());
  };
  double excluded = 0.0;
  for (EnergyForm form : {EnergyForm::kTotalEnergy, EnergyForm::kKineticEnergy}) {
    const auto with = run_energy_with_known<Robot>(trace, energy_params<Robot>(form), measured);
    LONGS_EQUAL(0, with.failures());
    excluded = std::max(excluded, max_abs(with.out));
  }
  const auto without = run_energy<Robot>(trace, energy_params<Robot>(EnergyForm::kTotalEnergy));
  std::printf("\n  [%s] F/T force as known torque: max |sigma| %.2e W (without: %.3f W)", Robot::kName, excluded,
              max_abs(without.out));
  CHECK(excluded <= kPowerBound_W);
  CHECK(max_abs(without.out) > kGammaSigma_W);
}

}  // namespace

TEST_GROUP(EnergyResidual){};

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(EnergyResidual, KnownExternalTorqueIsExcluded_panda) { known_external_torque_is_excluded<panda>(); }
TEST(EnergyResidual, KnownExternalTorqueIsExcluded_ur5) { known_external_torque_is_excluded<ur5>(); }
#endif
TEST(EnergyResidual, KnownExternalTorqueIsExcluded_planar2r) { known_external_torque_is_excluded<planar2r>(); }

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(EnergyResidual, DetectsForceAgainstMotion_panda) { detects_force_against_motion<panda>(); }
TEST(EnergyResidual, DetectsForceAgainstMotion_ur5) { detects_force_against_motion<ur5>(); }
#endif
TEST(EnergyResidual, DetectsForceAgainstMotion_planar2r) { detects_force_against_motion<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(EnergyResidual, BlindToForceOrthogonalToVelocity_panda) { blind_to_force_orthogonal_to_velocity<panda>(); }
TEST(EnergyResidual, BlindToForceOrthogonalToVelocity_ur5) { blind_to_force_orthogonal_to_velocity<ur5>(); }
#endif
TEST(EnergyResidual, BlindToForceOrthogonalToVelocity_planar2r) { blind_to_force_orthogonal_to_velocity<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(EnergyResidual, BlindWhileArmAtRest_panda) { blind_while_arm_at_rest<panda>(); }
TEST(EnergyResidual, BlindWhileArmAtRest_ur5) { blind_while_arm_at_rest<ur5>(); }
#endif
TEST(EnergyResidual, BlindWhileArmAtRest_planar2r) { blind_while_arm_at_rest<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(EnergyResidual, BlindToSlowlyIncreasingForceOnHeldArm_panda) { blind_to_slowly_increasing_force_on_held_arm<panda>(); }
TEST(EnergyResidual, BlindToSlowlyIncreasingForceOnHeldArm_ur5) { blind_to_slowly_increasing_force_on_held_arm<ur5>(); }
#endif
TEST(EnergyResidual, BlindToSlowlyIncreasingForceOnHeldArm_planar2r) {
  blind_to_slowly_increasing_force_on_held_arm<planar2r>();
}
