// Payload identification with inertia (identification/payload_dynamic.h) on the Panda,
// checked against an independent model: the SIL truth plant's run-time RNEA / CRBA
// (platform/sil rigid_body_model.h, Featherstone 2008; its own code, not the generated
// functions the regressor uses), with the payload merged into the tip body as a rigid body.
#include <momenta/estimation/reduced_order_velocity_observer.h>
#include <momenta/identification/payload_dynamic.h>
#include <momenta/residuals/momentum_residual.h>
#include <momenta/robots/panda.h>
#include <momenta/sim/plant/rigid_body_model.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>

#include <CppUTest/TestHarness.h>

using Panda = momenta::robots::panda;
using momenta::FaultWord;
using momenta::Status;
namespace fault = momenta::fault;

namespace {
using V = Panda::Vector<double>;
using M7 = Panda::Matrix<double>;
using Dyn = momenta::PayloadDynamics<Panda, double>;
using Estimator = momenta::PayloadInertialEstimator<Panda, double>;
using P10 = Dyn::Params10;
using Model = momenta::sil::RigidBodyModel<7>;
using Eval = momenta::sil::RigidBodyDynamics<7>;
constexpr int kBody = Panda::kTipBody;

// A gripper-sized tool: 1.5 kg, CoM 3 / -2 / 12 cm from the last body's origin (the flange
// is at 0.107 m), inertia about its CoM of a 0.16 m x 0.08 m x 0.06 m box, rotated 0.3 rad
// about z (off-diagonal terms): I = m/12 (b²+c², a²+c², a²+b²).
constexpr double kMass = 1.5;
const Eigen::Vector3d kCom(0.03, -0.02, 0.12);
Eigen::Matrix3d inertia_com() {
  const double a = 0.16, b = 0.08, c = 0.06;
  const Eigen::Vector3d d(kMass / 12.0 * (b * b + c * c), kMass / 12.0 * (a * a + c * c), kMass / 12.0 * (a * a + b * b));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return R * d.asDiagonal() * R.transpose();
}
P10 truth_pi() { return Dyn::parameters(kMass, kCom, inertia_com()); }
Model arm() { return Model::from_robot<Panda>(); }
Model arm_with_payload() {
  Model m = arm();
  m.add_rigid_body(kBody, kMass, kCom, inertia_com());
  return m;
}

V ready_pose() {
  V q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}

std::uint64_t lcg_state = 42u;
double uniform(double lo, double hi) {
  lcg_state = lcg_state * 6364136223846793005ull + 1442695040888963407ull;
  return lo + (hi - lo) * (static_cast<double>(lcg_state >> 11) / 9007199254740992.0);
}
V random_vec(double lo, double hi) {
  V v;
  for (int j = 0; j < 7; ++j) v(j) = uniform(lo, hi);
  return v;
}

// Eleven small motions from the ready pose and back (cosine blend, 0.8 s out, 0.8 s back,
// 0.3 s rest): the wrist rotates about each of its axes (ω, ω̇ excite the inertia), the
// shoulder and elbow tilt it (gravity in varied body directions excites m c).
// Amplitudes [rad] per joint.
const double kMotions[11][7] = {
    {0, 0, 0, 0, 0, 0, 1.0},  {0, 0, 0, 0, 0, 0.8, 0},    {0, 0, 0, 0, 1.0, 0, 0},   {0, 0, 0, 0, 0.8, 0.6, -0.8},
    {0, 0, 0, 0, -0.9, -0.6, 1.0}, {0, 0.3, 0, 0.3, 0, 0, 0}, {0.4, 0, 0, 0, 0, 0.5, 0}, {0, 0, 0.5, 0, 0.6, 0, 0.6},
    {0, 0, 0, -0.3, 0, -0.8, -0.9}, {0, 0, 0, 0, 0.7, -0.7, 0.7}, {0, -0.2, 0, 0, -0.8, 0.8, 0}};
constexpr double kOut = 0.8, kRest = 0.3, kFirstRest = 1.0;
constexpr double kMotionPeriod = 2.0 * kOut + kRest;
constexpr double kDuration = kFirstRest + 11 * kMotionPeriod;
void reference(double t, V& q, V& qd, V& qdd) {
  q = ready_pose();
  qd.setZero();
  qdd.setZero();
  if (t < kFirstRest) return;
  const int i = static_cast<int>((t - kFirstRest) / kMotionPeriod);
  if (i >= 11) return;
  double s = t - kFirstRest - i * kMotionPeriod;
  if (s >= 2.0 * kOut) return;
  // 0 -> 1 -> 0 over 2 kOut: (1 - cos(π s / kOut)) / 2
  const double w = M_PI / kOut;
  const double x = 0.5 - 0.5 * std::cos(w * s), xd = 0.5 * w * std::sin(w * s), xdd = 0.5 * w * w * std::cos(w * s);
  for (int j = 0; j < 7; ++j) {
    q(j) += kMotions[i][j] * x;
    qd(j) = kMotions[i][j] * xd;
    qdd(j) = kMotions[i][j] * xdd;
  }
}

struct RunResult {
  Estimator::Estimate estimate;
  Status status = Status::kOk;
  double max_residual = 0.0;         // max_t max_j |r_j| after the first rest
  double observer_error_rms = 0.0;   // RMS over t and joints of q̇ − v, after the first rest
  double residual_norm = 0.0;        // sqrt(Σ_t ‖r‖²) over the accumulated cycles
};

// The Panda carrying the payload (truth: RNEA/CRBA of rigid_body_model.h with the payload
// merged, RK4 at 1 ms), computed-torque control on the payload-free generated model along the
// motions above, encoder quantisation δ = 2.4e-5 rad (2^-18 rev, the shipped scenarios'), motor
// torque noise uniform ±0.03 Nm; the momentum residual (K_I = 25/s) on the true velocity (the
// velocity source is not what this test is about) and the reduced-order observer (k0 = 50/s)
// on the encoder. payload: nullptr = unknown to the model; else its π as known torque
// (PayloadDynamics::known_torque_implicit) for both. with_payload = false: the arm alone.
// residual_on_observer: the residual gets the observer's velocity instead of the true one.
RunResult run_arm(const P10* payload, bool with_payload, Estimator* est, bool residual_on_observer = false) {
  constexpr double T = 1e-3, delta = 2.3968e-5;
  const Model truth = with_payload ? arm_with_payload() : arm();
  const Eval eval(truth);
  momenta::MomentumResidual<Panda, double> residual(momenta::MomentumResidual<Panda, double>::Params::uniform(25.0));
  momenta::ReducedOrderVelocityObserver<Panda, double> observer;
  V q = ready_pose(), qd = V::Zero(), tau_prev = V::Zero(), known_prev = V::Zero();
  auto quantise = [&](const V& x) {
    V y;
    for (int j = 0; j < 7; ++j) y(j) = delta * std::round(x(j) / delta);
    return y;
  };
  FaultWord f;
  CHECK(observer.reset(quantise(q), V::Zero(), f) == Status::kOk);
  lcg_state = 7u;
  RunResult out;
  double err2 = 0.0;
  long n_err = 0;
  const long steps = static_cast<long>(kDuration / T);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * T;
    const V q_m = quantise(q);
    V tau_m = tau_prev;
    for (int j = 0; j < 7; ++j) tau_m(j) += uniform(-0.03, 0.03);
    if (k > 0) CHECK(observer.update(q_m, V(tau_m + known_prev), T, f) == Status::kOk);
    CHECK(residual.update(q_m, residual_on_observer ? observer.velocity() : qd, tau_m, known_prev, T, f) == Status::kOk);
    if (est != nullptr) CHECK(est->update(q_m, residual.residual(), t >= kFirstRest, f) == Status::kOk);
    if (t >= kFirstRest) {
      out.max_residual = std::fmax(out.max_residual, residual.residual().cwiseAbs().maxCoeff());
      out.residual_norm += residual.residual().squaredNorm();
      err2 += (qd - observer.velocity()).squaredNorm();
      n_err += 7;
    }
    // computed torque on the payload-free model (velocity: the observer's)
    V q_d, qd_d, qdd_d;
    reference(t + T, q_d, qd_d, qdd_d);
    M7 M;
    V c, g;
    const V v = observer.velocity();
    Panda::mass_matrix(q_m, M);
    Panda::coriolis_torque(q_m, v, c);
    Panda::gravity_torque(q_m, g);
    const V tau = M * (qdd_d + 400.0 * (q_d - q_m) + 40.0 * (qd_d - v)) + c + g;
    V known = V::Zero();
    if (payload != nullptr) CHECK(Dyn::known_torque_implicit(kBody, *payload, q_m, v, M, V(c + g), tau, known));
    // RK4 of the truth
    auto acc = [&](const V& qq, const V& vv) {
      V a;
      eval.forward_dynamics(qq, vv, tau, a);
      return a;
    };
    const V k1v = acc(q, qd), k1q = qd;
    const V k2q = qd + 0.5 * T * k1v, k2v = acc(V(q + 0.5 * T * k1q), k2q);
    const V k3q = qd + 0.5 * T * k2v, k3v = acc(V(q + 0.5 * T * k2q), k3q);
    const V k4q = qd + T * k3v, k4v = acc(V(q + T * k3q), k4q);
    q += T / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
    qd += T / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    tau_prev = tau;
    known_prev = known;
  }
  CHECK_FALSE(f.any());
  out.observer_error_rms = std::sqrt(err2 / static_cast<double>(n_err));
  out.residual_norm = std::sqrt(out.residual_norm);
  if (est != nullptr) {
    FaultWord e;
    out.status = est->estimate(e);
    out.estimate = est->last_estimate();
  }
  return out;
}
}  // namespace

