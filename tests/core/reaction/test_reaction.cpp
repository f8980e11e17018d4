// control/elastic_gravity.h, reaction/strategies.h, time_scaling.h, reaction_manager.h.
//
// Tolerances (why):
//  - ḡ(θ): with K = 1e4 Nm/rad the contraction factor ρ is a few 1e-2, so 12 iterations
//    reach round-off: K(θ − q̄) = g(q̄) to 1e-12 of |g|. The error ratio per iteration must
//    be <= ρ (the bound is a guarantee, not an estimate) up to 1e-15 absolute round-off.
//  - zero gravity: τ = g(q) makes rest an equilibrium: |Δq| < 1e-12 after 2 s. Pushed, the
//    kinetic energy equals the work of the push, ∫ q̇ᵀτ_ext dt, plus the work of the held
//    torque g(q_k) against g(q(t)) over each sample, whose first-order part is predicted
//    (−T/2 q̇ᵀΔg per sample); the rest is O(T²): 2e-6 relative at T = 0.1 ms (measured
//    3.9e-7, and 3.9e-5 at 1 ms: second order). A 0.1 % gravity error is 6.5e-4.
//  - time scaling: |s̈| <= a_max exactly (it is clamped), stop within ⌈ṡ/(a T)⌉ samples.
#include <Eigen/Dense>

#include <momenta/control/elastic_gravity.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/reaction/strategies.h>
#include <momenta/reaction/time_scaling.h>
#include <momenta/control/trajectory.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

#include <cmath>
#include <cstring>
#include <type_traits>

#include "elastic_plant.h"
#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

using momenta::Command;
using momenta::FaultWord;
using momenta::Status;
using momenta::Strategy;
using momenta::robots::planar2r;
using momenta::robots::ur5;

namespace {

constexpr double kT = 1e-3;

template <class Robot>
typename Robot::template Vector<double> test_pose(double shift = 0.0) {
  typename Robot::template Vector<double> q = Robot::template Vector<double>::Zero();
  for (int j = 0; j < Robot::kDof; ++j) q(j) = 0.4 - 0.25 * j + 0.05 * j * j + shift;
  return q;
}

// ---- elastic gravity -----------------------------------------------------------------

TEST_GROUP(ElasticGravity){};

template <class Robot, class S>
void check_fixed_point(double tolerance) {
  using V = typename Robot::template Vector<S>;
  momenta::ElasticGravity<Robot, S> gravity;
  FaultWord faults;
  CHECK(gravity.set_params(momenta::ElasticGravity<Robot, S>::Params::uniform(static_cast<S>(1e4), 12), &faults) ==
        Status::kOk);
  CHECK(gravity.contraction_factor() > S(0));
  CHECK(gravity.contraction_factor() < static_cast<S>(0.2));
  for (int trial = 0; trial < 4; ++trial) {
    const V theta = test_pose<Robot>(0.3 * trial).template cast<S>();
    V q_bar = V::Zero(), g_bar = V::Zero();
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(gravity.link_position_and_gravity(theta, q_bar, g_bar, faults) == Status::kOk);
    }
    // Equilibrium set Ω: K(θ − q̄) = g(q̄), checked in double with an independent g (RNEA).
    typename Robot::template Vector<double> g_ref = Robot::template Vector<double>::Zero();
    using VD = typename Robot::template Vector<double>;
    Robot::inverse_dynamics(VD(q_bar.template cast<double>()), VD(VD::Zero()), VD(VD::Zero()), g_ref);
    const typename Robot::template Vector<double> spring = 1e4 * (theta - q_bar).template cast<double>();
    CHECK((spring - g_ref).cwiseAbs().maxCoeff() <= tolerance * (1.0 + g_ref.cwiseAbs().maxCoeff()));
    CHECK((g_bar.template cast<double>() - g_ref).cwiseAbs().maxCoeff() <= tolerance * (1.0 + g_ref.cwiseAbs().maxCoeff()));
  }
  CHECK_FALSE(faults.any());
}

TEST(ElasticGravity, FixedPointLiesOnTheEquilibriumSetDouble) {
  check_fixed_point<planar2r, double>(1e-12);
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
  check_fixed_point<ur5, double>(1e-12);
#endif
}
TEST(ElasticGravity, FixedPointLiesOnTheEquilibriumSetFloat) {
  // float: |θ − q̄| has ~1e-7 relative precision of θ; times K = 1e4 that is ~1e-3 Nm.
  check_fixed_point<planar2r, float>(2e-3);
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
  check_fixed_point<ur5, float>(2e-3);
#endif
}

