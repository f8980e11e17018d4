// Contact models of the SIL plant (contacts.h), each against an independent expectation:
//   - scripted force F at a point: tau_external = (dp/dq)^T F with dp/dq by finite
//     differences of forward_kinematics (never point_jacobian), and qdd changes by
//     M_kdl^-1 tau_external;
//   - obstacles (sphere, plane, box) and the balloon: force = k delta (+ d delta_dot) along
//     the normal, delta from the geometry typed in the test, on the right body/link;
//   - the wrist F/T sensor sees only what acts beyond the flange;
//   - dummy head: free oscillation at sqrt(k/m) (damped: sqrt(k/m - (d/2m)^2)); when hit,
//     m a = -k (x - x_rest) - d v - F_on_robot (Newton's third law);
//   - payload: static torque change = J_c^T m g; energy conserved with a payload; attach
//     mid-run closes the ledger.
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

using momenta::sil::ContactKind;
using momenta::sil::Plant;
using momenta::sil::ProfileKind;
using V3 = Eigen::Vector3d;

template <class Robot>
typename Plant<Robot>::Options no_limits() {
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  return o;
}

template <class Robot>
void scripted_force_torque_is_jt_f(const char* urdf, const char* link, const V3& p_link,
                                   std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Plant<Robot> plant;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(no_limits<Robot>(), &err), err.c_str());
  const sil_test::Vec<Robot> q = sil_test::random_q<Robot>(rng);
  const sil_test::Vec<Robot> qd = sil_test::random_vec<Robot>(rng, 1.0);
  plant.reset(q, qd);
  const sil_test::Vec<Robot> qdd_free = plant.qdd();

  momenta::sil::ScriptedForce f;
  f.link = link;
  f.point_in_body_m = p_link;
  f.direction_root = V3(1.0, -2.0, 0.5);
  f.profile.kind = ProfileKind::kStep;
  f.profile.magnitude_N = 20.0;
  const int id = plant.contacts().add_scripted_force(f, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(q, qd);  // outputs refreshed with the force on (step from t = 0)

  int body = -9;
  V3 p_body;
  CHECK_TRUE(sil_test::link_point_in_body<Robot>(link, p_link, body, p_body));
  const V3 F = 20.0 * V3(1.0, -2.0, 0.5).normalized();
  const sil_test::Vec<Robot> want = sil_test::fd_point_jacobian<Robot>(body, p_body, q).transpose() * F;
  CHECK(sil_test::rel_err_vec(plant.tau_external(), want) < 1e-9);

  const auto& r = plant.contacts().report(id);
  CHECK_TRUE(r.active);
  LONGS_EQUAL(body, r.body);
  STRCMP_EQUAL(link, r.link);
  CHECK((r.point_root_m - sil_test::point_position<Robot>(body, p_body, q)).norm() < 1e-12);
  CHECK((r.force_root_N - F).norm() < 1e-12);
  DOUBLES_EQUAL(20.0, r.force_N, 1e-12);

  // The force drives the arm: qdd - qdd_free = M^-1 tau_ext (M from KDL).
  momenta::kdl_reference::Request req;
  req.urdf_path = urdf;
  req.root_link = Robot::kRootLink;
  req.tip_link = Robot::kTipLink;
  const momenta::kdl_reference::KdlReference kdl(req);
  const Eigen::VectorXd dqdd = kdl.mass_matrix(q).ldlt().solve(Eigen::VectorXd(want));
  CHECK(sil_test::rel_err_vec(plant.qdd() - qdd_free, dqdd) < 1e-8);
}

}  // namespace

TEST_GROUP(SilContacts){};

