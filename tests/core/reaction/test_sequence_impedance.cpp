// reaction/strategy_sequence.h (sequences of strategies, seed "sequence of strategies (e.g.,
// 4 + 2)") and reaction/impedance_reaction.h (seed "based on impedance control"), alone and
// through the ReactionManager, on planar2r (2R: fast to build, every law has its full form).
//
// Tolerances (why):
//  - a phase's law is compared with the law evaluated independently (g from RNEA, not from
//    gravity_torque; ḡ from a second ElasticGravity): round-off only, 1e-12 of |τ|.
//  - transitions: the phase time is a sum of dt's, so a phase ends at its nominal time or one
//    sample later (floating-point sum of 0.001's): [T_phase, T_phase + dt].
//  - impedance, static deflection: at rest (1) gives K_d (q − q_r) = τ_K exactly; after 20
//    closed-loop time constants (ζ >= 1 with these gains, slowest pole ~ K/D = 8/s) the
//    remaining velocity is below 1e-6 rad/s, the deflection error below 1e-8 rad.
//  - impedance, inertia shaping: with r = τ_K the closed loop IS (1), so the forward dynamics
//    of the generated model under τ + τ_K satisfy (1) to round-off: 1e-9 of |τ_K|.
#include <Eigen/Dense>

#include <momenta/control/elastic_gravity.h>
#include <momenta/reaction/impedance_reaction.h>
#include <momenta/reaction/reaction_manager.h>
#include <momenta/reaction/strategy_sequence.h>
#include <momenta/robots/planar2r.h>

#include <cmath>
#include <cstring>

#include "elastic_plant.h"
#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

using momenta::Command;
using momenta::FaultWord;
using momenta::Status;
using momenta::Strategy;
using momenta::robots::planar2r;

