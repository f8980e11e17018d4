// Energy balance of the SIL plant (the plant's own physics check, README "Energy ledger"):
//   E(t) - E(0) = actuator work - dissipated + external work,
// with E = kinetic + potential energy of the plant's truth model (rigid_body_model.h; equal
// to the generated model's for default options; computed from the state alone, not from the
// integrator) plus the
// elastic-joint springs and rotors and the payload. Free rigid and elastic arms conserve E;
// driven arms gain exactly the actuator work; friction and joint damping only remove energy.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>
#include <momenta/sim/plant/plant.h>

#include "sil_test_support.h"

#include <CppUTest/TestHarness.h>

namespace {

using momenta::sil::Plant;

// Measured (RK4, 0.1 ms substeps, 2 s, README.md): free-plant drift <= 1.4e-11 of the energy
// scale (panda), driven/friction/elastic ledgers <= 8e-11. The bounds leave ~1.5 decades.
constexpr double kFreeDriftBound = 1e-9;
constexpr double kBalanceBound = 1e-9;

struct Run {
  double max_drift = 0.0;      // max |E(t) - E(0) - ledger| / scale
  double scale = 0.0;          // max kinetic energy seen (+ |work| terms)
  double actuator = 0.0, dissipated = 0.0, external = 0.0;
  bool dissipation_monotone = true;
};

// Drives the plant for `seconds` at 1 ms with command(t, plant) and checks the ledger each ms.
template <class Robot, class Command>
Run run(Plant<Robot>& plant, double seconds, Command&& command) {
  Run r;
  const double e0 = plant.kinetic_energy() + plant.potential_energy();
  double last_diss = 0.0;
  const int steps = static_cast<int>(std::lround(seconds / 1e-3));
  double max_abs = 0.0;
  for (int k = 0; k < steps; ++k) {
    plant.set_command(command(plant));
    plant.advance(1e-3);
    const double e = plant.kinetic_energy() + plant.potential_energy();
    const double ledger = plant.actuator_work_J() - plant.dissipated_J() + plant.external_work_J();
    max_abs = std::max(max_abs, std::abs(e - e0 - ledger));
    r.scale = std::max(r.scale, plant.kinetic_energy());
    if (plant.dissipated_J() < last_diss - 1e-15) r.dissipation_monotone = false;
    last_diss = plant.dissipated_J();
  }
  r.actuator = plant.actuator_work_J();
  r.dissipated = plant.dissipated_J();
  r.external = plant.external_work_J();
  r.scale = std::max({r.scale, std::abs(r.actuator), std::abs(r.dissipated), 1e-3});
  r.max_drift = max_abs / r.scale;
  CHECK_FALSE(plant.diverged());
  return r;
}

template <class Robot>
typename Plant<Robot>::Options rigid_options() {
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  return o;
}

template <class Robot>
std::array<momenta::sil::FrictionJoint, Robot::kDof> test_friction() {
  std::array<momenta::sil::FrictionJoint, Robot::kDof> f{};
  // v_eps = 0.2 rad/s: the tanh's slope fs/v_eps over the smallest link inertia (ur5 wrist,
  // ~1e-3 kg m^2) must stay well inside RK4's stability at 0.1 ms (README "Limits").
  for (auto& j : f) j = momenta::sil::FrictionJoint{0.3, 0.4, 0.6, 0.1, 0.2};
  return f;
}

template <class Robot>
void free_rigid_conserves_energy(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Plant<Robot> plant;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(rigid_options<Robot>(), &err), err.c_str());
  plant.reset(sil_test::random_q<Robot>(rng, 0.3), sil_test::random_vec<Robot>(rng, 1.0));
  const Run r = run(plant, 2.0, [](const Plant<Robot>&) { return sil_test::Vec<Robot>::Zero().eval(); });
  std::printf("\n  [%s] free rigid, 2 s @10 kHz: |dE|/E_scale = %.2e (E_scale %.3f J)", Robot::kName,
              r.max_drift, r.scale);
  DOUBLES_EQUAL(0.0, r.actuator, 1e-12);
  DOUBLES_EQUAL(0.0, r.dissipated, 1e-12);
  CHECK(r.max_drift < kFreeDriftBound);
  CHECK(r.scale > 0.05);  // the arm really moved (falls and swings)
}

