// Sensor models (sensors.h): quantisation, noise statistics, determinism, delay, motor
// current scaling and sign, wrist F/T pass-through, bad options.
#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <string>

#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#include <momenta/sim/plant/sensors.h>

#include "sil_test_support.h"

#include <CppUTest/TestHarness.h>

namespace {
using momenta::sil::Plant;
using momenta::sil::SensorModel;
}  // namespace

TEST_GROUP(SilSensors){};

TEST(SilSensors, IdealSensorsReportTheTruth_ur5) {
  using Robot = momenta::robots::ur5;
  std::mt19937_64 rng(1);
  Plant<Robot> plant;
  plant.reset(sil_test::random_q<Robot>(rng), sil_test::random_vec<Robot>(rng, 1.0));
  plant.set_command(sil_test::random_vec<Robot>(rng, 5.0));
  plant.advance(1e-3);
  SensorModel<Robot> sensors;
  const auto m = sensors.sample(plant);
  DOUBLES_EQUAL(plant.time_s(), m.t_s, 0.0);
  CHECK(m.q == plant.q());
  CHECK(m.theta == plant.theta());
  CHECK(m.qd == plant.qd());
  CHECK(m.tau_joint == plant.tau_joint());
  CHECK(m.wrist_wrench == plant.wrist_wrench());
}

TEST(SilSensors, EncoderQuantisesToTheNearestCount_panda) {
  using Robot = momenta::robots::panda;
  const double res = 2.0 * M_PI / 16384.0;  // 14-bit encoder
  SensorModel<Robot> sensors;
  SensorModel<Robot>::Options o;
  o.encoder_resolution_rad = res;
  std::string err;
  CHECK_TRUE_TEXT(sensors.init(o, &err), err.c_str());
  std::mt19937_64 rng(2);
  double worst = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const sil_test::Vec<Robot> q = sil_test::random_q<Robot>(rng);
    const sil_test::Vec<Robot> m = sensors.encoder(q);
    for (int i = 0; i < Robot::kDof; ++i) {
      const double counts = m(i) / res;
      DOUBLES_EQUAL(std::round(counts), counts, 1e-6);  // a whole number of counts
      worst = std::max(worst, std::abs(m(i) - q(i)));
    }
  }
  CHECK(worst <= 0.5 * res * (1.0 + 1e-9));
  CHECK(worst > 0.4 * res);  // and it really quantises
}

TEST(SilSensors, NoiseHasTheRequestedStandardDeviationAndIsSeeded_planar2r) {
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  plant.reset(Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d::Zero());
  SensorModel<Robot>::Options o;
  o.position_noise_std_rad = 1e-3;
  o.joint_torque_noise_std_Nm = 0.05;
  o.current_noise_std_A = 0.02;
  o.wrist_ft_noise_std = 0.5;
  o.seed = 42;
  SensorModel<Robot> a, b, c;
  std::string err;
  CHECK_TRUE_TEXT(a.init(o, &err), err.c_str());
  CHECK_TRUE(b.init(o, &err));
  o.seed = 43;
  CHECK_TRUE(c.init(o, &err));
  const int n = 20000;
  double sq_q = 0.0, sq_tau = 0.0, sq_cur = 0.0, sq_ft = 0.0;
  bool same = true, different = false;
  for (int k = 0; k < n; ++k) {
    const auto ma = a.sample(plant), mb = b.sample(plant), mc = c.sample(plant);
    same = same && ma.q == mb.q && ma.tau_joint == mb.tau_joint && ma.wrist_wrench == mb.wrist_wrench;
    different = different || ma.q != mc.q;
    sq_q += (ma.q - plant.q()).squaredNorm();
    sq_tau += (ma.tau_joint - plant.tau_joint()).squaredNorm();
    sq_cur += (ma.motor_current_A - plant.tau_motor()).squaredNorm();  // k_t = gear = 1
    sq_ft += (ma.wrist_wrench - plant.wrist_wrench()).squaredNorm();
  }
  CHECK_TRUE(same);       // same seed, same stream
  CHECK_TRUE(different);  // another seed, another stream
  const double dofs = static_cast<double>(n * Robot::kDof);
  // 40000 draws: the sample std is within ~0.4 % (1 sigma) of the true one.
  DOUBLES_EQUAL(1e-3, std::sqrt(sq_q / dofs), 2e-5);
  DOUBLES_EQUAL(0.05, std::sqrt(sq_tau / dofs), 1e-3);
  DOUBLES_EQUAL(0.02, std::sqrt(sq_cur / dofs), 4e-4);
  DOUBLES_EQUAL(0.5, std::sqrt(sq_ft / (6.0 * n)), 1e-2);
}