TEST(SilContacts, ScriptedForceTorqueIsJacobianTransposeForce_panda) {
  scripted_force_torque_is_jt_f<momenta::robots::panda>(MOMENTA_URDF_panda, "panda_link5",
                                                        V3(0.02, 0.05, -0.1), 1);
  scripted_force_torque_is_jt_f<momenta::robots::panda>(MOMENTA_URDF_panda, "panda_link8",
                                                        V3(0.0, 0.03, 0.05), 2);
}
TEST(SilContacts, ScriptedForceTorqueIsJacobianTransposeForce_ur5) {
  scripted_force_torque_is_jt_f<momenta::robots::ur5>(MOMENTA_URDF_ur5, "forearm_link",
                                                      V3(-0.2, 0.0, 0.05), 3);
}
TEST(SilContacts, ScriptedForceTorqueIsJacobianTransposeForce_planar2r) {
  scripted_force_torque_is_jt_f<momenta::robots::planar2r>(MOMENTA_URDF_planar2r, "link2",
                                                           V3(0.5, 0.0, 0.03), 4);
}

TEST(SilContacts, ScriptedForceByBodyIndex_ur5) {
  using Robot = momenta::robots::ur5;
  Plant<Robot> plant;
  momenta::sil::ScriptedForce f;
  f.body = 4;
  f.point_in_body_m = V3(0.01, 0.02, 0.03);
  f.direction_root = V3(0, 0, 1);
  f.profile.magnitude_N = 5.0;
  std::string err;
  CHECK_TRUE_TEXT(plant.contacts().add_scripted_force(f, &err) >= 0, err.c_str());
  const sil_test::Vec<Robot> q = (sil_test::Vec<Robot>() << 0.1, -1.0, 1.2, -0.4, 0.7, 0.2).finished();
  plant.reset(q, sil_test::Vec<Robot>::Zero());
  const sil_test::Vec<Robot> want =
      sil_test::fd_point_jacobian<Robot>(4, f.point_in_body_m, q).transpose() * V3(0, 0, 5.0);
  CHECK(sil_test::rel_err_vec(plant.tau_external(), want) < 1e-9);
}

TEST(SilContacts, ForceProfilesFollowTheirDefinition) {
  momenta::sil::ForceProfile p;
  p.magnitude_N = 10.0;
  p.start_s = 1.0;
  DOUBLES_EQUAL(0.0, p.value_N(0.999), 0.0);
  DOUBLES_EQUAL(10.0, p.value_N(1.0), 0.0);
  DOUBLES_EQUAL(10.0, p.value_N(100.0), 0.0);
  p.duration_s = 0.5;
  DOUBLES_EQUAL(10.0, p.value_N(1.49), 0.0);
  DOUBLES_EQUAL(0.0, p.value_N(1.5), 0.0);
  p.kind = ProfileKind::kRamp;
  p.rise_s = 0.2;
  p.duration_s = 0.0;
  DOUBLES_EQUAL(0.0, p.value_N(0.9), 0.0);
  DOUBLES_EQUAL(5.0, p.value_N(1.1), 1e-12);
  DOUBLES_EQUAL(10.0, p.value_N(1.3), 0.0);
  p.kind = ProfileKind::kPulse;
  p.duration_s = 0.01;
  DOUBLES_EQUAL(10.0, p.value_N(1.005), 0.0);
  DOUBLES_EQUAL(0.0, p.value_N(1.01), 0.0);
  p.kind = ProfileKind::kTable;
  p.table = {{0.0, 0.0}, {1.0, 4.0}, {3.0, -2.0}};
  DOUBLES_EQUAL(0.0, p.value_N(-1.0), 0.0);
  DOUBLES_EQUAL(2.0, p.value_N(0.5), 1e-12);
  DOUBLES_EQUAL(1.0, p.value_N(2.0), 1e-12);
  DOUBLES_EQUAL(-2.0, p.value_N(7.0), 0.0);
}