namespace {

constexpr double kDt = 1e-3;
using V = planar2r::Vector<double>;
using Manager = momenta::ReactionManager<planar2r, double>;
using Sequence = momenta::StrategySequence<double>;

V gravity_rnea(const V& q) {  // independent of gravity_torque (which the strategies use)
  V g = V::Zero();
  planar2r::inverse_dynamics(q, V(V::Zero()), V(V::Zero()), g);
  return g;
}

// ---- sequences ------------------------------------------------------------------------

TEST_GROUP(StrategySequence){};

TEST(StrategySequence, LectureNumbersMapToTheStrategies) {
  Strategy s = Strategy::kNone;
  CHECK(momenta::lecture_strategy(2, true, s) && s == Strategy::kFloating);
  CHECK(momenta::lecture_strategy(3, true, s) && s == Strategy::kReflexTorque);
  CHECK(momenta::lecture_strategy(4, true, s) && s == Strategy::kAdmittance);
  CHECK(momenta::lecture_strategy(2, false, s) && s == Strategy::kZeroGravity);
  CHECK(momenta::lecture_strategy(3, false, s) && s == Strategy::kReflex);
  CHECK(momenta::lecture_strategy(1, false, s) && s == Strategy::kStopHold);
  CHECK_FALSE(momenta::lecture_strategy(4, false, s));  // admittance needs a motor side
  CHECK_FALSE(momenta::lecture_strategy(5, true, s));
  CHECK_FALSE(momenta::lecture_strategy(-1, true, s));
}

Manager::Params rigid_sequence_params() {
  Manager::Params p;
  p.portfolio.by_severity = {{Strategy::kNone, Strategy::kReflex, Strategy::kReflex, Strategy::kReflex,
                              Strategy::kStopBrake}};
  p.portfolio.intentional_contact = Strategy::kNone;  // no collaboration parameters here
  p.reflex_gain = V(0.8, 1.5);
  p.hold_gains = momenta::JointGains<planar2r, double>::uniform(500.0, 40.0);
  Sequence& s = p.sequence;
  s.count = 3;
  s.phases[0] = {Strategy::kReflex, momenta::SequenceTransition::kAfterTime, 0.1, 0.0, 0.0};
  s.phases[1] = {Strategy::kZeroGravity, momenta::SequenceTransition::kResidualBelow, 0.0, 1.0, 0.05};
  s.phases[2] = {Strategy::kStopHold, momenta::SequenceTransition::kAfterTime, 0.0, 0.0, 0.0};
  return p;
}

// 3 (reflex) for 0.1 s, then 2 (zero gravity) until ‖r‖∞ < 1 Nm for 0.05 s, then 1 (hold):
// every cycle's torque is the law of the phase the sequence is in, the phases come in order
// at their transition times. Swapping two phases, or a law, changes the torque and fails.
TEST(StrategySequence, RunsInOrderAndEachPhaseOutputsItsLaw) {
  Manager manager;
  FaultWord faults;
  const Manager::Params p = rigid_sequence_params();
  CHECK(manager.set_params(p, &faults) == Status::kOk);
  Manager::Inputs in;
  in.nominal.kind = Command<planar2r, double>::kTorque;
  in.nominal.value = V(3.0, -2.0);
  in.q = V(0.3, -0.7);
  const V r0(6.0, -4.0);
  Command<planar2r, double> out;
  int k_zero_gravity = -1, k_hold = -1, k_below = -1;
  V q_hold = V::Zero();
  for (int k = 0; k < 800; ++k) {
    const double t = k * kDt;
    in.q = V(0.3 + 0.1 * t, -0.7 + 0.05 * t);  // the arm moves (pushed away): laws depend on q
    in.qd = V(0.1, 0.05);
    // residual: the contact for 0.2 s, then the first-order decay of the residual (K_I = 25/s)
    in.residual_Nm = t < 0.2 ? r0 : V(r0 * std::exp(-25.0 * (t - 0.2)));
    in.detected = k < 3;  // a short detection latches; the sequence does not need it to go on
    in.severity = in.detected ? 2 : 0;
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);
    }
    CHECK(manager.state().latched);
    const Strategy now = manager.state().strategy;
    if (now == Strategy::kZeroGravity && k_zero_gravity < 0) k_zero_gravity = k;
    if (now == Strategy::kStopHold && k_hold < 0) {
      k_hold = k;
      q_hold = in.q;
    }
    if (k_below < 0 && in.residual_Nm.cwiseAbs().maxCoeff() < 1.0) k_below = k;
    const V g = gravity_rnea(in.q);
    V expected;
    if (now == Strategy::kReflex) {
      expected = p.reflex_gain.cwiseProduct(in.residual_Nm) + g;
      LONGS_EQUAL(0, manager.state().sequence_phase);
    } else if (now == Strategy::kZeroGravity) {
      expected = g;
      LONGS_EQUAL(1, manager.state().sequence_phase);
    } else {
      CHECK(now == Strategy::kStopHold);
      expected = p.hold_gains.kp.cwiseProduct(q_hold - in.q) - p.hold_gains.kd.cwiseProduct(in.qd) + g;
      LONGS_EQUAL(2, manager.state().sequence_phase);
    }
    CHECK((out.value - expected).cwiseAbs().maxCoeff() <= 1e-12 * (1.0 + expected.cwiseAbs().maxCoeff()));
  }
  // reflex from the latch (k = 0) for 0.1 s: zero gravity from k = 100 (or 101: the sum of dt's)
  CHECK(k_zero_gravity >= 100 && k_zero_gravity <= 101);
  // ‖r‖∞ = 6 e^{-25 (t - 0.2)} < 1 from t = 0.2 + ln 6 / 25 = 0.2717 s; then 0.05 s quiet
  CHECK(k_below == 272);
  CHECK(k_hold >= k_below + 49 && k_hold <= k_below + 51);
  LONGS_EQUAL(1, manager.state().event_count);  // one event, three phases
  manager.acknowledge();
  LONGS_EQUAL(-1, manager.state().sequence_phase);
  CHECK_FALSE(manager.state().latched);
  CHECK_FALSE(faults.any());
}

