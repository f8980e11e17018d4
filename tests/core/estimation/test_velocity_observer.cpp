// ReducedOrderVelocityObserver and NumericalDifferentiation on the shipped robots (panda 7R,
// ur5 6R, planar2r): convergence at the rate the header's analysis states, the switching
// gain recovering from a too-small gain, friction compensation, the ND baseline's exact
// discretisation, bad inputs, float and the fixed-point integrator. Plant:
// momenta_test::RigidArmSim (RK4, 4 substeps per 1 kHz sample). Every update runs inside a
// NoHeapScope.
#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <momenta/estimation/drive_friction.h>
#include <momenta/estimation/numerical_differentiation.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/fixed_point.h>
#include <momenta/robots/panda.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

#include "estimation_scenarios.h"
#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

namespace {

using momenta::FaultWord;
using momenta::Status;
namespace fault = momenta::fault;
using namespace momenta_estimation_test;

constexpr double kDt = 1e-3;
constexpr int kSubsteps = 4;

template <class Robot>
typename Robot::template Vector<double> home();
template <>
momenta::robots::panda::Vector<double> home<momenta::robots::panda>() {
  momenta::robots::panda::Vector<double> q;
  q << 0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8;
  return q;
}
template <>
momenta::robots::ur5::Vector<double> home<momenta::robots::ur5>() {
  momenta::robots::ur5::Vector<double> q;
  q << 0.0, -1.2, 1.4, -1.5, -1.5, 0.0;
  return q;
}
template <>
momenta::robots::planar2r::Vector<double> home<momenta::robots::planar2r>() {
  momenta::robots::planar2r::Vector<double> q;
  q << 0.3, 0.8;
  return q;
}

template <class Robot>
SinusoidTrajectory<Robot> moving_trajectory(double amplitude, double period_s) {
  SinusoidTrajectory<Robot> tr;
  tr.q0 = home<Robot>();
  for (int i = 0; i < Robot::kDof; ++i) {
    tr.amplitude(i) = amplitude;
    tr.omega(i) = 2.0 * kPi / (period_s * (1.0 + 0.15 * i));
    tr.phase(i) = 0.7 * i;
  }
  return tr;
}

// Least-squares slope of y over x.
double fit_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// rho(q, qd) = max |e^T S(q,qd) e| / e^T M(q) e: the largest |generalised eigenvalue| of
// (sym S, M) — the observer header's bound on how far the M-norm decay rate can be from k0.
template <class Robot>
double coupling_rate(const typename Robot::template Vector<double>& q,
                     const typename Robot::template Vector<double>& qd) {
  typename Robot::template Matrix<double> M, Sm;
  Robot::mass_matrix(q, M);
  Robot::christoffel_matrix(q, qd, Sm);
  const Eigen::MatrixXd sym = 0.5 * (Sm + Sm.transpose());
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(sym, Eigen::MatrixXd(M));
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

struct ConvergenceResult {
  double fitted_rate = 0.0;  // -slope of ln ||e||_M [1/s]
  double rho_max = 0.0;      // max coupling_rate along the fit window [1/s]
  int bad_status = 0;
};

// Observer started with error e0 on every joint; the robot at rest (tau = g(q0)) or tracking
// a trajectory (computed torque on the true state). Fit ln ||e||_M over [t_fit0, t_fit1].
template <class Robot, class S>
ConvergenceResult run_convergence(double k0, bool moving, double e0, double t_fit0, double t_fit1) {
  using V = typename Robot::template Vector<double>;
  using VS = typename Robot::template Vector<S>;
  const SinusoidTrajectory<Robot> tr = moving_trajectory<Robot>(0.4, 3.0);
  const JointController<Robot> ctrl = JointController<Robot>::computed(30.0, 1.0);
  V q_d, qd_d, qdd_d;
  if (moving) {
    tr.eval(0.0, q_d, qd_d, qdd_d);
  } else {
    q_d = home<Robot>();
    qd_d.setZero();
  }
  momenta_test::RigidArmSim<Robot> sim(q_d, qd_d);
  typename momenta::ReducedOrderVelocityObserver<Robot, S>::Params p;
  p.gain_per_s = k0;
  momenta::ReducedOrderVelocityObserver<Robot, S> obs(p);
  FaultWord faults;
  ConvergenceResult res;
  res.bad_status += obs.reset(sim.q().template cast<S>(), (sim.qd() + V::Constant(e0)).template cast<S>(),
                              faults) != Status::kOk;
  std::vector<double> ts, logs;
  V tau_prev = V::Zero();
  for (int k = 0; k <= static_cast<int>(t_fit1 / kDt) + 1; ++k) {
    const double t = k * kDt;
    if (k > 0) {
      const VS q_s = sim.q().template cast<S>();
      const VS tau_s = tau_prev.template cast<S>();
      momenta_test::NoHeapScope no_heap;
      res.bad_status += obs.update(q_s, tau_s, static_cast<S>(kDt), faults) != Status::kOk;
    }
    if (t >= t_fit0 && t <= t_fit1) {
      typename Robot::template Matrix<double> M;
      Robot::mass_matrix(sim.q(), M);
      const V e = sim.qd() - obs.velocity().template cast<double>();
      ts.push_back(t);
      logs.push_back(0.5 * std::log(e.dot(M * e)));
      res.rho_max = std::max(res.rho_max, coupling_rate<Robot>(sim.q(), sim.qd()));
    }
    V tau;
    if (moving) {
      tr.eval(t, q_d, qd_d, qdd_d);
      tau = ctrl.torque(q_d, qd_d, qdd_d, sim.q(), sim.qd());
    } else {
      Robot::gravity_torque(home<Robot>(), tau);
    }
    for (int i = 0; i < kSubsteps; ++i) sim.step(kDt / kSubsteps, tau);
    tau_prev = tau;
  }
  res.fitted_rate = -fit_slope(ts, logs);
  res.bad_status += faults.any() ? 1 : 0;
  return res;
}

// At rest the linearised error decays at exactly k0 (the exponential-Euler step contracts
// the linear part by exp(-k0 h) per sample): 1 % tolerance covers the quadratic Coriolis
// term S(q,e)e over the fit window.
template <class Robot>
void check_rate_at_rest(double k0) {
  const ConvergenceResult r = run_convergence<Robot, double>(k0, false, 0.2, 0.05, 0.4);
  std::printf("\n  %-9s at rest  k0 = %5.1f/s: fitted rate %.3f/s", Robot::kName, k0, r.fitted_rate);
  LONGS_EQUAL(0, r.bad_status);
  DOUBLES_EQUAL(k0, r.fitted_rate, 0.01 * k0);
}

// Moving: the M-norm decay rate lies within k0 -+ rho (header analysis, Theorem 1's
// Lyapunov argument) plus 2 % for the discretisation and the quadratic term.
template <class Robot>
void check_rate_moving(double k0) {
  const ConvergenceResult r = run_convergence<Robot, double>(k0, true, 0.2, 0.02, 0.12);
  std::printf("\n  %-9s moving   k0 = %5.1f/s: fitted rate %.3f/s, bound k0 -+ rho = %.3f -+ %.3f",
              Robot::kName, k0, r.fitted_rate, k0, r.rho_max);
  LONGS_EQUAL(0, r.bad_status);
  CHECK(r.fitted_rate >= k0 - r.rho_max - 0.02 * k0);
  CHECK(r.fitted_rate <= k0 + r.rho_max + 0.02 * k0);
  // and the bound says something: rho is well below k0 on these trajectories
  CHECK(r.rho_max < 0.5 * k0);
}

}  // namespace

TEST_GROUP(ObserverConvergence){};

TEST(ObserverConvergence, PandaAtRestDecaysAtK0) { check_rate_at_rest<momenta::robots::panda>(40.0); }
TEST(ObserverConvergence, Ur5AtRestDecaysAtK0) { check_rate_at_rest<momenta::robots::ur5>(40.0); }
TEST(ObserverConvergence, Planar2rAtRestDecaysAtK0) { check_rate_at_rest<momenta::robots::planar2r>(25.0); }
TEST(ObserverConvergence, PandaMovingDecaysWithinK0PlusMinusRho) {
  check_rate_moving<momenta::robots::panda>(40.0);
}
TEST(ObserverConvergence, Ur5MovingDecaysWithinK0PlusMinusRho) { check_rate_moving<momenta::robots::ur5>(40.0); }
TEST(ObserverConvergence, Planar2rMovingDecaysWithinK0PlusMinusRho) {
  check_rate_moving<momenta::robots::planar2r>(40.0);
}

// float: the same bound as in double, 3 % instead of 2 % for the rounding.
TEST(ObserverConvergence, PandaFloatMovingDecaysWithinK0PlusMinusRho) {
  const ConvergenceResult r = run_convergence<momenta::robots::panda, float>(40.0, true, 0.2, 0.02, 0.12);
  std::printf("\n  panda float moving k0 = 40.0/s: fitted rate %.3f/s, rho %.3f", r.fitted_rate, r.rho_max);
  LONGS_EQUAL(0, r.bad_status);
  CHECK(r.fitted_rate >= 40.0 - r.rho_max - 0.03 * 40.0);
  CHECK(r.fitted_rate <= 40.0 + r.rho_max + 0.03 * 40.0);
}

// ---------------------------------------------------------------------------------------
TEST_GROUP(ObserverSwitching){};

namespace {

struct SwitchingRun {
  double error_at_end = 0.0;  // max ||e|| over the last 0.5 s
  double peak_speed = 0.0;    // max ||qd|| of the plant
  int level = 0, switches = 0;
  bool latched = false;
  int bad_status = 0;
};

// planar2r (fastest and most coupled of the three) on a fast trajectory (|qd| ~ 2 rad/s),
// observer started with 1 rad/s error on each joint.
SwitchingRun run_switching(const momenta::ReducedOrderVelocityObserver<momenta::robots::planar2r>::Params& p,
                           double duration_s) {
  using Robot = momenta::robots::planar2r;
  using V = Robot::Vector<double>;
  const SinusoidTrajectory<Robot> tr = moving_trajectory<Robot>(0.6, 2.0);
  const JointController<Robot> ctrl = JointController<Robot>::computed(30.0, 1.0);
  V q_d, qd_d, qdd_d;
  tr.eval(0.0, q_d, qd_d, qdd_d);
  momenta_test::RigidArmSim<Robot> sim(q_d, qd_d);
  momenta::ReducedOrderVelocityObserver<Robot> obs(p);
  FaultWord faults;
  SwitchingRun out;
  out.bad_status += obs.reset(sim.q(), sim.qd() + V::Constant(1.0), faults) != Status::kOk;
  V tau_prev = V::Zero();
  momenta_test::NoHeapScope no_heap;
  for (int k = 0; k <= static_cast<int>(duration_s / kDt); ++k) {
    const double t = k * kDt;
    if (k > 0) out.bad_status += obs.update(sim.q(), tau_prev, kDt, faults) != Status::kOk;
    out.peak_speed = std::max(out.peak_speed, sim.qd().norm());
    if (t >= duration_s - 0.5) out.error_at_end = std::max(out.error_at_end, (sim.qd() - obs.velocity()).norm());
    tr.eval(t, q_d, qd_d, qdd_d);
    const V tau = ctrl.torque(q_d, qd_d, qdd_d, sim.q(), sim.qd());
    for (int i = 0; i < kSubsteps; ++i) sim.step(kDt / kSubsteps, tau);
    tau_prev = tau;
  }
  out.level = obs.gain_level();
  out.switches = obs.switch_count();
  out.latched = obs.gain_latched();
  out.bad_status += faults.any() ? 1 : 0;
  return out;
}

}  // namespace

// k0 = 0.5/s is far too small for |qd| ~ 2.5 rad/s (Theorem 1: k0 >= (c0 v + eta)/lambda_min):
// the fixed-gain observer diverges (kObserverDiverged). The innovation proxy raises the
// gain every 20 ms window until the mean error is below 0.02 rad/s, then latches; the
// error ends at the discretisation floor (~h |a'| / (2 k) < 1e-3 rad/s here).
TEST(ObserverSwitching, InnovationProxyRecoversFromTooSmallGain) {
  momenta::ReducedOrderVelocityObserver<momenta::robots::planar2r>::Params fixed;
  fixed.gain_per_s = 0.5;
  momenta::ReducedOrderVelocityObserver<momenta::robots::planar2r>::Params sw = fixed;
  sw.gain_mode = momenta::ObserverGainMode::kSwitching;
  sw.gain_levels = 8;  // 0.5 ... 64 /s
  const SwitchingRun f = run_switching(fixed, 1.5);
  const SwitchingRun s = run_switching(sw, 1.5);
  std::printf("\n  planar2r, e0 = 1 rad/s per joint, |qd| up to %.2f rad/s: fixed k0 = 0.5/s max error %.3g"
              " (%d rejected/diverged samples); switching max error %.3g at level %d (k = %.1f/s, %d switches,"
              " latched %d)",
              s.peak_speed, f.error_at_end, f.bad_status, s.error_at_end, s.level, 0.5 * std::pow(2.0, s.level), s.switches,
              s.latched);
  CHECK(f.bad_status > 0);  // diverged, reported
  LONGS_EQUAL(0, s.bad_status);
  CHECK(f.error_at_end > 0.3);
  CHECK(s.error_at_end < 1e-3);
  CHECK(s.level >= 4);
  CHECK(s.switches == s.level);  // only upward jumps, at most gain_levels - 1
  CHECK(s.latched);
}

// Theorem 2's speed proxy alone: the gain (and the speed bound v_j = v0 2^j it is good for)
// rises until v_j covers the largest observed speed, and then stops: j = ceil(log2(vmax/v0)).
TEST(ObserverSwitching, SpeedProxyRaisesGainUntilBoundCoversTheSpeed) {
  momenta::ReducedOrderVelocityObserver<momenta::robots::planar2r>::Params sw;
  sw.gain_per_s = 2.0;
  sw.gain_mode = momenta::ObserverGainMode::kSwitching;
  sw.gain_levels = 8;
  sw.innovation_threshold_rad_s = 1e3;  // innovation proxy out of the way
  sw.velocity_bound_rad_s = 0.2;
  sw.settle_windows = 0;  // never latch
  const SwitchingRun s = run_switching(sw, 2.0);
  const int expected = static_cast<int>(std::ceil(std::log2(s.peak_speed / 0.2)));
  std::printf("\n  speed proxy: peak |qd| %.2f rad/s, v0 = 0.2 -> level %d (expected %d +- 1)", s.peak_speed,
              s.level, expected);
  LONGS_EQUAL(0, s.bad_status);
  CHECK(s.level >= expected - 1 && s.level <= expected + 1);
  CHECK(!s.latched);
}

// ---------------------------------------------------------------------------------------
TEST_GROUP(ObserverFriction){};

// Plant with the drive friction of the config (Coulomb ~0.15-0.64 Nm on the Panda): the
// observer with f = 0 carries a bias e ~ M^-1 tau_F / k0; with the drive model it does not.
TEST(ObserverFriction, DriveModelRemovesFrictionBias) {
  using Robot = momenta::robots::panda;
  using V = Robot::Vector<double>;
  const SinusoidTrajectory<Robot> tr = moving_trajectory<Robot>(0.4, 3.0);
  const JointController<Robot> ctrl = JointController<Robot>::computed(30.0, 1.0);
  V q_d, qd_d, qdd_d;
  tr.eval(0.0, q_d, qd_d, qdd_d);
  momenta_test::RigidArmSim<Robot> sim(q_d, qd_d);
  momenta::ReducedOrderVelocityObserver<Robot>::Params with_p, without_p;
  with_p.friction = momenta::FrictionCompensation::kDriveModel;
  momenta::ReducedOrderVelocityObserver<Robot> with(with_p), without(without_p);
  FaultWord faults;
  with.reset(sim.q(), sim.qd(), faults);
  without.reset(sim.q(), sim.qd(), faults);
  double worst_with = 0.0, worst_without = 0.0;
  V tau_prev = V::Zero();
  auto friction = [](double, const V&, const V& qd) {
    V f;
    momenta::estimation::DriveFriction<Robot, double>::torque(qd, f);
    return V(-f);
  };
  for (int k = 0; k <= 2000; ++k) {
    if (k > 0) {
      momenta_test::NoHeapScope no_heap;
      with.update(sim.q(), tau_prev, kDt, faults);
      without.update(sim.q(), tau_prev, kDt, faults);
    }
    if (k > 200) {
      worst_with = std::max(worst_with, (with.velocity() - sim.qd()).cwiseAbs().maxCoeff());
      worst_without = std::max(worst_without, (without.velocity() - sim.qd()).cwiseAbs().maxCoeff());
    }
    tr.eval(k * kDt, q_d, qd_d, qdd_d);
    const V tau = ctrl.torque(q_d, qd_d, qdd_d, sim.q(), sim.qd());
    for (int i = 0; i < kSubsteps; ++i) sim.step(kDt / kSubsteps, tau, friction);
    tau_prev = tau;
  }
  std::printf("\n  panda with drive friction: max |e| without model %.3g rad/s, with model %.3g rad/s",
              worst_without, worst_with);
  LONGS_EQUAL(0u, faults.raw);
  CHECK(worst_without > 0.05);
  CHECK(worst_with < 0.1 * worst_without);
}

// ---------------------------------------------------------------------------------------
TEST_GROUP(NumericalDifferentiation){};

// q(t) = v t for t > 0 (at rest before): the backward difference is exact, and the low-pass
// output is the sampled step response v (1 - exp(-w_c t_k)) of w_c/(s + w_c) (exact ZOH).
TEST(NumericalDifferentiation, RampGivesExactDifferenceAndSampledStepResponse) {
  using Robot = momenta::robots::ur5;
  using V = Robot::Vector<double>;
  momenta::NumericalDifferentiation<Robot>::Params raw_p, lp_p;
  lp_p.low_pass = true;
  lp_p.cutoff_rad_s = 30.0;
  momenta::NumericalDifferentiation<Robot> raw(raw_p), lp(lp_p);
  FaultWord faults;
  const V q0 = home<Robot>();
  V v;
  for (int i = 0; i < Robot::kDof; ++i) v(i) = 0.3 * (i + 1) - 1.0;
  raw.reset(q0, V::Zero(), faults);
  lp.reset(q0, V::Zero(), faults);
  momenta_test::NoHeapScope no_heap;
  for (int k = 1; k <= 200; ++k) {
    const V q = q0 + v * (k * kDt);
    LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(raw.update(q, kDt, faults)));
    LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(lp.update(q, kDt, faults)));
    const double step = 1.0 - std::exp(-30.0 * k * kDt);
    for (int i = 0; i < Robot::kDof; ++i) {
      DOUBLES_EQUAL(v(i), raw.velocity()(i), 1e-9);
      DOUBLES_EQUAL(v(i) * step, lp.velocity()(i), 1e-9);
    }
  }
  LONGS_EQUAL(0u, faults.raw);
}