template <class Robot>
void driven_rigid_gains_actuator_work(bool friction, double mass_scale) {
  std::mt19937_64 rng(7);
  Plant<Robot> plant;
  auto o = rigid_options<Robot>();
  o.friction = friction;
  o.friction_params = test_friction<Robot>();
  o.mass_scale = mass_scale;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  plant.reset(sil_test::random_q<Robot>(rng, 0.3), sil_test::Vec<Robot>::Zero());
  const sil_test::Vec<Robot> phase = sil_test::random_vec<Robot>(rng, M_PI);
  // Gravity-compensating torque of the model plus a sinusoid worth ~4 rad/s^2 on each joint
  // (amplitude 4 M_ii(q0)): the arm moves a lot without falling far or spinning its light
  // wrist; the command is held over each 1 ms (zero-order hold).
  typename Robot::template Matrix<double> M0;
  Robot::mass_matrix(plant.q(), M0);
  const sil_test::Vec<Robot> amplitude = 4.0 * mass_scale * M0.diagonal();
  const Run r = run(plant, 2.0, [&](const Plant<Robot>& p) {
    sil_test::Vec<Robot> g;
    Robot::gravity_torque(p.q(), g);
    sil_test::Vec<Robot> u = mass_scale * g;
    for (int i = 0; i < Robot::kDof; ++i) {
      u(i) += amplitude(i) * std::sin(2.0 * M_PI * 1.3 * p.time_s() + phase(i));
    }
    return u;
  });
  std::printf("\n  [%s] driven rigid%s (mass_scale %.1f): |E-E0-(W_act-W_diss)|/scale = %.2e, "
              "W_act %.3f J, W_diss %.3f J", Robot::kName, friction ? " + friction" : "",
              mass_scale, r.max_drift, r.actuator, r.dissipated);
  CHECK(std::abs(r.actuator) > 0.05);
  CHECK(r.max_drift < kBalanceBound);
  if (friction) {
    CHECK(r.dissipated > 0.01);
    CHECK_TRUE(r.dissipation_monotone);
  } else {
    DOUBLES_EQUAL(0.0, r.dissipated, 1e-12);
  }
}

template <class Robot>
typename Plant<Robot>::Options elastic_options(double damping) {
  auto o = rigid_options<Robot>();
  o.elastic = true;
  o.stiffness_Nm_per_rad.setConstant(3000.0);
  o.damping_Nms_per_rad.setConstant(damping);
  o.motor_inertia_kgm2.setConstant(0.4);
  return o;
}

template <class Robot>
void elastic_balance(double damping, bool friction, bool driven) {
  std::mt19937_64 rng(11);
  Plant<Robot> plant;
  auto o = elastic_options<Robot>(damping);
  o.friction = friction;
  o.friction_params = test_friction<Robot>();
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  plant.reset(sil_test::random_q<Robot>(rng, 0.3), sil_test::random_vec<Robot>(rng, 0.5));
  const double spring0 = plant.potential_energy() - Robot::potential_energy(plant.q());
  const sil_test::Vec<Robot> phase = sil_test::random_vec<Robot>(rng, M_PI);
  double spring_max = 0.0;
  const Run r = run(plant, 2.0, [&](const Plant<Robot>& p) {
    sil_test::Vec<Robot> g = sil_test::Vec<Robot>::Zero();
    if (driven) {
      Robot::gravity_torque(p.q(), g);
      for (int i = 0; i < Robot::kDof; ++i) g(i) += 2.0 * std::sin(2.0 * M_PI * 2.1 * p.time_s() + phase(i));
    }
    const sil_test::Vec<Robot> d = p.theta() - p.q();
    spring_max = std::max(spring_max, 0.5 * 3000.0 * d.squaredNorm());
    return g;
  });
  std::printf("\n  [%s] elastic %s(D %.1f%s): balance residual/scale = %.2e, W_act %.3f J, W_diss "
              "%.4f J, spring energy at start %.4f J, max %.4f J", Robot::kName, driven ? "driven " : "free ", damping,
              friction ? ", friction" : "", r.max_drift, r.actuator, r.dissipated, spring0,
              spring_max);
  CHECK(r.max_drift < (driven || damping > 0.0 || friction ? kBalanceBound : kFreeDriftBound));
  if (!driven) DOUBLES_EQUAL(0.0, r.actuator, 1e-12);
  CHECK(spring_max > 1e-4);  // the springs carry energy, so leaving them out would show
  if (damping > 0.0 || friction) {
    CHECK(r.dissipated > 1e-4);
    CHECK_TRUE(r.dissipation_monotone);
  } else {
    DOUBLES_EQUAL(0.0, r.dissipated, 1e-12);
  }
}

}  // namespace

