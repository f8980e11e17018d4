// Contact force identification: recovers a known force at good conditioning (stated
// accuracy), flags singular configurations, and bad inputs.
#include <momenta/detection/contact_wrench.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/ur5.h>

#include <rigid_arm_sim.h>

#include <cmath>

#include <CppUTest/TestHarness.h>

using Panda = momenta::robots::panda;
using UR5 = momenta::robots::ur5;
using momenta::ContactModel;
using momenta::ContactWrenchEstimator;
using momenta::FaultWord;
using momenta::Status;
namespace fault = momenta::fault;

namespace {
using V = Panda::Vector<double>;
V ready_pose() {
  V q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}
const Eigen::Vector3d kForce(10.0, -8.0, 6.0);
}  // namespace

TEST_GROUP(ContactWrench){};

// Exact residual (r = J_Kᵀ F): bodies 4..6 of the ready pose are well conditioned
// (s_min >= 0.02 m; body 3 has s_min = 7e-4 m there, body 2 is always rank 2: see below)
// and the estimate is the exact least-squares solution: error < 1e-9 N in double
// (measured 1e-14), < 5e-5 N in float (measured 4.7e-6).
TEST(ContactWrench, RecoversAKnownForceAtGoodConditioning) {
  ContactWrenchEstimator<Panda, double> est;
  ContactWrenchEstimator<Panda, float> est_f;
  for (int body = 4; body < Panda::kDof; ++body) {
    const Eigen::Vector3d p(0.05, 0.03, 0.04);
    const V r = momenta_test::RigidArmSim<Panda>::joint_torque_of_force(body, p, kForce, ready_pose());
    FaultWord f;
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(est.estimate(r, body, p, ready_pose(), f) == Status::kOk);
      CHECK(est_f.estimate(r.cast<float>(), body, p.cast<float>(), ready_pose().cast<float>(), f) == Status::kOk);
    }
    CHECK_FALSE(f.any());
    CHECK(est.result().well_conditioned);
    CHECK((est.result().wrench - kForce).norm() < 1e-9);
    CHECK((est_f.result().wrench.cast<double>() - kForce).norm() < 5e-5);
    DOUBLES_EQUAL(0.0, est.result().damping, 0.0);
    CHECK(est.result().fit_error < 1e-9);
    CHECK(est.result().singular_min >= 0.02);
    DOUBLES_EQUAL(est.result().singular_max / est.result().singular_min, est.result().condition_number, 1e-9);
  }
}

// Singular values against an independent SVD (Eigen JacobiSVD of J_K): squares within
// 1e-15 m² (a rank-deficient J_K has s_min² at rounding level, so s_min itself ~1e-9).
TEST(ContactWrench, ConditioningMatchesAnIndependentSvd) {
  ContactWrenchEstimator<Panda, double> est;
  const Eigen::Vector3d p(0.02, -0.04, 0.06);
  for (int body = 0; body < Panda::kDof; ++body) {
    FaultWord f;
    est.estimate(V::Constant(0.3), body, p, ready_pose(), f);
    Panda::Jacobian<double> J;
    Panda::point_jacobian(body, p, ready_pose(), J);
    const Eigen::Matrix<double, 3, 7> JK = J.topRows<3>();
    Eigen::JacobiSVD<Eigen::Matrix<double, 3, 7>> svd(JK);
    DOUBLES_EQUAL(svd.singularValues()(0), est.result().singular_max, 1e-12);
    DOUBLES_EQUAL(svd.singularValues()(2) * svd.singularValues()(2),
                  est.result().singular_min * est.result().singular_min, 1e-15);
  }
}

// From the momentum residual of the simulated Panda at rest, holding a pose under PD +
// gravity compensation, 15.6 N on body 4 from 0.1 s: 0.3 s later the estimate is within
// 0.1 % of the force (measured 1.6e-5 relative: the arm yields a little under the force and
// settles; the residual is exact up to the filter lag and the discretisation).
TEST(ContactWrench, RecoversTheForceFromTheMomentumResidualInSimulation) {
  constexpr double dt = 1e-3;
  const int body = 4;
  const Eigen::Vector3d p(0.05, 0.03, -0.08);
  const V kp = (V() << 600, 600, 600, 600, 250, 150, 50).finished();
  const V kd = (V() << 50, 50, 50, 40, 20, 15, 5).finished();
  momenta_test::RigidArmSim<Panda> sim(ready_pose(), V::Zero());
  momenta::MomentumResidual<Panda, double> residual(momenta::MomentumResidual<Panda, double>::Params::uniform(50.0));
  ContactWrenchEstimator<Panda, double> est;
  auto external = [&](double t, const V& q, const V&) {
    return t >= 0.1 ? V(momenta_test::RigidArmSim<Panda>::joint_torque_of_force(body, p, kForce, q)) : V(V::Zero());
  };
  V tau_prev = V::Zero();
  for (int k = 0; k <= 400; ++k) {
    FaultWord f;
    residual.update(sim.q(), sim.qd(), tau_prev, dt, f);
    V g;
    Panda::gravity_torque(sim.q(), g);
    const V tau = g + kp.cwiseProduct(ready_pose() - sim.q()) - kd.cwiseProduct(sim.qd());
    sim.step(dt, tau, external);
    tau_prev = tau;
  }
  FaultWord f;
  CHECK(est.estimate(residual.residual(), body, p, sim.q(), f) == Status::kOk);
  CHECK((est.result().wrench - kForce).norm() <= 1e-3 * kForce.norm());
}