TEST(SilContacts, PulseActsOnlyDuringItsWindow_planar2r) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  momenta::sil::ScriptedForce f;
  f.link = "link2";
  f.point_in_body_m = V3(0.4, 0, 0);
  f.direction_root = V3(0, 0, 1);
  f.profile.kind = ProfileKind::kPulse;
  f.profile.magnitude_N = 7.0;
  f.profile.start_s = 0.010;
  f.profile.duration_s = 0.010;
  std::string err;
  const int id = plant.contacts().add_scripted_force(f, &err);
  plant.reset(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d::Zero());
  for (int k = 0; k < 15; ++k) plant.advance(1e-3);
  CHECK_TRUE(plant.contacts().report(id).active);
  DOUBLES_EQUAL(7.0, plant.contacts().report(id).force_N, 1e-12);
  for (int k = 0; k < 10; ++k) plant.advance(1e-3);
  CHECK_FALSE(plant.contacts().report(id).active);
  CHECK(plant.tau_external().norm() == 0.0);
}

TEST(SilContacts, HumanPushIsASmoothBell) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  std::string err;
  const int id = plant.contacts().add_human_push("link2", V3(0.6, 0, 0), V3(0, 0, -1), 40.0, 0.5,
                                                 1.0, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(Eigen::Vector2d(0.3, 0.0), Eigen::Vector2d::Zero());
  double peak = 0.0, before = -1.0, after = -1.0;
  for (int k = 0; k < 2000; ++k) {
    plant.advance(1e-3);
    const double f = plant.contacts().report(id).force_N;
    peak = std::max(peak, f);
    if (k == 400) before = f;
    if (k == 1600) after = f;
  }
  DOUBLES_EQUAL(40.0, peak, 0.05);
  DOUBLES_EQUAL(0.0, before, 0.0);
  DOUBLES_EQUAL(0.0, after, 0.0);
}

TEST(SilContacts, SphereObstacleForceFollowsPenetration_planar2r) {
  using Robot = momenta::robots::planar2r;
  // q = 0: link 2's capsule axis runs from (1, 0, 0) to (1.8, 0, 0), radius 0.05.
  for (double delta : {0.002, 0.006}) {
    Plant<Robot> plant;
    std::string err;
    const double R = 0.1, k = 2.0e4, d = 50.0;
    const int id = plant.contacts().add_sphere_obstacle(V3(1.4, 0.0, 0.05 + R - delta), R,
                                                        momenta::sil::Penalty{k, d}, &err);
    CHECK_TRUE_TEXT(id >= 0, err.c_str());
    plant.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
    const auto& r = plant.contacts().report(id);
    CHECK_TRUE(r.active);
    LONGS_EQUAL(1, r.body);
    STRCMP_EQUAL("link2", r.link);
    DOUBLES_EQUAL(delta, r.penetration_m, 1e-12);
    CHECK((r.force_root_N - V3(0, 0, -k * delta)).norm() < 1e-9);
    CHECK((r.point_root_m - V3(1.4, 0, 0.05)).norm() < 1e-12);
    const Eigen::Vector2d want =
        sil_test::fd_point_jacobian<Robot>(1, V3(0.4, 0, 0.05), Eigen::Vector2d::Zero()).transpose() *
        r.force_root_N;
    CHECK(sil_test::rel_err_vec(plant.tau_external(), want) < 1e-9);
    // Moving into the sphere adds d * delta_dot; the contact point (0.4, 0, 0.05) from the
    // elbow rises at 0.4 qd2.
    plant.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.0, 0.2));
    DOUBLES_EQUAL(k * delta + d * 0.4 * 0.2, plant.contacts().report(id).force_N, 1e-9);
    // Leaving fast: a penalty contact never pulls.
    plant.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.0, -20.0));
    CHECK_FALSE(plant.contacts().report(id).active);
    CHECK(plant.tau_external().norm() == 0.0);
  }
}

TEST(SilContacts, BalloonIsASoftSphere_planar2r) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  momenta::sil::Balloon b;
  b.radius_m = 0.2;
  b.center_m = V3(1.4, 0.0, 0.05 + 0.2 - 0.03);
  b.stiffness_N_per_m = 400.0;
  std::string err;
  const int id = plant.contacts().add_balloon(b, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  DOUBLES_EQUAL(400.0 * 0.03, plant.contacts().report(id).force_N, 1e-9);
  LONGS_EQUAL(static_cast<long>(ContactKind::kBalloon), static_cast<long>(plant.contacts().report(id).kind));
}

