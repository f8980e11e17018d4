// control/joint_controllers.h, cartesian_impedance.h, null_space.h on the test RK4 plant
// (tests/support/rigid_arm_sim.h; controller at 1 kHz, torque held over the sample).
//
// What is checked and why the tolerances:
//  - PD + g regulation under gravity: the model's g cancels gravity exactly, so the arm must
//    settle AT q_d (Lyapunov, no integral term needed): |q − q_d| < 1e-7 rad after 8 s, and
//    the held torque equals g(q_d) from inverse dynamics (an independent path in the model).
//  - computed torque: ë + K_D ė + K_P e = 0; with K_P = 100, K_D = 25 the roots are −5 and
//    −20. Fitting log|e| over t ∈ [0.35, 1.1] s (the −20 mode is e^{−5} below by then) must
//    give −5 within 1 % on every joint while the arm TRACKS a quintic (so M, c, g all
//    matter). Controller at 10 kHz (measured at 1 kHz: 1.7 % off, the
//    ZOH's forced error): the delay shifts the roots by O(λT) = 0.2 %.
//  - elastic-joint PD on a test elastic plant: the link converges to q_d, the motor to
//    θ_d = q_d + K⁻¹g(q_d).
//  - Cartesian impedance: with a constant tip force F at rest, x − x_d = K_x⁻¹F (the
//    projection makes the posture torque invisible to the task: exact, J M⁻¹ N = 0); 1e-3
//    relative after settling.
//  - projection identity J M⁻¹ N τ = 0 to round-off (1e-12 relative double, 1e-3 float).
#include <Eigen/Dense>

#include <momenta/control/cartesian_impedance.h>
#include <momenta/control/joint_controllers.h>
#include <momenta/control/null_space.h>
#include <momenta/control/trajectory.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "../reaction/elastic_plant.h"
#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

using momenta::FaultWord;
using momenta::Status;
using momenta::robots::panda;
using momenta::robots::planar2r;
using momenta::robots::ur5;

