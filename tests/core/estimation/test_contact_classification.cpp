// Telling contacts apart (seed): the motor-current detector of closed architectures
// separates a sharp collision from a slow intentional push (high-pass vs low-pass channel,
// thresholds along the desired trajectory), and the wrist F/T fusion separates an
// end-effector push from a link collision (J_EE^T F_m removed from the momentum residual).
// Plant: Panda, decentralised PD + feed-forward, RK4 with 4 substeps at 1 kHz.
#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>

#include <momenta/detection/current_signal_detector.h>
#include <momenta/detection/wrist_ft_fusion.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>

#include "estimation_scenarios.h"
#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

namespace {

using momenta::ContactClass;
using momenta::ContactLocation;
using momenta::FaultWord;
using momenta::Status;
namespace fault = momenta::fault;
using Robot = momenta::robots::panda;
using V = Robot::Vector<double>;
using W = Robot::Vector6<double>;
using namespace momenta_estimation_test;

constexpr double kDt = 1e-3;
constexpr int kSubsteps = 4;
constexpr double kResolution = 2.0 * kPi / 262144.0;

SinusoidTrajectory<Robot> trajectory() {
  SinusoidTrajectory<Robot> tr;
  tr.q0 << 0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8;
  tr.amplitude << 0.4, 0.3, 0.4, 0.4, 0.5, 0.4, 0.6;
  for (int i = 0; i < Robot::kDof; ++i) {
    tr.omega(i) = 2.0 * kPi / (3.0 + 0.4 * i);
    tr.phase(i) = 0.4 * i;
  }
  return tr;
}

// Motor current model: i = tau / k_t, k_t = effort limit / 10 A, plus 10 mA noise.
V torque_constant() {
  V kt;
  for (int i = 0; i < Robot::kDof; ++i) kt(i) = Robot::kEffortLimit[static_cast<std::size_t>(i)] / 10.0;
  return kt;
}

// ---------------------------------------------------------------------------------------
struct CurrentRun {
  int samples_collision = 0, samples_contact = 0;
  double first_collision_s = -1.0, first_contact_s = -1.0;
  int bad_status = 0;
};

enum class Contact { kNone, kSharpCollision, kSlowPush, kHitThenClamp };

CurrentRun run_current(Contact contact, bool trajectory_thresholds) {
  const SinusoidTrajectory<Robot> tr = trajectory();
  const JointController<Robot> ctrl = JointController<Robot>::decentralised(tr.q0, 30.0, 1.0);
  std::array<ForcePulse, 1> pulse{};
  pulse[0].body = 3;
  pulse[0].point_in_body = Eigen::Vector3d(-0.06, 0.2, 0.0);
  if (contact == Contact::kSharpCollision) {
    pulse[0].t0_s = 2.0;
    pulse[0].duration_s = 0.06;
    pulse[0].peak_N = 60.0;
  } else if (contact == Contact::kHitThenClamp) {
    pulse[0].t0_s = 2.0;
    pulse[0].duration_s = 0.06;  // 30 ms rise, held 1 s, 30 ms fall
    pulse[0].hold_s = 1.0;
    pulse[0].peak_N = 40.0;
  } else if (contact == Contact::kSlowPush) {
    pulse[0].t0_s = 1.0;
    pulse[0].duration_s = 4.0;  // raised cosine: 2 s up, 2 s down
    pulse[0].peak_N = 30.0;
  }
  V q_d, qd_d, qdd_d;
  tr.eval(pulse[0].t0_s + 0.5 * pulse[0].duration_s, q_d, qd_d, qdd_d);
  // (direction fixed at mid-rise)
  pulse[0].direction = loading_direction<Robot>(3, pulse[0].point_in_body, q_d, 1.0);

  const V kt = torque_constant();
  typename Robot::template Matrix<double> M0;
  Robot::mass_matrix(tr.q0, M0);
  momenta::CurrentSignalDetector<Robot>::Params p;
  p.high_pass_cutoff_rad_s = V::Constant(20.0);
  p.low_pass_cutoff_rad_s = V::Constant(3.0);
  p.collision_base_A = V::Constant(0.15);
  p.contact_base_A = V::Constant(0.05);
  p.max_current_A = V::Constant(30.0);
  if (trajectory_thresholds) {
    // commissioning from the model at q0: inertial current |M_ij| |qdd_d,j| / k_t,i and
    // Coriolis current |S_ij(q0, v_max)| |qd_d,j| / k_t,i, with margin 2 (M and S vary
    // along the path); the high-pass channel only sees their changes, a tenth of that
    Robot::Matrix<double> S0;
    Robot::christoffel_matrix(tr.q0, V(tr.amplitude.cwiseProduct(tr.omega)), S0);
    const Robot::Matrix<double> inertial = kt.cwiseInverse().asDiagonal() * M0.cwiseAbs();
    const Robot::Matrix<double> coriolis = kt.cwiseInverse().asDiagonal() * S0.cwiseAbs();
    p.contact_per_acceleration_A_s2_rad = 2.0 * inertial;
    p.contact_per_velocity_A_s_rad = 2.0 * coriolis;
    p.collision_per_acceleration_A_s2_rad = 0.2 * inertial;
    p.collision_per_velocity_A_s_rad = 0.2 * coriolis;
  }
  momenta::CurrentSignalDetector<Robot> det(p);

  tr.eval(0.0, q_d, qd_d, qdd_d);
  momenta_test::RigidArmSim<Robot> sim(q_d, qd_d);
  std::mt19937 rng(11u);
  std::normal_distribution<double> noise(0.0, 0.01);
  FaultWord faults;
  CurrentRun out;
  V tau_prev = V::Zero();
  momenta_test::NoHeapScope no_heap;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * kDt;
    tr.eval(t, q_d, qd_d, qdd_d);
    if (k > 0) {
      V i_m = tau_prev.cwiseQuotient(kt);
      for (int j = 0; j < Robot::kDof; ++j) i_m(j) += noise(rng);
      V g_d;
      Robot::gravity_torque(q_d, g_d);  // closed architecture: an identified gravity model only
      const V i_nom = g_d.cwiseQuotient(kt);
      out.bad_status += det.update(i_m, i_nom, qd_d, qdd_d, kDt, faults) != Status::kOk;
      if (t > 0.5) {
        if (det.classification() == ContactClass::kCollision) {
          ++out.samples_collision;
          if (out.first_collision_s < 0.0) out.first_collision_s = t;
        }
        if (det.classification() == ContactClass::kIntentionalContact) {
          ++out.samples_contact;
          if (out.first_contact_s < 0.0) out.first_contact_s = t;
        }
      }
    }
    const V tau = ctrl.torque(q_d, qd_d, qdd_d, sim.q(), sim.qd());
    for (int i = 0; i < kSubsteps; ++i) {
      sim.step(kDt / kSubsteps, tau, [&](double ts, const V& q, const V&) { return contact_torque<Robot>(pulse, ts, q); });
    }
    tau_prev = tau;
  }
  return out;
}

}  // namespace

