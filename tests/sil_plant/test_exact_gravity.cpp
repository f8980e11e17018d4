// Exact gravity cancellation for elastic joints (De Luca & Flacco, CDC 2010;
// core/include/momenta/reaction/elastic_gravity_cancellation.h) on the elastic SIL plant.
//
// Three elastic Panda plants from the same rest state, driven by the same gravity-free motor
// PD τ₀ = K_P(θ_d(t) − θ₀) − K_D θ̇₀ toward a smooth motor reference θ_d(t):
//   R  reference: the truth model WITHOUT gravity, θ₀ = θ   →  q₀(t)
//   E  with gravity, τ = τ_g + τ₀(θ₀, θ̇₀), τ_g and θ₀ = θ − K⁻¹g(q), θ̇₀ = θ̇ − K⁻¹ġ
//      from ElasticGravityCancellation (full state q, q̇, θ, θ̇)
//   Q  with gravity, the quasi-static law τ = ḡ(θ) + τ₀(θ − K⁻¹ḡ(θ), θ̇) (ḡ of
//      elastic_gravity.h; equal to E's at rest)
// Theorem (header, eq. (3)-(7)): in continuous time q_E(t) = q₀(t) exactly when the model is
// the plant's (nominal truth, no joint damping, no friction: the law's D_q = D_θ = 0).
// Sampled at T with the command held (zero-order hold), E deviates from R only through
// the hold, an O(T) error: halving T must halve it (ratio 2; accepted >= 1.6). Q's error
// is the dropped D_θK⁻¹ġ + BK⁻¹g̈ and ḡ(θ) − g(q) during motion, a property of the law, not
// of T: it must not shrink with T (ratio <= 1.2) and must exceed E's by >= 10x. The figures
// printed are the report's.
#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <string>

#include <momenta/control/elastic_gravity.h>
#include <momenta/reaction/elastic_gravity_cancellation.h>
#include <momenta/robots/panda.h>
#include <momenta/sim/plant/plant.h>

#include <CppUTest/TestHarness.h>

