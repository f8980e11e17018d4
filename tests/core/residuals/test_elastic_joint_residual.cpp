// ElasticJointResidual on an elastic-joint version of panda, ur5 and planar2r (test plant:
// residual_scenarios.h ElasticArmSim — link M q̈ + c + g = τ_J + τ_K, motor B θ̈ + τ_J =
// τ_m − τ_F, τ_J = K(θ − q) + D(θ̇ − q̇), joint modes near 12 Hz, motor friction on), tracking a
// motion under a motor-side PD, a contact on a middle link for 0.4 s.
//
// Claims (seed, elastic joint case): with the measured τ_J in place of the motor torque,
// r_EJ is K_I/(s + K_I) of τ_K, isolates the link, returns to zero, and is blind to the
// motor side (inertia B, friction) — which the rigid residual fed the motor torque is not.
// Tolerance: same O(T²) reasoning as the rigid case, but τ_J carries the 12 Hz joint
// oscillation: T²/12 τ̈_J with |τ̈_J| up to ~1e4 Nm/s² gives ~1e-3 Nm (measured up to 7e-4,
// printed); bound 2e-3 Nm,
// against contact torques of 2–10 Nm.
#include <Eigen/Dense>

#include <momenta/residuals/elastic_joint_residual.h>
#include <momenta/residuals/momentum_residual.h>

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

constexpr double kElasticBound_Nm = 2e-3;

template <class Robot>
void elastic_joint_residual_isolates_link_contact() {
  using V = typename Robot::template Vector<double>;
  const V q0 = Setup<Robot>::q0();
  const auto params = elastic_params<Robot>(q0);
  const PointContact<Robot> contact = setup_contact<Robot>(15.0);
  RunConfig cfg;
  cfg.samples = 1200;
  cfg.contact_on = 300;
  cfg.contact_off = 700;
  const V K_I = test_gains<Robot>();
  const auto trace = simulate_elastic<Robot>(params, q0, K_I, V::Constant(100.0), cfg,
                                             elastic_controller<Robot>(params, true), contact, true, NoHook<Robot>{});

  typename momenta::ElasticJointResidual<Robot>::Params p;
  p.gain_per_s = K_I;
  p.max_position_step = V::Constant(0.05);
  p.max_velocity = V::Constant(20.0);
  momenta::ElasticJointResidual<Robot> r_EJ(p);
  momenta::MomentumResidual<Robot> rigid(momentum_params<Robot>());  // fed the motor torque: wrong model
  momenta::FaultWord faults;
  std::vector<V> out(trace.size()), out_rigid(trace.size()), ref(trace.size());
  for (size_t k = 0; k < trace.size(); ++k) {
    const auto& s = trace[k];
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(r_EJ.update(s.q, s.qd, s.tau_J, 1e-3, faults) == momenta::Status::kOk);
      CHECK(rigid.update(s.q, s.qd, s.tau_m_held, 1e-3, faults) == momenta::Status::kOk);
    }
    out[k] = r_EJ.residual();
    out_rigid[k] = rigid.residual();
    ref[k] = s.r_ref;
  }
  CHECK_FALSE(faults.any());
  const int n = cfg.samples, on = cfg.contact_on, off = cfg.contact_off, body = Setup<Robot>::kContactBody;
  const auto* none = static_cast<const std::vector<V>*>(nullptr);
  const double err = max_abs_diff(out, &ref, 0, n, 0, Robot::kDof);
  const double before = max_abs_diff(out, none, 0, on + 1, 0, Robot::kDof);
  const double beyond = max_abs_diff(out, none, 0, n, body + 1, Robot::kDof);
  const double contact_joint = max_abs_diff(out, none, on, off + 1, body, body + 1);
  const int settled = off + static_cast<int>(15.0 / K_I.minCoeff() / 1e-3);
  const double after = max_abs_diff(out, none, settled, n, 0, Robot::kDof);
  const double rigid_before = max_abs_diff(out_rigid, none, 0, on + 1, 0, Robot::kDof);
  std::printf("\n  [%s] elastic: |r_EJ - r_ref| %.2e, before %.2e, beyond link %.2e, contact joint %.2f, after %.2e Nm;"
              " rigid residual on motor torque before contact %.2f Nm",
              Robot::kName, err, before, beyond, contact_joint, after, rigid_before);
  CHECK(err <= kElasticBound_Nm);
  CHECK(before <= kElasticBound_Nm);
  CHECK(beyond <= kElasticBound_Nm);
  CHECK(contact_joint >= 300.0 * kElasticBound_Nm);
  CHECK(after <= kElasticBound_Nm);
  CHECK(rigid_before >= 30.0 * kElasticBound_Nm);  // motor inertia and friction look like a collision
}

}  // namespace

TEST_GROUP(ElasticJointResidual){};

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(ElasticJointResidual, IsolatesLinkContactAndIgnoresMotorSide_panda) {
  elastic_joint_residual_isolates_link_contact<panda>();
}
TEST(ElasticJointResidual, IsolatesLinkContactAndIgnoresMotorSide_ur5) {
  elastic_joint_residual_isolates_link_contact<ur5>();
}
#endif
TEST(ElasticJointResidual, IsolatesLinkContactAndIgnoresMotorSide_planar2r) {
  elastic_joint_residual_isolates_link_contact<planar2r>();
}