TEST_GROUP(CurrentSignalDetector){};

TEST(CurrentSignalDetector, SharpCollisionIsACollision) {
  const CurrentRun r = run_current(Contact::kSharpCollision, true);
  std::printf("\n  60 N / 60 ms hit on link 4 at 2 s: collision from %.3f s (%d samples), intentional %d samples",
              r.first_collision_s, r.samples_collision, r.samples_contact);
  LONGS_EQUAL(0, r.bad_status);
  CHECK(r.first_collision_s >= 2.0 && r.first_collision_s <= 2.04);
  LONGS_EQUAL(0, r.samples_contact);
}

TEST(CurrentSignalDetector, SlowPushIsAnIntentionalContact) {
  const CurrentRun r = run_current(Contact::kSlowPush, true);
  std::printf("\n  30 N push on link 4 over 4 s from 1 s: intentional from %.3f s (%d samples), collision %d samples",
              r.first_contact_s, r.samples_contact, r.samples_collision);
  LONGS_EQUAL(0, r.bad_status);
  CHECK(r.first_contact_s > 1.0 && r.first_contact_s < 3.0);
  CHECK(r.samples_contact > 1000);
  LONGS_EQUAL(0, r.samples_collision);
}

// A hit that turns into a clamp (fast rise, force held for 1 s): the high-pass response
// decays while the force is held, but the event stays a collision (latched until both
// channels have been quiet for collision_hold_s = 0.2 s, which bridges the ~40 ms before
// the low-pass channel catches up); it never becomes an "intentional contact".
TEST(CurrentSignalDetector, HitFollowedByAClampStaysACollision) {
  const CurrentRun r = run_current(Contact::kHitThenClamp, true);
  std::printf("\n  40 N hit at 2 s held 1 s: collision from %.3f s (%d samples), intentional %d samples",
              r.first_collision_s, r.samples_collision, r.samples_contact);
  LONGS_EQUAL(0, r.bad_status);
  CHECK(r.first_collision_s >= 2.0 && r.first_collision_s <= 2.04);
  CHECK(r.samples_collision > 900);
  LONGS_EQUAL(0, r.samples_contact);
}