namespace {

constexpr double kT = 1e-3;

template <class Robot>
typename Robot::template Vector<double> test_pose() {
  typename Robot::template Vector<double> q = Robot::template Vector<double>::Zero();
  for (int j = 0; j < Robot::kDof; ++j) q(j) = 0.4 - 0.25 * j + 0.05 * j * j;
  return q;
}

template <class Robot, class S>
momenta::JointGains<Robot, S> gains(double kp, double kd) {
  auto g = momenta::JointGains<Robot, S>::uniform(static_cast<S>(kp), static_cast<S>(kd));
  g.torque_limit_Nm = Robot::template Vector<S>::Constant(static_cast<S>(1e6));  // the pure law
  return g;
}

// Gains per joint from the mass-matrix diagonal at q (K_P = ω² M_jj, K_D = 2ζω M_jj): the
// ur5's wrist has ~1e-3 kg m², a uniform K_D of 40 would make the 1 kHz loop unstable.
template <class Robot, class S>
momenta::JointGains<Robot, S> inertia_scaled_gains(const typename Robot::template Vector<double>& q, double omega,
                                                   double zeta) {
  typename Robot::template Matrix<double> M;
  Robot::mass_matrix(q, M);
  auto g = gains<Robot, S>(1.0, 1.0);
  for (int j = 0; j < Robot::kDof; ++j) {
    g.kp(j) = static_cast<S>(omega * omega * M(j, j));
    g.kd(j) = static_cast<S>(2 * zeta * omega * M(j, j));
  }
  return g;
}

// PD + g: settles at q_d with no steady error under gravity; holds g(q_d).
template <class Robot, class S>
void check_pd_gravity_settles() {
  using V = typename Robot::template Vector<double>;
  using VS = typename Robot::template Vector<S>;
  const V q_d = test_pose<Robot>();
  momenta_test::RigidArmSim<Robot> sim(V(q_d + V::Constant(0.08)), V::Zero());
  momenta::JointPdGravity<Robot, S> pd(inertia_scaled_gains<Robot, S>(q_d, 15.0, 1.0));
  FaultWord faults;
  VS tau = VS::Zero();
  for (int k = 0; k < 8000; ++k) {
    {
      momenta_test::NoHeapScope no_heap;
      const Status status = pd.compute(sim.q().template cast<S>(), sim.qd().template cast<S>(), q_d.template cast<S>(), VS::Zero(), tau,
                                       faults);
      if (status != Status::kOk) std::printf("\nPD status %d faults %x\n", static_cast<int>(status), faults.raw);
      CHECK(status == Status::kOk);
    }
    sim.step(kT, tau.template cast<double>());
  }
  const double tol = std::is_same<S, double>::value ? 1e-7 : 2e-4;
  CHECK((sim.q() - q_d).cwiseAbs().maxCoeff() < tol);
  CHECK(sim.qd().cwiseAbs().maxCoeff() < tol);
  V g_ref = V::Zero();
  Robot::inverse_dynamics(q_d, V(V::Zero()), V(V::Zero()), g_ref);
  CHECK((tau.template cast<double>() - g_ref).cwiseAbs().maxCoeff() < (std::is_same<S, double>::value ? 1e-4 : 1e-1));
  CHECK_FALSE(faults.any());
}

TEST_GROUP(JointControllers){};

TEST(JointControllers, PdGravityHoldsPoseWithoutSteadyErrorDouble) {
  check_pd_gravity_settles<planar2r, double>();
  check_pd_gravity_settles<ur5, double>();
}
TEST(JointControllers, PdGravityHoldsPoseWithoutSteadyErrorFloat) {
  check_pd_gravity_settles<planar2r, float>();
  check_pd_gravity_settles<ur5, float>();
}

// Computed torque tracking a quintic: the error decays with the slow root of
// s² + K_D s + K_P (−5 for 100/25), fitted by least squares on log|e_j|.
template <class Robot, class S>
void check_computed_torque_decay_rate(double tolerance) {
  using V = typename Robot::template Vector<double>;
  using VS = typename Robot::template Vector<S>;
  const double kp = 100.0, kd = 25.0;
  const double slow_root = (-kd + std::sqrt(kd * kd - 4 * kp)) / 2;  // −5
  const V q0 = test_pose<Robot>(), q1 = V(q0 + V::Constant(0.6));
  momenta::JointQuintic<Robot, double> path;
  FaultWord faults;
  CHECK(path.set(q0, q1, 3.0, &faults) == Status::kOk);
  const V e0 = V::Constant(0.1);
  // 10 kHz here: the held torque lags the moving arm by T/2, a forced error ≈ (T/2) τ̇_ff /
  // (M K_P) (ġ, Ṁq̈_d, ...) that does not decay; at 10 kHz it is < 1 % of e(t) over the window.
  const double dt = 1e-4;
  momenta_test::RigidArmSim<Robot> sim(V(q0 - e0), V::Zero());
  momenta::ComputedTorque<Robot, S> ct(gains<Robot, S>(kp, kd));
  typename momenta::JointQuintic<Robot, double>::Sample ref;
  // Least squares of log|e_j(t)| = a + λ t over the window.
  double sum_t = 0, sum_tt = 0;
  V sum_y = V::Zero(), sum_ty = V::Zero();
  int n = 0;
  VS tau = VS::Zero();
  for (int k = 0; k < 11000; ++k) {
    const double t = k * dt;
    CHECK(path.evaluate(t, ref, faults) == Status::kOk);
    const V e = ref.position - sim.q();
    if (t >= 0.35) {
      for (int j = 0; j < Robot::kDof; ++j) {
        sum_y(j) += std::log(std::fabs(e(j)));
        sum_ty(j) += t * std::log(std::fabs(e(j)));
      }
      sum_t += t;
      sum_tt += t * t;
      ++n;
    }
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(ct.compute(sim.q().template cast<S>(), sim.qd().template cast<S>(), ref.position.template cast<S>(),
                       ref.d_ds.template cast<S>(), ref.d2_ds2.template cast<S>(), tau, faults) == Status::kOk);
    }
    sim.step(dt, tau.template cast<double>());
  }
  for (int j = 0; j < Robot::kDof; ++j) {
    const double rate = (n * sum_ty(j) - sum_t * sum_y(j)) / (n * sum_tt - sum_t * sum_t);
    if (!(std::fabs(rate - slow_root) < tolerance * std::fabs(slow_root)))
      std::printf("\n%s joint %d: fitted rate %.5f, expected %.5f\n", Robot::kName, j, rate, slow_root);
    CHECK(std::fabs(rate - slow_root) < tolerance * std::fabs(slow_root));
  }
  CHECK_FALSE(faults.any());
}

