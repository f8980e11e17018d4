// Motor currents of a priori unknown sign (core unsigned_current_residual.h,
// current_sign_retrieval.h) on the SIL plant: the UR5 as a closed architecture (the drive's
// own stiff position loop, plant DriveMode::kPositionLoop, gains of scenario 09), truth
// plant with inertial errors (3 % mass, 3 mm CoM, 10 % inertia), 2 % torque-constant error,
// 0.5 % ripple and the robot config's friction; the user reads q and |τ_m| + noise only
// (|i| k_t, 0.02 A at 10 Nm/A: 0.2 Nm std).
//  - Sign retrieval, the seed's criterion ("39/39 segments of motor currents correctly
//    handled"): every segment's retrieved sign equals the sign of the true drive torque over
//    the segment (Σ τ_m over its samples), on a multi-sine excitation of all joints; the run
//    must produce >= 12 segments (else the criterion is empty).
//  - Sign-free residual r_u = |w| − m: in free motion |r_u| stays below the threshold
//    (model-error bound: 2 % k_t + 0.5 % ripple of |τ_m| ≤ 150 Nm → ≤ 3.75 Nm on the big
//    joints, plus friction; thresholds 6 / 2 Nm); a 60 N push on the forearm (body 2) is
//    detected (|τ_ext| ~ 60 N × lever ≫ 6 Nm) and isolated on body 2 (r_u = 0 beyond the
//    contact link), from |i| alone.
#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <momenta/identification/current_sign_retrieval.h>
#include <momenta/residuals/unsigned_current_residual.h>
#include <momenta/robots/ur5.h>
#include <momenta/sim/plant/plant.h>

#include <CppUTest/TestHarness.h>

namespace {

using Robot = momenta::robots::ur5;
using Vec = Eigen::Matrix<double, Robot::kDof, 1>;
using momenta::sil::Plant;

Plant<Robot>::Options closed_architecture() {
  Plant<Robot>::Options o;
  o.integration_dt_s = 2.5e-4;
  o.drive = momenta::sil::DriveMode::kPositionLoop;
  o.position_kp << 4500.0, 3100.0, 575.0, 26.0, 10.0, 0.33;  // scenario 09's drive
  o.position_kd << 180.0, 125.0, 23.0, 1.0, 0.4, 0.013;
  o.friction = true;
  o.inertial_errors.sigma_mass_rel = 0.03;
  o.inertial_errors.sigma_com_m = 0.003;
  o.inertial_errors.sigma_inertia_rel = 0.10;
  o.inertial_errors.seed = 15;
  for (int j = 0; j < Robot::kDof; ++j) {
    o.motor_errors.torque_constant_scale[static_cast<std::size_t>(j)] = j % 2 == 0 ? 1.02 : 0.98;
    o.motor_errors.ripple_amplitude[static_cast<std::size_t>(j)] = 0.005;
  }
  return o;
}

Vec start_level() {
  Vec v;
  v << 7.0, 3.0, 2.5, 2.5, 2.5, 2.5;  // ε_on − ε_off >= 7.5σ: noise does not reopen
  return v;
}

struct Outcome {
  int segments = 0, right = 0;
  double min_confidence = 1.0;
  double max_free_over_threshold = 0.0;  // max_j |r_u,j| / threshold_j before the push
  double t_detect = -1.0;
  int isolated = -1;
  std::array<int, Robot::kDof> per_joint{};
  Vec max_model_error = Vec::Zero();  // max_t |w − τ_m| per joint in free motion (truth known)
};

// flip_model: the sign retrieval is fed −w (a wrong model), so the criterion must fail.
Outcome simulate(bool push, bool flip_model) {
  Plant<Robot> plant;
  std::string err;
  CHECK_TRUE_TEXT(plant.init(closed_architecture(), &err), err.c_str());
  Vec q0;
  q0 << 0.0, -1.0, 1.2, -1.77, -1.57, 0.0;
  plant.reset(q0, Vec::Zero());
  const double push_at = 5.0;
  if (push) {
    momenta::sil::ScriptedForce f;
    f.body = 2;  // forearm
    f.point_in_body_m = Eigen::Vector3d(0.2, 0.0, 0.0);
    f.direction_root = Eigen::Vector3d(0.0, 0.0, 1.0);
    f.profile.magnitude_N = 60.0;
    f.profile.start_s = push_at;
    f.profile.rise_s = 0.0;
    CHECK(plant.contacts().add_scripted_force(f, &err) >= 0);
  }
  const double T = 1e-3;
  momenta::UnsignedCurrentResidual<Robot>::Params rp;
  rp.residual = momenta::MomentumResidual<Robot>::Params::uniform(100.0);
  rp.threshold_Nm << 6.0, 6.0, 6.0, 2.0, 2.0, 2.0;
  momenta::UnsignedCurrentResidual<Robot> residual(rp);
  momenta::CurrentSignRetrieval<Robot, double, 256>::Params sp;
  sp.zero_level_Nm = Vec::Constant(1.0);   // 5 sigma of the 0.2 Nm current noise
  // ε_on: above the model error of w (max |w − τ_m|, printed; checked below) + 5σ noise.
  sp.start_level_Nm = start_level();
  momenta::CurrentSignRetrieval<Robot, double, 256> retrieval(sp);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.2);
  Vec a, w, phase;
  a << 0.6, 0.4, 0.5, 1.2, 1.2, 1.0;
  w << 3.3, 1.1, 2.1, 2.7, 3.1, 3.7;
  phase << 0.0, 0.5, 1.0, 1.5, 2.0, 2.5;
  std::vector<Vec> true_tau;
  true_tau.reserve(20000);
  momenta::FaultWord faults;
  Outcome out;
  const int steps = push ? 6000 : 20000;
  for (int k = 0; k < steps; ++k) {
    const double t = k * T;
    // smooth start: amplitude ramps in over 1 s
    const double ramp = t < 1.0 ? t * t * (3.0 - 2.0 * t) : 1.0;
    Vec q_ref;
    for (int j = 0; j < Robot::kDof; ++j) q_ref(j) = q0(j) + ramp * a(j) * (std::sin(w(j) * t + phase(j)) - std::sin(phase(j)));
    plant.set_command(q_ref);
    plant.advance(T);
    const Vec tau = plant.tau_motor();  // the drive's torque over the interval just ended
    Vec abs_tau;
    for (int j = 0; j < Robot::kDof; ++j) abs_tau(j) = std::abs(tau(j) + noise(rng));  // |i| k_t
    CHECK(residual.update(plant.q(), plant.qd(), abs_tau, Vec::Zero(), T, faults) == momenta::Status::kOk);
    if (!push) {
      const Vec model = flip_model ? Vec(-residual.total_torque()) : residual.total_torque();
      CHECK(retrieval.update(abs_tau, model, faults) == momenta::Status::kOk);
      true_tau.push_back(tau);
      if (t > 1.0) out.max_model_error = out.max_model_error.cwiseMax((residual.total_torque() - tau).cwiseAbs());
    }
    if (t > 1.0 && t < push_at)
      out.max_free_over_threshold =
          std::max(out.max_free_over_threshold, residual.residual().cwiseAbs().cwiseQuotient(rp.threshold_Nm).maxCoeff());
    if (push && t >= push_at && out.t_detect < 0.0 && residual.detected()) {
      out.t_detect = t;
      out.isolated = residual.isolated_body();
    }
  }
  CHECK_FALSE(faults.any());
  if (!push) {
    CHECK_EQUAL(0, retrieval.overflow());
    for (int j = 0; j < Robot::kDof; ++j)
      for (int s = 0; s < retrieval.segment_count(j); ++s) {
        const auto& seg = retrieval.segment(j, s);
        double sum = 0.0;
        for (int i = seg.first_sample; i <= seg.last_sample; ++i) sum += true_tau[static_cast<std::size_t>(i)](j);
        ++out.segments;
        ++out.per_joint[static_cast<std::size_t>(j)];
        out.right += (sum < 0.0 ? -1 : 1) == seg.sign() ? 1 : 0;
        if ((sum < 0.0 ? -1 : 1) != seg.sign() && !flip_model)
          std::printf("\n    wrong: joint %d samples %d..%d confidence %.3f sum %.3f", j, seg.first_sample, seg.last_sample, seg.confidence(), sum);
        out.min_confidence = std::min(out.min_confidence, seg.confidence());
      }
  }
  return out;
}

}  // namespace

