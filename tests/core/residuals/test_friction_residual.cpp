// FrictionResidual and compensate_friction() on the elastic-joint plant (residual_scenarios.h)
// with motor friction f(θ̇) = f_v θ̇ + f_c tanh(θ̇/v_ε) (f_v = 0.3 Nms/rad, f_c = 0.6 Nm,
// v_ε = 0.02 rad/s), tracking a motion under a motor-side PD.
//
// Claims (seed, "Other uses of residuals"): r_F = K_F[Bθ̇ − ∫(τ − τ_J + r_F)ds] is
// K_F/(s + K_F) of τ_F (= −f(θ̇), the seed's sign), and τ = τ_any − r_F removes the friction
// without a model of it: the compensated arm moves like the frictionless one.
// K_F = 300/s: the compensation can only be as fast as r_F follows τ_F, and the Coulomb
// term flips by 2 f_c within ~10 ms at every velocity reversal (at K_F = 100/s the
// compensated arm still deviated by 14–19% of the uncompensated deviation at reversals).
// Tolerance on r_F: O(T²) as for the other residuals; the dominant term is the ramp lag
// K_F T²/12 τ̇_F with τ̇_F ≈ 1.2 Nm / 10 ms at reversals: ~3e-3 Nm (measured 1.7e-3,
// printed); bound 5e-3 Nm against |τ_F| up to ~1 Nm.
// Compensation: link deviation from the frictionless run, rms ≤ 5% and max ≤ 15% of the
// uncompensated one (the max is at reversals, where r_F lags by ~1/K_F).
#include <Eigen/Dense>

#include <momenta/residuals/friction_residual.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "elastic_runs.h"
#include "residual_runs.h"
#include "residual_scenarios.h"

#include <CppUTest/TestHarness.h>

using namespace residual_test;
using momenta::robots::panda;
using momenta::robots::planar2r;
using momenta::robots::ur5;

namespace {

constexpr double kFrictionBound_Nm = 5e-3;
constexpr double kFrictionGain = 300.0;  // K_F [1/s]

template <class Robot>
typename momenta::FrictionResidual<Robot>::Params friction_params(const typename ElasticArmSim<Robot>::Params& plant) {
  using V = typename Robot::template Vector<double>;
  auto p = momenta::FrictionResidual<Robot>::Params::uniform(kFrictionGain, V(plant.B), 0.05);
  CHECK(p.validate() == momenta::Status::kOk);
  return p;
}

// Runs the elastic plant; with `compensate`, a FrictionResidual runs in the loop and the
// motor torque is compensate_friction()'d. Returns the trace; r_F per sample in *r_F.
template <class Robot>
std::vector<ElasticSample<Robot>> friction_run(bool with_friction, bool compensate,
                                               std::vector<typename Robot::template Vector<double>>* r_F) {
  using V = typename Robot::template Vector<double>;
  const V q0 = Setup<Robot>::q0();
  const auto plant = elastic_params<Robot>(q0);
  RunConfig cfg;
  cfg.samples = 2000;  // two periods of the 0.5 Hz motion: reversals included
  momenta::FrictionResidual<Robot> residual(friction_params<Robot>(plant));
  momenta::FaultWord faults;
  auto hook = [&](const ElasticSample<Robot>& s) -> V {
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(residual.update(s.theta, s.theta_dot, s.tau_m_held, s.tau_J, 1e-3, faults) == momenta::Status::kOk);
    }
    if (r_F) r_F->push_back(residual.residual());
    if (!compensate) return V::Zero();
    V tau;
    const V zero = V::Zero();
    momenta::compensate_friction(residual, zero, tau);  // τ = τ_any − r_F with τ_any added by the caller
    return tau;
  };
  PointContact<Robot> no_contact;
  auto trace = simulate_elastic<Robot>(plant, q0, test_gains<Robot>(), V::Constant(kFrictionGain), cfg,
                                       elastic_controller<Robot>(plant, true), no_contact, with_friction, hook);
  CHECK_FALSE(faults.any());
  return trace;
}

template <class Robot>
void friction_residual_estimates_motor_friction() {
  using V = typename Robot::template Vector<double>;
  std::vector<V> r_F;
  const auto trace = friction_run<Robot>(true, false, &r_F);
  std::vector<V> ref;
  for (const auto& s : trace) ref.push_back(s.rF_ref);
  const double err = max_abs_diff(r_F, &ref, 0, static_cast<int>(trace.size()), 0, Robot::kDof);
  const double peak = max_abs_diff(ref, static_cast<const std::vector<V>*>(nullptr), 0,
                                   static_cast<int>(trace.size()), 0, Robot::kDof);
  std::printf("\n  [%s] friction: max |r_F - K_F/(s+K_F) tau_F| = %.2e Nm (peak |tau_F filtered| %.2f Nm)", Robot::kName,
              err, peak);
  CHECK(peak > 0.5);
  CHECK(err <= kFrictionBound_Nm);
}

template <class Robot>
void compensation_removes_friction() {
  const auto ideal = friction_run<Robot>(false, false, nullptr);
  const auto plain = friction_run<Robot>(true, false, nullptr);
  const auto compensated = friction_run<Robot>(true, true, nullptr);
  double dev_plain = 0.0, dev_comp = 0.0, ms_plain = 0.0, ms_comp = 0.0;
  for (size_t k = 0; k < ideal.size(); ++k) {
    dev_plain = std::max(dev_plain, (plain[k].q - ideal[k].q).cwiseAbs().maxCoeff());
    dev_comp = std::max(dev_comp, (compensated[k].q - ideal[k].q).cwiseAbs().maxCoeff());
    ms_plain += (plain[k].q - ideal[k].q).squaredNorm();
    ms_comp += (compensated[k].q - ideal[k].q).squaredNorm();
  }
  const double rms_ratio = std::sqrt(ms_comp / ms_plain);
  std::printf("\n  [%s] link deviation from the frictionless arm: max uncompensated %.2e rad, compensated %.2e rad "
              "(%.1f%%); rms ratio %.1f%%",
              Robot::kName, dev_plain, dev_comp, 100.0 * dev_comp / dev_plain, 100.0 * rms_ratio);
  CHECK(dev_plain > 1e-3);
  CHECK(rms_ratio <= 0.05);
  CHECK(dev_comp <= 0.15 * dev_plain);
}

}  // namespace

TEST_GROUP(FrictionResidual){};

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(FrictionResidual, EstimatesMotorFriction_panda) { friction_residual_estimates_motor_friction<panda>(); }
TEST(FrictionResidual, EstimatesMotorFriction_ur5) { friction_residual_estimates_motor_friction<ur5>(); }
#endif
TEST(FrictionResidual, EstimatesMotorFriction_planar2r) { friction_residual_estimates_motor_friction<planar2r>(); }
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(FrictionResidual, CompensationRemovesFriction_panda) { compensation_removes_friction<panda>(); }
TEST(FrictionResidual, CompensationRemovesFriction_ur5) { compensation_removes_friction<ur5>(); }
#endif
TEST(FrictionResidual, CompensationRemovesFriction_planar2r) { compensation_removes_friction<planar2r>(); }