// A detection of another strategy does not start the sequence; an escalation leaves it.
TEST(StrategySequence, OnlyItsFirstStrategyStartsItAndEscalationLeavesIt) {
  Manager manager(rigid_sequence_params());
  FaultWord faults;
  Manager::Inputs in;
  in.nominal.kind = Command<planar2r, double>::kTorque;
  in.residual_Nm = V(5.0, 5.0);
  in.detected = true;
  in.severity = 4;  // stop_brake: not the sequence's first phase
  Command<planar2r, double> out;
  for (int k = 0; k < 200; ++k) CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kStopBrake);
  LONGS_EQUAL(-1, manager.state().sequence_phase);
  manager.acknowledge();
  in.severity = 2;
  CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);
  LONGS_EQUAL(0, manager.state().sequence_phase);
  in.severity = 4;  // escalation during the sequence
  CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kStopBrake);
  LONGS_EQUAL(-1, manager.state().sequence_phase);
  CHECK_FALSE(faults.any());
}

TEST(StrategySequence, BadSequencesAreRefused) {
  Manager manager;
  {
    Manager::Params p = rigid_sequence_params();
    p.sequence.phases[0].duration_s = 0.0;  // a phase that never ends (or ends at once)
    FaultWord faults;
    CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
    CHECK(faults.has(momenta::fault::kBadThreshold));
  }
  {
    Manager::Params p = rigid_sequence_params();
    p.sequence.phases[1].strategy = Strategy::kCollaboration;  // has its own release rule
    FaultWord faults;
    CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
  }
  {
    Manager::Params p = rigid_sequence_params();
    p.sequence.phases[0].strategy = Strategy::kZeroGravity;  // the portfolio never latches it
    FaultWord faults;
    CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
    CHECK(faults.has(momenta::fault::kBadThreshold));
  }
  {
    Manager::Params p = rigid_sequence_params();
    p.sequence.phases[1].strategy = Strategy::kFloating;  // elastic phase on a rigid arm
    FaultWord faults;
    CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
  }
  {
    Manager::Params p = rigid_sequence_params();
    p.sequence.count = 5;
    FaultWord faults;
    CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
  }
  {  // the refused manager brakes
    Manager::Params p = rigid_sequence_params();
    p.sequence.phases[1].residual_below_Nm = -1.0;
    FaultWord faults;
    CHECK(manager.set_params(p, &faults) == Status::kInvalidParameter);
    Manager::Inputs in;
    Command<planar2r, double> out;
    CHECK(manager.compute(in, kDt, out, faults) == Status::kInvalidParameter);
    CHECK((out.kind == Command<planar2r, double>::kBrake));
  }
}

