// The rigid plant's acceleration against INDEPENDENT references:
//   - Orocos KDL (tests/reference: urdfdom -> KDL, no code shared with codegen) at random
//     states: qdd = M_kdl^-1 (tau_m - tau_F - s (c + g)) / s for mass_scale s, friction law
//     typed here from momenta/model_types.h;
//   - the textbook planar 2R (Siciliano et al., section 7.3.2; parameters typed from
//     robots/planar2r/planar2r.urdf's comment);
//   - static identities: the elastic arm starts in equilibrium (theta0 = q0 + K^-1 g), the
//     position loop settles where Kp (q_ref - q) + g_model(q_ref) = s g(q), saturation.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#include <momenta/sim/plant/plant.h>
#include <momenta_kdl/kdl_reference.h>

#include "sil_test_support.h"

#include <CppUTest/TestHarness.h>

namespace {

using momenta::sil::Plant;

template <class Robot>
momenta::kdl_reference::KdlReference make_kdl(const char* urdf) {
  momenta::kdl_reference::Request req;
  req.urdf_path = urdf;
  req.root_link = Robot::kRootLink;
  req.tip_link = Robot::kTipLink;
  req.gravity = Eigen::Vector3d(Robot::kGravity[0], Robot::kGravity[1], Robot::kGravity[2]);
  return momenta::kdl_reference::KdlReference(req);
}

double friction_law(const momenta::sil::FrictionJoint& f, double v) {
  return f.fv * v + (f.fc + (f.fs - f.fc) * std::exp(-(v / f.vs) * (v / f.vs))) * std::tanh(v / f.v_eps);
}

template <class Robot>
void qdd_matches_kdl(const char* urdf, double mass_scale, bool friction, std::uint64_t seed) {
  const auto kdl = make_kdl<Robot>(urdf);
  std::mt19937_64 rng(seed);
  Plant<Robot> plant;
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  o.mass_scale = mass_scale;
  o.friction = friction;
  for (auto& f : o.friction_params) f = momenta::sil::FrictionJoint{0.4, 0.7, 1.1, 0.2, 0.05};
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  double worst = 0.0;
  for (int n = 0; n < 200; ++n) {
    const sil_test::Vec<Robot> q = sil_test::random_q<Robot>(rng);
    const sil_test::Vec<Robot> qd = sil_test::random_vec<Robot>(rng, 2.0);
    const sil_test::Vec<Robot> tau = sil_test::random_vec<Robot>(rng, 20.0);
    plant.reset(q, qd);
    plant.set_command(tau);
    Eigen::VectorXd rhs = tau;
    if (friction) {
      for (int i = 0; i < Robot::kDof; ++i) rhs(i) -= friction_law(o.friction_params[static_cast<std::size_t>(i)], qd(i));
    }
    const Eigen::VectorXd bias = kdl.inverse_dynamics(q, qd, Eigen::VectorXd::Zero(Robot::kDof));
    const Eigen::MatrixXd M = kdl.mass_matrix(q);
    const Eigen::VectorXd want = (mass_scale * M).ldlt().solve(rhs - mass_scale * bias);
    worst = std::max(worst, sil_test::rel_err_vec(plant.qdd(), want));
    // tau_joint of a rigid arm = what reaches the link: tau_m - tau_F.
    CHECK(sil_test::rel_err_vec(plant.tau_joint(), rhs) < 1e-12);
  }
  std::printf("\n  [%s] plant qdd vs KDL (mass_scale %.1f%s), 200 states: worst rel err %.2e",
              Robot::kName, mass_scale, friction ? ", friction" : "", worst);
  CHECK(worst < 1e-8);
}

}  // namespace

TEST_GROUP(SilReference){};

TEST(SilReference, RigidQddMatchesKdl_panda) {
  qdd_matches_kdl<momenta::robots::panda>(MOMENTA_URDF_panda, 1.0, false, 1);
  qdd_matches_kdl<momenta::robots::panda>(MOMENTA_URDF_panda, 1.25, true, 2);
}
TEST(SilReference, RigidQddMatchesKdl_ur5) {
  qdd_matches_kdl<momenta::robots::ur5>(MOMENTA_URDF_ur5, 1.0, false, 3);
  qdd_matches_kdl<momenta::robots::ur5>(MOMENTA_URDF_ur5, 0.8, true, 4);
}
TEST(SilReference, RigidQddMatchesKdl_planar2r) {
  qdd_matches_kdl<momenta::robots::planar2r>(MOMENTA_URDF_planar2r, 1.0, true, 5);
}