// Following the trajectory changes the current (inertia): constant thresholds at the same
// base flag contacts that are not there; thresholds along q_d, qdd_d do not.
TEST(CurrentSignalDetector, ThresholdsAlongTheTrajectoryAvoidFalseContacts) {
  const CurrentRun varying = run_current(Contact::kNone, true);
  const CurrentRun constant = run_current(Contact::kNone, false);
  std::printf("\n  no contact: false flags with trajectory thresholds %d, with constant thresholds %d",
              varying.samples_collision + varying.samples_contact, constant.samples_collision + constant.samples_contact);
  LONGS_EQUAL(0, varying.samples_collision + varying.samples_contact);
  CHECK(constant.samples_collision + constant.samples_contact > 0);
}

TEST(CurrentSignalDetector, BadInputsGiveStatusAndFault) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  momenta::CurrentSignalDetector<Robot> unset;  // zero cutoffs and thresholds
  FaultWord f;
  const V z = V::Zero();
  LONGS_EQUAL(static_cast<int>(Status::kInvalidParameter), static_cast<int>(unset.update(z, z, z, z, kDt, f)));
  CHECK(f.has(fault::kBadGain) && f.has(fault::kBadThreshold));

  momenta::CurrentSignalDetector<Robot>::Params p;
  p.high_pass_cutoff_rad_s = V::Constant(20.0);
  p.low_pass_cutoff_rad_s = V::Constant(3.0);
  p.collision_base_A = V::Constant(0.1);
  p.contact_base_A = V::Constant(0.05);
  p.max_current_A = V::Constant(10.0);
  p.contact_per_velocity_A_s_rad(2, 1) = -1.0;
  FaultWord f1;
  CHECK(p.validate(&f1) == Status::kInvalidParameter && f1.has(fault::kBadThreshold));
  p.contact_per_velocity_A_s_rad(2, 1) = 0.0;
  momenta::CurrentSignalDetector<Robot> det(p);
  FaultWord f2;
  momenta_test::NoHeapScope no_heap;
  LONGS_EQUAL(0, static_cast<int>(det.update(z, z, z, z, kDt, f2)));
  V bad = z;
  bad(4) = nan;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(det.update(bad, z, z, z, kDt, f2)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(det.update(z, z, bad, z, kDt, f2)));
  CHECK(f2.has(fault::kNonFiniteInput));
  V over = z;
  over(1) = 11.0;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(det.update(over, z, z, z, kDt, f2)));
  CHECK(f2.has(fault::kSensorRange));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(det.update(z, z, z, z, 0.0, f2)));
  CHECK(f2.has(fault::kBadSampleTime));
  CHECK(det.classification() == ContactClass::kNone);
  CHECK((det.high_pass().array() == 0.0).all());  // held
}