// Error after n iterations: e_{n+1} <= ρ e_n (sup norm), and e_n <= ρⁿ/(1 − ρ)‖q1 − q0‖.
// A softer stiffness (larger ρ) makes the decrease visible over several iterations.
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(ElasticGravity, ErrorShrinksByTheContractionFactorPerIteration) {
  using V = ur5::Vector<double>;
  const double K = 1200.0;
  momenta::ElasticGravity<ur5, double> reference(momenta::ElasticGravity<ur5, double>::Params::uniform(K, 64));
  const double rho = reference.contraction_factor();
  CHECK(rho > 0.05);
  CHECK(rho < 1.0);
  const V theta = test_pose<ur5>(0.2);
  V q_star = V::Zero(), g_star = V::Zero();
  FaultWord faults;
  CHECK(reference.link_position_and_gravity(theta, q_star, g_star, faults) == Status::kOk);
  V g_theta = V::Zero();
  ur5::gravity_torque(theta, g_theta);
  const double first_step = (g_theta / K).cwiseAbs().maxCoeff();  // ‖q1 − q0‖
  double previous = first_step * 10.0;
  int decreasing = 0;
  for (int n = 1; n <= 8; ++n) {
    momenta::ElasticGravity<ur5, double> gravity(momenta::ElasticGravity<ur5, double>::Params::uniform(K, n));
    V q_n = V::Zero(), g_n = V::Zero();
    CHECK(gravity.link_position_and_gravity(theta, q_n, g_n, faults) == Status::kOk);
    const double error = (q_n - q_star).cwiseAbs().maxCoeff();
    CHECK(error <= std::pow(rho, n) / (1 - rho) * first_step + 1e-15);
    if (n > 1) CHECK(error <= rho * previous + 1e-15);
    decreasing += error < previous ? 1 : 0;
    previous = error;
  }
  LONGS_EQUAL(8, decreasing);
  CHECK_FALSE(faults.any());
}
#endif

// The model bound G_i >= Σ_j |∂g_i/∂q_j| at many configurations (central differences).
template <class Robot>
void check_gradient_bound() {
  using V = typename Robot::template Vector<double>;
  V bound = V::Zero();
  CHECK((momenta::ElasticGravity<Robot, double>::model_gradient_row_bound(bound)));
  double tightest = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    V q = V::Zero();
    for (int j = 0; j < Robot::kDof; ++j) q(j) = std::sin(1.7 * trial + 0.9 * j) * 3.0;
    Eigen::Matrix<double, Robot::kDof, Robot::kDof> G;
    for (int j = 0; j < Robot::kDof; ++j) {
      V a = q, b = q, ga, gb;
      a(j) -= 1e-6;
      b(j) += 1e-6;
      Robot::gravity_torque(a, ga);
      Robot::gravity_torque(b, gb);
      G.col(j) = (gb - ga) / 2e-6;
    }
    for (int i = 0; i < Robot::kDof; ++i) {
      const double row = G.row(i).cwiseAbs().sum();
      CHECK(row <= bound(i) * (1 + 1e-6) + 1e-6);
      tightest = std::fmax(tightest, row / bound(i));
    }
  }
  CHECK(tightest > 0.1);  // the bound is not vacuous
  // The float bound (single-precision targets compute it in S, from constants converted at
  // compile time) is the double one to float round-off: each of the ≤ N² + N rounded
  // products and sums adds ≤ 2⁻²⁴ relative, all terms being positive (+8: the norms and
  // the zero-pose forward kinematics of the segment lengths).
  typename Robot::template Vector<float> bound_float = Robot::template Vector<float>::Zero();
  CHECK((momenta::ElasticGravity<Robot, float>::model_gradient_row_bound(bound_float)));
  const double float_tolerance = (Robot::kDof * Robot::kDof + Robot::kDof + 8) * std::ldexp(1.0, -24);
  for (int i = 0; i < Robot::kDof; ++i)
    CHECK(std::fabs(static_cast<double>(bound_float(i)) - bound(i)) <= float_tolerance * bound(i));
}

TEST(ElasticGravity, ModelGradientBoundHoldsEverywhere) {
  check_gradient_bound<planar2r>();
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
  check_gradient_bound<ur5>();
#endif
}

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(ElasticGravity, MotorReferenceIsOnTheEquilibriumSet) {
  using V = ur5::Vector<double>;
  momenta::ElasticGravity<ur5, double> gravity(momenta::ElasticGravity<ur5, double>::Params::uniform(5000.0));
  const V q_d = test_pose<ur5>();
  V theta_d = V::Zero(), g = V::Zero();
  FaultWord faults;
  CHECK(gravity.motor_reference(q_d, theta_d, faults) == Status::kOk);
  ur5::gravity_torque(q_d, g);
  CHECK((5000.0 * (theta_d - q_d) - g).cwiseAbs().maxCoeff() < 1e-12 * (1 + g.cwiseAbs().maxCoeff()));
}

