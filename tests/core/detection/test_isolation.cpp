// Isolation on the Panda: a force on each of the seven bodies, the residual taken (a) as
// J_Kᵀ F directly and (b) from the MomentumResidual on the RigidArmSim plant in motion.
#include <momenta/detection/collision_detector.h>
#include <momenta/detection/isolation.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>

#include <rigid_arm_sim.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include <CppUTest/TestHarness.h>

using Panda = momenta::robots::panda;
using momenta::CollisionIsolator;
using momenta::FaultWord;
using momenta::IsolationResult;
using momenta::Status;
namespace fault = momenta::fault;

namespace {
using V = Panda::Vector<double>;
using Isolator = CollisionIsolator<Panda, double>;

V ready_pose() {
  V q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}
// A contact point on each body (body frame, metres) off the body's joint axis (z), and a
// force that follows the body: 12 N tangential to the joint axis at that point plus a
// constant part (body frame), so the body's own joint always feels it (the generic case of
// the seed) while the arm moves.
Eigen::Vector3d contact_point(int body) {
  return Eigen::Vector3d(0.04 + 0.01 * body, 0.03, 0.05 - 0.01 * body);
}
Eigen::Vector3d force_on(int body, const V& q) {
  const Eigen::Vector3d p = contact_point(body);
  const Eigen::Vector3d tangential = Eigen::Vector3d::UnitZ().cross(p).normalized();
  const Eigen::Vector3d f_body = 12.0 * tangential + Eigen::Vector3d(2.0, -2.0, 3.0);
  Panda::BodyPoses<double> poses;
  Panda::forward_kinematics(q, poses);
  return poses[static_cast<std::size_t>(body)].R * f_body;
}

Isolator::Params significance(double nm) {
  Isolator::Params p;
  p.significance_threshold = V::Constant(nm);
  return p;
}
}  // namespace

TEST_GROUP(Isolation){};

TEST(Isolation, ForceOnEachLinkIsolatesThatLinkFromJKTransposeF) {
  Isolator iso(significance(0.05));
  for (int body = 0; body < Panda::kDof; ++body) {
    const V r = momenta_test::RigidArmSim<Panda>::joint_torque_of_force(body, contact_point(body), force_on(body, ready_pose()), ready_pose());
    // the isolation property itself: nothing beyond the contact body
    for (int j = body + 1; j < Panda::kDof; ++j) DOUBLES_EQUAL(0.0, r(j), 1e-12);
    FaultWord f;
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(iso.update(r, f) == Status::kOk);
    }
    CHECK_FALSE(f.any());
    CHECK_EQUAL(body, iso.result().body);
    STRCMP_EQUAL(Panda::kBodyLinkNames[static_cast<std::size_t>(body)], iso.result().link_name);
  }
  STRCMP_EQUAL("panda_link4", Isolator::isolate_from_mask(0x0Bu).link_name);
}

TEST(Isolation, NoSignificantResidualIsolatesNothing) {
  Isolator iso(significance(0.05));
  FaultWord f;
  CHECK(iso.update(V::Constant(0.049), f) == Status::kOk);
  CHECK_FALSE(iso.result().isolated());
  CHECK_EQUAL(-1, iso.result().body);
  CHECK(iso.result().link_name == nullptr);
  CHECK_EQUAL(0u, iso.result().joint_mask);
}

// The rule on every mask of the Panda's seven joints and with bits beyond them set: the
// highest significant joint, found here by scanning down from the last joint (the rule as
// the seed states it: r_i significant, r_(i+1..N) not).
TEST(Isolation, EveryMaskIsolatesItsHighestSignificantJoint) {
  for (std::uint32_t mask = 0; mask < (1u << Panda::kDof); ++mask) {
    int expected = -1;
    for (int j = Panda::kDof - 1; j >= 0 && expected < 0; --j) {
      if ((mask >> static_cast<unsigned>(j)) & 1u) expected = j;
    }
    for (const std::uint32_t beyond : {0u, 0xFFFFFF80u, 0x80000000u}) {
      const IsolationResult res = Isolator::isolate_from_mask(mask | beyond);
      CHECK_EQUAL(expected, res.body);
      CHECK_EQUAL(mask, res.joint_mask);
      if (expected < 0) {
        CHECK(res.link_name == nullptr);
      } else {
        STRCMP_EQUAL(Panda::kBodyLinkNames[static_cast<std::size_t>(expected)], res.link_name);
      }
    }
  }
}