TEST(SilSensors, DelayReturnsTheSampleTakenDelaySamplesEarlier_panda) {
  using Robot = momenta::robots::panda;
  Plant<Robot> plant;
  std::mt19937_64 rng(3);
  plant.reset(sil_test::random_q<Robot>(rng), sil_test::Vec<Robot>::Zero());
  SensorModel<Robot> sensors;
  SensorModel<Robot>::Options o;
  o.delay_samples = 3;
  std::string err;
  CHECK_TRUE_TEXT(sensors.init(o, &err), err.c_str());
  std::vector<sil_test::Vec<Robot>> truth;
  for (int k = 0; k < 10; ++k) {
    truth.push_back(plant.q());
    const auto m = sensors.sample(plant);
    const int src = k < 3 ? 0 : k - 3;  // until the line is full: the first sample
    DOUBLES_EQUAL(1e-3 * src, m.t_s, 1e-12);
    CHECK(m.q == truth[static_cast<std::size_t>(src)]);
    plant.advance(1e-3);
  }
}

TEST(SilSensors, MotorCurrentIsTorqueOverKtTimesGearWithItsSign_panda) {
  using Robot = momenta::robots::panda;
  Plant<Robot> plant;
  sil_test::Vec<Robot> u;
  u << 10, -20, 5, -3, 1, -2, 0.5;
  plant.set_command(u);
  SensorModel<Robot>::Options o;
  o.torque_constant_Nm_per_A = (sil_test::Vec<Robot>() << 0.5, 0.5, 0.4, 0.4, 0.2, 0.2, 0.1).finished();
  SensorModel<Robot> plus, minus;
  std::string err;
  CHECK_TRUE_TEXT(plus.init(o, &err), err.c_str());
  o.current_sign = -1;
  CHECK_TRUE(minus.init(o, &err));
  const auto mp = plus.sample(plant), mm = minus.sample(plant);
  for (int i = 0; i < Robot::kDof; ++i) {
    const double gear = Robot::kDrive[static_cast<std::size_t>(i)].gear_ratio;
    DOUBLES_EQUAL(u(i) / (o.torque_constant_Nm_per_A(i) * gear), mp.motor_current_A(i), 1e-12);
    DOUBLES_EQUAL(-mp.motor_current_A(i), mm.motor_current_A(i), 0.0);
  }
  // Saturated torque: the current shows what the motor really gives (87 Nm, not 200).
  u(0) = 200.0;
  plant.set_command(u);
  DOUBLES_EQUAL(87.0 / 0.5, plus.sample(plant).motor_current_A(0), 1e-12);
}

TEST(SilSensors, BadOptionsAreRejectedWithTheirName) {
  using Robot = momenta::robots::ur5;
  SensorModel<Robot> s;
  std::string err;
  auto rejects = [&](SensorModel<Robot>::Options o, const char* field) {
    err.clear();
    CHECK_FALSE(s.init(o, &err));
    CHECK_TEXT(err.find(field) != std::string::npos, err.c_str());
  };
  SensorModel<Robot>::Options o;
  o.encoder_resolution_rad = -1e-3;
  rejects(o, "encoder_resolution_rad");
  o = {};
  o.position_noise_std_rad = std::nan("");
  rejects(o, "position_noise_std_rad");
  o = {};
  o.joint_torque_noise_std_Nm = HUGE_VAL;
  rejects(o, "joint_torque_noise_std_Nm");
  o = {};
  o.current_sign = 0;
  rejects(o, "current_sign");
  o = {};
  o.delay_samples = -1;
  rejects(o, "delay_samples");
  o = {};
  o.torque_constant_Nm_per_A(3) = 0.0;
  rejects(o, "torque_constant_Nm_per_A(3) [wrist_1_joint]");
  o = {};
  o.wrist_ft_noise_std = -0.1;
  rejects(o, "wrist_ft_noise_std");
  o = {};
  o.current_noise_std_A = -0.1;
  rejects(o, "current_noise_std_A");
  // A rejected init keeps the previous (valid) options.
  CHECK_EQUAL(0.0, s.options().encoder_resolution_rad);
}