// ---------------------------------------------------------------------------------------
namespace {

struct FusionRun {
  // samples (with |f| or residual over threshold) of each classification, per fusion mode
  std::array<std::array<int, 4>, 2> count{};  // [mode][ContactLocation]
  int plain_residual_over = 0;                // samples the un-fused residual is over threshold
  int bad_status = 0;
};

enum class Touch { kEndEffectorPush, kLinkCollision, kBoth };

// EE push: 20 N at the tip over 1 s (raised cosine) from t = 1 s, measured by the wrist
// sensor (tip frame, 0.1 N noise). Link collision: 40 N / 0.3 s on link 3 at t = 1.3 s.
FusionRun run_fusion(Touch touch) {
  const SinusoidTrajectory<Robot> tr = trajectory();
  const JointController<Robot> ctrl = JointController<Robot>::decentralised(tr.q0, 30.0, 1.0);
  const Eigen::Vector3d tip_point(Robot::kTipOffset.p[0], Robot::kTipOffset.p[1], Robot::kTipOffset.p[2]);
  ForcePulse ee;
  ee.t0_s = 1.0;
  ee.duration_s = 1.0;
  ee.body = Robot::kTipBody;
  ee.point_in_body = tip_point;
  ee.direction = Eigen::Vector3d(0.3, -0.5, -0.8).normalized();
  ee.peak_N = touch == Touch::kLinkCollision ? 0.0 : 20.0;
  std::array<ForcePulse, 2> pulses{};
  pulses[0] = ee;
  pulses[1].t0_s = 1.3;
  pulses[1].duration_s = 0.3;
  pulses[1].body = 2;
  pulses[1].point_in_body = Eigen::Vector3d(0.06, 0.05, -0.08);
  pulses[1].peak_N = touch == Touch::kEndEffectorPush ? 0.0 : 40.0;
  V q_d, qd_d, qdd_d;
  tr.eval(1.3, q_d, qd_d, qdd_d);
  pulses[1].direction = loading_direction<Robot>(2, pulses[1].point_in_body, q_d, 1.0);

  tr.eval(0.0, q_d, qd_d, qdd_d);
  momenta_test::RigidArmSim<Robot> sim(q_d, qd_d);
  Encoder<Robot> encoder(kResolution, 0.5, 21u);
  std::mt19937 rng(12u);
  std::normal_distribution<double> ft_noise(0.0, 0.1);

  V threshold;
  for (int j = 0; j < Robot::kDof; ++j) threshold(j) = 0.01 * Robot::kEffortLimit[static_cast<std::size_t>(j)];
  momenta::WristFtFusion<Robot>::Params fp;
  fp.frame = momenta::WrenchFrame::kTip;
  fp.residual_threshold_Nm = threshold;
  fp.force_threshold_N = 3.0;
  fp.moment_threshold_Nm = 1.0;
  fp.max_force_N = 200.0;
  fp.max_moment_Nm = 20.0;
  momenta::WristFtFusion<Robot>::Params fu = fp;
  fu.residual_input = momenta::ResidualInput::kUncompensated;
  fu.residual_gain_per_s = V::Constant(50.0);
  std::array<momenta::WristFtFusion<Robot>, 2> fusion = {momenta::WristFtFusion<Robot>(fp),
                                                         momenta::WristFtFusion<Robot>(fu)};
  momenta::ReducedOrderVelocityObserver<Robot> observer;
  momenta::MomentumResidual<Robot> compensated(momenta::MomentumResidual<Robot>::Params::uniform(50.0));
  momenta::MomentumResidual<Robot> plain(momenta::MomentumResidual<Robot>::Params::uniform(50.0));

  FaultWord faults;
  FusionRun out;
  const V q_first = encoder.read(sim.q());
  observer.reset(q_first, qd_d, faults);
  V tau_prev = V::Zero();
  momenta_test::NoHeapScope no_heap;
  for (int k = 0; k <= 2500; ++k) {
    const double t = k * kDt;
    const V q_m = k == 0 ? q_first : encoder.read(sim.q());
    if (k > 0) out.bad_status += observer.update(q_m, tau_prev, kDt, faults) != Status::kOk;
    // wrist sensor: the EE force in the tip frame, plus noise
    Robot::Pose<double> tip;
    Robot::tip_pose(sim.q(), tip);
    W wrench = W::Zero();
    wrench.head<3>() = tip.R.transpose() * (ee.magnitude(t) * ee.direction);
    for (int i = 0; i < 6; ++i) wrench(i) += ft_noise(rng);
    for (auto& fz : fusion) out.bad_status += fz.update(q_m, wrench, kDt, faults) != Status::kOk;
    out.bad_status += compensated.update(q_m, observer.velocity(), tau_prev, fusion[0].known_external_torque(), kDt,
                                         faults) != Status::kOk;
    out.bad_status += plain.update(q_m, observer.velocity(), tau_prev, kDt, faults) != Status::kOk;
    out.bad_status += fusion[0].classify(compensated.residual(), faults) != Status::kOk;
    out.bad_status += fusion[1].classify(plain.residual(), faults) != Status::kOk;
    if (t > 0.3) {
      for (int m = 0; m < 2; ++m) ++out.count[m][static_cast<int>(fusion[m].location())];
      if ((plain.residual().cwiseAbs().array() > threshold.array()).any()) ++out.plain_residual_over;
    }
    tr.eval(t, q_d, qd_d, qdd_d);
    const V tau = ctrl.torque(q_d, qd_d, qdd_d, q_m, observer.velocity());
    for (int i = 0; i < kSubsteps; ++i) {
      sim.step(kDt / kSubsteps, tau, [&](double ts, const V& q, const V&) { return contact_torque<Robot>(pulses, ts, q); });
    }
    tau_prev = tau;
  }
  return out;
}

void print_fusion(const char* what, const FusionRun& r) {
  const char* mode[2] = {"compensated residual", "uncompensated + matched filter"};
  for (int m = 0; m < 2; ++m) {
    std::printf("\n  %-18s %-31s none %4d  EE contact %4d  elsewhere %4d  both %4d", what, mode[m], r.count[m][0],
                r.count[m][1], r.count[m][2], r.count[m][3]);
  }
  std::printf("\n  %-18s plain residual over threshold: %d samples", what, r.plain_residual_over);
}

constexpr int kEE = static_cast<int>(ContactLocation::kEndEffectorContact);
constexpr int kElsewhere = static_cast<int>(ContactLocation::kCollisionElsewhere);
constexpr int kBothIdx = static_cast<int>(ContactLocation::kBoth);

}  // namespace

