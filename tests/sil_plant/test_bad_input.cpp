// Bad input to the SIL plant gets a clear message (which field, why) or a safe reaction,
// never a crash or silence; and advance() never touches the heap.
#include <Eigen/Dense>

#include <cfenv>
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
using V3 = Eigen::Vector3d;
using Panda = momenta::robots::panda;
using PandaOptions = Plant<Panda>::Options;

void rejects(const PandaOptions& o, const char* expected_text) {
  Plant<Panda> plant;
  std::string err;
  CHECK_FALSE_TEXT(plant.init(o, &err), expected_text);
  CHECK_TEXT(err.find(expected_text) != std::string::npos, err.c_str());
  CHECK_TEXT(err.find("sil::Plant<panda>::init") != std::string::npos, err.c_str());
}
}  // namespace

TEST_GROUP(SilBadInput){};

TEST(SilBadInput, PlantOptionsAreCheckedFieldByField) {
  PandaOptions o;
  o.integration_dt_s = 0.0;
  rejects(o, "integration_dt_s");
  o = {};
  o.integration_dt_s = std::nan("");
  rejects(o, "integration_dt_s");
  o = {};
  o.mass_scale = -1.0;
  rejects(o, "mass_scale");
  o = {};
  o.torque_limit_Nm(2) = -5.0;
  rejects(o, "torque_limit_Nm(2) [panda_joint3]");
  o = {};
  o.friction = true;
  o.friction_params[4].v_eps = 0.0;
  rejects(o, "friction_params(4) [panda_joint5]: vs and v_eps");
  o.friction_params[4].v_eps = 0.1;
  o.friction_params[1].fc = -0.1;
  rejects(o, "friction_params(1) [panda_joint2]: fv, fc, fs must be >= 0");
  o = {};
  o.elastic = true;  // the panda config has no joint stiffness
  rejects(o, "stiffness_Nm_per_rad(0) [panda_joint1] must be finite and > 0");
  o.stiffness_Nm_per_rad.setConstant(1e4);
  rejects(o, "motor_inertia_kgm2(0)");
  o.motor_inertia_kgm2.setConstant(0.5);
  o.damping_Nms_per_rad(6) = -1.0;
  rejects(o, "damping_Nms_per_rad(6)");
  o.damping_Nms_per_rad(6) = 1.0;
  o.motor_inertia_kgm2(3) = 1e-5;  // sqrt(K/B) = 3.2e4 rad/s: RK4 at 0.1 ms would blow up
  rejects(o, "too fast for integration_dt_s");
  o = {};
  o.drive = momenta::sil::DriveMode::kPositionLoop;
  rejects(o, "position_kp(0) [panda_joint1] must be finite and > 0 in kPositionLoop");
}

TEST(SilBadInput, RejectedInitKeepsTheWorkingPlant) {
  Plant<Panda> plant;
  PandaOptions good;
  good.mass_scale = 1.5;
  std::string err;
  CHECK_TRUE(plant.init(good, &err));
  PandaOptions bad;
  bad.mass_scale = 0.0;
  CHECK_FALSE(plant.init(bad, &err));
  DOUBLES_EQUAL(1.5, plant.options().mass_scale, 0.0);
  plant.advance(1e-3);
  CHECK_FALSE(plant.diverged());
}

TEST(SilBadInput, NonFiniteCommandIsRefusedAndCounted) {
  Plant<Panda> plant;
  Plant<Panda>::Vec u = Plant<Panda>::Vec::Constant(1.0);
  CHECK_TRUE(plant.set_command(u));
  Plant<Panda>::Vec bad = u;
  bad(3) = std::nan("");
  CHECK_FALSE(plant.set_command(bad));
  bad(3) = HUGE_VAL;
  CHECK_FALSE(plant.set_command(bad));
  LONGS_EQUAL(2, plant.rejected_commands());
  CHECK(plant.tau_motor() == u);  // the last good command stays
  plant.advance(1e-3);
  CHECK(sil_test::rel_err_vec(plant.tau_motor(), u) < 1e-15);
}

