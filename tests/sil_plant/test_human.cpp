// Human body regions (contacts.h HumanBody, body_regions.h), each against physics:
//   - free transient impact (ISO/TS 15066 Annex A two-mass model): the peak force is
//     v_rel sqrt(mu K_H), mu = (1/m_R + 1/m_H)^-1, with m_R the arm's reflected mass at the
//     contact point along the normal, 1 / (n^T J M^-1 J^T n); after the impact the region
//     moves off with the elastic-collision speed 2 mu v_rel / m_H;
//   - clamped region (quasi-static): F = K_H delta, and the region never moves;
//   - a hand pushing as an impedance towards a target: against a rigid robot the force
//     settles at the series stiffness (1/k_m + 1/K_H)^-1 times the target's overshoot; a robot
//     that yields (gravity-compensated, torque mode) relieves the force;
//   - the verdict against the region's limits (transient window, head regions).
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <string>

#include <momenta/robots/planar2r.h>
#include <momenta/sim/plant/body_regions.h>
#include <momenta/sim/plant/plant.h>

#include <CppUTest/TestHarness.h>

namespace {

using momenta::sil::BodyRegion;
using momenta::sil::HumanBody;
using momenta::sil::Plant;
using Robot = momenta::robots::planar2r;
using V2 = Eigen::Vector2d;
using V3 = Eigen::Vector3d;

constexpr double kLinkRadius = 0.05;  // planar2r.urdf: link 2 is a cylinder of radius 0.05 m

// Holds the arm against gravity (the plant's truth gravity equals the model's here: the
// test uses no model error), so that only the contact accelerates it.
void gravity_compensate(Plant<Robot>& plant) {
  V2 g;
  Robot::gravity_torque(plant.q(), g);
  plant.set_command(g);
}

// Reflected mass of the arm at a point of body `body` along the unit direction n.
double reflected_mass(int body, const V3& point_root, const V3& n, const V2& q) {
  typename Robot::template BodyPoses<double> poses;
  Robot::forward_kinematics(q, poses);
  const auto& P = poses[static_cast<std::size_t>(body)];
  const V3 p_body = P.R.transpose() * (point_root - P.p);
  Robot::Jacobian<double> J;
  Robot::point_jacobian(body, p_body, q, J);
  Robot::Matrix<double> M;
  Robot::mass_matrix(q, M);
  const Eigen::Matrix<double, 3, 2> Jl = J.topRows<3>();
  const double inv = n.dot(Jl * M.inverse() * Jl.transpose() * n);
  return 1.0 / inv;
}

}  // namespace

TEST_GROUP(SilHumanBody){};