// ---------------------------------------------------------------------------------------
TEST_GROUP(EstimatorBadInput){};

namespace {
using Panda = momenta::robots::panda;
using PV = Panda::Vector<double>;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

template <class Estimator>
void check_rejected(Estimator& est, const PV& q, const PV& tau, double dt, Status expected_status,
                    std::uint32_t expected_fault) {
  const PV before = est.velocity();
  FaultWord faults;
  Status st;
  {
    momenta_test::NoHeapScope no_heap;
    st = est.update(q, tau, dt, faults);
  }
  LONGS_EQUAL(static_cast<int>(expected_status), static_cast<int>(st));
  CHECK(faults.has(expected_fault));
  CHECK((est.velocity().array() == before.array()).all());  // output held
}

template <class Estimator>
void run_bad_input_suite(Estimator& est) {
  FaultWord faults;
  const PV q0 = home<Panda>();
  PV tau;
  Panda::gravity_torque(q0, tau);
  // update before reset
  check_rejected(est, q0, tau, kDt, Status::kNotInitialised, fault::kNotInitialised);
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(est.reset(q0, PV::Constant(0.01), faults)));
  // non-finite positions and torques
  PV q_bad = q0;
  q_bad(3) = kNaN;
  check_rejected(est, q_bad, tau, kDt, Status::kInvalidInput, fault::kNonFiniteInput);
  q_bad(3) = kInf;
  check_rejected(est, q_bad, tau, kDt, Status::kInvalidInput, fault::kNonFiniteInput);
  // absurd jump: 0.5 rad in one sample (500 rad/s)
  PV q_jump = q0;
  q_jump(5) += 0.5;
  check_rejected(est, q_jump, tau, kDt, Status::kInvalidInput, fault::kPositionJump);
  // bad sample times
  check_rejected(est, q0, tau, 0.0, Status::kInvalidInput, fault::kBadSampleTime);
  check_rejected(est, q0, tau, -1e-3, Status::kInvalidInput, fault::kBadSampleTime);
  check_rejected(est, q0, tau, kNaN, Status::kInvalidInput, fault::kBadSampleTime);
  // a good sample after the rejections is accepted and spans the bridged time
  {
    momenta_test::NoHeapScope no_heap;
    LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(est.update(q0, tau, kDt, faults)));
  }
  CHECK(momenta::estimation::detail::all_finite(est.velocity()));
  // a gap longer than max_gap_s (0.1 s) cannot be bridged: reset needed
  for (int i = 0; i < 100; ++i) {
    momenta_test::NoHeapScope no_heap;
    est.update(q_bad, tau, kDt, faults);
  }
  check_rejected(est, q0, tau, 2 * kDt, Status::kNotInitialised, fault::kNotInitialised);
  CHECK(!est.initialised());
}
}  // namespace