TEST_GROUP(PayloadDynamic){};

// τ_p = Y(q, q̇, q̈) π is the payload's share of the arm's inverse dynamics, and M_p, h_p its
// share of M and of the bias, on random states, against the independent RNEA/CRBA. Bound:
// double round-off of two O(100 Nm) evaluations (1e-9 Nm, ~1e4 ulps).
TEST(PayloadDynamic, RegressorIsThePayloadsShareOfAnIndependentInverseDynamics) {
  const Eval a(arm()), ap(arm_with_payload());
  const P10 pi = truth_pi();
  lcg_state = 1u;
  for (int n = 0; n < 20; ++n) {
    const V q = random_vec(-2.5, 2.5), qd = random_vec(-2.0, 2.0), qdd = random_vec(-10.0, 10.0);
    V t0, t1;
    a.inverse_dynamics(q, qd, qdd, t0);
    ap.inverse_dynamics(q, qd, qdd, t1);
    Dyn::Regressor Y;
    CHECK(Dyn::regressor(kBody, q, qd, qdd, Y));
    CHECK((Y * pi - (t1 - t0)).cwiseAbs().maxCoeff() < 1e-9);
    M7 M0, M1, Mp;
    V b0, b1, hp;
    a.mass_matrix(q, M0);
    ap.mass_matrix(q, M1);
    a.bias_torque(q, qd, b0);
    ap.bias_torque(q, qd, b1);
    CHECK(Dyn::mass_and_bias(kBody, pi, q, qd, Mp, hp));
    CHECK((Mp - (M1 - M0)).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((hp - (b1 - b0)).cwiseAbs().maxCoeff() < 1e-9);
    // the implicit known torque is −τ_p at the acceleration the loaded arm really has
    V qdd_true;
    const V tau = random_vec(-20.0, 20.0);
    ap.forward_dynamics(q, qd, tau, qdd_true);
    V known;
    CHECK(Dyn::known_torque_implicit(kBody, pi, q, qd, M0, b0, tau, known));
    CHECK((known + Y * pi).norm() > 0.0);  // Y was at another q̈: not the same number
    Dyn::Regressor Yt;
    Dyn::regressor(kBody, q, qd, qdd_true, Yt);
    CHECK((known + Yt * pi).cwiseAbs().maxCoeff() < 1e-9);
  }
  // a bad body index is refused, not evaluated
  Dyn::Regressor Y;
  CHECK_FALSE(Dyn::regressor(7, ready_pose(), V::Zero(), V::Zero(), Y));
  CHECK(Y.isZero(0.0));
}

// The ten parameters from eleven small motions (~21 s). Per-parameter bound = noise + method:
//  noise: the LS standard deviation σ_i (white-residual approximation, payload_dynamic.h)
//    inflated by the residual's noise correlation — first-order filtered noise has
//    (1 + a)/(1 − a) ≈ 2/(K_I T) = 80 samples per independent one, so the spread is ≈ √80 ≈ 9 σ_i;
//    three standard deviations: 27 σ_i;
//  method: the state-variable filter's commutation error L[Y(q)] − Y(L[q]) is second order:
//    its impulse response ω² t e^{−ωt} has variance 2/ω², which leaves ≈ (1/ω²) Y'' q̇², i.e. a
//    torque error ‖ε‖ <= (v_max/ω_f)² ‖y‖ (v_max = 1.0 rad x π/(2 x 0.8 s) = 1.96 rad/s, the
//    largest reference speed; ‖y‖ = sqrt(Σ‖r‖²)); through the LS, |δπ_i| = |e_iᵀA⁻¹Y_Fᵀε| <=
//    sqrt((A⁻¹)_ii) ‖ε‖ = (σ_i/σ̂) ‖ε‖ (Cauchy–Schwarz), σ̂ = fit RMS.
// And the physical figures: mass within 1 % and CoM within 5 mm (the seed's scenario-06
// bounds), the inertia about the CoM within 10 % of its largest moment.
// Measured: m 1.50006 kg, CoM error 0.14 mm, max |ΔI_c| 8.9e-5 kg m² (2.4 % of 3.65e-3),
// excitation 0.070, fit RMS 2.3e-3 Nm, 20,901 samples; the largest error 57 σ_i (m c_x).
TEST(PayloadDynamic, TenParametersFromElevenSmallMotions) {
  Estimator est;
  const RunResult r = run_arm(nullptr, true, &est);
  CHECK(r.status == Status::kOk);
  const auto& e = r.estimate;
  CHECK(e.accepted);
  const P10 pi = truth_pi();
  const double v_max = 1.0 * M_PI / (2.0 * kOut), w_f = est.params().filter_rad_s;
  const double method = (v_max / w_f) * (v_max / w_f) * r.residual_norm / e.fit_rms;
  for (int i = 0; i < 10; ++i) CHECK(std::fabs(e.pi(i) - pi(i)) <= (27.0 + method) * e.sigma(i));
  DOUBLES_EQUAL(kMass, e.mass, 0.01 * kMass);
  CHECK((e.com - kCom).norm() < 5e-3);
  const double scale = inertia_com().cwiseAbs().maxCoeff();
  CHECK((e.inertia_com - inertia_com()).cwiseAbs().maxCoeff() < 0.1 * scale);
}

// The residual on the observer's velocity (as in the SIL pipeline): r ≈ K_I/(s+K_I) k0/(s+k0) τ_K
// (payload_dynamic.h), so the regressor needs the observer's lag too (observer_gain_per_s = k0):
// with it the seed's figures hold (mass 1 %, CoM 5 mm; inertia 10 % of its largest moment),
// without it the inertia about the CoM is wrong by more than that (the lag mismatch is taken
// for inertia).
TEST(PayloadDynamic, ResidualOnTheObserverVelocityNeedsTheObserverLagInTheRegressor) {
  Estimator::Params p;
  p.observer_gain_per_s = 50.0;  // the observer's k0 in run_arm
  Estimator with_lag(p);
  const RunResult a = run_arm(nullptr, true, &with_lag, true);
  CHECK(a.status == Status::kOk);
  const double scale = inertia_com().cwiseAbs().maxCoeff();
  DOUBLES_EQUAL(kMass, a.estimate.mass, 0.01 * kMass);
  CHECK((a.estimate.com - kCom).norm() < 5e-3);
  CHECK((a.estimate.inertia_com - inertia_com()).cwiseAbs().maxCoeff() < 0.1 * scale);
  Estimator without_lag;
  const RunResult b = run_arm(nullptr, true, &without_lag, true);
  CHECK((b.estimate.inertia_com - inertia_com()).cwiseAbs().maxCoeff() > 0.1 * scale);
}

// After the model update the residual and the observer see the payload-carrying arm: the
// observer's velocity error returns to the level of the arm without payload (bound: 1.5x that
// level — what is left is noise, the estimate's error and the ZOH of the observer), from a
// level several times above it with the payload unknown (bias M⁻¹ τ_p / k0).
// Measured: observer velocity error RMS 0.337 rad/s with the payload unknown, 4.643e-3 after
// the update, 4.641e-3 for the arm without payload; max |r| 8.31 Nm before, 0.0139 Nm after.
TEST(PayloadDynamic, ObserverAndResidualUnbiasedAfterIdentification) {
  Estimator est;
  const RunResult id = run_arm(nullptr, true, &est);
  CHECK(id.estimate.accepted);
  const RunResult bare = run_arm(nullptr, false, nullptr);
  const RunResult after = run_arm(&id.estimate.pi, true, nullptr);
  CHECK(id.observer_error_rms > 3.0 * bare.observer_error_rms);
  CHECK(after.observer_error_rms < 1.5 * bare.observer_error_rms);
  // residual: the payload's ~1.5 kg x 9.81 x lever ~ Nm before, noise + estimate error after
  CHECK(id.max_residual > 10.0 * after.max_residual);
}

// Without motion the inertia is unobservable: the same run with the arm held at one pose
// gives an ill-conditioned normal matrix, refused with a clear status; too few samples,
// non-finite input and bad parameters are refused too.
TEST(PayloadDynamic, RefusesUnexcitedTooFewBadInputAndBadParameters) {
  Estimator est;
  FaultWord f;
  const Model truth = arm_with_payload();
  V g;
  Eval(truth).gravity_torque(ready_pose(), g);
  V g0;
  Panda::gravity_torque(ready_pose(), g0);
  const V r = -(g - g0);  // the settled residual of the payload's gravity at rest
  for (int k = 0; k < 2000; ++k) CHECK(est.update(ready_pose(), r, true, f) == Status::kOk);
  FaultWord a;
  CHECK(est.estimate(a) == Status::kIllConditioned);
  CHECK(a.has(fault::kIllConditioned));
  CHECK(a.has(fault::kEstimateRejected));
  CHECK_FALSE(est.last_estimate().accepted);
  CHECK(est.last_estimate().excitation < 1e-6);

  est.reset();
  for (int k = 0; k < 10; ++k) CHECK(est.update(ready_pose(), r, true, f) == Status::kOk);
  FaultWord b;
  CHECK(est.estimate(b) == Status::kNotInitialised);
  CHECK(b.has(fault::kNotInitialised));

  V bad = r;
  bad(3) = std::nan("");
  FaultWord c;
  CHECK(est.update(ready_pose(), bad, true, c) == Status::kInvalidInput);
  CHECK(c.has(fault::kNonFiniteInput));
  CHECK_EQUAL(10, est.samples());

  Estimator::Params p;
  p.filter_rad_s = 600.0;  // ω_f T = 0.6: the semi-implicit Euler filter would be too coarse
  FaultWord d;
  CHECK(p.validate(&d) == Status::kInvalidParameter);
  CHECK(d.has(fault::kBadGain));
  p = Estimator::Params{};
  p.min_samples = 9;
  CHECK(p.validate() == Status::kInvalidParameter);
  Estimator broken(p);
  FaultWord e;
  CHECK(broken.update(ready_pose(), r, true, e) == Status::kInvalidParameter);
  CHECK(e.has(fault::kBadThreshold));
}