TEST(SilContacts, PlaneUnderAStretchedArmPushesBothLinks_planar2r) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  const double delta = 0.004, k = 1e4;
  std::string err;
  const int id = plant.contacts().add_plane_obstacle(V3(0, 0, -0.05 + delta), V3(0, 0, 2.0),
                                                     momenta::sil::Penalty{k, 0.0}, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  const auto& r = plant.contacts().report(id);
  // Each capsule lies flat: one contact at the middle of its axis, k delta up.
  CHECK((r.force_root_N - V3(0, 0, 2.0 * k * delta)).norm() < 1e-9);
  const V3 F(0, 0, k * delta);
  const Eigen::Vector2d want =
      sil_test::fd_point_jacobian<Robot>(0, V3(0.5, 0, -0.05), Eigen::Vector2d::Zero()).transpose() * F +
      sil_test::fd_point_jacobian<Robot>(1, V3(0.4, 0, -0.05), Eigen::Vector2d::Zero()).transpose() * F;
  CHECK(sil_test::rel_err_vec(plant.tau_external(), want) < 1e-9);
}

TEST(SilContacts, BoxObstacleTouchesTheDeepestPoint_planar2r) {
  using Robot = momenta::robots::planar2r;
  // Elbow up 0.1 rad: link 2's axis rises towards its end (1 + 0.8 cos 0.1, 0, 0.8 sin 0.1),
  // so the end is the deepest point under a box whose bottom face is just below it.
  const Eigen::Vector2d q(0.0, 0.1);
  const V3 end(1.0 + 0.8 * std::cos(0.1), 0.0, 0.8 * std::sin(0.1));
  const double delta = 0.003, k = 3e4;
  const double bottom = end.z() + 0.05 - delta;
  Plant<Robot> plant;
  std::string err;
  const int id = plant.contacts().add_box_obstacle(V3(1.75, 0, bottom + 0.1), Eigen::Matrix3d::Identity(),
                                                   V3(0.2, 0.2, 0.1), momenta::sil::Penalty{k, 0.0}, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(q, Eigen::Vector2d::Zero());
  const auto& r = plant.contacts().report(id);
  CHECK_TRUE(r.active);
  DOUBLES_EQUAL(delta, r.penetration_m, 1e-9);
  CHECK((r.force_root_N - V3(0, 0, -k * delta)).norm() < 1e-5);
  CHECK((r.point_root_m - (end + V3(0, 0, 0.05))).norm() < 1e-8);
}

TEST(SilContacts, ObstacleReportNamesTheTouchedLink_panda) {
  using Robot = momenta::robots::panda;
  sil_test::Vec<Robot> q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  // Shape 5 of kCollision: panda_link4's cylinder (body 3); touch it from the side, at its
  // middle, with a small sphere.
  const auto& shape = Robot::kCollision[5];
  STRCMP_EQUAL("panda_link4", shape.link);
  Eigen::Matrix3d Rs;
  V3 ps;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) Rs(i, j) = shape.pose.R[i][j];
    ps(i) = shape.pose.p[i];
  }
  Robot::BodyPoses<double> poses;
  Robot::forward_kinematics(q, poses);
  const auto& b = poses[3];
  const V3 mid = b.p + b.R * ps;
  const V3 axis = b.R * Rs.col(2);
  const V3 side = axis.unitOrthogonal();
  const double R = 0.02, delta = 0.001;
  // Both perpendicular sides; the one facing away from the arm's other links is checked.
  Plant<Robot> plant;
  std::string err;
  const int id = plant.contacts().add_sphere_obstacle(mid + (shape.dims[0] + R - delta) * side, R,
                                                      momenta::sil::Penalty{1e4, 0.0}, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(q, sil_test::Vec<Robot>::Zero());
  const auto& r = plant.contacts().report(id);
  CHECK_TRUE(r.active);
  LONGS_EQUAL(3, r.body);
  STRCMP_EQUAL("panda_link4", r.link);
  DOUBLES_EQUAL(delta, r.penetration_m, 1e-9);
  CHECK((r.force_root_N.normalized() + side).norm() < 1e-9);  // pushes the link away
}

