// StiffnessEstimator (identification/stiffness_estimator.h) on an analytic one-motor model:
// each joint of planar2r is a motor B θ̈ = τ_m − τ_e(δ, t), δ = θ − q, with the link clamped
// (q fixed), integrated here with RK4 at T/20 (independent of the estimator: the test's
// plant knows k(t), the estimator only B, τ_m, θ, θ̇, q).
//
// Claims and where each bound comes from:
//  1. Static load (τ_m = τ₀, θ at rest at δ₀ = τ₀/k): the residual anchored at r = 0 obeys
//     the seed's ṙ = K(−τ_e − r) sampled exactly: −r_k = τ₀ (1 − e^{−K k T}) (bound 1e-9 τ₀:
//     rounding). The naive ratio −r/δ then starts at k(1 − e^{−K t}) — 5 % low at t = 3/K —
//     while k̂ (regressor through the same filter) is exact from the first update, up to the
//     prior's weight: |k̂ − k| ≤ |k̂₀ − k| / (1 + P₀ Σ λ^{n−j} δ_f,j²) (recursive = batch
//     weighted least squares with the prior as one pseudo-sample).
//  2. Forced motion, constant k (and k₃): the residual integrates τ_m exactly (held) and
//     τ_e by the trapezoid, error T³/12 |τ̈_e| per step, i.e. a relative error in k̂ of
//     ≈ T² ω²/12 for motion at ω; the forcing is at ω = 2π·2 rad/s and the transient of the
//     damped motor mode (ω₀ = √(k/B) = 100 rad/s) is gone before the window: bound 1e-4 of k
//     (T²ω₀²/12 = 8e-4 is the worst case even for the motor mode; the window sees ω only).
//  3. Ramp k(t) = k₀ + ρ t at constant deflection: lag k − k̂ → ρ (1/K + T_f) (header, first order
//     in 1/K and T_f); checked within ±10 % (the higher orders: K T_f ≫ 1, T ≪ 1/K).
//  4. Unloaded spring (δ = 0): the guard holds k̂ at the prior, no update, excited() false.
//  5. Parameter and input checks (header "Checks").
#include <Eigen/Dense>

#include <momenta/identification/stiffness_estimator.h>
#include <momenta/robots/planar2r.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include <CppUTest/TestHarness.h>

