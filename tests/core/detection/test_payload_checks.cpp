// Payload identification on the Panda (static, identification/payload.h): the compensation's
// reference-acceleration form, and the estimator's refusals (the open-loop part of the former
// test_payload.cpp; the fixture is payload_test_fixture.h).
#include "payload_test_fixture.h"

#include <momenta/residuals/momentum_residual.h>

#include <cmath>
#include <cstdint>

#include <CppUTest/TestHarness.h>

using momenta::CollisionDetector;
using momenta::FaultWord;
using momenta::MotionPhase;
using momenta::PayloadCompensation;
using momenta::PayloadEstimator;
using momenta::Status;
namespace fault = momenta::fault;
using namespace payload_test;

TEST_GROUP(PayloadChecks){};

// The reference-acceleration form also removes most of the inertial part.
TEST(PayloadChecks, CompensationWithReferenceAccelerationAddsTheInertialTerm) {
  PayloadCompensation<Panda, double> comp;
  FaultWord f;
  CHECK(comp.set(kMass, kCom, kBody, f) == Status::kOk);
  V q = pose(4), qd = V::Constant(0.3), qdd = V::Constant(1.0);
  V gravity_only, full;
  comp.known_torque(q, gravity_only);
  comp.known_torque(q, qd, qdd, full);
  Panda::Jacobian<double> J;
  Panda::Vector6<double> Jdqd;
  Panda::point_jacobian(kBody, kCom, q, J);
  Panda::point_jacobian_dot_qd(kBody, kCom, q, qd, Jdqd);
  const Eigen::Vector3d a = J.topRows<3>() * qdd + Jdqd.head<3>();
  CHECK((full - (gravity_only - kMass * J.topRows<3>().transpose() * a)).norm() < 1e-12);
  // gravity-only form at rest equals minus the static torque excess the estimator models
  PayloadEstimator<Panda, double>::Regressor Y;
  PayloadEstimator<Panda, double>::regressor(kBody, q, Y);
  const Eigen::Vector4d theta(kMass, kMass * kCom(0), kMass * kCom(1), kMass * kCom(2));
  CHECK((Y * theta + gravity_only).norm() < 1e-12);
}

TEST(PayloadChecks, RejectsTooFewPosesPoorExcitationAndImplausibleEstimates) {
  PayloadCompensation<Panda, double> truth;
  FaultWord f;
  truth.set(kMass, kCom, kBody, f);
  auto excess_at = [&](const V& q) {
    V hold;
    truth.holding_torque(q, hold);
    return hold;
  };
  PayloadEstimator<Panda, double> est;
  for (int i = 0; i < 5; ++i) est.add_static_sample(pose(i), V::Zero(), excess_at(pose(i)), f);
  FaultWord a;
  CHECK(est.estimate(a) == Status::kNotInitialised);
  CHECK(a.has(fault::kNotInitialised));
  // ten samples of one pose: m c is not observable
  est.reset();
  for (int i = 0; i < 10; ++i) est.add_static_sample(pose(3), V::Zero(), excess_at(pose(3)), f);
  FaultWord b;
  CHECK(est.estimate(b) == Status::kIllConditioned);
  CHECK(b.has(fault::kIllConditioned));
  CHECK(b.has(fault::kEstimateRejected));
  CHECK_FALSE(est.last_estimate().accepted);
  // a 12 kg "payload" is beyond max_mass (5 kg)
  est.reset();
  for (int i = 0; i < 10; ++i) est.add_static_sample(pose(i), V::Zero(), 10.0 * excess_at(pose(i)), f);
  FaultWord c;
  CHECK(est.estimate(c) == Status::kIllConditioned);
  CHECK(c.has(fault::kEstimateRejected));
  DOUBLES_EQUAL(10.0 * kMass, est.last_estimate().mass, 1e-9);  // reported, not accepted
  PayloadCompensation<Panda, double> comp;
  FaultWord d;
  CHECK(comp.set(est.last_estimate(), kBody, d) == Status::kIllConditioned);
  CHECK(d.has(fault::kEstimateRejected));
  CHECK_EQUAL(-1, comp.body());
  // torques inconsistent with any payload (noise of 2 Nm): the fit is rejected
  est.reset();
  for (int i = 0; i < 10; ++i) {
    V excess = excess_at(pose(i));
    excess(i % 7) += (i % 2 == 0 ? 2.0 : -2.0);
    est.add_static_sample(pose(i), V::Zero(), excess, f);
  }
  FaultWord g;
  CHECK(est.estimate(g) == Status::kIllConditioned);
  CHECK(g.has(fault::kEstimateRejected));
  CHECK(est.last_estimate().fit_rms > 0.3);
}

TEST(PayloadChecks, BadSamplesAndParameters) {
  PayloadEstimator<Panda, double> est;
  FaultWord a;
  CHECK(est.add_static_sample(pose(0), V::Constant(0.05), V::Zero(), a) == Status::kInvalidInput);
  CHECK(a.has(fault::kEstimateRejected));  // moving: not a static sample
  FaultWord b;
  V bad = V::Zero();
  bad(2) = std::nan("");
  CHECK(est.add_static_sample(pose(0), V::Zero(), bad, b) == Status::kInvalidInput);
  CHECK(b.has(fault::kNonFiniteInput));
  CHECK_EQUAL(0, est.samples());
  PayloadEstimator<Panda, double>::Params p;
  p.max_mass = p.min_mass;
  FaultWord c;
  CHECK(p.validate(&c) == Status::kInvalidParameter);
  CHECK(c.has(fault::kBadThreshold));
  p = PayloadEstimator<Panda, double>::Params{};
  p.body = 7;
  CHECK(p.validate() == Status::kInvalidParameter);
  p = PayloadEstimator<Panda, double>::Params{};
  p.min_samples = 3;
  CHECK(p.validate() == Status::kInvalidParameter);
  PayloadCompensation<Panda, double> comp;
  FaultWord d;
  CHECK(comp.set(-1.0, kCom, kBody, d) == Status::kInvalidParameter);
  CHECK(d.has(fault::kBadThreshold));
  CHECK(comp.set(1.0, Eigen::Vector3d(0.0, std::nan(""), 0.0), kBody, d) == Status::kInvalidParameter);
  V tau;
  comp.known_torque(pose(0), tau);
  CHECK(tau.isZero(0.0));
}
