// Industrial collision detectors (seed slide "Collision detection in industrial robots"):
// each detects a link collision on a trajectory, and each shows the weakness the seed
// names ("sensitive to the actual control law and reference trajectory", "require noisy
// acceleration estimates or on-line inversion of the robot inertia matrix"), against the
// momentum residual fed by the reduced-order observer on the same samples.
// Plant: Panda, decentralised PD + feed-forward, 2^-18 rev encoders + 0.5 count noise,
// RK4 with 4 substeps at 1 kHz. Thresholds: calibrated on a collision-free run (1.5 x the
// largest value seen), as an integrator would commission them.
#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include <momenta/detection/industrial_baselines.h>
#include <momenta/estimation/drive_friction.h>
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>

#include "estimation_scenarios.h"
#include "rigid_arm_sim.h"

#include <CppUTest/TestHarness.h>

namespace {

using momenta::FaultWord;
using momenta::Status;
namespace fault = momenta::fault;
using Robot = momenta::robots::panda;
using V = Robot::Vector<double>;
using namespace momenta_estimation_test;

constexpr double kDt = 1e-3;
constexpr int kSubsteps = 4;
constexpr double kResolution = 2.0 * kPi / 262144.0;

enum Detector { kVariation = 0, kNominal, kModel, kParallel, kResidual, kDetectors };
const char* const kName[kDetectors] = {"torque variation", "nominal torque", "model torque (ND accel)",
                                       "parallel simulation", "momentum residual (observer)"};

struct Setup {
  bool collision = false;       // 60 N, 80 ms raised cosine on link 4 at t = 1.5 s
  bool reference_step = false;  // +0.05 rad step of q_d on joint 2 at t = 1.5 s
  bool friction = false;        // unmodelled drive friction in the plant
  double resolution = kResolution;
  double resync_s = 0.5;
  double duration_s = 3.0;
  std::uint32_t noise_seed = 5u;
};

struct Signals {  // per detector: the monitored per-joint signal, |.| max over a window
  std::array<V, kDetectors> peak_before;  // t in [0.3, 1.5) s
  std::array<V, kDetectors> peak_after;   // t in [1.5, 1.5 + 0.4] s
  std::array<V, kDetectors> peak_all;     // t >= 0.3 s
  std::array<double, kDetectors> first_trip_s{};  // first time over threshold (t >= 0.3), -1 none
  int bad_status = 0;
};

constexpr double kEvent = 1.5;

// One run; thresholds[d] per detector (used for first_trip_s).
Signals run_baselines(const Setup& setup, const std::array<V, kDetectors>& thresholds) {
  Signals out;
  for (int d = 0; d < kDetectors; ++d) {
    out.peak_before[d].setZero();
    out.peak_after[d].setZero();
    out.peak_all[d].setZero();
    out.first_trip_s[d] = -1.0;
  }
  SinusoidTrajectory<Robot> tr;
  tr.q0 << 0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8;
  tr.amplitude << 0.4, 0.3, 0.4, 0.4, 0.5, 0.4, 0.6;
  for (int i = 0; i < Robot::kDof; ++i) {
    tr.omega(i) = 2.0 * kPi / (4.0 + 0.5 * i);
    tr.phase(i) = 0.4 * i;
  }
  const JointController<Robot> ctrl = JointController<Robot>::decentralised(tr.q0, 30.0, 1.0);
  std::array<ForcePulse, 1> pulse{};
  pulse[0].t0_s = kEvent;
  pulse[0].duration_s = 0.08;
  pulse[0].body = 3;
  pulse[0].point_in_body = Eigen::Vector3d(-0.06, 0.2, 0.0);
  pulse[0].peak_N = setup.collision ? 60.0 : 0.0;
  V q_d, qd_d, qdd_d;
  tr.eval(kEvent, q_d, qd_d, qdd_d);
  pulse[0].direction = loading_direction<Robot>(3, pulse[0].point_in_body, q_d, 1.0);

  tr.eval(0.0, q_d, qd_d, qdd_d);
  momenta_test::RigidArmSim<Robot> sim(q_d, qd_d);
  Encoder<Robot> encoder(setup.resolution, setup.resolution > 0.0 ? 0.5 : 0.0, setup.noise_seed);

  momenta::ReducedOrderVelocityObserver<Robot> observer;  // k0 = 50/s
  momenta::TorqueVariationDetector<Robot>::Params tv_p;
  tv_p.threshold = thresholds[kVariation];
  momenta::NominalTorqueDetector<Robot>::Params nt_p;
  nt_p.threshold_Nm = thresholds[kNominal];
  momenta::ModelTorqueDetector<Robot>::Params mt_p;
  mt_p.threshold_Nm = thresholds[kModel];
  momenta::ParallelSimulationDetector<Robot>::Params ps_p;
  ps_p.velocity_threshold_rad_s = thresholds[kParallel];
  ps_p.position_threshold_rad = V::Constant(1.0);  // the velocity error is the one compared here
  ps_p.resync_period_s = setup.resync_s;
  momenta::TorqueVariationDetector<Robot> variation(tv_p);
  momenta::NominalTorqueDetector<Robot> nominal(nt_p);
  momenta::ModelTorqueDetector<Robot> model(mt_p);
  momenta::ParallelSimulationDetector<Robot> parallel(ps_p);
  momenta::MomentumResidual<Robot> residual(momenta::MomentumResidual<Robot>::Params::uniform(50.0));

  FaultWord faults;
  const V q_first = encoder.read(sim.q());
  observer.reset(q_first, qd_d, faults);
  V tau_prev = V::Zero(), qd_d_prev = qd_d, q_d_prev = q_d, qdd_d_prev = qdd_d;
  auto external = [&](double t, const V& q, const V& qd) {
    V tau = contact_torque<Robot>(pulse, t, q);
    if (setup.friction) {
      V f;
      momenta::estimation::DriveFriction<Robot, double>::torque(qd, f);
      tau -= f;
    }
    return tau;
  };
  momenta_test::NoHeapScope no_heap;
  for (int k = 0; k <= static_cast<int>(setup.duration_s / kDt); ++k) {
    const double t = k * kDt;
    const V q_m = k == 0 ? q_first : encoder.read(sim.q());
    if (k > 0) out.bad_status += observer.update(q_m, tau_prev, kDt, faults) != Status::kOk;
    const V& v = observer.velocity();
    std::array<const V*, kDetectors> signal{};
    if (k > 0) {
      out.bad_status += variation.update(tau_prev, faults) != Status::kOk;
      // the torque applied over the last interval was computed for the reference of t_{k-1}
      out.bad_status += nominal.update(tau_prev, q_d_prev, qd_d_prev, qdd_d_prev, faults) != Status::kOk;
    }
    out.bad_status += model.update(q_m, v, tau_prev, kDt, faults) != Status::kOk;
    out.bad_status += parallel.update(q_m, v, tau_prev, kDt, faults) != Status::kOk;
    out.bad_status += residual.update(q_m, v, tau_prev, kDt, faults) != Status::kOk;
    signal[kVariation] = &variation.variation();
    signal[kNominal] = &nominal.error();
    signal[kModel] = &model.error();
    signal[kParallel] = &parallel.velocity_error();
    signal[kResidual] = &residual.residual();
    if (t >= 0.3) {
      for (int d = 0; d < kDetectors; ++d) {
        const V a = signal[d]->cwiseAbs();
        out.peak_all[d] = out.peak_all[d].cwiseMax(a);
        if (t < kEvent) out.peak_before[d] = out.peak_before[d].cwiseMax(a);
        if (t >= kEvent && t <= kEvent + 0.4) out.peak_after[d] = out.peak_after[d].cwiseMax(a);
        if (out.first_trip_s[d] < 0.0 && (a.array() >= thresholds[d].array()).any()) out.first_trip_s[d] = t;
      }
    }
    tr.eval(t, q_d, qd_d, qdd_d);
    if (setup.reference_step && t >= kEvent) q_d(1) += 0.05;
    const V tau = ctrl.torque(q_d, qd_d, qdd_d, q_m, v);
    for (int i = 0; i < kSubsteps; ++i) sim.step(kDt / kSubsteps, tau, external);
    tau_prev = tau;
    q_d_prev = q_d;
    qd_d_prev = qd_d;
    qdd_d_prev = qdd_d;
  }
  return out;
}

std::array<V, kDetectors> huge_thresholds() {
  std::array<V, kDetectors> th;
  for (auto& t : th) t = V::Constant(1e9);
  return th;
}

// Thresholds from a collision-free run of the same trajectory (other encoder noise): 1.5 x
// the peak.
std::array<V, kDetectors> calibrate(Setup nominal) {
  nominal.noise_seed = 6u;
  const Signals s = run_baselines(nominal, huge_thresholds());
  std::array<V, kDetectors> th;
  for (int d = 0; d < kDetectors; ++d) th[d] = 1.5 * s.peak_all[d] + V::Constant(1e-6);
  return th;
}

double max_ratio(const V& signal, const V& threshold) { return signal.cwiseQuotient(threshold).maxCoeff(); }

}  // namespace