TEST(EstimatorBadInput, ObserverRejectsBadSamplesAndHoldsItsOutput) {
  momenta::ReducedOrderVelocityObserver<Panda> obs;
  run_bad_input_suite(obs);
  // non-finite torque
  FaultWord faults;
  const PV q0 = home<Panda>();
  obs.reset(q0, PV::Zero(), faults);
  PV tau = PV::Zero();
  tau(0) = kNaN;
  check_rejected(obs, q0, tau, kDt, Status::kInvalidInput, fault::kNonFiniteInput);
  // a torque that drives the estimate beyond max_joint_speed: diverged, held
  tau = PV::Constant(5e4);
  check_rejected(obs, q0, tau, kDt, Status::kIllConditioned, fault::kObserverDiverged);
}

TEST(EstimatorBadInput, NumericalDifferentiationRejectsBadSamplesAndHoldsItsOutput) {
  momenta::NumericalDifferentiation<Panda>::Params p;
  p.low_pass = true;
  momenta::NumericalDifferentiation<Panda> nd(p);
  run_bad_input_suite(nd);
}

TEST(EstimatorBadInput, GainsAtOrBelowZeroAreRejected) {
  const double bad_gains[] = {0.0, -5.0, kNaN, kInf};
  for (double g : bad_gains) {
    momenta::ReducedOrderVelocityObserver<Panda>::Params p;
    p.gain_per_s = g;
    FaultWord faults;
    CHECK(p.validate(&faults) == Status::kInvalidParameter);
    CHECK(faults.has(fault::kBadGain));
    momenta::ReducedOrderVelocityObserver<Panda> obs(p);
    FaultWord f2;
    LONGS_EQUAL(static_cast<int>(Status::kInvalidParameter),
                static_cast<int>(obs.reset(home<Panda>(), PV::Zero(), f2)));
    LONGS_EQUAL(static_cast<int>(Status::kInvalidParameter),
                static_cast<int>(obs.update(home<Panda>(), PV::Zero(), kDt, f2)));
    CHECK(f2.has(fault::kBadGain));

    momenta::NumericalDifferentiation<Panda>::Params np;
    np.low_pass = true;
    np.cutoff_rad_s = g;
    FaultWord f3;
    CHECK(np.validate(&f3) == Status::kInvalidParameter);
    CHECK(f3.has(fault::kBadGain));
  }
  // switching ladder: ratio <= 1, levels out of range, non-positive windows/thresholds
  momenta::ReducedOrderVelocityObserver<Panda>::Params sw;
  sw.gain_mode = momenta::ObserverGainMode::kSwitching;
  sw.gain_ratio = 1.0;
  FaultWord f4;
  CHECK(sw.validate(&f4) == Status::kInvalidParameter && f4.has(fault::kBadGain));
  sw.gain_ratio = 2.0;
  sw.gain_levels = 9;
  FaultWord f5;
  CHECK(sw.validate(&f5) == Status::kInvalidParameter && f5.has(fault::kBadGain));
  sw.gain_levels = 4;
  sw.dwell_s = 0.0;
  FaultWord f6;
  CHECK(sw.validate(&f6) == Status::kInvalidParameter && f6.has(fault::kBadThreshold));
  sw.dwell_s = 0.02;
  CHECK(sw.validate() == Status::kOk);
}