TEST(SilBadInput, NonFiniteResetAndDurationAreHarmless) {
  Plant<Panda> plant;
  Plant<Panda>::Vec q = Plant<Panda>::Vec::Zero();
  q(0) = std::nan("");
  CHECK_FALSE(plant.reset(q, Plant<Panda>::Vec::Zero()));
  CHECK(plant.q() == Plant<Panda>::Vec::Zero());
  plant.advance(std::nan(""));
  plant.advance(-1.0);
  plant.advance(0.0);
  DOUBLES_EQUAL(0.0, plant.time_s(), 0.0);
  plant.advance(2.5e-4);  // not a multiple of the step: 3 substeps of 83 us
  DOUBLES_EQUAL(2.5e-4, plant.time_s(), 1e-18);
}

TEST(SilBadInput, ContactSetupErrorsSayWhatAndWhere) {
  Plant<Panda> plant;
  std::string err;
  momenta::sil::ScriptedForce f;
  f.link = "panda_link99";
  LONGS_EQUAL(-1, plant.contacts().add_scripted_force(f, &err));
  CHECK_TEXT(err.find("unknown link 'panda_link99'") != std::string::npos, err.c_str());
  CHECK_TEXT(err.find("panda_link4") != std::string::npos, err.c_str());  // lists the known ones
  f.link = "panda_link0";
  LONGS_EQUAL(-1, plant.contacts().add_scripted_force(f, &err));
  CHECK_TEXT(err.find("fixed to the root") != std::string::npos, err.c_str());
  f.link = "";
  f.body = 7;
  LONGS_EQUAL(-1, plant.contacts().add_scripted_force(f, &err));
  CHECK_TEXT(err.find("body 7") != std::string::npos, err.c_str());
  f.link = "panda_link3";
  f.direction_root = V3::Zero();
  LONGS_EQUAL(-1, plant.contacts().add_scripted_force(f, &err));
  CHECK_TEXT(err.find("direction_root") != std::string::npos, err.c_str());
  f.direction_root = V3::UnitX();
  f.profile.kind = momenta::sil::ProfileKind::kTable;
  f.profile.table = {{0.0, 1.0}, {0.0, 2.0}};
  LONGS_EQUAL(-1, plant.contacts().add_scripted_force(f, &err));
  CHECK_TEXT(err.find("increase strictly (entry 1)") != std::string::npos, err.c_str());
  f.profile.kind = momenta::sil::ProfileKind::kPulse;
  LONGS_EQUAL(-1, plant.contacts().add_scripted_force(f, &err));
  CHECK_TEXT(err.find("pulse needs duration_s > 0") != std::string::npos, err.c_str());

  LONGS_EQUAL(-1, plant.contacts().add_sphere_obstacle(V3::Zero(), -0.1, {}, &err));
  CHECK_TEXT(err.find("sphere obstacle radius_m") != std::string::npos, err.c_str());
  LONGS_EQUAL(-1, plant.contacts().add_sphere_obstacle(V3(std::nan(""), 0, 0), 0.1, {}, &err));
  CHECK_TEXT(err.find("sphere obstacle centre") != std::string::npos, err.c_str());
  LONGS_EQUAL(-1, plant.contacts().add_box_obstacle(V3::Zero(), 2.0 * Eigen::Matrix3d::Identity(),
                                                    V3::Ones(), {}, &err));
  CHECK_TEXT(err.find("rotation matrix") != std::string::npos, err.c_str());
  LONGS_EQUAL(-1, plant.contacts().add_plane_obstacle(V3::Zero(), V3::Zero(), {}, &err));
  CHECK_TEXT(err.find("normal") != std::string::npos, err.c_str());
  LONGS_EQUAL(-1, plant.contacts().add_plane_obstacle(V3::Zero(), V3::UnitZ(),
                                                      momenta::sil::Penalty{0.0, 1.0}, &err));
  CHECK_TEXT(err.find("plane obstacle: stiffness_N_per_m") != std::string::npos, err.c_str());
  momenta::sil::DummyHead head;
  head.mass_kg = 0.0;
  LONGS_EQUAL(-1, plant.contacts().add_dummy_head(head, &err));
  CHECK_TEXT(err.find("dummy head mass_kg") != std::string::npos, err.c_str());
  momenta::sil::Payload p;
  p.detach_s = p.attach_s;
  LONGS_EQUAL(-1, plant.contacts().add_payload(p, &err));
  CHECK_TEXT(err.find("detach_s > attach_s") != std::string::npos, err.c_str());
  LONGS_EQUAL(0, plant.contacts().count());  // nothing half-added
  // Unknown ids: safe defaults.
  CHECK_FALSE(plant.contacts().set_enabled(3, false));
  CHECK_FALSE(plant.contacts().report(-1).active);
  CHECK_FALSE(plant.contacts().set_head_state(0, V3::Zero(), V3::Zero()));
}