TEST_GROUP(IndustrialBaselines){};

// All four baselines (and the residual) detect a 60 N link collision on the trajectory,
// within 60 ms, and none trips before it.
TEST(IndustrialBaselines, EachDetectsALinkCollisionOnATrajectory) {
  Setup nominal;
  const std::array<V, kDetectors> th = calibrate(nominal);
  Setup hit;
  hit.collision = true;
  const Signals s = run_baselines(hit, th);
  LONGS_EQUAL(0, s.bad_status);
  std::printf("\n  60 N / 80 ms collision on link 4 at t = 1.5 s (peak signal / threshold, delay):");
  for (int d = 0; d < kDetectors; ++d) {
    std::printf("\n    %-30s before %.2f  after %.2f  first trip %.0f ms", kName[d],
                max_ratio(s.peak_before[d], th[d]), max_ratio(s.peak_after[d], th[d]),
                1e3 * (s.first_trip_s[d] - kEvent));
    CHECK(max_ratio(s.peak_before[d], th[d]) < 1.0);
    CHECK(max_ratio(s.peak_after[d], th[d]) >= 1.0);
    CHECK(s.first_trip_s[d] >= kEvent && s.first_trip_s[d] <= kEvent + 0.06);
  }
}

// A fast reference change (a 0.05 rad step of q_d on joint 2, no contact) makes the command
// jump: torque variation and nominal torque both trip; the model-based methods (model
// torque, parallel simulation, residual) see no external torque and stay quiet.
TEST(IndustrialBaselines, TorqueVariationAndNominalTorqueTripOnAReferenceStep) {
  Setup nominal;
  const std::array<V, kDetectors> th = calibrate(nominal);
  Setup step;
  step.reference_step = true;
  const Signals s = run_baselines(step, th);
  LONGS_EQUAL(0, s.bad_status);
  std::printf("\n  reference step, no contact (peak after / threshold):");
  for (int d = 0; d < kDetectors; ++d) std::printf("\n    %-30s %.2f", kName[d], max_ratio(s.peak_after[d], th[d]));
  CHECK(max_ratio(s.peak_after[kVariation], th[kVariation]) > 1.0);
  CHECK(max_ratio(s.peak_after[kNominal], th[kNominal]) > 1.0);
  CHECK(max_ratio(s.peak_after[kResidual], th[kResidual]) < 1.0);
  CHECK(max_ratio(s.peak_after[kParallel], th[kParallel]) < 1.0);
}