// The seed's "4 + 2" on an elastic arm: admittance (θ̇_d = K_R,θ r_EJ) for 0.2 s, then
// floating (τ_J,d = ḡ(θ), K_P = 0: τ_m = ḡ(θ) − K_D θ̇ with K_Pτ = K_Dτ = 0).
TEST(StrategySequence, FourThenTwoOnAnElasticArm) {
  const double K = 2000.0;
  Manager::Params p;
  p.portfolio.by_severity = {{Strategy::kNone, Strategy::kAdmittance, Strategy::kAdmittance, Strategy::kAdmittance,
                              Strategy::kAdmittance}};
  p.portfolio.intentional_contact = Strategy::kNone;
  p.elastic_joints = true;
  p.elastic.gravity = momenta::ElasticGravity<planar2r, double>::Params::uniform(K, 16);
  p.elastic.kd = V::Constant(5.0);
  p.elastic.kp_admittance = V::Constant(200.0);
  p.elastic.reflex_gain = V::Constant(0.5);
  p.elastic.admittance_gain = V::Constant(0.05);
  p.elastic.torque_limit_Nm = V::Constant(1e6);
  Strategy four = Strategy::kNone, two = Strategy::kNone;
  CHECK(momenta::lecture_strategy(4, true, four));
  CHECK(momenta::lecture_strategy(2, true, two));
  p.sequence.count = 2;
  p.sequence.phases[0] = {four, momenta::SequenceTransition::kAfterTime, 0.2, 0.0, 0.0};
  p.sequence.phases[1] = {two, momenta::SequenceTransition::kAfterTime, 0.0, 0.0, 0.0};
  Manager manager;
  FaultWord faults;
  CHECK(manager.set_params(p, &faults) == Status::kOk);
  momenta::ElasticGravity<planar2r, double> gravity(p.elastic.gravity);  // independent ḡ(θ)
  momenta_test::ElasticPlant<planar2r> plant;
  plant.K = V::Constant(K);
  plant.B = V::Constant(0.2);
  plant.theta = V(0.4, -0.6);
  V g_bar = V::Zero();
  CHECK(gravity.link_position_and_gravity(plant.theta, plant.q, g_bar, faults) == Status::kOk);
  Manager::Inputs in;
  in.nominal.kind = Command<planar2r, double>::kMotorTorque;
  Command<planar2r, double> out;
  V theta_d = V::Zero();
  int k_floating = -1;
  for (int k = 0; k < 600; ++k) {
    const double t = k * kDt;
    const V tau_ext = t < 0.15 ? V(3.0, -1.5) : V(V::Zero());
    in.q = plant.q;
    in.elastic.theta = plant.theta;
    in.elastic.theta_dot = plant.theta_dot;
    in.elastic.tau_J = plant.joint_torque();
    in.elastic.residual_EJ = tau_ext;  // the ideal r_EJ (= τ_K, seed r_EJ' = K_I (τ_K − r_EJ), K_I → ∞)
    in.residual_Nm = tau_ext;
    in.detected = k == 0;
    in.severity = in.detected ? 2 : 0;
    if (k == 0) theta_d = plant.theta;
    CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);
    CHECK((out.kind == Command<planar2r, double>::kMotorTorque));
    CHECK(gravity.gravity_bar(plant.theta, g_bar, faults) == Status::kOk);
    if (manager.state().strategy == Strategy::kAdmittance) {
      // τ_m = K_P(θ_d − θ) + K_D(θ̇_d − θ̇) + ḡ(θ), θ_d += dt K_R,θ r_EJ
      const V theta_dot_d = p.elastic.admittance_gain.cwiseProduct(in.elastic.residual_EJ);
      theta_d += kDt * theta_dot_d;
      const V expected = p.elastic.kp_admittance.cwiseProduct(theta_d - plant.theta) +
                         p.elastic.kd.cwiseProduct(theta_dot_d - plant.theta_dot) + g_bar;
      CHECK((out.value - expected).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + expected.cwiseAbs().maxCoeff()));
    } else {
      CHECK(manager.state().strategy == Strategy::kFloating);
      if (k_floating < 0) k_floating = k;
      const V expected = g_bar - p.elastic.kd.cwiseProduct(plant.theta_dot);
      CHECK((out.value - expected).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + expected.cwiseAbs().maxCoeff()));
    }
    for (int sub = 0; sub < 4; ++sub) plant.step(kDt / 4, out.value, tau_ext);
  }
  CHECK(k_floating >= 200 && k_floating <= 201);
  // the admittance moved the motors along r_EJ (θ_d travelled K_R,θ r ∫dt = 0.05·(3, −1.5)·0.15)
  CHECK(std::fabs(theta_d(0) - 0.4 - 0.05 * 3.0 * 0.15) < 1e-9);
  CHECK_FALSE(faults.any());
}

// ---- impedance ------------------------------------------------------------------------

TEST_GROUP(ImpedanceReaction){};

momenta::ImpedanceReaction<planar2r, double>::Params impedance_params(bool shape_inertia) {
  momenta::ImpedanceReaction<planar2r, double>::Params p;
  p.stiffness = V(80.0, 40.0);
  p.damping = V(20.0, 10.0);
  p.inertia = shape_inertia ? V(0.2, 0.1) : V(V::Zero());
  p.retract_rad_per_Nm = V(0.01, 0.02);
  p.torque_limit_Nm = V::Constant(1e6);
  return p;
}