TEST_GROUP(WristFtFusion){};

// The push on the tool is an end-effector contact and never a collision elsewhere; the
// same residual without the fusion would have called it a collision.
TEST(WristFtFusion, EndEffectorPushIsNotACollision) {
  const FusionRun r = run_fusion(Touch::kEndEffectorPush);
  print_fusion("EE push", r);
  LONGS_EQUAL(0, r.bad_status);
  for (int m = 0; m < 2; ++m) {
    CHECK(r.count[m][kEE] > 500);
    LONGS_EQUAL(0, r.count[m][kElsewhere]);
    LONGS_EQUAL(0, r.count[m][kBothIdx]);
  }
  CHECK(r.plain_residual_over > 200);
}

TEST(WristFtFusion, LinkCollisionIsACollisionElsewhere) {
  const FusionRun r = run_fusion(Touch::kLinkCollision);
  print_fusion("link collision", r);
  LONGS_EQUAL(0, r.bad_status);
  for (int m = 0; m < 2; ++m) {
    CHECK(r.count[m][kElsewhere] > 50);
    LONGS_EQUAL(0, r.count[m][kEE]);
    LONGS_EQUAL(0, r.count[m][kBothIdx]);
  }
}

TEST(WristFtFusion, PushAndCollisionTogetherAreBoth) {
  const FusionRun r = run_fusion(Touch::kBoth);
  print_fusion("both", r);
  LONGS_EQUAL(0, r.bad_status);
  for (int m = 0; m < 2; ++m) CHECK(r.count[m][kBothIdx] > 50);
}

TEST(WristFtFusion, BadInputsGiveStatusAndFault) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  momenta::WristFtFusion<Robot> unset;  // zero thresholds
  FaultWord f;
  V q;
  q << 0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidParameter), static_cast<int>(unset.update(q, W::Zero(), kDt, f)));
  CHECK(f.has(fault::kBadThreshold));

  momenta::WristFtFusion<Robot>::Params p;
  p.residual_threshold_Nm = V::Constant(0.5);
  p.force_threshold_N = 3.0;
  p.moment_threshold_Nm = 1.0;
  p.max_force_N = 100.0;
  p.max_moment_Nm = 10.0;
  p.residual_input = momenta::ResidualInput::kUncompensated;  // needs K_I > 0
  FaultWord f1;
  CHECK(p.validate(&f1) == Status::kInvalidParameter && f1.has(fault::kBadGain));
  p.residual_input = momenta::ResidualInput::kCompensated;
  momenta::WristFtFusion<Robot> fusion(p);
  FaultWord f2;
  momenta_test::NoHeapScope no_heap;
  LONGS_EQUAL(static_cast<int>(Status::kNotInitialised), static_cast<int>(fusion.classify(V::Zero(), f2)));
  CHECK(f2.has(fault::kNotInitialised));
  W w = W::Zero();
  w(2) = nan;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(fusion.update(q, w, kDt, f2)));
  CHECK(f2.has(fault::kNonFiniteInput));
  w(2) = 150.0;  // beyond the 100 N range
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(fusion.update(q, w, kDt, f2)));
  CHECK(f2.has(fault::kSensorRange));
  w(2) = 10.0;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(fusion.update(q, w, -1.0, f2)));
  CHECK(f2.has(fault::kBadSampleTime));
  CHECK((fusion.known_external_torque().array() == 0.0).all());  // held
  LONGS_EQUAL(0, static_cast<int>(fusion.update(q, w, kDt, f2)));
  V r_bad = V::Zero();
  r_bad(0) = nan;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(fusion.classify(r_bad, f2)));
  LONGS_EQUAL(0, static_cast<int>(fusion.classify(V::Zero(), f2)));
  CHECK(fusion.location() == ContactLocation::kEndEffectorContact);
}