TEST(SilContacts, WristSensorSeesOnlyWhatIsBeyondTheFlange_panda) {
  using Robot = momenta::robots::panda;
  std::mt19937_64 rng(5);
  const sil_test::Vec<Robot> q = sil_test::random_q<Robot>(rng);
  Plant<Robot> plant;
  momenta::sil::ScriptedForce tool;
  tool.link = "panda_link8";
  tool.point_in_body_m = V3(0.01, 0.0, 0.06);
  tool.direction_root = V3(0.3, 1.0, -0.2);
  tool.profile.magnitude_N = 15.0;
  momenta::sil::ScriptedForce behind = tool;
  behind.link = "panda_link7";
  behind.point_in_body_m = V3(0.0, 0.05, 0.02);  // link7 frame: 0.087 m behind the flange
  std::string err;
  CHECK_TRUE_TEXT(plant.contacts().add_scripted_force(tool, &err) >= 0, err.c_str());
  const int behind_id = plant.contacts().add_scripted_force(behind, &err);
  CHECK_TRUE_TEXT(behind_id >= 0, err.c_str());
  plant.reset(q, sil_test::Vec<Robot>::Zero());
  Robot::Pose<double> flange;
  Robot::tip_pose(q, flange);
  const V3 F = 15.0 * tool.direction_root.normalized();
  const V3 p = flange.p + flange.R * tool.point_in_body_m;
  const Eigen::Matrix<double, 6, 1> w = plant.wrist_wrench();
  CHECK((w.head<3>() - F).norm() < 1e-12);
  CHECK((w.tail<3>() - (p - flange.p).cross(F)).norm() < 1e-12);
  CHECK(plant.contacts().report(behind_id).active);  // it acts on the arm ...
  CHECK((plant.flange_position() - flange.p).norm() < 1e-12);
}

TEST(SilContacts, DummyHeadOscillatesAtItsNaturalFrequency) {
  using Robot = momenta::robots::planar2r;
  for (double damping : {0.0, 40.0}) {
    Plant<Robot> plant;
    momenta::sil::DummyHead head;
    head.mass_kg = 4.0;
    head.stiffness_N_per_m = 1e4;
    head.damping_Ns_per_m = damping;
    head.rest_position_m = V3(0.0, 3.0, 0.0);  // far from the arm
    std::string err;
    const int id = plant.contacts().add_dummy_head(head, &err);
    CHECK_TRUE_TEXT(id >= 0, err.c_str());
    plant.reset(Eigen::Vector2d(-M_PI / 2, 0.0), Eigen::Vector2d::Zero());
    CHECK_TRUE(plant.contacts().set_head_state(id, head.rest_position_m + V3(0.01, 0, 0), V3::Zero()));
    double last = 0.01, first = -1.0, latest = -1.0;
    int crossings = 0;
    for (int k = 0; k < 1000; ++k) {
      plant.advance(1e-3);
      const V3 x = plant.contacts().head_position(id) - head.rest_position_m;
      const V3 v = plant.contacts().head_velocity(id);
      // a = (-k x - d v) / m while nothing touches it.
      CHECK((plant.contacts().head_acceleration(id) - (-1e4 * x - damping * v) / 4.0).norm() < 1e-9);
      if (last > 0.0 && x.x() <= 0.0) {
        const double t = plant.time_s() - 1e-3 * x.x() / (x.x() - last);
        if (first < 0.0) first = t;
        latest = t;
        ++crossings;
      }
      last = x.x();
    }
    const double omega_measured = 2.0 * M_PI * (crossings - 1) / (latest - first);
    const double omega = std::sqrt(1e4 / 4.0 - (damping / 8.0) * (damping / 8.0));
    std::printf("\n  dummy head (d = %.0f): omega %.5f rad/s, expected %.5f", damping, omega_measured, omega);
    CHECK(crossings >= 5);
    // Linear interpolation of the crossings at 1 ms samples: ~1e-4 relative.
    CHECK(sil_test::rel_err(omega_measured, omega) < 5e-4);
  }
}