// The model torque differentiates a velocity estimate once more: with 2^-18 rev encoders its
// noise floor is far above the one with ideal encoders (and above the residual's, which
// never differentiates the velocity).
TEST(IndustrialBaselines, ModelTorqueNeedsANoisyAccelerationEstimate) {
  Setup quantised;
  Setup ideal;
  ideal.resolution = 0.0;
  const Signals q = run_baselines(quantised, huge_thresholds());
  const Signals i = run_baselines(ideal, huge_thresholds());
  const double noisy = q.peak_all[kModel].maxCoeff();
  const double clean = i.peak_all[kModel].maxCoeff();
  const double residual_noisy = q.peak_all[kResidual].maxCoeff();
  std::printf("\n  model torque |tau - tau_N| peak: ideal encoders %.3g Nm, 2^-18 rev %.3g Nm;"
              " residual with 2^-18 rev %.3g Nm",
              clean, noisy, residual_noisy);
  CHECK(noisy > 10.0 * clean);
  // with ideal encoders what remains is the discretisation (midpoint state, second order)
  // and the observer's own error: below 0.5 mNm here
  CHECK(clean < 5e-4);
  CHECK(noisy > 5.0 * residual_noisy);
}

// Unmodelled friction (the config's Coulomb friction, absent from the detector's model)
// integrates in the parallel simulation: without re-synchronisation qd - qd_C grows with
// time and trips without any contact; re-synchronising every 0.1 s bounds the drift to
// what accumulates in 0.1 s, at the price of forgetting what happened before each re-sync.
TEST(IndustrialBaselines, ParallelSimulationDriftsWithUnmodelledFriction) {
  Setup nominal;
  const std::array<V, kDetectors> th = calibrate(nominal);
  Setup drift;
  drift.friction = true;
  drift.resync_s = 0.0;
  const Signals never = run_baselines(drift, th);
  drift.resync_s = 0.1;
  const Signals resync = run_baselines(drift, th);
  std::printf("\n  friction in the plant, no contact: parallel simulation peak/threshold %.1f without"
              " re-sync (first trip at %.2f s), %.1f re-synchronised every 0.1 s",
              max_ratio(never.peak_all[kParallel], th[kParallel]), never.first_trip_s[kParallel],
              max_ratio(resync.peak_all[kParallel], th[kParallel]));
  CHECK(max_ratio(never.peak_all[kParallel], th[kParallel]) > 10.0 * max_ratio(resync.peak_all[kParallel], th[kParallel]));
  CHECK(never.first_trip_s[kParallel] > 0.0);
}