TEST(ElasticGravity, ContractionConditionAndBadParametersAreChecked) {
  FaultWord faults;
  momenta::ElasticGravity<ur5, double> gravity;
  CHECK(gravity.set_params(momenta::ElasticGravity<ur5, double>::Params::uniform(20.0), &faults) ==
        Status::kIllConditioned);  // K far below ‖∂g/∂q‖: not a contraction
  CHECK(faults.has(momenta::fault::kIllConditioned));
  ur5::Vector<double> q_bar = ur5::Vector<double>::Zero(), g_bar = ur5::Vector<double>::Zero();
  faults.raw = 0;
  CHECK(gravity.link_position_and_gravity(ur5::Vector<double>::Zero(), q_bar, g_bar, faults) == Status::kIllConditioned);
  CHECK(faults.has(momenta::fault::kIllConditioned));
  // θ_d = q_d + K⁻¹ g(q_d) is exact (no iteration, header): it needs K > 0 only, so the failed
  // contraction condition does not stop it. Checked on the equilibrium set K(θ_d − q_d) = g(q_d).
  {
    const ur5::Vector<double> q_d = test_pose<ur5>();
    ur5::Vector<double> theta_d = ur5::Vector<double>::Zero(), g = ur5::Vector<double>::Zero();
    faults.raw = 0;
    CHECK(gravity.motor_reference(q_d, theta_d, faults) == Status::kOk);
    CHECK(faults.raw == 0u);
    ur5::gravity_torque(q_d, g);
    CHECK((20.0 * (theta_d - q_d) - g).cwiseAbs().maxCoeff() < 1e-12 * (1 + g.cwiseAbs().maxCoeff()));
  }
  faults.raw = 0;
  CHECK(gravity.set_params(momenta::ElasticGravity<ur5, double>::Params::uniform(-1.0), &faults) ==
        Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  faults.raw = 0;
  CHECK(gravity.set_params(momenta::ElasticGravity<ur5, double>::Params::uniform(1e4, 0), &faults) ==
        Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  faults.raw = 0;
  CHECK(gravity.set_params(momenta::ElasticGravity<ur5, double>::Params::from_model(), &faults) ==
        Status::kInvalidParameter);  // the shipped ur5 is rigid (stiffness 0)
  CHECK(gravity.set_params(momenta::ElasticGravity<ur5, double>::Params::uniform(1e4)) == Status::kOk);
  faults.raw = 0;
  ur5::Vector<double> theta = ur5::Vector<double>::Zero();
  theta(1) = std::nan("");
  CHECK(gravity.gravity_bar(theta, g_bar, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kNonFiniteInput));
}
#endif

// ---- rigid strategies ----------------------------------------------------------------

TEST_GROUP(Strategies){};

template <class S>
void check_reflex_law() {
  using V = ur5::Vector<S>;
  const V q = test_pose<ur5>().template cast<S>();
  const V r = V::LinSpaced(static_cast<S>(-2), static_cast<S>(3));
  const V K_R = V::LinSpaced(static_cast<S>(0.5), static_cast<S>(2));
  Command<ur5, S> out;
  FaultWord faults;
  {
    momenta_test::NoHeapScope no_heap;
    CHECK((momenta::reaction::reflex<ur5, S>(q, r, K_R, out, faults) == Status::kOk));
  }
  ur5::Vector<double> g = ur5::Vector<double>::Zero();
  using VD = ur5::Vector<double>;
  ur5::inverse_dynamics(VD(q.template cast<double>()), VD(VD::Zero()), VD(VD::Zero()), g);
  const ur5::Vector<double> expected = K_R.template cast<double>().cwiseProduct(r.template cast<double>()) + g;
  CHECK((out.value.template cast<double>() - expected).cwiseAbs().maxCoeff() <
        (std::is_same<S, double>::value ? 1e-12 : 1e-4) * (1 + expected.cwiseAbs().maxCoeff()));
  CHECK((out.kind == Command<ur5, S>::kTorque));
  CHECK_FALSE(faults.any());
}

TEST(Strategies, ReflexIsGainTimesResidualPlusGravity) {
  check_reflex_law<double>();
  check_reflex_law<float>();
}

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(Strategies, ZeroGravityKeepsRestAndConvertsPushWorkIntoKineticEnergy) {
  using V = ur5::Vector<double>;
  const V q0 = test_pose<ur5>();
  momenta_test::RigidArmSim<ur5> sim(q0, V::Zero());
  FaultWord faults;
  Command<ur5, double> out;
  for (int k = 0; k < 2000; ++k) {
    CHECK((momenta::reaction::zero_gravity<ur5, double>(sim.q(), out, faults) == Status::kOk));
    sim.step(kT, out.value);
  }
  CHECK((sim.q() - q0).cwiseAbs().maxCoeff() < 1e-12);
  // Push at the tip for 0.2 s; work = ∫ q̇ᵀτ_ext dt must equal the kinetic energy.
  const Eigen::Vector3d tip(ur5::kTipOffset.p[0], ur5::kTipOffset.p[1], ur5::kTipOffset.p[2]);
  const Eigen::Vector3d force(0.0, 15.0, 5.0);
  double work = 0.0, hold_work = 0.0;
  // Gravity for the sample-and-hold estimate from RNEA, not from gravity_torque (which the
  // strategy uses): an independent path in the model.
  auto gravity = [](const V& q) {
    V g = V::Zero();
    ur5::inverse_dynamics(q, V(V::Zero()), V(V::Zero()), g);
    return g;
  };
  const double T = kT / 10;  // control and work at 10 kHz
  for (int k = 0; k < 400; ++k) {
    const bool pushing = k < 200;
    auto ext = [&](double, const V& q, const V&) {
      return pushing ? V(momenta_test::RigidArmSim<ur5>::joint_torque_of_force(ur5::kTipBody, tip, force, q))
                     : V(V::Zero());
    };
    for (int sub = 0; sub < 10; ++sub) {
      CHECK((momenta::reaction::zero_gravity<ur5, double>(sim.q(), out, faults) == Status::kOk));
      const V q_before = sim.q(), qd_before = sim.qd(), tau_before = ext(0.0, sim.q(), sim.qd());
      sim.step(T, out.value, ext);
      const V tau_after = ext(0.0, sim.q(), sim.qd());
      work += 0.5 * T * (qd_before.dot(tau_before) + sim.qd().dot(tau_after));
      // The torque g(q_k) is held while g(q(t)) moves on: over the sample it does the work
      // ∫ q̇ᵀ(g(q_k) − g(q(t))) dt = −T/2 q̇ᵀ(g(q_{k+1}) − g(q_k)) + O(T³), the ZOH's, not the
      // strategy's (0.16 % of the push's work at 1 kHz).
      hold_work -= 0.5 * T * (0.5 * (qd_before + sim.qd())).dot(gravity(sim.q()) - gravity(q_before));
    }
  }
  CHECK((sim.q() - q0).cwiseAbs().maxCoeff() > 1e-2);  // it moved
  const double kinetic = ur5::kinetic_energy(sim.q(), sim.qd());
  CHECK(work > 0.1);
  CHECK(std::fabs(hold_work) < 1e-3 * work);  // the sampling term is a correction, not the result
  // Gravity cancelled: T gains only the push's work and the (predicted) sampling term.
  DOUBLES_EQUAL(work + hold_work, kinetic, 2e-6 * work);
  CHECK_FALSE(faults.any());
}

TEST(Strategies, StopHoldReturnsToTheFrozenPosition) {
  using V = ur5::Vector<double>;
  const V q0 = test_pose<ur5>();
  momenta_test::RigidArmSim<ur5> sim(q0, V::Constant(0.3));
  // High hold gains per joint from the mass-matrix diagonal (ω = 40 rad/s, ζ = 0.7): the ur5's
  // wrist inertia is ~1e-3 kg m², uniform gains would be unstable at 1 kHz.
  ur5::Matrix<double> M;
  ur5::mass_matrix(q0, M);
  auto hold_gains = momenta::JointGains<ur5, double>::uniform(1.0, 1.0);
  for (int j = 0; j < ur5::kDof; ++j) {
    hold_gains.kp(j) = 1600.0 * M(j, j);
    hold_gains.kd(j) = 56.0 * M(j, j);
  }
  hold_gains.torque_limit_Nm = V::Constant(1e6);
  momenta::StopHold<ur5, double> hold(hold_gains);
  FaultWord faults;
  Command<ur5, double> out;
  CHECK(hold.compute_torque(q0, V::Zero(), out, faults) == Status::kNotInitialised);  // before engage
  CHECK(faults.has(momenta::fault::kNotInitialised));
  faults.raw = 0;
  CHECK(hold.engage(sim.q(), faults) == Status::kOk);
  double peak = 0.0;
  for (int k = 0; k < 3000; ++k) {
    CHECK(hold.compute_torque(sim.q(), sim.qd(), out, faults) == Status::kOk);
    sim.step(kT, out.value);
    peak = std::fmax(peak, (sim.q() - q0).cwiseAbs().maxCoeff());
  }
  CHECK(peak > 1e-3);                                   // it did overshoot the freeze point
  CHECK((sim.q() - q0).cwiseAbs().maxCoeff() < 1e-7);  // and came back to it
  CHECK(hold.compute_reference(out, faults) == Status::kOk);
  CHECK((out.kind == Command<ur5, double>::kPositionReference));
  CHECK(out.value == q0);
  CHECK_FALSE(faults.any());
}
#endif

// ---- elastic strategies --------------------------------------------------------------

momenta::ElasticReaction<planar2r, double>::Params elastic_params(double K) {
  using V = planar2r::Vector<double>;
  momenta::ElasticReaction<planar2r, double>::Params p;
  p.gravity = momenta::ElasticGravity<planar2r, double>::Params::uniform(K, 16);
  p.kd = V::Constant(5.0);
  p.kp_admittance = V::Constant(200.0);
  p.reflex_gain = V::Constant(0.5);
  p.admittance_gain = V::Constant(0.05);
  p.kp_torque = V::Zero();
  p.kd_torque = V::Zero();
  p.torque_limit_Nm = V::Constant(1e6);
  return p;
}

// Strategy 2: at an equilibrium (θ, q̄(θ)) ∈ Ω the floating torque keeps the arm at rest
// (ḡ(θ) = g(q) on Ω: the quasi-static cancellation is exact at rest only; in motion see
// tests/sil_plant/test_exact_gravity.cpp); pushed, it floats to a new rest and stays there.
TEST(Strategies, FloatingHoldsTheEquilibriumAndFloatsAfterAPush) {
  using V = planar2r::Vector<double>;
  const double K = 2000.0;
  momenta::ElasticReaction<planar2r, double> reaction;
  FaultWord faults;
  CHECK(reaction.set_params(elastic_params(K), &faults) == Status::kOk);
  momenta_test::ElasticPlant<planar2r> plant;
  plant.K = V::Constant(K);
  plant.B = V::Constant(0.2);
  plant.theta = test_pose<planar2r>();
  V g_bar = V::Zero();
  CHECK(reaction.gravity().link_position_and_gravity(plant.theta, plant.q, g_bar, faults) == Status::kOk);
  momenta::ElasticJointState<planar2r, double> x;
  Command<planar2r, double> out;
  auto run = [&](int steps, const V& tau_ext) {
    for (int k = 0; k < steps; ++k) {
      x.theta = plant.theta;
      x.theta_dot = plant.theta_dot;
      x.tau_J = plant.joint_torque();
      {
        momenta_test::NoHeapScope no_heap;
        CHECK(reaction.compute(Strategy::kFloating, x, kT, out, faults) == Status::kOk);
      }
      for (int sub = 0; sub < 4; ++sub) plant.step(kT / 4, out.value, tau_ext);
    }
  };
  const V q_start = plant.q;
  run(2000, V::Zero());
  CHECK((plant.q - q_start).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((out.kind == Command<planar2r, double>::kMotorTorque));
  run(300, V(2.0, -1.0));   // push
  run(8000, V::Zero());     // let it come to rest
  CHECK((plant.q - q_start).cwiseAbs().maxCoeff() > 1e-2);  // did not spring back
  CHECK(plant.qd.cwiseAbs().maxCoeff() < 1e-4);
  CHECK_FALSE(faults.any());
}

TEST(Strategies, ReflexTorqueAndAdmittanceUseTheElasticResidual) {
  using V = planar2r::Vector<double>;
  momenta::ElasticReaction<planar2r, double> reaction(elastic_params(2000.0));
  momenta::ElasticJointState<planar2r, double> x;
  x.theta = test_pose<planar2r>();
  x.residual_EJ = V(4.0, -2.0);
  FaultWord faults;
  Command<planar2r, double> out;
  V g_bar = V::Zero();
  CHECK(reaction.gravity().gravity_bar(x.theta, g_bar, faults) == Status::kOk);
  CHECK(reaction.compute(Strategy::kReflexTorque, x, kT, out, faults) == Status::kOk);
  CHECK((reaction.desired_joint_torque() - (0.5 * x.residual_EJ + g_bar)).cwiseAbs().maxCoeff() < 1e-14);
  // K_P = 0, θ̇ = 0, K_Pτ = K_Dτ = 0: τ_m = τ_J,d.
  CHECK((out.value - reaction.desired_joint_torque()).cwiseAbs().maxCoeff() < 1e-14);
  reaction.start_admittance(x.theta);
  for (int k = 0; k < 100; ++k) CHECK(reaction.compute(Strategy::kAdmittance, x, kT, out, faults) == Status::kOk);
  // θ_d = θ0 + ∫ K_R,θ r_EJ dt.
  CHECK((reaction.admittance_reference() - (x.theta + 100 * kT * 0.05 * x.residual_EJ)).cwiseAbs().maxCoeff() < 1e-13);
  CHECK((reaction.desired_joint_torque() - g_bar).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(reaction.compute(Strategy::kReflex, x, kT, out, faults) == Status::kInvalidParameter);  // not elastic
  CHECK(faults.has(momenta::fault::kBadThreshold));
}

// ---- time scaling --------------------------------------------------------------------

TEST_GROUP(TimeScaling){};

TEST(TimeScaling, SlowStopReverseRepriseWithBoundedAcceleration) {
  momenta::TimeScaling<double>::Params p;
  p.max_acceleration_per_s = 2.0;
  p.slow_ratio = 0.4;
  p.reverse_ratio = 0.5;
  p.s_end = 10.0;
  momenta::TimeScaling<double> ts(p);
  FaultWord faults;
  ts.reset();
  double max_sdd = 0.0, previous_sd = ts.s_dot();
  auto run = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      CHECK(ts.step(kT, faults) == Status::kOk);
      max_sdd = std::fmax(max_sdd, std::fabs(ts.s_ddot()));
      // The reported s̈ is the actual change of ṡ.
      DOUBLES_EQUAL(ts.s_ddot(), (ts.s_dot() - previous_sd) / kT, 1e-9);
      previous_sd = ts.s_dot();
    }
  };
  run(1000);
  DOUBLES_EQUAL(1.0, ts.s(), 1e-12);  // nominal: s = t
  ts.slow();
  run(1000);
  DOUBLES_EQUAL(0.4, ts.s_dot(), 1e-12);  // 0.6 change at 2/s takes 0.3 s
  ts.stop();
  // from 0.4 at 2/s: 200 samples
  run(199);
  CHECK(ts.s_dot() > 0.0);
  run(1);
  CHECK(ts.stopped());
  const double s_stop = ts.s();
  run(500);
  DOUBLES_EQUAL(s_stop, ts.s(), 0.0);  // stopped means stopped
  ts.reverse();
  run(1000);
  DOUBLES_EQUAL(-0.5, ts.s_dot(), 1e-12);
  CHECK(ts.s() < s_stop);  // going back along the path
  ts.reprise();
  CHECK(ts.mode() == momenta::TimeScalingMode::kReprise);
  run(1000);  // −0.5 → 1 takes 0.75 s
  DOUBLES_EQUAL(1.0, ts.s_dot(), 1e-12);
  CHECK(ts.mode() == momenta::TimeScalingMode::kNominal);
  CHECK(max_sdd <= 2.0 + 1e-12);
  CHECK(max_sdd >= 2.0 - 1e-12);
  CHECK_FALSE(faults.any());
}

// Reversing retraces the same geometric path: the reference at each s on the way back is
// the one of the way forward (path unchanged), and it ends at rest at the start.
TEST(TimeScaling, ReverseReturnsToTheStartAlongThePath) {
  using V = planar2r::Vector<double>;
  momenta::JointQuintic<planar2r, double> path;
  FaultWord faults;
  CHECK(path.set(V(0.0, 0.0), V(1.0, -0.5), 2.0, &faults) == Status::kOk);
  momenta::TimeScaling<double>::Params p;
  p.s_end = path.s_end();
  p.reverse_ratio = 1.0;
  momenta::TimeScaling<double> ts(p);
  ts.reset();
  for (int k = 0; k < 800; ++k) CHECK(ts.step(kT, faults) == Status::kOk);
  ts.reverse();
  momenta::JointQuintic<planar2r, double>::Sample sample;
  for (int k = 0; k < 3000; ++k) {
    CHECK(ts.step(kT, faults) == Status::kOk);
    CHECK(path.evaluate(ts.s(), sample, faults) == Status::kOk);
    // On the straight joint-space segment from (0,0) to (1,−0.5): q2 = −q1/2.
    DOUBLES_EQUAL(-0.5 * sample.position(0), sample.position(1), 1e-14);
  }
  CHECK(ts.at_start());
  CHECK(sample.position.cwiseAbs().maxCoeff() < 1e-14);
  V qd_d = V::Zero(), qdd_d = V::Zero();
  momenta::scale_in_time(sample, ts.s_dot(), ts.s_ddot(), qd_d, qdd_d);
  CHECK(qd_d.cwiseAbs().maxCoeff() < 1e-14);  // at rest at the start
}

TEST(TimeScaling, BadParametersAndSampleTimeAreRejected) {
  momenta::TimeScaling<double>::Params p;
  p.max_acceleration_per_s = 0.0;
  FaultWord faults;
  momenta::TimeScaling<double> ts;
  CHECK(ts.set_params(p, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  CHECK(ts.step(kT, faults) == Status::kInvalidParameter);
  p.max_acceleration_per_s = 1.0;
  p.slow_ratio = 1.5;
  faults.raw = 0;
  CHECK(ts.set_params(p, &faults) == Status::kInvalidParameter);
  p.slow_ratio = 0.5;
  CHECK(ts.set_params(p, &faults) == Status::kOk);
  faults.raw = 0;
  const double s_before = ts.s();
  CHECK(ts.step(-1.0, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kBadSampleTime));
  CHECK(ts.s() == s_before);
}

#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
// ---- reaction manager ----------------------------------------------------------------

using Manager = momenta::ReactionManager<ur5, double>;

Manager::Params manager_params() {
  using V = ur5::Vector<double>;
  Manager::Params p;
  p.portfolio.by_severity = {{Strategy::kNone, Strategy::kTimeScaling, Strategy::kReflex, Strategy::kStopHold,
                              Strategy::kStopBrake}};
  p.reflex_gain = V::Constant(0.8);
  p.hold_gains = momenta::JointGains<ur5, double>::uniform(2000.0, 100.0);
  p.collaboration_damping = V::Constant(0.5);
  p.collaboration_quiet_residual_Nm = 1.0;
  p.collaboration_quiet_time_s = 0.5;
  p.time_scaling_quiet_time_s = 0.2;
  p.time_scaling.s_end = 100.0;
  return p;
}

Manager::Inputs nominal_inputs() {
  Manager::Inputs in;
  in.q = test_pose<ur5>();
  in.nominal.kind = Command<ur5, double>::kTorque;
  in.nominal.value = ur5::Vector<double>::Constant(1.25);
  in.residual_Nm = ur5::Vector<double>::LinSpaced(-1.5, 2.5);
  return in;
}

TEST_GROUP(ReactionManager){};

TEST(ReactionManager, PortfolioMapsSeverityAndIntentionalContact) {
  momenta::Portfolio portfolio;
  CHECK(portfolio.select(0, false) == Strategy::kNone);
  CHECK(portfolio.select(1, false) == Strategy::kTimeScaling);
  CHECK(portfolio.select(2, false) == Strategy::kReflex);
  CHECK(portfolio.select(4, false) == Strategy::kStopBrake);
  CHECK(portfolio.select(9, false) == Strategy::kStopBrake);
  CHECK(portfolio.select(2, true) == Strategy::kCollaboration);
  // Every severity through the manager, each a fresh event.
  for (int severity = 1; severity <= 4; ++severity) {
    Manager manager;
    FaultWord faults;
    CHECK(manager.set_params(manager_params(), &faults) == Status::kOk);
    Manager::Inputs in = nominal_inputs();
    in.detected = true;
    in.severity = severity;
    in.isolated_link = 3;
    Command<ur5, double> out;
    for (int k = 0; k < 3; ++k) {  // latch + two cycles of the strategy, no heap
      momenta_test::NoHeapScope no_heap;
      CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
    }
    CHECK(manager.state().strategy == manager_params().portfolio.by_severity[static_cast<std::size_t>(severity)]);
    LONGS_EQUAL(3, manager.state().isolated_link);
    CHECK_FALSE(faults.any());
  }
  CHECK(std::strcmp("task_preserving", momenta::to_string(Strategy::kTaskPreserving)) == 0);
}

TEST(ReactionManager, LatchesEscalatesAndHoldsUntilAcknowledged) {
  Manager manager(manager_params());
  FaultWord faults;
  Manager::Inputs in = nominal_inputs();
  Command<ur5, double> out;
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK((out.kind == Command<ur5, double>::kTorque));
  CHECK(out.value == in.nominal.value);  // no detection: nominal passes
  in.detected = true;
  in.severity = 2;
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kReflex);
  Command<ur5, double> reflex;
  CHECK((momenta::reaction::reflex<ur5, double>(in.q, in.residual_Nm, manager.params().reflex_gain, reflex, faults) ==
        Status::kOk));
  CHECK(out.value == reflex.value);
  in.detected = false;
  in.severity = 0;
  for (int k = 0; k < 2000; ++k) CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kReflex);  // latched
  in.detected = true;
  in.severity = 1;  // lower: no change
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kReflex);
  in.severity = 4;  // higher: escalate
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kStopBrake);
  CHECK((out.kind == Command<ur5, double>::kBrake));
  LONGS_EQUAL(2, manager.state().event_count);
  manager.acknowledge();
  in.detected = false;
  in.severity = 0;
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kNone);
  CHECK(out.value == in.nominal.value);
  CHECK_FALSE(faults.any());
}