TEST(SilContacts, DummyHeadHitByTheArmObeysNewtonsThirdLaw) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  momenta::sil::DummyHead head;
  head.rest_position_m = V3(1.4, 0.0, -0.05 - head.radius_m - 0.001);  // just below link 2 at q = 0
  std::string err;
  const int id = plant.contacts().add_dummy_head(head, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(Eigen::Vector2d(0.05, 0.0), Eigen::Vector2d::Zero());  // falls onto the head
  int active = 0;
  double peak_acc = 0.0;
  for (int k = 0; k < 400; ++k) {
    plant.advance(1e-3);
    const auto& r = plant.contacts().report(id);
    const V3 x = plant.contacts().head_position(id) - head.rest_position_m;
    const V3 v = plant.contacts().head_velocity(id);
    const V3 a = plant.contacts().head_acceleration(id);
    const V3 want = (-head.stiffness_N_per_m * x - head.damping_Ns_per_m * v - r.force_root_N) / head.mass_kg;
    CHECK((a - want).norm() < 1e-9 * std::max(1.0, a.norm()));
    if (r.active) {
      ++active;
      LONGS_EQUAL(1, r.body);
      CHECK(r.force_root_N.z() > 0.0);  // the head pushes the arm up
    }
    peak_acc = std::max(peak_acc, a.norm());
  }
  std::printf("\n  dummy head hit by planar2r: peak head acceleration %.1f m/s^2, %d ms in contact",
              peak_acc, active);
  CHECK(active > 10);
  CHECK(peak_acc > 1.0);
  CHECK_FALSE(plant.diverged());
}

TEST(SilContacts, PayloadStaticTorqueIsJcTransposeMg_panda) {
  using Robot = momenta::robots::panda;
  std::mt19937_64 rng(31);
  const V3 g(Robot::kGravity[0], Robot::kGravity[1], Robot::kGravity[2]);
  for (int n = 0; n < 20; ++n) {
    const sil_test::Vec<Robot> q = sil_test::random_q<Robot>(rng);
    Plant<Robot> plant;
    std::string err;
    CHECK_TRUE(plant.init(no_limits<Robot>(), &err));
    momenta::sil::Payload p;
    p.mass_kg = 2.0;
    p.com_in_tip_body_m = V3(0.01, 0.02, 0.15);
    CHECK_TRUE_TEXT(plant.contacts().add_payload(p, &err) >= 0, err.c_str());
    plant.reset(q, sil_test::Vec<Robot>::Zero());
    const Eigen::Matrix<double, 3, Robot::kDof> Jc =
        sil_test::fd_point_jacobian<Robot>(Robot::kTipBody, p.com_in_tip_body_m, q);
    const sil_test::Vec<Robot> hold = -Jc.transpose() * (p.mass_kg * g);  // J_c^T m g (lift)
    sil_test::Vec<Robot> g_arm;
    Robot::gravity_torque(q, g_arm);
    plant.set_command(g_arm + hold);
    CHECK(plant.qdd().cwiseAbs().maxCoeff() < 1e-8);
    CHECK(sil_test::rel_err_vec(plant.tau_payload(), sil_test::Vec<Robot>(-hold)) < 1e-9);
    // The wrist sensor carries the payload's weight.
    const V3 pc = sil_test::point_position<Robot>(Robot::kTipBody, p.com_in_tip_body_m, q);
    CHECK((plant.wrist_wrench().head<3>() - p.mass_kg * g).norm() < 1e-9);
    CHECK((plant.wrist_wrench().tail<3>() - (pc - plant.flange_position()).cross(p.mass_kg * g)).norm() < 1e-9);
    plant.set_command(g_arm);  // without the payload share the arm sags
    CHECK(plant.qdd().norm() > 0.1);
  }
}