TEST(SilReference, Planar2rQddMatchesTextbook) {
  using Robot = momenta::robots::planar2r;
  const double l1 = 1.0, m1 = 2.0, m2 = 1.5, lc1 = 0.5, lc2 = 0.4, r = 0.05, g0 = 9.81, l2 = 0.8;
  const double I1 = m1 * (3 * r * r + l1 * l1) / 12.0, I2 = m2 * (3 * r * r + l2 * l2) / 12.0;
  std::mt19937_64 rng(9);
  Plant<Robot> plant;
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  for (int n = 0; n < 100; ++n) {
    const Eigen::Vector2d q = sil_test::random_q<Robot>(rng), qd = sil_test::random_vec<Robot>(rng, 3.0);
    const Eigen::Vector2d tau = sil_test::random_vec<Robot>(rng, 30.0);
    const double c1 = std::cos(q(0)), c2 = std::cos(q(1)), s2 = std::sin(q(1)), c12 = std::cos(q(0) + q(1));
    Eigen::Matrix2d M;
    M(0, 0) = I1 + m1 * lc1 * lc1 + I2 + m2 * (l1 * l1 + lc2 * lc2 + 2 * l1 * lc2 * c2);
    M(0, 1) = M(1, 0) = I2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
    M(1, 1) = I2 + m2 * lc2 * lc2;
    const double h = m2 * l1 * lc2 * s2;
    const Eigen::Vector2d c(-h * (2 * qd(0) * qd(1) + qd(1) * qd(1)), h * qd(0) * qd(0));
    const Eigen::Vector2d g(g0 * ((m1 * lc1 + m2 * l1) * c1 + m2 * lc2 * c12), g0 * m2 * lc2 * c12);
    plant.reset(q, qd);
    plant.set_command(tau);
    const Eigen::Vector2d want = M.inverse() * (tau - c - g);
    CHECK(sil_test::rel_err_vec(plant.qdd(), want) < 1e-10);
  }
}

TEST(SilReference, Planar2rSmallSwingPeriodMatchesPendulum) {
  // Swing the whole arm about the shoulder with the elbow torque of the textbook that keeps
  // q2 = 0 (tau2 = M21 qdd1 + c2 + g2): a compound pendulum; at small amplitude its period
  // is 2 pi sqrt(I_O / (m g d)) with I_O = M11(q2 = 0), m d = m1 lc1 + m2 (l1 + lc2).
  using Robot = momenta::robots::planar2r;
  const double l1 = 1.0, m1 = 2.0, m2 = 1.5, lc1 = 0.5, lc2 = 0.4, r = 0.05, g0 = 9.81, l2 = 0.8;
  const double I1 = m1 * (3 * r * r + l1 * l1) / 12.0, I2 = m2 * (3 * r * r + l2 * l2) / 12.0;
  const double IO = I1 + m1 * lc1 * lc1 + I2 + m2 * (l1 + lc2) * (l1 + lc2);
  const double md = m1 * lc1 + m2 * (l1 + lc2);
  const double period = 2.0 * M_PI * std::sqrt(IO / (md * g0));
  Plant<Robot> plant;
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  const double amp = 0.01;  // hanging down: q1 = -pi/2
  plant.reset(Eigen::Vector2d(-M_PI / 2 + amp, 0.0), Eigen::Vector2d::Zero());
  double last = plant.q()(0) + M_PI / 2, first_cross = -1.0, last_cross = -1.0;
  int crossings = 0;
  for (int k = 0; k < 8000; ++k) {
    // Elbow torque holding q2 = 0 (textbook, with q2 = qd2 = qdd2 = 0, so h = 0):
    // tau2 = M21 qdd1 + g2, qdd1 = -(m d g0 cos q1) / IO.
    const double q1 = plant.q()(0);
    const double M21 = I2 + m2 * (lc2 * lc2 + l1 * lc2);
    const double qdd1 = -md * g0 * std::cos(q1) / IO;
    const double tau2 = M21 * qdd1 + g0 * m2 * lc2 * std::cos(q1);
    plant.set_command(Eigen::Vector2d(0.0, tau2));
    plant.advance(1e-3);
    const double now = plant.q()(0) + M_PI / 2;
    if (last < 0.0 && now >= 0.0) {
      const double t = plant.time_s() - 1e-3 * now / (now - last);
      if (first_cross < 0.0) first_cross = t;
      last_cross = t;
      ++crossings;
    }
    last = now;
  }
  CHECK(crossings >= 3);
  const double measured = (last_cross - first_cross) / (crossings - 1);
  std::printf("\n  [planar2r] pendulum period %.6f s, expected %.6f s", measured, period);
  // Small-angle error (amp^2/16 ~ 6e-6) plus zero-order hold of the elbow torque.
  CHECK(sil_test::rel_err(measured, period) < 1e-4);
  DOUBLES_EQUAL(0.0, plant.q()(1), 1e-5);
}