TEST_GROUP(SilEnergy){};

TEST(SilEnergy, FreeRigidArmConservesEnergy_panda) { free_rigid_conserves_energy<momenta::robots::panda>(1); }
TEST(SilEnergy, FreeRigidArmConservesEnergy_ur5) { free_rigid_conserves_energy<momenta::robots::ur5>(2); }
TEST(SilEnergy, FreeRigidArmConservesEnergy_planar2r) { free_rigid_conserves_energy<momenta::robots::planar2r>(3); }

TEST(SilEnergy, DrivenRigidArmGainsActuatorWork_panda) {
  driven_rigid_gains_actuator_work<momenta::robots::panda>(false, 1.0);
  driven_rigid_gains_actuator_work<momenta::robots::panda>(false, 1.3);
}
TEST(SilEnergy, DrivenRigidArmGainsActuatorWork_ur5) { driven_rigid_gains_actuator_work<momenta::robots::ur5>(false, 1.0); }
TEST(SilEnergy, DrivenRigidArmGainsActuatorWork_planar2r) {
  driven_rigid_gains_actuator_work<momenta::robots::planar2r>(false, 1.0);
}

TEST(SilEnergy, FrictionDissipatesAndBalanceCloses_panda) {
  driven_rigid_gains_actuator_work<momenta::robots::panda>(true, 1.0);
}
TEST(SilEnergy, FrictionDissipatesAndBalanceCloses_ur5) { driven_rigid_gains_actuator_work<momenta::robots::ur5>(true, 1.0); }
TEST(SilEnergy, FrictionDissipatesAndBalanceCloses_planar2r) {
  driven_rigid_gains_actuator_work<momenta::robots::planar2r>(true, 1.0);
}

TEST(SilEnergy, FrictionLawDissipatesAtEveryVelocity) {
  // tau_F(v) v >= 0 for any v (fv, fc, fs >= 0): the ledger's dissipation can only grow.
  const momenta::sil::FrictionJoint f{0.2, 0.5, 0.9, 0.1, 0.01};
  for (double v = -3.0; v <= 3.0; v += 1e-3) {
    CHECK(Plant<momenta::robots::planar2r>::friction_torque(f, v) * v >= 0.0);
  }
  // Stribeck: near zero velocity the friction approaches fs, at high velocity fc + fv v.
  // The documented law (momenta/model_types.h), typed here independently.
  const double v = 0.05;
  DOUBLES_EQUAL(0.2 * v + (0.5 + 0.4 * std::exp(-0.25)) * std::tanh(v / 0.01),
                Plant<momenta::robots::planar2r>::friction_torque(f, v), 1e-12);
  CHECK(Plant<momenta::robots::planar2r>::friction_torque(f, 0.03) > 0.85);  // Stribeck peak
  DOUBLES_EQUAL(0.5 + 0.2 * 2.0, Plant<momenta::robots::planar2r>::friction_torque(f, 2.0), 1e-9);
}

TEST(SilEnergy, ElasticFreeArmConservesEnergyInclSprings_panda) { elastic_balance<momenta::robots::panda>(0.0, false, false); }
TEST(SilEnergy, ElasticFreeArmConservesEnergyInclSprings_ur5) { elastic_balance<momenta::robots::ur5>(0.0, false, false); }
TEST(SilEnergy, ElasticFreeArmConservesEnergyInclSprings_planar2r) {
  elastic_balance<momenta::robots::planar2r>(0.0, false, false);
}
TEST(SilEnergy, ElasticDrivenArmGainsActuatorWork_panda) { elastic_balance<momenta::robots::panda>(0.0, false, true); }
TEST(SilEnergy, ElasticDampedArmWithFrictionBalanceCloses_panda) { elastic_balance<momenta::robots::panda>(8.0, true, true); }
TEST(SilEnergy, ElasticDampedArmBalanceCloses_planar2r) { elastic_balance<momenta::robots::planar2r>(8.0, false, true); }