TEST(SilHumanBody, FreeImpactPeakForceIsVSqrtMuK) {
  // A hand region below link 2 at x = 1.5 m; the arm swings down onto it at 0.5 rad/s
  // (0.75 m/s at the contact). Pure two-mass impact: no mount spring, no tissue damping.
  Plant<Robot> plant;
  HumanBody h;
  h.region = BodyRegion::kHandFinger;
  h.radius_m = 0.04;
  h.rest_position_m = V3(1.5, 0.0, -(kLinkRadius + h.radius_m + 0.001));
  h.mount_stiffness_N_per_m = 0.0;
  h.mount_damping_Ns_per_m = 0.0;
  h.tissue_damping_Ns_per_m = 0.0;
  std::string err;
  const int id = plant.contacts().add_human_body(h, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(V2(0.0, 0.0), V2(-0.5, 0.0));
  const momenta::sil::BodyRegionData& d = momenta::sil::body_region_data(h.region);
  const double K = 1000.0 * d.spring_N_per_mm;
  double peak = 0.0, predicted = 0.0, v_after_predicted = 0.0;
  bool touched = false;
  for (int k = 0; k < 400; ++k) {  // 40 ms at 0.1 ms
    gravity_compensate(plant);
    plant.advance(1e-4);
    const momenta::sil::ContactReport& r = plant.contacts().report(id);
    if (r.active && !touched) {
      touched = true;
      // contact just began: the approach speed and the reflected mass at this instant
      const V3 n = r.force_root_N.normalized();  // on the robot, from the hand towards it
      typename Robot::template BodyPoses<double> poses;
      Robot::forward_kinematics(plant.q(), poses);
      Robot::Jacobian<double> J;
      const auto& P = poses[1];
      const V3 p_body = P.R.transpose() * (r.point_root_m - P.p);
      Robot::point_jacobian(1, p_body, plant.q(), J);
      const double v_rel = -n.dot(J.topRows<3>() * plant.qd());
      const double m_R = reflected_mass(1, r.point_root_m, n, plant.q());
      const double mu = 1.0 / (1.0 / m_R + 1.0 / d.effective_mass_kg);
      predicted = v_rel * std::sqrt(mu * K);
      v_after_predicted = 2.0 * mu * v_rel / d.effective_mass_kg;
    }
    peak = std::max(peak, r.force_N);
  }
  CHECK_TRUE(touched);
  const double v_after = plant.contacts().head_velocity(id).norm();
  std::printf("\n  free hand impact: peak %.2f N, two-mass model %.2f N; hand speed after %.4f m/s, model %.4f",
              peak, predicted, v_after, v_after_predicted);
  // 2 %: what the two-mass model leaves out over the ~7 ms impact — the arm's centripetal
  // terms (w^2 r / (F/m) ~ 0.4 %) and the change of J and M with the 3.5 mrad it turns.
  DOUBLES_EQUAL(predicted, peak, 0.02 * predicted);
  DOUBLES_EQUAL(v_after_predicted, v_after, 0.02 * v_after_predicted);
  CHECK(peak > 50.0);  // the case is not degenerate
}

TEST(SilHumanBody, ClampedRegionForceIsKDeltaAndItNeverMoves) {
  Plant<Robot> plant;
  HumanBody h;
  h.region = BodyRegion::kChest;
  h.radius_m = 0.15;
  h.clamped = true;
  const double delta = 0.002;
  h.rest_position_m = V3(1.5, 0.0, -(kLinkRadius + h.radius_m - delta));
  std::string err;
  const int id = plant.contacts().add_human_body(h, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(V2::Zero(), V2::Zero());
  const double K = 1000.0 * momenta::sil::body_region_data(BodyRegion::kChest).spring_N_per_mm;
  const momenta::sil::ContactReport& r = plant.contacts().report(id);
  DOUBLES_EQUAL(K * delta, r.force_N, 1e-9 * K * delta);
  DOUBLES_EQUAL(r.force_N / h.contact_area_cm2, r.pressure_N_per_cm2, 1e-12);
  LONGS_EQUAL(static_cast<int>(BodyRegion::kChest), r.body_region);
  for (int k = 0; k < 200; ++k) {
    gravity_compensate(plant);
    plant.advance(1e-3);
  }
  CHECK(plant.qd()(0) > 0.0);  // the chest pushed the arm up
  CHECK((plant.contacts().head_position(id) - h.rest_position_m).norm() == 0.0);
}

namespace {

// Final and peak force of a hand pushing 2 cm past the touching point onto link 2.
struct PushResult {
  double final_N = 0.0;
  double peak_N = 0.0;
};
PushResult push_on(bool rigid_robot, double mount_stiffness) {
  Plant<Robot> plant;
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  if (rigid_robot) {  // a stiff position loop stands for a robot that does not yield
    o.drive = momenta::sil::DriveMode::kPositionLoop;
    o.position_kp = V2::Constant(1e6);
    // kd: the fastest mode, kd / lambda_min(M) ~ 1e4 /s, stays inside RK4's stability
    // region at the 0.1 ms substep (|lambda h| ~ 1 < 2.78)
    o.position_kd = V2::Constant(1e3);
  }
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  HumanBody h;
  h.region = BodyRegion::kHandFinger;
  h.radius_m = 0.04;
  h.rest_position_m = V3(1.5, 0.0, -(kLinkRadius + h.radius_m));  // just touching
  h.mount_stiffness_N_per_m = mount_stiffness;
  h.push = true;
  h.push_target_m = h.rest_position_m + V3(0.0, 0.0, 0.02);
  h.push_start_s = 0.1;
  h.push_duration_s = 0.5;
  const int id = plant.contacts().add_human_body(h, &err);
  CHECK_TRUE_TEXT(id >= 0, err.c_str());
  plant.reset(V2::Zero(), V2::Zero());
  if (rigid_robot) plant.set_command(V2::Zero());
  PushResult out;
  for (int k = 0; k < 2000; ++k) {  // 2 s
    if (!rigid_robot) gravity_compensate(plant);
    plant.advance(1e-3);
    out.peak_N = std::max(out.peak_N, plant.contacts().report(id).force_N);
  }
  out.final_N = plant.contacts().report(id).force_N;
  CHECK_FALSE(plant.diverged());
  return out;
}

}  // namespace

TEST(SilHumanBody, PushAgainstARigidRobotSettlesAtTheSeriesStiffness) {
  const double km = 500.0;  // N/m: order of a human arm's endpoint stiffness
  const double K = 1000.0 * momenta::sil::body_region_data(BodyRegion::kHandFinger).spring_N_per_mm;
  const double expected = 0.02 / (1.0 / km + 1.0 / K);
  const PushResult r = push_on(true, km);
  std::printf("\n  push on a rigid robot: %.4f N, series springs %.4f N", r.final_N, expected);
  // 1 %: the position loop yields tau / kp = 15 Nm / 1e6 -> 2e-5 m at the hand (0.1 % of
  // the 2 cm), and the mount's critically damped transient has decayed by e^-40 at 2 s.
  DOUBLES_EQUAL(expected, r.final_N, 0.01 * expected);
}

TEST(SilHumanBody, ARobotThatYieldsRelievesThePush) {
  const PushResult rigid = push_on(true, 500.0);
  const PushResult yielding = push_on(false, 500.0);
  std::printf("\n  push: rigid robot final %.2f N peak %.2f N; yielding robot final %.2f N peak %.2f N",
              rigid.final_N, rigid.peak_N, yielding.final_N, yielding.peak_N);
  // A gravity-compensated, frictionless arm cannot hold a static force: it is pushed away,
  // so the force at the end is well below what the rigid robot has to bear.
  CHECK(yielding.final_N < 0.5 * rigid.final_N);
  CHECK(yielding.peak_N < rigid.peak_N);
}

TEST(SilHumanBody, VerdictUsesTheRegionLimitsAndTheTransientWindow) {
  momenta::sil::BodyRegionMonitor m;
  m.reset(BodyRegion::kChest, 2.0);  // chest: 140 N / 120 N/cm^2 quasi-static, x2 transient
  m.sample(0.00, 0.0);
  m.sample(0.01, 200.0);  // transient: 200 <= 280 N, 100 <= 240 N/cm^2
  CHECK_TRUE(m.verdict().within_limits);
  m.sample(0.40, 139.0);  // still transient (0.39 s after onset)
  m.sample(0.52, 139.0);  // quasi-static: 139 <= 140 N, 69.5 <= 120 N/cm^2
  CHECK_TRUE(m.verdict().within_limits);
  DOUBLES_EQUAL(200.0, m.verdict().peak_force_transient_N, 0.0);
  DOUBLES_EQUAL(139.0, m.verdict().peak_force_quasi_static_N, 0.0);
  m.sample(0.60, 141.0);  // quasi-static force above 140 N
  CHECK_FALSE(m.verdict().within_limits);

  m.reset(BodyRegion::kChest, 0.5);  // a sharp edge: 100 N over 0.5 cm^2 = 200 N/cm^2
  m.sample(0.0, 100.0);
  CHECK_TRUE(m.verdict().within_limits);  // transient pressure limit 240
  m.sample(0.6, 100.0);
  CHECK_FALSE(m.verdict().within_limits);  // quasi-static pressure limit 120

  m.reset(BodyRegion::kSkullForehead, 1.0);  // transient contact with the head: not permitted
  m.sample(0.0, 1.0);
  CHECK_FALSE(m.verdict().within_limits);
}

TEST(SilHumanBody, BadInputIsRejectedWithAReason) {
  Plant<Robot> plant;
  std::string err;
  HumanBody h;
  h.radius_m = -1.0;
  CHECK(plant.contacts().add_human_body(h, &err) < 0);
  CHECK(err.find("radius_m") != std::string::npos);
  h = HumanBody{};
  h.region = static_cast<BodyRegion>(200);
  err.clear();
  CHECK(plant.contacts().add_human_body(h, &err) < 0);
  CHECK(err.find("region") != std::string::npos);
  h = HumanBody{};
  h.clamped = true;
  h.push = true;
  err.clear();
  CHECK(plant.contacts().add_human_body(h, &err) < 0);
  CHECK(err.find("clamped") != std::string::npos);
  h = HumanBody{};
  h.contact_area_cm2 = 0.0;
  err.clear();
  CHECK(plant.contacts().add_human_body(h, &err) < 0);
  CHECK(err.find("contact_area_cm2") != std::string::npos);
  BodyRegion r;
  CHECK_TRUE(momenta::sil::body_region_from_name("lower_arm_wrist", r));
  CHECK(r == BodyRegion::kLowerArmWrist);
  CHECK_FALSE(momenta::sil::body_region_from_name("tentacle", r));
}