// Static deflection = K_d⁻¹ τ_K (law 2 and law 3 alike): a constant external torque on the
// simulated arm, the impedance holds it, the arm comes to rest at q_r + K_d⁻¹ τ_K.
TEST(ImpedanceReaction, SteadyStateDeflectionIsTorqueOverStiffness) {
  for (int shaped = 0; shaped < 2; ++shaped) {
    momenta::ImpedanceReaction<planar2r, double> impedance;
    FaultWord faults;
    CHECK(impedance.set_params(impedance_params(shaped == 1), &faults) == Status::kOk);
    const V q0(0.5, -0.9), r_det(2.0, -1.0);
    CHECK(impedance.engage(q0, r_det, faults) == Status::kOk);
    // retracted rest pose: q_r = q_det + ρ ⊙ r_det
    CHECK((impedance.rest_position() - V(0.5 + 0.02, -0.9 - 0.02)).cwiseAbs().maxCoeff() < 1e-15);
    momenta_test::RigidArmSim<planar2r> sim(q0, V::Zero());
    const V tau_ext(1.6, -0.8);
    Command<planar2r, double> out;
    for (int k = 0; k < 20000; ++k) {  // 20 s: > 20 time constants of the slowest pole
      {
        momenta_test::NoHeapScope no_heap;
        // law 3 gets the ideal residual r = τ_K (seed: r → τ_K for K_I → ∞)
        CHECK(impedance.compute(sim.q(), sim.qd(), tau_ext, out, faults) == Status::kOk);
      }
      for (int sub = 0; sub < 4; ++sub) sim.step(kDt / 4, out.value, [&](double, const V&, const V&) { return tau_ext; });
    }
    CHECK(sim.qd().cwiseAbs().maxCoeff() < 1e-6);
    const V deflection = sim.q() - impedance.rest_position();
    const V expected = tau_ext.cwiseQuotient(impedance.params().stiffness);  // (1) at rest
    CHECK((deflection - expected).cwiseAbs().maxCoeff() < 1e-8);
    CHECK(expected.cwiseAbs().minCoeff() > 1e-2);  // the deflection is large against the bound
    CHECK_FALSE(faults.any());
  }
}

// Law 3 with r = τ_K makes the closed loop exactly M_d q̈ + D_d q̇ + K_d (q − q_r) = τ_K: the
// model's forward dynamics under τ + τ_K satisfy it at any state.
TEST(ImpedanceReaction, InertiaShapingImposesTheDesiredImpedance) {
  momenta::ImpedanceReaction<planar2r, double> impedance(impedance_params(true));
  FaultWord faults;
  CHECK(impedance.engage(V(0.2, 0.4), V(1.0, 1.0), faults) == Status::kOk);
  const auto& p = impedance.params();
  for (int trial = 0; trial < 5; ++trial) {
    const V q(0.3 * trial - 0.5, 1.1 - 0.4 * trial), qd(0.7 - 0.3 * trial, 0.2 * trial - 0.4);
    const V tau_ext(2.0 - trial, 0.5 * trial - 1.0);
    Command<planar2r, double> out;
    CHECK(impedance.compute(q, qd, tau_ext, out, faults) == Status::kOk);
    V qdd = V::Zero();
    planar2r::forward_dynamics(q, qd, V(out.value + tau_ext), qdd);
    const V lhs = p.inertia.cwiseProduct(qdd) + p.damping.cwiseProduct(qd) +
                  p.stiffness.cwiseProduct(q - impedance.rest_position());
    CHECK((lhs - tau_ext).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + tau_ext.cwiseAbs().maxCoeff()));
    // without shaping the robot keeps its own inertia: the same state gives another q̈
    momenta::ImpedanceReaction<planar2r, double> plain(impedance_params(false));
    CHECK(plain.engage(V(0.2, 0.4), V(1.0, 1.0), faults) == Status::kOk);
    Command<planar2r, double> plain_out;
    CHECK(plain.compute(q, qd, tau_ext, plain_out, faults) == Status::kOk);
    const V expected_plain = gravity_rnea(q) + p.stiffness.cwiseProduct(plain.rest_position() - q) - p.damping.cwiseProduct(qd);
    CHECK((plain_out.value - expected_plain).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + expected_plain.cwiseAbs().maxCoeff()));
  }
  CHECK_FALSE(faults.any());
}