namespace {

using Robot = momenta::robots::panda;
using Vec = Eigen::Matrix<double, Robot::kDof, 1>;
using momenta::sil::Plant;

constexpr double kStiffness = 2000.0;   // [Nm/rad]: soft enough that B K⁻¹ g̈ matters
constexpr double kMotorInertia = 0.4;   // [kg m²] (as tests/sil_plant/test_energy.cpp)

Plant<Robot>::Options elastic_options(bool gravity) {
  Plant<Robot>::Options o;
  o.elastic = true;
  o.stiffness_Nm_per_rad.setConstant(kStiffness);
  o.damping_Nms_per_rad.setZero();  // the law's model has no relative joint damping
  o.motor_inertia_kgm2.setConstant(kMotorInertia);
  o.friction = false;
  o.torque_limit_Nm.setZero();
  if (!gravity) o.truth_model.gravity.setZero();
  return o;
}

enum class Law { kReference, kExact, kQuasiStatic };

struct Trace {
  double max_dev = 0.0;      // max_t |q(t) − q₀(t)|_∞ [rad]
  double max_travel = 0.0;   // max_t |q₀(t) − q₀(0)|_∞ [rad]
  double max_tau_g_minus_g = 0.0;  // max_t |τ_g − g(q)|_∞ on E [Nm]: the dynamic terms
};

// Runs R and one gravity plant side by side for `duration` s at control period T.
Trace simulate(Law law, double T, double duration) {
  Plant<Robot> ref, arm;
  std::string err;
  Plant<Robot>::Options o = elastic_options(true);
  o.integration_dt_s = std::min(1e-4, T);
  CHECK_TRUE_TEXT(arm.init(o, &err), err.c_str());
  Plant<Robot>::Options oref = elastic_options(false);
  oref.integration_dt_s = o.integration_dt_s;
  CHECK_TRUE_TEXT(ref.init(oref, &err), err.c_str());
  Vec q0;
  q0 << 0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8;
  ref.reset(q0, Vec::Zero());
  arm.reset(q0, Vec::Zero());  // θ(0) = q0 + K⁻¹ g(q0): θ₀(0) = θ_ref(0) = q0, eq. (3)

  momenta::ElasticGravityCancellation<Robot>::Params p;
  p.stiffness_Nm_per_rad.setConstant(kStiffness);
  p.motor_inertia_kgm2.setConstant(kMotorInertia);
  const momenta::ElasticGravityCancellation<Robot> exact(p);
  const momenta::ElasticGravity<Robot> quasi(momenta::ElasticGravity<Robot>::Params::uniform(kStiffness, 16));
  Vec kp, kd, amplitude;
  kp << 600, 600, 400, 400, 100, 100, 100;
  kd << 60, 60, 40, 40, 10, 10, 10;
  amplitude << 0.5, 0.4, 0.5, 0.5, 0.6, 0.5, 0.6;
  const double w = 2.0 * M_PI * 0.6;  // θ_d(t) = q0 + a (1 − cos ωt): smooth start at rest
  momenta::FaultWord faults;
  Trace tr;
  const long steps = std::lround(duration / T);
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * T;
    const Vec theta_d = q0 + amplitude * (1.0 - std::cos(w * t));
    ref.set_command(kp.cwiseProduct(theta_d - ref.theta()) - kd.cwiseProduct(ref.theta_dot()));
    Vec tau;
    if (law == Law::kExact) {
      momenta::ElasticGravityCancellation<Robot>::Output out;
      CHECK(exact.compute(arm.q(), arm.qd(), arm.theta(), arm.theta_dot(), out, faults) == momenta::Status::kOk);
      tau = out.tau_g + kp.cwiseProduct(theta_d - out.theta0) - kd.cwiseProduct(out.theta0_dot);
      tr.max_tau_g_minus_g = std::max(tr.max_tau_g_minus_g, (out.tau_g - out.g).cwiseAbs().maxCoeff());
    } else {
      Vec q_bar, g_bar;
      CHECK(quasi.link_position_and_gravity(arm.theta(), q_bar, g_bar, faults) == momenta::Status::kOk);
      const Vec theta0 = arm.theta() - g_bar / kStiffness;
      tau = g_bar + kp.cwiseProduct(theta_d - theta0) - kd.cwiseProduct(arm.theta_dot());
    }
    arm.set_command(tau);
    ref.advance(T);
    arm.advance(T);
    tr.max_dev = std::max(tr.max_dev, (arm.q() - ref.q()).cwiseAbs().maxCoeff());
    tr.max_travel = std::max(tr.max_travel, (ref.q() - q0).cwiseAbs().maxCoeff());
  }
  CHECK_FALSE(arm.diverged() || ref.diverged());
  CHECK_FALSE(faults.any());
  return tr;
}

}  // namespace

TEST_GROUP(ExactElasticGravity){};

TEST(ExactElasticGravity, LinkFollowsTheGravityFreeMotionWhereTheQuasiStaticLawDoesNot) {
  const double duration = 2.0;
  const Trace e1 = simulate(Law::kExact, 1e-3, duration);
  const Trace e2 = simulate(Law::kExact, 5e-4, duration);
  const Trace q1 = simulate(Law::kQuasiStatic, 1e-3, duration);
  const Trace q2 = simulate(Law::kQuasiStatic, 5e-4, duration);
  std::printf("\n  [panda, K %.0f Nm/rad, B %.1f kg m2, %.1f s] max |q - q0|: exact %.3e rad (T 1 ms), %.3e rad "
              "(T 0.5 ms), ratio %.2f; quasi-static g_bar(theta) %.3e rad (1 ms), %.3e rad (0.5 ms), ratio %.2f; "
              "travel of q0 %.3f rad; max |tau_g - g| %.3f Nm",
              kStiffness, kMotorInertia, duration, e1.max_dev, e2.max_dev, e1.max_dev / e2.max_dev, q1.max_dev,
              q2.max_dev, q1.max_dev / q2.max_dev, e1.max_travel, e1.max_tau_g_minus_g);
  CHECK(e1.max_travel > 0.5);                 // the reference really moves
  CHECK(e1.max_dev / e2.max_dev > 1.6);       // exact: only the O(T) hold error (ratio 2)
  CHECK(q1.max_dev / q2.max_dev < 1.2);       // quasi-static: an error of the law, not of T
  CHECK(q2.max_dev > 10.0 * e2.max_dev);      // and >= 10x the exact law's
}