// Singular cases are flagged (kIllConditioned + fault), with a bounded damped estimate:
//  - body 0 (one joint: J_K has rank 1), body 1 (rank 2) and body 2 (three joints, but the
//    Panda's first three axes meet at the shoulder: the point's velocity is always ⟂ to
//    its offset from the shoulder, rank 2 in every configuration) for a 3-D force;
//  - the origin of body 1's frame, on the axes of joints 1, 2 (J_K = 0);
//  - a 6-D wrench on body 4 (five joints < six unknowns).
TEST(ContactWrench, FlagsSingularConfigurations) {
  ContactWrenchEstimator<Panda, double> est;
  const Eigen::Vector3d p(0.05, 0.03, 0.04);
  for (int body = 0; body < 3; ++body) {
    const V r = momenta_test::RigidArmSim<Panda>::joint_torque_of_force(body, p, kForce, ready_pose());
    FaultWord f;
    CHECK(est.estimate(r + V::Constant(0.01), body, p, ready_pose(), f) == Status::kIllConditioned);
    CHECK(f.has(fault::kIllConditioned));
    CHECK_FALSE(est.result().well_conditioned);
    CHECK(est.result().singular_min < 1e-8);
    CHECK(est.result().damping > 0.019);
    // damped: bounded by |J_K r| / λ² instead of dividing by ~0
    CHECK(est.result().wrench.norm() < 1e3);
    CHECK(std::isfinite(est.result().condition_number));
  }
  FaultWord f;
  CHECK(est.estimate(V::Constant(0.5), 1, Eigen::Vector3d::Zero(), ready_pose(), f) == Status::kIllConditioned);
  DOUBLES_EQUAL(0.0, est.result().singular_max, 1e-12);
  CHECK(est.result().wrench.norm() < 1e-9);
  ContactWrenchEstimator<Panda, double, ContactModel::kWrench> wrench;
  FaultWord g;
  CHECK(wrench.estimate(V::Constant(0.5), 4, p, ready_pose(), g) == Status::kIllConditioned);
  CHECK(g.has(fault::kIllConditioned));
}

// Near a singularity the damping rises smoothly: the UR5's wrist centre (forearm body 2,
// the point where joint 4's axis meets it) as the elbow stretches (q3 -> 0, the elbow
// singularity of the 3-joint chain): s_min falls monotonically, the damping grows from 0,
// and the estimate stays bounded (|F| < 10 x the true force even at q3 = 0, where the
// undamped least squares would divide by 0).
TEST(ContactWrench, DampingRisesSmoothlyTowardsASingularity) {
  using VU = UR5::Vector<double>;
  ContactWrenchEstimator<UR5, double> est;
  const Eigen::Vector3d p(-0.39225, 0.0, 0.0);
  double previous_smin = 1e9, previous_damping = -1.0;
  for (double q3 : {1.0, 0.5, 0.2, 0.05, 0.01, 0.0}) {
    VU q;
    q << 0.0, -1.2, q3, -0.5, 1.2, 0.3;
    const VU r = momenta_test::RigidArmSim<UR5>::joint_torque_of_force(2, p, kForce, q) + VU::Constant(0.01);
    FaultWord f;
    const Status s = est.estimate(r, 2, p, q, f);
    CHECK(est.result().singular_min < previous_smin);
    CHECK(est.result().damping >= previous_damping);
    previous_smin = est.result().singular_min;
    previous_damping = est.result().damping;
    CHECK((s == Status::kOk) == est.result().well_conditioned);
    CHECK(f.has(fault::kIllConditioned) == !est.result().well_conditioned);
    CHECK(est.result().wrench.norm() < 10.0 * kForce.norm());
    if (q3 >= 0.5) {
      CHECK(s == Status::kOk);
      CHECK((est.result().wrench - kForce).norm() < 0.02 * kForce.norm());  // 0.01 Nm noise
    }
  }
  CHECK(previous_smin < 1e-6);
  DOUBLES_EQUAL(0.02, previous_damping, 1e-6);
}

TEST(ContactWrench, BadInputs) {
  ContactWrenchEstimator<Panda, double> est;
  const Eigen::Vector3d p(0.05, 0.03, 0.04);
  FaultWord f;
  CHECK(est.estimate(V::Zero(), 7, p, ready_pose(), f) == Status::kInvalidInput);
  CHECK(f.has(fault::kBadIndex));
  FaultWord g;
  CHECK(est.estimate(V::Zero(), -1, p, ready_pose(), g) == Status::kInvalidInput);
  FaultWord h;
  V r = V::Zero();
  r(2) = std::nan("");
  CHECK(est.estimate(r, 3, p, ready_pose(), h) == Status::kInvalidInput);
  CHECK(h.has(fault::kNonFiniteInput));
  FaultWord i;
  CHECK(est.estimate(V::Zero(), 3, Eigen::Vector3d(0.0, HUGE_VAL, 0.0), ready_pose(), i) == Status::kInvalidInput);
  CHECK(i.has(fault::kNonFiniteInput));
  ContactWrenchEstimator<Panda, double>::Params bad;
  bad.max_damping = 0.0;
  FaultWord j;
  CHECK(bad.validate(&j) == Status::kInvalidParameter);
  CHECK(j.has(fault::kBadGain));
  ContactWrenchEstimator<Panda, double> bad_est(bad);
  FaultWord k;
  CHECK(bad_est.estimate(V::Zero(), 3, p, ready_pose(), k) == Status::kInvalidParameter);
  bad = ContactWrenchEstimator<Panda, double>::Params{};
  bad.singular_value_floor = -1.0;
  CHECK(bad.validate() == Status::kInvalidParameter);
}
