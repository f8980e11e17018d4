// Contact point estimation (detection/contact_point.h): a known force at a known point on
// a Panda link's collision surface is recovered from τ = J_pᵀ F (the generated point
// Jacobian at the point itself, not the body-origin wrench form the estimator solves);
// with residual noise the point error stays below a bound derived from the noise; and the
// cases that cannot be solved are refused with their reason.
#include <momenta/detection/contact_point.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>

#include <rigid_arm_sim.h>

#include <cmath>
#include <cstdio>

#include <CppUTest/TestHarness.h>

using Panda = momenta::robots::panda;
using momenta::ContactPointEstimator;
using momenta::ContactPointOutcome;
using momenta::FaultWord;
using momenta::Status;
namespace fault = momenta::fault;

namespace {
using V = Panda::Vector<double>;
using Sim = momenta_test::RigidArmSim<Panda>;

V ready_pose() {
  V q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

struct Contact {
  int body;
  Eigen::Vector3d point_in_body;   // on the surface of the body's collision cylinder
  Eigen::Vector3d normal_in_body;  // outward unit normal there
  Eigen::Vector3d force_in_body;   // pushes into the surface: force · normal < 0
};

Eigen::Matrix3d shape_rotation(int s) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = Panda::kCollision[static_cast<std::size_t>(s)].pose.R[i][j];
  return R;
}
Eigen::Vector3d shape_origin(int s) {
  const auto& p = Panda::kCollision[static_cast<std::size_t>(s)].pose.p;
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

// A point on the side of cylinder shape s at angle phi and height z (shape frame), pushed
// with a normal component fn and a tangential component ft along the axis and the
// circumference (inside a friction cone of 45°, as a contact can transmit).
Contact side_contact(int s, double phi, double z, double fn, double ft_axis, double ft_circ) {
  const auto& prim = Panda::kCollision[static_cast<std::size_t>(s)];
  const double rho = prim.dims[0];
  const Eigen::Matrix3d R = shape_rotation(s);
  const Eigen::Vector3d n_s(std::cos(phi), std::sin(phi), 0.0);
  const Eigen::Vector3d t_s(-std::sin(phi), std::cos(phi), 0.0);
  Contact c;
  c.body = prim.body;
  c.point_in_body = R * Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z) + shape_origin(s);
  c.normal_in_body = R * n_s;
  c.force_in_body = R * (-fn * n_s + ft_axis * Eigen::Vector3d::UnitZ() + ft_circ * t_s);
  return c;
}

// A point on the +z cap of cylinder shape s at (x, y) (shape frame), pushed along -z.
Contact cap_contact(int s, double x, double y, double fn, double ft) {
  const auto& prim = Panda::kCollision[static_cast<std::size_t>(s)];
  const Eigen::Matrix3d R = shape_rotation(s);
  Contact c;
  c.body = prim.body;
  c.point_in_body = R * Eigen::Vector3d(x, y, 0.5 * prim.dims[1]) + shape_origin(s);
  c.normal_in_body = R * Eigen::Vector3d::UnitZ();
  c.force_in_body = R * Eigen::Vector3d(ft, 0.0, -fn);
  return c;
}

Eigen::Matrix3d body_rotation(int body, const V& q) {
  Panda::BodyPoses<double> poses;
  Panda::forward_kinematics(q, poses);
  return poses[static_cast<std::size_t>(body)].R;
}

V torque_of(const Contact& c, const V& q) {
  return Sim::joint_torque_of_force(c.body, c.point_in_body, body_rotation(c.body, q) * c.force_in_body, q);
}

// Panda shapes: 7 = link6 (body 5, six joints), 8 = link7 (body 6, seven joints).
const Contact kContacts[] = {
    side_contact(8, 0.3, 0.01, 20.0, 5.0, -4.0),  side_contact(8, 2.4, -0.04, 15.0, -3.0, 6.0),
    side_contact(8, -1.9, 0.05, 25.0, 0.0, 0.0),  cap_contact(8, 0.02, -0.03, 20.0, 6.0),
    side_contact(7, 1.0, 0.03, 20.0, 4.0, 4.0),   side_contact(7, -2.6, -0.07, 18.0, -5.0, 2.0),
    cap_contact(7, -0.03, 0.02, 22.0, -7.0),
};
}  // namespace