TEST_GROUP(IndustrialBaselinesBadInput){};

TEST(IndustrialBaselinesBadInput, BadInputsGiveStatusAndFault) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  V q;
  q << 0.0, -0.4, 0.0, -2.0, 0.0, 1.8, 0.8;
  const V zero = V::Zero();
  V bad = q;
  bad(2) = nan;
  momenta_test::NoHeapScope no_heap;

  // thresholds <= 0
  {
    momenta::TorqueVariationDetector<Robot> tv;  // default: zero thresholds
    FaultWord f;
    LONGS_EQUAL(static_cast<int>(Status::kInvalidParameter), static_cast<int>(tv.update(zero, f)));
    CHECK(f.has(fault::kBadThreshold));
    momenta::ParallelSimulationDetector<Robot>::Params p;
    p.velocity_threshold_rad_s = V::Constant(0.1);
    p.position_threshold_rad = V::Constant(0.1);
    p.resync_period_s = -1.0;
    FaultWord f2;
    CHECK(p.validate(&f2) == Status::kInvalidParameter && f2.has(fault::kBadThreshold));
    momenta::ModelTorqueDetector<Robot>::Params mp;
    mp.threshold_Nm = V::Constant(1.0);
    mp.low_pass = true;
    mp.cutoff_rad_s = 0.0;
    FaultWord f3;
    CHECK(mp.validate(&f3) == Status::kInvalidParameter && f3.has(fault::kBadGain));
  }
  momenta::TorqueVariationDetector<Robot>::Params tv_p;
  tv_p.threshold = V::Constant(1.0);
  momenta::TorqueVariationDetector<Robot> tv(tv_p);
  momenta::NominalTorqueDetector<Robot>::Params nt_p;
  nt_p.threshold_Nm = V::Constant(1.0);
  momenta::NominalTorqueDetector<Robot> nt(nt_p);
  momenta::ModelTorqueDetector<Robot>::Params mt_p;
  mt_p.threshold_Nm = V::Constant(1.0);
  momenta::ModelTorqueDetector<Robot> mt(mt_p);
  momenta::ParallelSimulationDetector<Robot>::Params ps_p;
  ps_p.velocity_threshold_rad_s = V::Constant(0.1);
  ps_p.position_threshold_rad = V::Constant(0.1);
  momenta::ParallelSimulationDetector<Robot> ps(ps_p);

  FaultWord f;
  LONGS_EQUAL(0, static_cast<int>(tv.update(zero, f)));
  LONGS_EQUAL(0, static_cast<int>(mt.update(q, zero, zero, kDt, f)));
  LONGS_EQUAL(0, static_cast<int>(ps.update(q, zero, zero, kDt, f)));
  LONGS_EQUAL(0u, f.raw);

  // NaN / Inf
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(tv.update(bad, f)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(nt.update(zero, bad, zero, zero, f)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(mt.update(bad, zero, zero, kDt, f)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(ps.update(q, bad, zero, kDt, f)));
  CHECK(f.has(fault::kNonFiniteInput));
  // dt <= 0
  FaultWord f4;
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(mt.update(q, zero, zero, 0.0, f4)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(ps.update(q, zero, zero, -kDt, f4)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(ps.update(q, zero, zero, nan, f4)));
  CHECK(f4.has(fault::kBadSampleTime));
  // absurd jump: 0.5 rad in 1 ms
  V jump = q;
  jump(0) += 0.5;
  FaultWord f5;
  const V before = ps.velocity_error();
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(ps.update(jump, zero, zero, kDt, f5)));
  LONGS_EQUAL(static_cast<int>(Status::kInvalidInput), static_cast<int>(mt.update(jump, zero, zero, kDt, f5)));
  CHECK(f5.has(fault::kPositionJump));
  CHECK((ps.velocity_error().array() == before.array()).all());  // held
}
