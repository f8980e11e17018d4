// Variable-stiffness (VSA) joints of the SIL plant (sim/plant variable_stiffness.h):
//  - the joint torque the plant reports is k(t) δ + k₃ δ³ + D δ̇ at every sample (the model's
//    definition, evaluated here from the state and the table, not from the plant's internals);
//  - the energy balance E(t) − E(0) = W_act − W_diss + W_ext still closes with the preset
//    motor's work ½ k̇ δ² in W_act (leaving that term out would miss by its size, here > 1e-3
//    of the scale). Bound: 1e-9 of the scale (test_energy.cpp, fixed springs) plus what RK4
//    makes of the table's kinks: the stage at a breakpoint t_b (a substep boundary) takes the
//    left slope for the substep after it, an error (h/6) ½ |Δk̇| δ² per breakpoint;
//  - reset() puts the motor where the nonlinear spring holds the arm (τ_e(δ₀) = g(q₀));
//  - tables and combinations the plant cannot run are refused with a reason.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <momenta/robots/planar2r.h>
#include <momenta/sim/plant/plant.h>

#include "sil_test_support.h"

#include <CppUTest/TestHarness.h>

namespace {

using Robot = momenta::robots::planar2r;
using momenta::sil::Plant;
using Vec = Plant<Robot>::Vec;

Plant<Robot>::Options vsa_options() {
  Plant<Robot>::Options o;
  o.torque_limit_Nm.setZero();
  o.elastic = true;
  o.stiffness_Nm_per_rad.setConstant(3000.0);
  o.damping_Nms_per_rad.setConstant(4.0);
  o.motor_inertia_kgm2.setConstant(0.4);
  auto& j = o.variable_stiffness.joints[0];
  j.points = 3;
  j.t_s = {0.0, 0.5, 1.5};
  j.k_Nm_per_rad = {800.0, 800.0, 2400.0};
  j.cubic_Nm_per_rad3 = 2e5;
  return o;
}

}  // namespace

TEST_GROUP(SilVariableStiffness){};

TEST(SilVariableStiffness, JointTorqueIsThePresetSpringAndTheBalanceCloses) {
  Plant<Robot> plant;
  const auto o = vsa_options();
  std::string err;
  CHECK_TRUE_TEXT(plant.init(o, &err), err.c_str());
  const Vec q0(0.3, -0.4);
  plant.reset(q0, Vec::Zero());
  Vec g;
  Robot::gravity_torque(q0, g);
  const double d0 = plant.theta()(0) - plant.q()(0);
  DOUBLES_EQUAL(g(0), 800.0 * d0 + 2e5 * d0 * d0 * d0, 1e-9 * std::fabs(g(0)));  // held by the spring
  const double e0 = plant.kinetic_energy() + plant.potential_energy();
  double max_abs = 0.0, scale = 1e-3, preset_work = 0.0, max_tau_err = 0.0, max_d2 = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 1e-3;
    Vec tau;
    Robot::gravity_torque(plant.q(), tau);
    tau(0) += 3.0 * std::sin(2.0 * M_PI * 1.3 * t);
    tau(1) += 2.0 * std::sin(2.0 * M_PI * 0.7 * t + 1.0);
    plant.set_command(tau);
    // the reported joint torque against the model's definition from the state
    const double d = plant.theta()(0) - plant.q()(0);
    max_d2 = std::max(max_d2, d * d);
    const double dd = plant.theta_dot()(0) - plant.qd()(0);
    const double k_t = t <= 0.5 ? 800.0 : std::min(2400.0, 800.0 + 1600.0 * (t - 0.5));
    max_tau_err = std::max(max_tau_err, std::fabs(plant.tau_joint()(0) - (k_t * d + 2e5 * d * d * d + 4.0 * dd)));
    DOUBLES_EQUAL(k_t, plant.joint_stiffness(0), 1e-9);
    DOUBLES_EQUAL(k_t + 6e5 * d * d, plant.joint_tangent_stiffness(0), 1e-6);
    // ½ k̇ δ² by the rectangle rule, only for the "without it" comparison below
    if (t > 0.5 && t < 1.5) preset_work += 0.5 * 1600.0 * d * d * 1e-3;
    plant.advance(1e-3);
    const double e = plant.kinetic_energy() + plant.potential_energy();
    const double ledger = plant.actuator_work_J() - plant.dissipated_J() + plant.external_work_J();
    max_abs = std::max(max_abs, std::fabs(e - e0 - ledger));
    scale = std::max({scale, plant.kinetic_energy(), std::fabs(plant.actuator_work_J())});
  }
  CHECK_FALSE(plant.diverged());
  std::printf("\n  VSA: balance residual/scale %.2e, preset work %.4f J (scale %.3f J), tau_J err %.2e Nm", max_abs / scale,
              preset_work, scale, max_tau_err);
  CHECK(max_tau_err < 1e-9);
  const double h = o.integration_dt_s;  // two breakpoints with |Δk̇| = 1600 Nm/rad/s each
  const double kink_bound = 2.0 * (h / 6.0) * 0.5 * 1600.0 * max_d2;
  std::printf(", kink bound %.2e J, error %.2e J", kink_bound, max_abs);
  CHECK(max_abs < 1e-9 * scale + kink_bound);
  CHECK(preset_work / scale > 1e-3);  // the preset's work is visible in the ledger
}

TEST(SilVariableStiffness, RefusesWhatItCannotRun) {
  Plant<Robot> plant;
  std::string err;
  auto o = vsa_options();
  o.elastic = false;
  CHECK_FALSE(plant.init(o, &err));
  CHECK(err.find("needs elastic joints") != std::string::npos);
  o = vsa_options();
  o.variable_stiffness.joints[0].t_s[2] = 0.2;  // not increasing
  CHECK_FALSE(plant.init(o, &err));
  CHECK(err.find("increase") != std::string::npos);
  o = vsa_options();
  o.variable_stiffness.joints[0].k_Nm_per_rad[1] = 0.0;
  CHECK_FALSE(plant.init(o, &err));
  o = vsa_options();
  o.variable_stiffness.joints[0].k_Nm_per_rad[1] = 1e9;  // sqrt(k/B) h = 5 > 1
  CHECK_FALSE(plant.init(o, &err));
  CHECK(err.find("too fast") != std::string::npos);
}