TEST(SilContacts, PayloadArmConservesEnergyAndAttachClosesTheLedger_panda) {
  using Robot = momenta::robots::panda;
  std::mt19937_64 rng(32);
  for (double attach : {0.0, 0.4}) {
    Plant<Robot> plant;
    std::string err;
    CHECK_TRUE(plant.init(no_limits<Robot>(), &err));
    momenta::sil::Payload p;
    p.attach_s = attach;
    p.detach_s = attach > 0.0 ? 0.9 : p.detach_s;
    p.mass_kg = 1.5;
    p.com_in_tip_body_m = V3(0.0, 0.03, 0.12);
    CHECK_TRUE(plant.contacts().add_payload(p, &err) >= 0);
    plant.reset(sil_test::random_q<Robot>(rng, 0.3), sil_test::random_vec<Robot>(rng, 0.8));
    const double e0 = plant.kinetic_energy() + plant.potential_energy();
    double worst = 0.0, scale = 1e-3;
    bool attached_seen = false;
    for (int k = 0; k < 1200; ++k) {
      plant.advance(1e-3);
      const double e = plant.kinetic_energy() + plant.potential_energy();
      worst = std::max(worst, std::abs(e - e0 - plant.external_work_J()));
      scale = std::max(scale, plant.kinetic_energy());
      if (plant.tau_payload().norm() > 0.0) attached_seen = true;
      if (attach > 0.0 && plant.time_s() < attach - 1e-9) CHECK(plant.tau_payload().norm() == 0.0);
      if (attach > 0.0 && plant.time_s() > 0.9 + 1e-9) CHECK(plant.tau_payload().norm() == 0.0);
    }
    std::printf("\n  [panda] payload (attach %.1f s): |dE - W_ext|/scale = %.2e, W_ext %.4f J", attach,
                worst / scale, plant.external_work_J());
    CHECK_TRUE(attached_seen);
    CHECK(worst / scale < 1e-8);
    if (attach == 0.0) DOUBLES_EQUAL(0.0, plant.external_work_J(), 1e-12);
    if (attach > 0.0) CHECK(std::abs(plant.external_work_J()) > 1e-3);  // attach/detach steps
  }
}

TEST(SilContacts, ExtraRobotCapsuleTouchesLikeAUrdfShape_planar2r) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  std::string err;
  const int before = plant.contacts().robot_shape_count();
  // A 0.1 m tool along the tip frame's z, from z = 0.05 to 0.15 (tip at (1.8, 0, 0), q = 0).
  const int shape = plant.contacts().add_robot_capsule("tip", V3(0, 0, 0.1), V3(0, 0, 3.0), 0.02, 0.1, &err);
  CHECK_TRUE_TEXT(shape >= 0, err.c_str());
  LONGS_EQUAL(before + 1, plant.contacts().robot_shape_count());
  LONGS_EQUAL(-1, plant.contacts().add_robot_capsule("no_such_link", V3::Zero(), V3::UnitZ(), 0.02, 0.1, &err));
  CHECK_TEXT(err.find("unknown link 'no_such_link'") != std::string::npos, err.c_str());
  const double R = 0.05, delta = 0.002, k = 1e4;
  const int id = plant.contacts().add_sphere_obstacle(V3(1.8, 0, 0.15 + 0.02 + R - delta), R,
                                                      momenta::sil::Penalty{k, 0.0}, &err);
  plant.reset(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  const auto& r = plant.contacts().report(id);
  CHECK_TRUE(r.active);
  LONGS_EQUAL(1, r.body);
  STRCMP_EQUAL("tip", r.link);
  DOUBLES_EQUAL(delta, r.penetration_m, 1e-12);
  CHECK((r.force_root_N - V3(0, 0, -k * delta)).norm() < 1e-9);
}