TEST_GROUP(ContactPoint){};

// Exact residual: the estimate is the true surface point to rounding (1e-9 m in double;
// the 6x6 least squares of the body-origin wrench has condition ~1e2 here) and the force
// to 1e-8 N; the pitch of a pure force is 0.
TEST(ContactPoint, RecoversAKnownPointAndForceFromAnExactResidual) {
  ContactPointEstimator<Panda, double> est;
  for (const Contact& c : kContacts) {
    FaultWord f;
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(est.estimate(torque_of(c, ready_pose()), c.body, ready_pose(), f) == Status::kOk);
    }
    CHECK_FALSE(f.any());
    CHECK(est.result().outcome == ContactPointOutcome::kOk);
    CHECK((est.result().point_in_body - c.point_in_body).norm() < 1e-9);
    CHECK((est.result().force_in_body - c.force_in_body).norm() < 1e-8);
    CHECK(std::fabs(est.result().pitch) < 1e-9);
  }
}

// Residual noise: each joint's residual off by up to σ (uniform, deterministic draws).
// Bound, first order in the wrench error δw = [δF; δm] of the body-origin problem
// r = J_oᵀ w (least squares: |δw| <= |δr| / s_min(J_o), |δr| <= σ √7, s_min from an
// independent SVD): the line x0 + λ d (x0 = F × m / |F|², d = F/|F|) moves sideways at the
// contact by at most |δx0| + |λ| |δd| <= ((3|x0| + |λ|) |δF| + |δm|) / |F|
// <= |δw| √((3|x0| + |λ|)² + 1) / |F|, and the surface point by that over cos θ, θ the
// angle between the force and the surface normal. The factor 2 covers the second-order
// terms (the surface's curvature and δF² / |F|²: < 10 % at these magnitudes). x0, λ, θ
// come from the true contact, not from the estimate.
TEST(ContactPoint, PointErrorUnderResidualNoiseIsWithinTheDerivedBound) {
  ContactPointEstimator<Panda, double> est;
  const double sigma = 0.05;  // [Nm] per joint: a joint-torque-sensor-level residual noise
  unsigned state = 12345u;
  auto uniform = [&state]() {  // LCG (Numerical Recipes constants): reproducible draws in [-1, 1]
    state = 1664525u * state + 1013904223u;
    return 2.0 * (static_cast<double>(state) / 4294967296.0) - 1.0;
  };
  double worst_ratio = 0.0, worst_error = 0.0;
  for (const Contact& c : kContacts) {
    Panda::Jacobian<double> Jo;
    Panda::point_jacobian(c.body, Eigen::Vector3d(Eigen::Vector3d::Zero()), V(ready_pose()), Jo);
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>> svd(Jo);
    const double s_min = svd.singularValues()(5);
    const Eigen::Vector3d d = c.force_in_body.normalized();
    const double lambda = c.point_in_body.dot(d);
    const Eigen::Vector3d x0 = c.point_in_body - lambda * d;
    const double cos_theta = std::fabs(d.dot(c.normal_in_body));
    const double dw = sigma * std::sqrt(7.0) / s_min;
    const double bound = 2.0 * dw * std::sqrt(std::pow(3.0 * x0.norm() + std::fabs(lambda), 2) + 1.0) /
                         (c.force_in_body.norm() * cos_theta);
    for (int draw = 0; draw < 20; ++draw) {
      V noise;
      for (int j = 0; j < 7; ++j) noise(j) = sigma * uniform();
      FaultWord f;
      CHECK(est.estimate(torque_of(c, ready_pose()) + noise, c.body, ready_pose(), f) == Status::kOk);
      const double e = (est.result().point_in_body - c.point_in_body).norm();
      CHECK(e <= bound);
      worst_error = std::fmax(worst_error, e);
      worst_ratio = std::fmax(worst_ratio, e / bound);
    }
  }
  std::printf("\n  contact point under %.2f Nm noise: worst error %.2f mm, worst error/bound %.2f\n", sigma,
              1e3 * worst_error, worst_ratio);
}