// ---------------------------------------------------------------------------------------
TEST_GROUP(ObserverFixedPoint){};

// The observer's integrator step runs in the Q-format type (fixed_point.h): Q31_32 state,
// same inputs as a double step; error within a few LSB-scaled units of the inputs.
TEST(ObserverFixedPoint, IntegratorStepInQ31_32MatchesDouble) {
  using Robot = momenta::robots::panda;
  using Q = momenta::Q31_32;
  using VD = Robot::Vector<double>;
  using VQ = Robot::Vector<Q>;
  using Obs = momenta::ReducedOrderVelocityObserver<Robot>;
  VD v, q1, q0, a;
  for (int i = 0; i < Robot::kDof; ++i) {
    v(i) = 0.3 * i - 1.0;
    q0(i) = 0.2 * i - 0.5;
    q1(i) = q0(i) + 1e-3 * (0.5 - 0.1 * i);
    a(i) = 4.0 - 1.5 * i;
  }
  VD next_d;
  Obs::integrate_step(50.0, kDt, v, q1, q0, a, next_d);
  VQ next_q;
  momenta::fixed_point::clear_saturation();
  Obs::integrate_step(Q(50.0), Q(kDt), VQ(v.cast<Q>()), VQ(q1.cast<Q>()), VQ(q0.cast<Q>()), VQ(a.cast<Q>()),
                      next_q);
  CHECK(!momenta::fixed_point::saturation_occurred());
  double worst = 0.0;
  for (int i = 0; i < Robot::kDof; ++i) {
    worst = std::max(worst, std::fabs(static_cast<double>(next_q(i)) - next_d(i)));
  }
  std::printf("\n  integrator step Q31_32 vs double: max error %.3g rad/s", worst);
  CHECK(worst < 1e-6);
}