TEST_GROUP(UnknownSignCurrents){};

TEST(UnknownSignCurrents, EverySegmentGetsItsRightSign) {
  const Outcome o = simulate(false, false);
  std::printf("\n  [ur5 closed architecture, 20 s multi-sine] sign retrieval: %d/%d segments right, min confidence %.3f; "
              "free-motion max |r_u|/threshold %.3f",
              o.right, o.segments, o.min_confidence, o.max_free_over_threshold);
  std::printf(" (segments per joint:");
  for (int n : o.per_joint) std::printf(" %d", n);
  std::printf("); max |w - tau_m|:");
  for (int j = 0; j < Robot::kDof; ++j) std::printf(" %.2f", o.max_model_error(j));
  CHECK(o.segments >= 12);  // the base joint changes sign several times: the criterion is not empty
  // The premise of the levels: the model error of w stays below ε_on − 5σ on every joint.
  CHECK(((o.max_model_error + Vec::Constant(1.0)).array() < start_level().array()).all());
  CHECK_EQUAL(o.segments, o.right);  // the seed's criterion: all segments' signs right
  CHECK(o.max_free_over_threshold < 1.0);
  const Outcome wrong = simulate(false, true);  // a sign-inverted model must fail the criterion
  CHECK(wrong.right < wrong.segments);
}

TEST(UnknownSignCurrents, SignFreeResidualDetectsAndIsolatesAPushOnTheForearm) {
  const Outcome o = simulate(true, false);
  std::printf("\n  [ur5 closed architecture] 60 N push on body 2 at 5 s: sign-free residual detected after %.1f ms, "
              "isolated body %d; free-motion max |r_u|/threshold %.3f",
              (o.t_detect - 5.0) * 1e3, o.isolated, o.max_free_over_threshold);
  CHECK(o.max_free_over_threshold < 1.0);
  CHECK(o.t_detect >= 5.0);
  // Within 2/K_I (20 ms: the filters reach 86 % of a step) + the drive's time constant
  // 1/ω = 20 ms (scenario 09: ω = 50 rad/s), the time the drive takes to answer the push.
  CHECK(o.t_detect < 5.04);
  CHECK_EQUAL(2, o.isolated);
}