namespace {

using Robot = momenta::robots::planar2r;
using V = Robot::Vector<double>;
using Estimator = momenta::StiffnessEstimator<Robot>;

constexpr double kT = 1e-3;       // controller period [s]
constexpr double kGain = 50.0;    // K [1/s]
constexpr double kB = 0.1;        // motor inertia [kg m^2]
constexpr double kStiffness = 1000.0;  // [Nm/rad]

Estimator::Params params(bool cubic = false) {
  Estimator::Params p;
  p.residual_gain_per_s = V::Constant(kGain);
  p.motor_inertia = V::Constant(kB);
  p.forgetting_time_s = V::Constant(0.5);
  p.initial_stiffness = V::Constant(500.0);
  p.initial_stiffness_std = V::Constant(1e4);
  p.min_deflection_rad = V::Constant(1e-3);
  p.max_deflection_rad = V::Constant(0.2);
  p.cubic = cubic;
  p.deflection_scale_rad = 0.02;
  p.initial_cubic_std = 1e4;
  return p;
}

// One motor per joint, link clamped at q = 0: B θ̈ = τ_m − τ_e(θ, t).
struct MotorModel {
  std::function<double(double t)> k = [](double) { return kStiffness; };
  double k3 = 0.0;  // [Nm/rad^3]
  V theta = V::Zero(), theta_dot = V::Zero();
  double tau_e(double t, double d) const { return k(t) * d + k3 * d * d * d; }
  void advance(double t0, const V& tau_m) {
    const int n = 20;
    const double h = kT / n;
    for (int s = 0; s < n; ++s) {
      const double t = t0 + s * h;
      for (int i = 0; i < 2; ++i) {
        auto acc = [&](double tt, double x) { return (tau_m(i) - tau_e(tt, x)) / kB; };
        const double x = theta(i), v = theta_dot(i);
        const double k1x = v, k1v = acc(t, x);
        const double k2x = v + 0.5 * h * k1v, k2v = acc(t + 0.5 * h, x + 0.5 * h * k1x);
        const double k3x = v + 0.5 * h * k2v, k3v = acc(t + 0.5 * h, x + 0.5 * h * k2x);
        const double k4x = v + h * k3v, k4v = acc(t + h, x + h * k3x);
        theta(i) = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
        theta_dot(i) = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
    }
  }
};

}  // namespace

TEST_GROUP(StiffnessEstimator){};

// Claim 1.
TEST(StiffnessEstimator, StaticLoadExactWhereTheRatioLagsByTheResidualsFirstOrderDynamics) {
  Estimator est(params());
  MotorModel m;
  const V tau0(20.0, -10.0);
  m.theta = tau0 / kStiffness;  // at rest at δ₀ = τ₀/k
  momenta::FaultWord faults;
  const double lambda = std::exp(-kT / 0.5);
  V info = V::Zero();  // Σ λ^{n−j} δ_f,j² per joint
  const int n3 = static_cast<int>(std::lround(3.0 / kGain / kT));  // t = 3/K
  double worst_k = 0.0;
  for (int k = 0; k <= n3; ++k) {
    const double t = k * kT;
    CHECK(est.update(m.theta, m.theta_dot, V::Zero(), tau0, kT, faults) == momenta::Status::kOk);
    const double decay = 1.0 - std::exp(-kGain * t);
    for (int i = 0; i < 2; ++i) {
      // the residual: the sampled first-order step response of the missing τ_e (seed)
      DOUBLES_EQUAL(tau0(i) * decay, est.elastic_torque()(i), 1e-9 * std::fabs(tau0(i)));
      const double delta_f = m.theta(i) * decay;
      if (std::fabs(delta_f) >= 1e-3) {
        CHECK(est.excited(i));
        info(i) = lambda * info(i) + delta_f * delta_f;
        const double bound = std::fabs(500.0 - kStiffness) / (1.0 + 1e8 * info(i)) + 1e-9 * kStiffness;
        const double err = std::fabs(est.stiffness()(i) - kStiffness);
        CHECK_TEXT(err <= bound, "k̂ beyond the prior-weight bound");
        worst_k = std::max(worst_k, err / bound);
      }
    }
    m.advance(t, tau0);
  }
  // the naive ratio at t = 3/K is 5 % low (e^{-3}); k̂ is not
  const double ratio = est.elastic_torque()(0) / m.theta(0);
  DOUBLES_EQUAL(kStiffness * (1.0 - std::exp(-3.0)), ratio, 1e-6 * kStiffness);
  DOUBLES_EQUAL(kStiffness, est.stiffness()(0), 1e-3);
  CHECK(faults.raw == 0u);
  std::printf("\n  static: k̂ - k at 3/K = %.3g Nm/rad (ratio -r/δ = %.1f), worst err/bound %.3f\n",
              est.stiffness()(0) - kStiffness, ratio, worst_k);
}

// Claim 2, linear and cubic spring.
static void forced_motion(bool cubic) {
  Estimator est(params(cubic));
  MotorModel m;
  m.k3 = cubic ? 4e5 : 0.0;  // 4e5 δ³ = 0.1 k δ at δ = 0.016 rad: a 30 % stiffer spring at 0.03 rad
  const double w = 2.0 * M_PI * 2.0, damping = 2.0 * 0.7 * std::sqrt(kStiffness * kB);
  auto tau_ff = [&](double t, int i) { return (i == 0 ? 15.0 : -8.0) + 10.0 * std::sin(w * t + i); };
  m.theta = V(15.0, -8.0) / kStiffness;
  momenta::FaultWord faults;
  V tau = V::Zero();
  const int n = 4000;
  double max_err = 0.0, max_err3 = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double t = k * kT;
    CHECK(est.update(m.theta, m.theta_dot, V::Zero(), tau, kT, faults) == momenta::Status::kOk);
    if (t >= 2.0) {  // after 4 T_f and many decays of the motor mode (1/(0.7 ω₀) = 14 ms)
      for (int i = 0; i < 2; ++i) {
        max_err = std::max(max_err, std::fabs(est.stiffness()(i) - kStiffness) / kStiffness);
        if (cubic) max_err3 = std::max(max_err3, std::fabs(est.cubic_coefficient()(i) - m.k3) / m.k3);
      }
    }
    for (int i = 0; i < 2; ++i) tau(i) = tau_ff(t, i) - damping * m.theta_dot(i);  // held over (t, t + T]
    m.advance(t, tau);
  }
  std::printf("\n  forced (%s): max |k̂ - k|/k = %.3g, max |k̂3 - k3|/k3 = %.3g\n", cubic ? "cubic" : "linear",
              max_err, max_err3);
  CHECK(max_err <= 1e-4);
  // k₃ is the coefficient of δ³ with δ ≤ 0.03 rad: its column is ~δ²/δ_s² = 2 smaller and
  // correlated with δ over this range, so its relative bound is that of k̂ times the
  // conditioning of the 2x2 normal matrix (≤ 50 here, printed by a run): 5e-3.
  if (cubic) CHECK(max_err3 <= 5e-3);
  CHECK(faults.raw == 0u);
}
TEST(StiffnessEstimator, ForcedMotionConstantLinearSpring) { forced_motion(false); }
TEST(StiffnessEstimator, ForcedMotionConstantCubicSpring) { forced_motion(true); }