TEST(ReactionManager, TimeScalingStopsThePathAndReprisesAfterQuietTime) {
  Manager manager(manager_params());
  FaultWord faults;
  Manager::Inputs in = nominal_inputs();
  Command<ur5, double> out;
  manager.time_scaling().reset();
  for (int k = 0; k < 100; ++k) CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  in.detected = true;
  in.severity = 1;
  for (int k = 0; k < 700; ++k) CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kTimeScaling);
  CHECK(manager.time_scaling().stopped());  // 1 → 0 at 2/s: 0.5 s
  CHECK(out.value == in.nominal.value);     // the nominal command, on the stopped path
  in.detected = false;
  in.severity = 0;
  for (int k = 0; k < 199; ++k) CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kTimeScaling);
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);  // 0.2 s quiet
  CHECK(manager.state().strategy == Strategy::kNone);
  CHECK_FALSE(manager.state().latched);
  for (int k = 0; k < 600; ++k) CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  DOUBLES_EQUAL(1.0, manager.time_scaling().s_dot(), 1e-12);  // resumed
  CHECK_FALSE(faults.any());
}

TEST(ReactionManager, CollaborationEndsAfterQuietTimeIntoAHold) {
  Manager manager(manager_params());
  FaultWord faults;
  Manager::Inputs in = nominal_inputs();
  Command<ur5, double> out;
  in.detected = true;
  in.severity = 2;
  in.intentional_contact = true;
  in.residual_Nm = ur5::Vector<double>::Constant(5.0);
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kCollaboration);
  Command<ur5, double> expected;
  CHECK((momenta::reaction::collaboration<ur5, double>(in.q, in.qd, manager.params().collaboration_damping, expected,
                                                      faults) == Status::kOk));
  CHECK(out.value == expected.value);
  // the human guides the arm somewhere else, then lets go
  in.q = test_pose<ur5>(0.1);
  in.residual_Nm = ur5::Vector<double>::Constant(0.2);
  in.detected = false;
  in.severity = 0;
  for (int k = 0; k < 499; ++k) CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kCollaboration);
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kStopHold);
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  // holding where it was left: the hold torque there is g(q)
  ur5::Vector<double> g = ur5::Vector<double>::Zero();
  ur5::gravity_torque(in.q, g);
  CHECK((out.value - g).cwiseAbs().maxCoeff() < 1e-12);
  CHECK_FALSE(faults.any());
}