namespace {
// The Panda without collision geometry (a robot whose URDF has no <collision>).
struct PandaWithoutShapes : Panda {
  static constexpr int kNumShapes = 0;
  static constexpr std::array<momenta::CollisionPrimitive, 0> kCollision{};
};
}  // namespace

// Refusals: each with its reason, its fault bit and the previous point held.
TEST(ContactPoint, RefusesWhatCannotBeSolved) {
  ContactPointEstimator<Panda, double> est;
  FaultWord f;
  const Contact good = kContacts[0];
  CHECK(est.estimate(torque_of(good, ready_pose()), good.body, ready_pose(), f) == Status::kOk);
  const Eigen::Vector3d held = est.result().point_in_body;

  // Body 4 (link5): five joints for six unknowns of the body-origin wrench.
  const Contact on_link5 = side_contact(6, 0.5, 0.0, 20.0, 0.0, 0.0);
  CHECK_EQUAL(4, on_link5.body);
  f = FaultWord{};
  CHECK(est.estimate(torque_of(on_link5, ready_pose()), 4, ready_pose(), f) == Status::kIllConditioned);
  CHECK(est.result().outcome == ContactPointOutcome::kChainTooShort);
  CHECK(f.has(fault::kIllConditioned));
  CHECK(est.result().point_in_body == held);

  // A force whose line of action passes 0.5 m from link7's cylinder (axis parallel to it).
  f = FaultWord{};
  const V far = Sim::joint_torque_of_force(6, Eigen::Vector3d(0.5, 0.0, 0.05),
                                           body_rotation(6, ready_pose()) * Eigen::Vector3d(0.0, 0.0, -20.0),
                                           ready_pose());
  CHECK(est.estimate(far, 6, ready_pose(), f) == Status::kIllConditioned);
  CHECK(est.result().outcome == ContactPointOutcome::kMissesGeometry);
  CHECK(f.has(fault::kEstimateRejected));
  CHECK(est.result().point_in_body == held);

  // No force: the line is undefined.
  f = FaultWord{};
  CHECK(est.estimate(V::Zero(), 6, ready_pose(), f) == Status::kIllConditioned);
  CHECK(est.result().outcome == ContactPointOutcome::kNoForce);
  CHECK(f.has(fault::kEstimateRejected));

  // No collision geometry on the link.
  ContactPointEstimator<PandaWithoutShapes, double> bare;
  f = FaultWord{};
  CHECK(bare.estimate(torque_of(good, ready_pose()), good.body, ready_pose(), f) == Status::kIllConditioned);
  CHECK(bare.result().outcome == ContactPointOutcome::kNoGeometry);
  CHECK(f.has(fault::kEstimateRejected));

  // Bad input: NaN residual, body out of range.
  f = FaultWord{};
  V bad = torque_of(good, ready_pose());
  bad(2) = std::nan("");
  CHECK(est.estimate(bad, 6, ready_pose(), f) == Status::kInvalidInput);
  CHECK(f.has(fault::kNonFiniteInput));
  f = FaultWord{};
  CHECK(est.estimate(V::Zero(), 7, ready_pose(), f) == Status::kInvalidInput);
  CHECK(est.result().point_in_body == held);

  // A two-joint arm: the chain is too short on every link (and compiles without the
  // six-joint path).
  using P2 = momenta::robots::planar2r;
  ContactPointEstimator<P2, double> planar;
  f = FaultWord{};
  CHECK(planar.estimate(P2::Vector<double>(1.0, 0.5), 1, P2::Vector<double>(0.2, 0.3), f) == Status::kIllConditioned);
  CHECK(planar.result().outcome == ContactPointOutcome::kChainTooShort);
  CHECK(f.has(fault::kIllConditioned));
}
