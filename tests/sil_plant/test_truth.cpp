// The plant integrates the truth model, not the controller's (sim/plant/plant.h):
//   - default options: the truth is the nominal, qdd = the generated FD (equal parameters);
//   - with inertial errors the plant's qdd is the truth model's FD and differs from the
//     generated FD by what the errors predict (M_truth qdd = tau - b_truth);
//   - mass_scale still scales every mass and inertia;
//   - motor errors: tau_motor() is what the drive reports, tau_motor_applied() follows
//     k (1 + a sin(n gear q + phi)) tau_m, and the arm moves with the applied torque;
//   - the energy ledger closes with truth errors, motor errors and friction;
//   - plant time is k T exactly: a step at 1.5 s with T = 1 ms acts from cycle 1500.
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

template <class A, class B>
double rel_dev(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

template <class Robot>
typename Plant<Robot>::Options perturbed_options(std::uint64_t seed) {
  typename Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  o.inertial_errors.sigma_mass_rel = 0.1;
  o.inertial_errors.sigma_com_m = 0.01;
  o.inertial_errors.sigma_inertia_rel = 0.1;
  o.inertial_errors.seed = seed;
  return o;
}

template <class Robot>
void plant_follows_truth(std::uint64_t seed) {
  constexpr int N = Robot::kDof;
  using V = Eigen::Matrix<double, N, 1>;
  std::mt19937_64 rng(seed);
  Plant<Robot> nominal, truth;
  std::string err;
  typename Plant<Robot>::Options o0;
  o0.torque_limit_Nm.setZero();
  CHECK_TRUE_TEXT(nominal.init(o0, &err), err.c_str());
  CHECK_TRUE_TEXT(truth.init(perturbed_options<Robot>(seed), &err), err.c_str());
  double worst_nominal = 0.0, worst_truth = 0.0, min_diff = 1e300;
  for (int n = 0; n < 50; ++n) {
    const V q = sil_test::random_q<Robot>(rng), qd = sil_test::random_vec<Robot>(rng, 1.0);
    const V tau = sil_test::random_vec<Robot>(rng, 10.0);
    V gen;
    Robot::forward_dynamics(q, qd, tau, gen);
    for (Plant<Robot>* p : {&nominal, &truth}) {
      p->reset(q, qd);
      p->set_command(tau);
    }
    worst_nominal = std::max(worst_nominal, rel_dev(nominal.qdd(), gen));
    // The truth's own equation of motion: M_truth qdd + b_truth = tau
    typename Plant<Robot>::Mat M;
    V b;
    truth.truth_model().mass_matrix(q, M);
    truth.truth_model().bias_torque(q, qd, b);
    worst_truth = std::max(worst_truth, rel_dev(V(M * truth.qdd() + b), tau));
    min_diff = std::min(min_diff, rel_dev(truth.qdd(), gen));
  }
  std::printf("\n  %-9s plant qdd: nominal vs generated %.1e, truth EoM residual %.1e, "
              "truth vs generated >= %.2e",
              Robot::kName, worst_nominal, worst_truth, min_diff);
  CHECK_TRUE(worst_nominal <= 1e-9);  // equal parameters (test_rigid_body_model bound)
  CHECK_TRUE(worst_truth <= 1e-9);
  CHECK_TRUE(min_diff > 1e-4);  // 10 % errors must show in every state's qdd
}

}  // namespace

TEST_GROUP(TruthPlant){};

TEST(TruthPlant, QddIsTheTruthModelsPanda) { plant_follows_truth<momenta::robots::panda>(1); }
TEST(TruthPlant, QddIsTheTruthModelsUr5) { plant_follows_truth<momenta::robots::ur5>(2); }
TEST(TruthPlant, QddIsTheTruthModelsPlanar2r) { plant_follows_truth<momenta::robots::planar2r>(3); }

TEST(TruthPlant, MassScaleScalesEveryMassAndInertia) {
  using R = momenta::robots::panda;
  Plant<R> plant;
  Plant<R>::Options o;
  o.mass_scale = 1.05;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  for (int i = 0; i < 7; ++i) {
    DOUBLES_EQUAL(1.05 * R::kBodyMass[i], plant.truth_model().bodies[i].mass, 1e-15);
    DOUBLES_EQUAL(1.05 * R::kBodyInertia[i][0], plant.truth_model().bodies[i].inertia_com(0, 0), 1e-15);
  }
  // ... and the plant's gravity load is 1.05 g (elastic start: theta0 - q0 = K^-1 g_true)
}