TEST(SilBadInput, DivergenceFreezesTheLastFiniteStateAndSaysSo) {
  // A contact far too stiff for the step (k/m_eff * h^2 >> 1) makes RK4 blow up.
  using Robot = momenta::robots::planar2r;
  Plant<Robot> plant;
  std::string err;
  CHECK_TRUE(plant.contacts().add_plane_obstacle(V3(0, 0, -0.06), V3::UnitZ(),
                                                 momenta::sil::Penalty{1e12, 0.0}, &err) >= 0);
  plant.reset(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(-3.0, 0.0));
  for (int k = 0; k < 100; ++k) plant.advance(1e-3);
  CHECK_TRUE(plant.diverged());
  CHECK_TRUE(sil_test::Vec<Robot>(plant.q()).allFinite());
  DOUBLES_EQUAL(0.1, plant.time_s(), 1e-12);
  std::feclearexcept(FE_ALL_EXCEPT);  // the blow-up overflowed on purpose
}

TEST(SilBadInput, AdvanceAndSampleDoNotAllocate) {
  using Robot = momenta::robots::panda;
  Plant<Robot> plant;
  Plant<Robot>::Options o;
  o.friction = true;
  o.elastic = true;
  o.stiffness_Nm_per_rad.setConstant(4000.0);
  o.damping_Nms_per_rad.setConstant(5.0);
  o.motor_inertia_kgm2.setConstant(0.3);
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  auto& c = plant.contacts();
  CHECK_TRUE(c.add_sphere_obstacle(V3(0.4, 0.0, 0.4), 0.1, {}, &err) >= 0);
  CHECK_TRUE(c.add_box_obstacle(V3(0.5, 0.3, 0.2), Eigen::Matrix3d::Identity(), V3(0.1, 0.1, 0.1), {}, &err) >= 0);
  CHECK_TRUE(c.add_plane_obstacle(V3(0, 0, 0.05), V3::UnitZ(), {}, &err) >= 0);
  CHECK_TRUE(c.add_balloon(momenta::sil::Balloon{V3(0.3, -0.3, 0.5), 0.15, 500.0, 5.0}, &err) >= 0);
  momenta::sil::DummyHead head;
  head.rest_position_m = V3(0.45, 0.0, 0.6);
  CHECK_TRUE(c.add_dummy_head(head, &err) >= 0);
  CHECK_TRUE(c.add_human_push("panda_link6", V3(0, 0, 0.05), V3(0, 1, 0), 30.0, 0.005, 0.02, &err) >= 0);
  momenta::sil::Payload p;
  p.attach_s = 0.01;
  p.mass_kg = 1.0;
  CHECK_TRUE(c.add_payload(p, &err) >= 0);
  momenta::sil::SensorModel<Robot> sensors;
  momenta::sil::SensorModel<Robot>::Options so;
  so.position_noise_std_rad = 1e-4;
  so.wrist_ft_noise_std = 0.1;
  so.delay_samples = 2;
  CHECK_TRUE(sensors.init(so, &err));
  plant.reset((sil_test::Vec<Robot>() << 0.0, -0.3, 0.0, -2.0, 0.0, 1.9, 0.8).finished(),
              sil_test::Vec<Robot>::Zero());
  double checksum = 0.0;
  {
    momenta_test::NoHeapScope no_heap;
    for (int k = 0; k < 40; ++k) {
      const auto m = sensors.sample(plant);
      checksum += m.q.sum() + m.wrist_wrench.sum() + plant.tau_external().sum();
      plant.set_command(m.tau_joint);
      plant.advance(1e-3);
      checksum += plant.kinetic_energy() + plant.potential_energy() + c.report(4).force_N;
    }
  }
  CHECK(std::isfinite(checksum));
  CHECK_FALSE(plant.diverged());
}