// Claim 3.
TEST(StiffnessEstimator, RampedStiffnessLagsByGainAndMemory) {
  Estimator::Params p = params();
  const double tf = 0.2, rho = 2000.0;  // T_f [s]; k̇ [Nm/rad/s]
  p.forgetting_time_s = V::Constant(tf);
  Estimator est(p);
  MotorModel m;
  m.k = [&](double t) { return kStiffness + rho * t; };
  const double delta0 = 0.02;  // τ_m = k(t) δ₀ keeps δ ≈ δ₀ (the header's constant-δ case)
  m.theta = V::Constant(delta0);
  const double damping = 2.0 * 0.7 * std::sqrt(3000.0 * kB);
  momenta::FaultWord faults;
  V tau = V::Constant(kStiffness * delta0);
  const int n = 1000;  // 5 T_f: the start's transient e^{−5}
  for (int k = 0; k <= n; ++k) {
    const double t = k * kT;
    CHECK(est.update(m.theta, m.theta_dot, V::Zero(), tau, kT, faults) == momenta::Status::kOk);
    if (k == n) {
      const double lag = m.k(t) - est.stiffness()(0);
      const double expected = rho * (1.0 / kGain + tf);
      std::printf("\n  ramp: lag %.2f Nm/rad, ρ(1/K + T_f) = %.2f\n", lag, expected);
      DOUBLES_EQUAL(expected, lag, 0.1 * expected);
    }
    tau = V::Constant(m.k(t + kT) * delta0) - damping * m.theta_dot;
    m.advance(t, tau);
  }
}

// Claim 4.
TEST(StiffnessEstimator, GuardHoldsThePriorWhileTheSpringIsUnloaded) {
  Estimator est(params());
  MotorModel m;
  momenta::FaultWord faults;
  for (int k = 0; k < 200; ++k) {
    CHECK(est.update(m.theta, m.theta_dot, V::Zero(), V::Zero(), kT, faults) == momenta::Status::kOk);
    m.advance(k * kT, V::Zero());
  }
  CHECK(!est.excited(0));
  LONGS_EQUAL(0, est.updates(0));
  DOUBLES_EQUAL(500.0, est.stiffness()(0), 0.0);
  DOUBLES_EQUAL(1e8, est.stiffness_variance(0), 0.0);
}

// Claim 5.
TEST(StiffnessEstimator, RejectsBadParametersAndInputs) {
  Estimator::Params p = params();
  p.residual_gain_per_s(1) = 0.0;
  momenta::FaultWord bits;
  CHECK(p.validate(&bits) == momenta::Status::kInvalidParameter);
  CHECK((bits.raw & momenta::fault::kBadGain) != 0u);
  p = params();
  p.min_deflection_rad(0) = 0.5;  // above max_deflection_rad
  bits = momenta::FaultWord{};
  CHECK(p.validate(&bits) == momenta::Status::kInvalidParameter);
  CHECK((bits.raw & momenta::fault::kBadThreshold) != 0u);

  Estimator bad(p);
  momenta::FaultWord f;
  CHECK(bad.update(V::Zero(), V::Zero(), V::Zero(), V::Zero(), kT, f) == momenta::Status::kInvalidParameter);
  CHECK((f.raw & momenta::fault::kBadThreshold) != 0u);

  Estimator est(params());
  const V theta = V::Constant(0.02), tau = V::Constant(20.0);
  f = momenta::FaultWord{};
  CHECK(est.update(theta, V::Zero(), V::Zero(), tau, -kT, f) == momenta::Status::kInvalidInput);  // a bad dt_s argument is bad input (faults.h contract)
  CHECK((f.raw & momenta::fault::kBadSampleTime) != 0u);
  for (int k = 0; k < 50; ++k) CHECK(est.update(theta, V::Zero(), V::Zero(), tau, kT, f) == momenta::Status::kOk);
  const double k_before = est.stiffness()(0);
  const V nan_q = V::Constant(std::nan(""));
  f = momenta::FaultWord{};
  CHECK(est.update(theta, V::Zero(), nan_q, tau, kT, f) == momenta::Status::kInvalidInput);
  CHECK((f.raw & momenta::fault::kNonFiniteInput) != 0u);
  f = momenta::FaultWord{};
  CHECK(est.update(V::Constant(0.5), V::Zero(), V::Zero(), tau, kT, f) == momenta::Status::kInvalidInput);
  CHECK((f.raw & (momenta::fault::kSensorRange | momenta::fault::kPositionJump)) != 0u);
  DOUBLES_EQUAL(k_before, est.stiffness()(0), 0.0);  // held
  // the next good sample re-anchors: τ̂_e restarts from 0 with the regressor filters
  f = momenta::FaultWord{};
  CHECK(est.update(theta, V::Zero(), V::Zero(), tau, kT, f) == momenta::Status::kOk);
  DOUBLES_EQUAL(0.0, est.elastic_torque()(0), 0.0);
  DOUBLES_EQUAL(k_before, est.stiffness()(0), 0.0);
}

// Every member compiles in single precision too (-Wconversion above), as on the FPU targets.
template class momenta::StiffnessEstimator<momenta::robots::planar2r, float>;