TEST(TruthPlant, InvalidTruthIsAnInputErrorAndKeepsThePlant) {
  using R = momenta::robots::panda;
  Plant<R> plant;
  Plant<R>::Options o;
  o.inertial_errors.body[3].inertia_rel = {{-0.95, -0.95, 0.0}};
  std::string err;
  CHECK_FALSE(plant.init(o, &err));
  CHECK_TRUE_TEXT(err.find("truth link 3") != std::string::npos, err.c_str());
  CHECK_TRUE(plant.truth_model().bodies[3].inertia_com == Plant<R>::Options{}.truth_model.bodies[3].inertia_com);
  o = Plant<R>::Options{};
  o.motor_errors.torque_constant_scale[5] = 0.0;
  CHECK_FALSE(plant.init(o, &err));
  CHECK_TRUE_TEXT(err.find("torque_constant_scale(5)") != std::string::npos, err.c_str());
  o = Plant<R>::Options{};
  o.motor_errors.ripple_amplitude[1] = 1.0;
  CHECK_FALSE(plant.init(o, &err));
  CHECK_TRUE_TEXT(err.find("ripple_amplitude(1)") != std::string::npos, err.c_str());
  o = Plant<R>::Options{};
  o.truth_model.bodies[0].mass = -1.0;
  CHECK_FALSE(plant.init(o, &err));
  CHECK_TRUE_TEXT(err.find("truth_model: link 0") != std::string::npos, err.c_str());
}

TEST(TruthPlant, MotorErrorsActOnTheArmNotOnTheReport) {
  using R = momenta::robots::panda;
  using V = Eigen::Matrix<double, 7, 1>;
  Plant<R> plant;
  Plant<R>::Options o;
  o.torque_limit_Nm.setZero();
  for (int i = 0; i < 7; ++i) {
    o.motor_errors.torque_constant_scale[i] = 1.0 + 0.02 * (i - 3);
    o.motor_errors.ripple_amplitude[i] = 0.01 * (i + 1);
    o.motor_errors.ripple_periods_per_rev[i] = 6.0;
    o.motor_errors.ripple_phase_rad[i] = 0.3 * i;
  }
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  std::mt19937_64 rng(7);
  for (int n = 0; n < 20; ++n) {
    const V q = sil_test::random_q<R>(rng), qd = sil_test::random_vec<R>(rng, 1.0);
    const V tau = sil_test::random_vec<R>(rng, 10.0);
    plant.reset(q, qd);
    plant.set_command(tau);
    CHECK_TRUE(plant.tau_motor() == tau);  // the drive reports the command
    V expected;
    for (int i = 0; i < 7; ++i) {
      const double gear = R::kDrive[i].gear_ratio;
      expected(i) = (1.0 + 0.02 * (i - 3)) * tau(i) * (1.0 + 0.01 * (i + 1) * std::sin(6.0 * gear * q(i) + 0.3 * i));
    }
    CHECK_TRUE(rel_dev(plant.tau_motor_applied(), expected) <= 1e-15);
    V qdd;
    plant.truth_model().forward_dynamics(q, qd, expected, qdd);
    CHECK_TRUE(rel_dev(plant.qdd(), qdd) <= 1e-12);
    CHECK_TRUE(rel_dev(plant.tau_joint(), expected) <= 1e-15);  // rigid, no friction
  }
}

// The plant reuses refresh_outputs()'s derivative as the next RK4 step's k1 (plant.h
// rk4_step) when the contact set holds nothing but payloads. That must change nothing: a
// twin plant whose reuse is defeated before every advance (the non-const contacts()
// accessor invalidates it) must follow the same trajectory bit for bit — with truth errors,
// friction, motor ripple, a changing command, one and four substeps per cycle, and a payload
// that attaches mid-run (the model changes under the cached k1).
TEST(TruthPlant, ReusedFirstStageChangesNothing) {
  using R = momenta::robots::panda;
  using V = Eigen::Matrix<double, 7, 1>;
  for (const double substep : {1e-3, 0.25e-3}) {
    Plant<R>::Options o = perturbed_options<R>(5);
    o.friction = true;
    o.integration_dt_s = substep;
    for (int i = 0; i < 7; ++i) o.motor_errors.ripple_amplitude[i] = 0.01;
    Plant<R> reuse, full;
    std::string err;
    CHECK_TRUE_TEXT(reuse.init(o, &err), err.c_str());
    CHECK_TRUE_TEXT(full.init(o, &err), err.c_str());
    momenta::sil::Payload p;
    p.attach_s = 0.2005;  // inside a cycle: attaches at a substep boundary
    p.mass_kg = 1.5;
    p.com_in_tip_body_m = Eigen::Vector3d(0.02, 0.0, 0.1);
    CHECK_TRUE(reuse.contacts().add_payload(p, &err) >= 0);
    CHECK_TRUE(full.contacts().add_payload(p, &err) >= 0);
    V q0;
    q0 << 0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8;
    reuse.reset(q0, V::Zero());
    full.reset(q0, V::Zero());
    V g;
    R::gravity_torque(q0, g);
    for (int k = 0; k < 400; ++k) {
      const V u = g + V::Constant(3.0 * std::sin(0.02 * k));
      reuse.set_command(u);
      full.set_command(u);
      (void)full.contacts();  // defeats the reuse for this advance
      reuse.advance(1e-3);
      full.advance(1e-3);
    }
    CHECK_TRUE(reuse.q() == full.q());
    CHECK_TRUE(reuse.qd() == full.qd());
    CHECK_TRUE(reuse.energy_balance_residual_J() == full.energy_balance_residual_J());
    CHECK_TRUE((reuse.q() - q0).cwiseAbs().maxCoeff() > 1e-3);  // the arm did move
  }
}