TEST(ReactionManager, BadParametersAndInputsGiveBrakeAndFaultBits) {
  FaultWord faults;
  Manager::Params p = manager_params();
  p.portfolio.by_severity[2] = Strategy::kFloating;  // elastic strategy on a rigid arm
  Manager manager;
  CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadThreshold));
  Command<ur5, double> out;
  out.kind = Command<ur5, double>::kTorque;
  faults.raw = 0;
  CHECK(manager.compute(nominal_inputs(), kT, out, faults) == Status::kInvalidParameter);
  CHECK((out.kind == Command<ur5, double>::kBrake));
  p = manager_params();
  p.position_controlled = true;  // closed architecture cannot do a torque reflex
  faults.raw = 0;
  CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadThreshold));
  p = manager_params();
  p.reflex_gain(0) = 0.0;
  faults.raw = 0;
  CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  CHECK(manager.set_params(manager_params()) == Status::kOk);
  Manager::Inputs in = nominal_inputs();
  in.qd(2) = std::nan("");
  faults.raw = 0;
  out.kind = Command<ur5, double>::kTorque;
  CHECK(manager.compute(in, kT, out, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kNonFiniteInput));
  CHECK((out.kind == Command<ur5, double>::kBrake));
  faults.raw = 0;
  CHECK(manager.compute(nominal_inputs(), 0.0, out, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kBadSampleTime));
}

TEST(ReactionManager, ClosedArchitectureHoldsTheFrozenReference) {
  Manager::Params p = manager_params();
  p.position_controlled = true;
  p.portfolio.by_severity = {{Strategy::kNone, Strategy::kTimeScaling, Strategy::kStopHold, Strategy::kStopHold,
                              Strategy::kStopBrake}};
  p.portfolio.intentional_contact = Strategy::kStopHold;  // no manual guidance without torque control
  Manager manager;
  FaultWord faults;
  CHECK(manager.set_params(p, &faults) == Status::kOk);
  Manager::Inputs in = nominal_inputs();
  in.nominal.kind = Command<ur5, double>::kPositionReference;
  in.nominal.value = in.q;
  in.detected = true;
  in.severity = 2;
  Command<ur5, double> out;
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK((out.kind == Command<ur5, double>::kPositionReference));
  CHECK(out.value == test_pose<ur5>());
  in.q = test_pose<ur5>(0.01);  // drifts: the reference stays frozen
  in.nominal.value = test_pose<ur5>(0.05);
  CHECK(manager.compute(in, kT, out, faults) == Status::kOk);
  CHECK(out.value == test_pose<ur5>());
  CHECK_FALSE(faults.any());
}
#endif

}  // namespace