// The seed's non-generic case: a force through the last joint axis of its body isolates an
// earlier link (the contact lies on a body >= the isolated one).
TEST(Isolation, ForceThroughTheOwnJointAxisIsolatesAnEarlierLink) {
  const V q = ready_pose();
  Panda::Jacobian<double> J;
  const Eigen::Vector3d p = contact_point(6);
  Panda::point_jacobian(6, p, q, J);
  // joint 7's axis in the root frame = angular column 6; a force along it gives no torque
  // about joint 7 (moment arm ⟂ axis x force).
  const Eigen::Vector3d axis = J.block<3, 1>(3, 6).normalized();
  const V r = momenta_test::RigidArmSim<Panda>::joint_torque_of_force(6, p, 12.0 * axis, q);
  Isolator iso(significance(0.05));
  FaultWord f;
  CHECK(iso.update(r, f) == Status::kOk);
  CHECK(iso.result().body < 6);
  CHECK(iso.result().body >= 0);
}

TEST(Isolation, BadInputs) {
  Isolator bad(significance(0.0));
  FaultWord f;
  CHECK(bad.update(V::Zero(), f) == Status::kInvalidParameter);
  CHECK(f.has(fault::kBadThreshold));
  Isolator iso(significance(0.05));
  FaultWord g;
  CHECK(iso.update(V::Constant(1.0), g) == Status::kOk);
  V r = V::Zero();
  r(3) = std::nan("");
  CHECK(iso.update(r, g) == Status::kInvalidInput);
  CHECK(g.has(fault::kNonFiniteInput));
  CHECK_EQUAL(6, iso.result().body);  // held
}

// Dynamic case: the Panda tracks a joint sinusoid under PD + gravity compensation; the
// force_on(k) (about 13 N) acts on body k from 0.20 s to 0.50 s. MomentumResidual K_I = 50 /s at 1 kHz
// with the exact simulated q, q̇. During the contact (from 30 ms after its start, when the
// residual is past its rise) the isolated link is k at every sample, the residuals beyond
// k stay below 1e-4 Nm (measured 1.5e-5: RK4 and trapezoid errors), and 0.25 s after the contact every residual is below 0.02 Nm.
TEST(Isolation, MomentumResidualIsolatesEveryLinkOfAMovingPanda) {
  constexpr double dt = 1e-3;
  const V kp = (V() << 600, 600, 600, 600, 250, 150, 50).finished();
  const V kd = (V() << 50, 50, 50, 40, 20, 15, 5).finished();
  for (int body = 0; body < Panda::kDof; ++body) {
    const V q0 = ready_pose();
    momenta_test::RigidArmSim<Panda> sim(q0, V::Zero());
    momenta::MomentumResidual<Panda, double> residual(momenta::MomentumResidual<Panda, double>::Params::uniform(50.0));
    Isolator iso(significance(0.1));
    const Eigen::Vector3d point = contact_point(body);
    auto external = [&](double t, const V& q, const V&) {
      if (t >= 0.2 && t < 0.5) return V(momenta_test::RigidArmSim<Panda>::joint_torque_of_force(body, point, force_on(body, q), q));
      return V(V::Zero());
    };
    V tau_prev = V::Zero();
    int checked = 0, wrong = 0;
    double worst_beyond = 0.0, worst_after = 0.0;
    for (int k = 0; k <= 750; ++k) {
      const double t = k * dt;
      FaultWord f;
      {
        momenta_test::NoHeapScope no_heap;
        CHECK(residual.update(sim.q(), sim.qd(), tau_prev, dt, f) == Status::kOk);
        CHECK(iso.update(residual.residual(), f) == Status::kOk);
      }
      CHECK_FALSE(f.any());
      if (t >= 0.23 && t < 0.5) {
        ++checked;
        if (iso.result().body != body) ++wrong;
        for (int j = body + 1; j < Panda::kDof; ++j) worst_beyond = std::fmax(worst_beyond, std::fabs(residual.residual()(j)));
      }
      if (t >= 0.75 - 1e-9) worst_after = residual.residual().cwiseAbs().maxCoeff();
      // controller for the next interval: q_d = q0 + 0.2 sin(2π 0.5 t) on every joint
      V qd_des, q_des;
      for (int j = 0; j < Panda::kDof; ++j) {
        q_des(j) = q0(j) + 0.2 * std::sin(M_PI * t + j);
        qd_des(j) = 0.2 * M_PI * std::cos(M_PI * t + j);
      }
      V g;
      Panda::gravity_torque(sim.q(), g);
      const V tau = g + kp.cwiseProduct(q_des - sim.q()) + kd.cwiseProduct(qd_des - sim.qd());
      sim.step(dt, tau, external);
      tau_prev = tau;
    }
    CHECK_EQUAL(270, checked);
    CHECK_EQUAL(0, wrong);
    CHECK(worst_beyond <= 1e-4);
    CHECK(worst_after <= 0.02);
  }
}