TEST(ImpedanceReaction, ThroughTheManagerAndBadInput) {
  Manager::Params mp;
  mp.portfolio.by_severity = {{Strategy::kNone, Strategy::kImpedance, Strategy::kImpedance, Strategy::kImpedance,
                               Strategy::kImpedance}};
  mp.portfolio.intentional_contact = Strategy::kNone;
  mp.impedance = impedance_params(false);
  Manager manager;
  FaultWord faults;
  CHECK(manager.set_params(mp, &faults) == Status::kOk);
  Manager::Inputs in;
  in.q = V(0.1, 0.2);
  in.residual_Nm = V(3.0, -2.0);
  in.detected = true;
  in.severity = 1;
  Command<planar2r, double> out;
  CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);
  CHECK(manager.state().strategy == Strategy::kImpedance);
  CHECK(std::strcmp("impedance", momenta::to_string(Strategy::kImpedance)) == 0);
  const V q_r = in.q + mp.impedance.retract_rad_per_Nm.cwiseProduct(in.residual_Nm);
  in.q = V(0.15, 0.1);
  in.detected = false;
  in.severity = 0;
  CHECK(manager.compute(in, kDt, out, faults) == Status::kOk);  // latched: rest pose kept from detection
  const V expected = gravity_rnea(in.q) + mp.impedance.stiffness.cwiseProduct(q_r - in.q);
  CHECK((out.value - expected).cwiseAbs().maxCoeff() < 1e-12 * (1.0 + expected.cwiseAbs().maxCoeff()));
  CHECK_FALSE(faults.any());

  // bad gains
  momenta::ImpedanceReaction<planar2r, double> bad;
  auto p = impedance_params(true);
  p.stiffness(1) = 0.0;
  CHECK(bad.set_params(p, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  p = impedance_params(true);
  p.inertia(1) = 0.0;  // half shaped: neither law
  faults.raw = 0;
  CHECK(bad.set_params(p, &faults) == Status::kInvalidParameter);
  // the manager refuses it too, and brakes
  mp.impedance = p;
  faults.raw = 0;
  CHECK(manager.set_params(mp, &faults) == Status::kInvalidParameter);
  CHECK(manager.compute(in, kDt, out, faults) == Status::kInvalidParameter);
  CHECK((out.kind == Command<planar2r, double>::kBrake));
  // not engaged, non-finite input
  momenta::ImpedanceReaction<planar2r, double> fresh(impedance_params(false));
  faults.raw = 0;
  CHECK(fresh.compute(in.q, in.qd, in.residual_Nm, out, faults) == Status::kNotInitialised);
  CHECK(faults.has(momenta::fault::kNotInitialised));
  V nan_q = in.q;
  nan_q(0) = std::nan("");
  CHECK(fresh.engage(nan_q, in.residual_Nm, faults) == Status::kInvalidInput);
  CHECK(fresh.engage(in.q, in.residual_Nm, faults) == Status::kOk);
  CHECK(fresh.compute(nan_q, in.qd, in.residual_Nm, out, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kNonFiniteInput));
  // a closed architecture cannot run it
  Manager::Params closed = mp;
  closed.impedance = impedance_params(false);
  closed.position_controlled = true;
  faults.raw = 0;
  CHECK(manager.set_params(closed, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadThreshold));
}

}  // namespace