TEST(SilReference, ElasticArmStartsInEquilibrium_panda) {
  using Robot = momenta::robots::panda;
  std::mt19937_64 rng(21);
  Plant<Robot> plant;
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  o.elastic = true;
  o.stiffness_Nm_per_rad.setConstant(5000.0);
  o.damping_Nms_per_rad.setConstant(10.0);
  o.motor_inertia_kgm2.setConstant(0.3);
  o.mass_scale = 1.1;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  const sil_test::Vec<Robot> q0 = sil_test::random_q<Robot>(rng);
  plant.reset(q0, sil_test::Vec<Robot>::Zero());
  sil_test::Vec<Robot> g;
  Robot::gravity_torque(q0, g);
  g *= 1.1;
  // The springs carry the true gravity load: K (theta - q) = s g(q0).
  CHECK(sil_test::rel_err_vec(plant.tau_joint(), g) < 1e-12);
  // Holding the motors with tau_m = s g(q0): nothing moves.
  plant.set_command(g);
  CHECK(plant.qdd().cwiseAbs().maxCoeff() < 1e-9);
  for (int k = 0; k < 500; ++k) plant.advance(1e-3);
  CHECK((plant.q() - q0).cwiseAbs().maxCoeff() < 1e-9);
}

TEST(SilReference, PositionLoopSettlesAtItsStaticEquilibrium_panda) {
  using Robot = momenta::robots::panda;
  std::mt19937_64 rng(22);
  for (double s : {1.0, 1.2}) {
    Plant<Robot> plant;
    typename Plant<Robot>::Options o;
    o.drive = momenta::sil::DriveMode::kPositionLoop;
    o.position_kp.setConstant(3000.0);
    o.position_kd.setConstant(60.0);
    o.mass_scale = s;
    std::string err;
    CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
    const sil_test::Vec<Robot> q0 = sil_test::random_q<Robot>(rng, 0.3);
    plant.reset(q0, sil_test::Vec<Robot>::Zero());
    const sil_test::Vec<Robot> q_ref = q0 + sil_test::random_vec<Robot>(rng, 0.1);
    plant.set_command(q_ref);
    for (int k = 0; k < 3000; ++k) plant.advance(1e-3);
    sil_test::Vec<Robot> g_ref, g_q;
    Robot::gravity_torque(q_ref, g_ref);
    Robot::gravity_torque(plant.q(), g_q);
    const sil_test::Vec<Robot> residual = o.position_kp.cwiseProduct(q_ref - plant.q()) + g_ref - s * g_q;
    CHECK(residual.cwiseAbs().maxCoeff() < 1e-6);
    if (s == 1.0) CHECK((plant.q() - q_ref).cwiseAbs().maxCoeff() < 1e-9);
    if (s != 1.0) CHECK((plant.q() - q_ref).cwiseAbs().maxCoeff() > 1e-4);  // the model error shows
  }
}

TEST(SilReference, MotorTorqueSaturatesAtTheLimit_panda) {
  using Robot = momenta::robots::panda;
  Plant<Robot> plant;  // default torque limits = robot config (87 / 12 Nm)
  sil_test::Vec<Robot> u;
  u << 200, -200, 50, -50, 30, -30, 5;
  plant.set_command(u);
  sil_test::Vec<Robot> want;
  want << 87, -87, 50, -50, 12, -12, 5;
  CHECK((plant.tau_motor() - want).cwiseAbs().maxCoeff() < 1e-12);
}