// The ledger with truth errors, friction and motor errors (the bound and its source as in
// test_energy.cpp: measured <= 8e-11 there, bound 1e-9).
TEST(TruthPlant, EnergyBalanceClosesWithTruthErrorsFrictionAndMotorErrors) {
  using R = momenta::robots::panda;
  using V = Eigen::Matrix<double, 7, 1>;
  Plant<R> plant;
  Plant<R>::Options o = perturbed_options<R>(9);
  o.integration_dt_s = 1e-4;
  o.friction = true;
  for (auto& f : o.friction_params) f = momenta::sil::FrictionJoint{0.3, 0.4, 0.6, 0.1, 0.2};
  for (int i = 0; i < 7; ++i) {
    o.motor_errors.torque_constant_scale[i] = 0.97;
    o.motor_errors.ripple_amplitude[i] = 0.02;
  }
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  V q0;
  q0 << 0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8;
  plant.reset(q0, V::Zero());
  const double e0 = plant.kinetic_energy() + plant.potential_energy();
  double worst = 0.0, scale = 1e-3;
  for (int k = 0; k < 2000; ++k) {
    const double t = plant.time_s();
    V g;
    R::gravity_torque(plant.q(), g);  // the controller's (nominal) model: does not cancel the truth
    V u = g;
    for (int i = 0; i < 7; ++i) u(i) += 5.0 * std::sin(3.0 * t + i);
    plant.set_command(u);
    plant.advance(1e-3);
    const double e = plant.kinetic_energy() + plant.potential_energy();
    const double ledger = plant.actuator_work_J() - plant.dissipated_J() + plant.external_work_J();
    worst = std::max(worst, std::abs(e - e0 - ledger));
    scale = std::max({scale, plant.kinetic_energy(), std::abs(plant.actuator_work_J()), plant.dissipated_J()});
  }
  std::printf("\n  truth ledger (panda, errors + friction + ripple, 2 s): %.1e of %.2f J", worst / scale, scale);
  CHECK_FALSE(plant.diverged());
  CHECK_TRUE(plant.dissipated_J() > 0.0);
  CHECK_TRUE(worst / scale <= 1e-9);
}

// Issue 9 "Plant clock": t_k = k T exactly. planar2r, T = 1 ms, a step of 8 N starting at
// 1.5 s on the tip: after the 1499th advance (t = 1.499 s) no force, after the 1500th
// (t = 1.5 s exactly) the force acts, and the 1501st advance is the first whose integration
// feels it (so qd after 1500 advances is unchanged by it). With a running sum the time after
// 1500 steps is 1.4999999999999456 s and the force would start one cycle late.
TEST(TruthPlant, TimeIsCycleCountTimesPeriod) {
  using R = momenta::robots::planar2r;
  Plant<R> plant;
  Plant<R>::Options o;
  o.integration_dt_s = 1e-3;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  momenta::sil::ScriptedForce f;
  f.body = R::kTipBody;
  f.point_in_body_m = Eigen::Vector3d(0.5, 0.0, 0.0);
  f.direction_root = Eigen::Vector3d::UnitX();
  f.profile.kind = momenta::sil::ProfileKind::kStep;
  f.profile.magnitude_N = 8.0;
  f.profile.start_s = 1.5;
  CHECK_TRUE_TEXT(plant.contacts().add_scripted_force(f, &err) >= 0, err.c_str());
  const double T = 1e-3;
  int first_active = -1;
  for (int k = 1; k <= 2000; ++k) {
    plant.set_command(Eigen::Vector2d::Zero());
    plant.advance(T);
    if (first_active < 0 && plant.tau_external().norm() > 0.0) first_active = k;
    if (k == 1500) CHECK_TRUE(plant.time_s() == 1.5);
  }
  std::printf("\n  clock: first cycle with the 1.5 s step active k = %d", first_active);
  CHECK_EQUAL(1500, first_active);
}

// time_s() == k T bit-exactly over one simulated hour at 1 kHz (k <= 3.6e6): the clock is
// a count, so no rounding accumulates (a running sum is off by ~1e-10 s after an hour).
TEST(TruthPlant, TimeIsExactlyKTOverAnHour) {
  using R = momenta::robots::planar2r;
  Plant<R> plant;
  Plant<R>::Options o;
  o.integration_dt_s = 1e-3;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  const double T = 1e-3;
  long long mismatches = 0;
  double running_sum = 0.0;
  for (long long k = 1; k <= 3600000; ++k) {
    plant.advance(T);
    running_sum += T;
    if (plant.time_s() != static_cast<double>(k) * T) ++mismatches;
  }
  std::printf("\n  clock: time != k T at %lld of 3.6e6 cycles; a running sum ends %.3e s off",
              mismatches, running_sum - 3600.0);
  CHECK_EQUAL(0LL, mismatches);
  // A change of period restarts the count from the current time.
  const double t_end = plant.time_s();
  plant.advance(0.5e-3);
  plant.advance(0.5e-3);
  CHECK_TRUE(plant.time_s() == t_end + 2.0 * 0.5e-3);
}