TEST(JointControllers, ComputedTorqueErrorDecaysWithTheGainsRootsDouble) {
  check_computed_torque_decay_rate<planar2r, double>(0.01);
  check_computed_torque_decay_rate<ur5, double>(0.01);
}
TEST(JointControllers, ComputedTorqueErrorDecaysWithTheGainsRootsFloat) {
  // float: the error falls to 0.03·e^{−8} = 1e-5 rad, ~100 float ulps of q: 3 %.
  check_computed_torque_decay_rate<planar2r, float>(0.03);
}

TEST(JointControllers, ElasticJointPdPlacesTheLinkAtTheDesiredPositionUnderGravity) {
  using V = planar2r::Vector<double>;
  momenta_test::ElasticPlant<planar2r> plant;
  plant.K = V::Constant(3000.0);
  plant.B = V::Constant(0.3);
  const V q_d = test_pose<planar2r>();
  plant.q = q_d + V::Constant(0.05);
  plant.qd.setZero();
  plant.theta = plant.q;
  plant.theta_dot.setZero();
  momenta::ElasticJointPd<planar2r, double>::Params params;
  params.gains = gains<planar2r, double>(400.0, 30.0);
  params.elastic = momenta::ElasticGravity<planar2r, double>::Params::uniform(3000.0);
  momenta::ElasticJointPd<planar2r, double> pd;
  FaultWord faults;
  CHECK(pd.set_params(params, &faults) == Status::kOk);
  V tau = V::Zero();
  for (int k = 0; k < 20000; ++k) {
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(pd.compute(plant.theta, plant.theta_dot, q_d, tau, faults) == Status::kOk);
    }
    for (int sub = 0; sub < 4; ++sub) plant.step(kT / 4, tau);
  }
  V g = V::Zero();
  planar2r::gravity_torque(q_d, g);
  CHECK((plant.q - q_d).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((plant.theta - (q_d + g.cwiseQuotient(plant.K))).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((pd.motor_reference() - (q_d + g / 3000.0)).cwiseAbs().maxCoeff() < 1e-15);
  CHECK_FALSE(faults.any());
}

TEST(JointControllers, PositionReferenceIsRateLimitedAndFreezes) {
  using V = planar2r::Vector<double>;
  momenta::PositionReference<planar2r, double>::Params params;
  params.max_velocity = V(1.0, 2.0);
  momenta::PositionReference<planar2r, double> reference(params);
  FaultWord faults;
  V q_ref = V::Zero();
  CHECK(reference.compute(V::Zero(), 0.01, q_ref, faults) == Status::kOk);
  CHECK(q_ref.isZero(0.0));
  const V target(0.5, -0.5);
  for (int k = 1; k <= 10; ++k) {
    CHECK(reference.compute(target, 0.01, q_ref, faults) == Status::kOk);
    DOUBLES_EQUAL(0.01 * k, q_ref(0), 1e-15);
    DOUBLES_EQUAL(-0.02 * k, q_ref(1), 1e-15);
  }
  reference.freeze();
  const V held = q_ref;
  for (int k = 0; k < 100; ++k) CHECK(reference.compute(target, 0.01, q_ref, faults) == Status::kOk);
  CHECK(q_ref == held);
  CHECK(reference.frozen());
  reference.unfreeze();
  for (int k = 0; k < 100; ++k) CHECK(reference.compute(target, 0.01, q_ref, faults) == Status::kOk);
  CHECK((q_ref - target).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(reference.compute(target, 0.0, q_ref, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kBadSampleTime));
}

TEST(JointControllers, TorqueLimitClampsAndReportsTheJoint) {
  using V = planar2r::Vector<double>;
  auto g = momenta::JointGains<planar2r, double>::uniform(1000.0, 10.0);
  momenta::JointPdGravity<planar2r, double> pd(g);
  FaultWord faults;
  V tau = V::Zero();
  CHECK(pd.compute(V::Zero(), V::Zero(), V(1.0, 0.0), V::Zero(), tau, faults) == Status::kOk);
  DOUBLES_EQUAL(planar2r::kDrive[0].torque_limit_Nm, tau(0), 0.0);
  LONGS_EQUAL(1u, pd.saturated_joints());
  CHECK_FALSE(faults.any());
}

TEST(JointControllers, BadParametersAndInputsAreRejected) {
  using V = ur5::Vector<double>;
  FaultWord faults;
  momenta::JointPdGravity<ur5, double> pd;  // default: no valid gains
  V tau = V::Constant(3.0);
  CHECK(pd.compute(V::Zero(), V::Zero(), V::Zero(), V::Zero(), tau, faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  CHECK(tau(0) == 3.0);
  auto bad = gains<ur5, double>(100.0, 10.0);
  bad.kd(3) = -1.0;
  faults.raw = 0;
  momenta::ComputedTorque<ur5, double> ct;
  CHECK(ct.set_params(bad, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  CHECK(ct.set_params(gains<ur5, double>(100.0, 10.0)) == Status::kOk);
  faults.raw = 0;
  V q = V::Zero();
  q(2) = std::nan("");
  CHECK(ct.compute(q, V::Zero(), V::Zero(), V::Zero(), V::Zero(), tau, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kNonFiniteInput));
  momenta::ElasticJointPd<ur5, double>::Params ep;
  ep.gains = gains<ur5, double>(100.0, 10.0);  // stiffness left at 0: rigid, invalid
  faults.raw = 0;
  momenta::ElasticJointPd<ur5, double> elastic;
  CHECK(elastic.set_params(ep, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
  auto ip = momenta::CartesianImpedance<ur5, double>::Params::uniform(100.0, 10.0, -1.0, 1.0);
  faults.raw = 0;
  momenta::CartesianImpedance<ur5, double> impedance;
  CHECK(impedance.set_params(ip, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadGain));
}

// ---- null space ----------------------------------------------------------------------

template <class S>
void check_projection_identity(double tolerance) {
  using V = panda::Vector<S>;
  using J6 = panda::Jacobian<S>;
  FaultWord faults;
  momenta::DynamicallyConsistentProjection<panda, S> projection;
  for (int trial = 0; trial < 5; ++trial) {
    const V q = (test_pose<panda>() + panda::Vector<double>::Constant(0.2 * trial)).template cast<S>();
    V tau = V::Zero();
    for (int j = 0; j < panda::kDof; ++j) tau(j) = static_cast<S>(std::sin(1.3 * j + trial) * 10.0);
    J6 J;
    panda::tip_jacobian(q, J);
    for (std::uint8_t rows : {momenta::task_rows::kFull, momenta::task_rows::kLinear}) {
      {
        momenta_test::NoHeapScope no_heap;
        CHECK(projection.compute(q, J, rows, S(0), static_cast<S>(1e-9), faults) == Status::kOk);
      }
      // Independent evaluation in double: J M⁻¹ (N τ) for the kept rows.
      panda::Matrix<double> M;
      panda::mass_matrix(panda::Vector<double>(q.template cast<double>()), M);
      const panda::Jacobian<double> Jd = J.template cast<double>();
      const Eigen::Matrix<double, 6, 1> acceleration =
          Jd * M.ldlt().solve((projection.projector * tau).template cast<double>());
      const Eigen::Matrix<double, 6, 1> unprojected = Jd * M.ldlt().solve(tau.template cast<double>());
      for (int r = 0; r < 6; ++r) {
        if ((rows & (1u << r)) != 0u) CHECK(std::fabs(acceleration(r)) <= tolerance * unprojected.norm());
      }
      if (rows == momenta::task_rows::kLinear)  // orientation is free now: it is moved
        CHECK(acceleration.tail<3>().norm() > 1e-3 * unprojected.norm());
    }
  }
  CHECK_FALSE(faults.any());
}

TEST_GROUP(NullSpace){};

TEST(NullSpace, ProjectedTorqueCausesNoTaskAccelerationDouble) { check_projection_identity<double>(1e-12); }
TEST(NullSpace, ProjectedTorqueCausesNoTaskAccelerationFloat) { check_projection_identity<float>(1e-3); }

TEST(NullSpace, DampedProjectionObeysItsIdentityAndSingularIsReported) {
  using V = panda::Vector<double>;
  FaultWord faults;
  momenta::DynamicallyConsistentProjection<panda, double> projection;
  const V q = test_pose<panda>();
  panda::Jacobian<double> J;
  panda::tip_jacobian(q, J);
  const double lambda = 0.3;
  CHECK(projection.compute(q, J, momenta::task_rows::kFull, lambda, 1e-9, faults) == Status::kOk);
  const V tau = V::LinSpaced(-3.0, 4.0);
  const panda::Matrix<double> M = projection.mass_matrix;
  // J M⁻¹ N τ = λ² Λ J M⁻¹ τ
  const Eigen::Matrix<double, 6, 1> lhs = J * M.ldlt().solve(projection.projector * tau);
  const Eigen::Matrix<double, 6, 1> rhs = lambda * lambda * projection.lambda * (J * M.ldlt().solve(tau));
  CHECK((lhs - rhs).norm() < 1e-12 * rhs.norm());
  // planar2r has rank 2: a 6-row task is singular.
  momenta::DynamicallyConsistentProjection<planar2r, double> small;
  planar2r::Jacobian<double> J2;
  planar2r::tip_jacobian(planar2r::Vector<double>(0.3, 0.4), J2);
  CHECK(small.compute(planar2r::Vector<double>(0.3, 0.4), J2, momenta::task_rows::kFull, 0.0, 1e-9, faults) ==
        Status::kIllConditioned);
  CHECK(faults.has(momenta::fault::kIllConditioned));
  CHECK(small.projector.isZero(0.0));
}

// ---- Cartesian impedance -------------------------------------------------------------

TEST_GROUP(CartesianImpedance){};

TEST(CartesianImpedance, OrientationErrorIsSineTimesAxis) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -1, 0.4).normalized()).toRotationMatrix();
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -0.5).normalized();
  const double angle = 0.3;
  const Eigen::Matrix3d R_d = Eigen::AngleAxisd(angle, axis).toRotationMatrix() * R;
  const auto e = momenta::CartesianImpedance<panda, double>::pose_error(Eigen::Vector3d::Zero(), R,
                                                                        Eigen::Vector3d(1, 2, 3), R_d);
  CHECK((e.head<3>() - Eigen::Vector3d(1, 2, 3)).norm() < 1e-15);
  CHECK((e.tail<3>() - std::sin(angle) * axis).norm() < 1e-14);
}

// Static stiffness: a constant force at the tip displaces it by K_x⁻¹F, posture on.
template <class S>
void check_static_stiffness(double tolerance) {
  using V = panda::Vector<double>;
  using VS = panda::Vector<S>;
  const V q0 = (V() << 0.1, -0.4, 0.1, -2.0, 0.1, 1.7, 0.6).finished();
  panda::Pose<double> tip0;
  panda::tip_pose(q0, tip0);
  auto params = momenta::CartesianImpedance<panda, S>::Params::uniform(S(800), S(80), S(80), S(8));
  params.use_null_space_posture = true;
  params.posture = q0.template cast<S>();
  params.null_stiffness = VS::Constant(S(20));
  params.null_damping = VS::Constant(S(3));
  params.torque_limit_Nm = VS::Constant(S(1e6));
  momenta::CartesianImpedance<panda, S> impedance(params);
  const Eigen::Vector3d force(12.0, -6.0, 9.0);
  const Eigen::Vector3d tip_in_body(panda::kTipOffset.p[0], panda::kTipOffset.p[1], panda::kTipOffset.p[2]);
  auto push = [&](double, const V& q, const V&) {
    return V(momenta_test::RigidArmSim<panda>::joint_torque_of_force(panda::kTipBody, tip_in_body, force, q));
  };
  momenta_test::RigidArmSim<panda> sim(q0, V::Zero());
  FaultWord faults;
  VS tau = VS::Zero();
  for (int k = 0; k < 6000; ++k) {
    {
      momenta_test::NoHeapScope no_heap;
      CHECK(impedance.compute(sim.q().template cast<S>(), sim.qd().template cast<S>(), tip0.p.template cast<S>(),
                              tip0.R.template cast<S>(), panda::Vector6<S>::Zero(), tau, faults) == Status::kOk);
    }
    sim.step(kT, tau.template cast<double>(), push);
  }
  panda::Pose<double> tip;
  panda::tip_pose(sim.q(), tip);
  const Eigen::Vector3d expected = force / 800.0;
  const Eigen::Vector3d displacement = tip.p - tip0.p;
  if (!((displacement - expected).norm() < tolerance * expected.norm()))
    std::printf("\ndisplacement %g %g %g expected %g %g %g\n", displacement(0), displacement(1), displacement(2),
                expected(0), expected(1), expected(2));
  CHECK((displacement - expected).norm() < tolerance * expected.norm());
  CHECK(sim.qd().norm() < 1e-5);
  CHECK_FALSE(faults.any());
}

TEST(CartesianImpedance, StaticDisplacementIsComplianceTimesForceDouble) { check_static_stiffness<double>(1e-3); }
TEST(CartesianImpedance, StaticDisplacementIsComplianceTimesForceFloat) { check_static_stiffness<float>(2e-2); }

}  // namespace
