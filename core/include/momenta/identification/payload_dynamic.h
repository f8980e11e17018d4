// Momenta — payload identification with inertia from a few small motions, and the payload in
// the observer's / residual's model after identification (seed: "Need for a good dynamic
// model …": "~10 small motions are sufficient to capture the mass and CoM of a payload
// (becoming part of dynamic parameters of the last link)"; Gaz & De Luca, IROS 2017).
// payload.h is the static, gravity-only variant (4 parameters from resting poses).
//
// Parameters (the standard 10 inertial parameters of a rigid body, Khalil & Dombre 2002
// §9.3): π = (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz), c the CoM and I_o
// the inertia about the ORIGIN of body b (normally the tip body), body axes;
// I_o = I_c + m (‖c‖² 1 − c cᵀ) (parallel axes).
//
// Newton–Euler regressor. With (body-frame coordinates) ω, ω̇ the body's angular velocity and
// acceleration, a the classical acceleration of its origin and ā = a − Rᵀ g₀, the wrench the
// arm must apply to the payload at the body origin is (Newton–Euler about a non-CoM point)
//   f = m ā + ω̇ × (m c) + ω × (ω × (m c))
//   n = I_o ω̇ + ω × (I_o ω) + (m c) × ā
// — linear in π: [f; n] = Y_W(ω, ω̇, ā) π, Y_W 6 x 10:
//   f rows: [ ā | [ω̇]× + [ω]×[ω]× | 0 ],   n rows: [ 0 | −[ā]× | L(ω̇) + [ω]× L(ω) ],
//   L(w) I = I_o w  (L 3 x 6 in the order above).
// The joint torque the payload demands is τ_p = J_oᵀ R f + J_ωᵀ R n = Y(q, q̇, q̈) π (J_o, J_ω
// the root-frame rows of the body-origin Jacobian, R the body rotation; a = J_o q̈ + J̇_o q̇,
// ω = Rᵀ J_ω q̇, ω̇ = Rᵀ(J_ω q̈ + J̇_ω q̇)). Static (q̇ = q̈ = 0): Y's first four columns are
// payload.h's regressor with the sign of y = τ − g.
//
// What the residual of the payload-free model sees: τ_K = −τ_p (the payload pushes on the
// arm), filtered: r = F(s)[−Y π], F(s) = K_I/(s + K_I) (momentum_residual.h). The lag is
// accounted for by filtering the regressor with the same filter, Y_F = F(s)[Y] (π is constant,
// so F[Y π] = F[Y] π exactly: Slotine & Li, "Applied Nonlinear Control" §9.1's filtered
// regressor), discretised as the residual is: Y_F,k = a Y_F,k−1 + (1 − a)(Y_k + Y_k−1)/2,
// a = exp(−K_I T) (the residual's ZOH form on the trapezoidal mean of the interval).
//
// Residual fed by the reduced-order observer's velocity v (not the true q̇): the observer
// error e = q̇ − v obeys M ė ≈ −k0 M e + τ_K (reduced_order_velocity_observer.h, Coriolis terms
// neglected), and the residual built on v sees τ_K − d/dt(M e) ≈ k0 M e, so
// r ≈ K_I/(s + K_I) · k0/(s + k0) τ_K: a second first-order lag. Params::observer_gain_per_s = k0
// puts the same lag in the regressor (Y_O,k = b Y_O,k−1 + (1 − b)(Y_k + Y_k−1)/2, b = exp(−k0 T),
// the observer's exact per-sample contraction, then F on Y_O); 0 = a residual on a velocity
// without that lag.
//
// Velocity and acceleration: a filtered estimate, not the trajectory reference — before the
// model update the controller does not know the payload either, so the arm does not follow
// the reference's acceleration (on a Panda wrist under computed torque the payload's gravity
// alone is a steady error of ~M⁻¹τ_p/k_p ~ 0.3 rad). The estimate is a state-variable filter
// on the measured q (Gautier's "parallel filtering"): L(s) = ω_f²/(s² + 2ω_f s + ω_f²) gives
// q_f, q̇_f, q̈_f consistently (q̇_f, q̈_f its states, no differencing), and the same L is applied
// to r, so both sides carry the same delay: −L[r] = L F[Y(q,q̇,q̈)] π ≈ F[Y(q_f, q̇_f, q̈_f)] π.
// The "≈" (Y is nonlinear in q, q̇) is second order in (motion bandwidth / ω_f); ω_f = 60 rad/s
// against ~1 Hz small motions. Noise: encoder quantisation δ through s²L(s) gives
// σ(q̈_f) ~ δ ω_f^2.5 √T / 2 (white-noise approximation), ~3e-3 rad/s² for δ = 2.4e-5 rad,
// ω_f = 60 rad/s, T = 1 ms.
// Discretisation of L: semi-implicit Euler at T (the same recursion on q and on r, so the
// alignment holds whatever its accuracy): ẍ = ω_f²(u − x) − 2ω_f ẋ; ẋ += T ẍ; x += T ẋ.
// Start: the first update() anchors x = u, ẋ = 0, Y_F = Y(q, 0, 0): the arm must rest and the
// residual have settled (r = F's steady state, ≥ 5/K_I after the last motion) when update()
// is first called. Samples are accumulated only when the caller says so (`use`), so the
// anchoring rest and the motions to accumulate are the caller's choice.
//
// Estimation: normal equations A = Σ Y_Fᵀ Y_F, b = Σ Y_Fᵀ (−L r) (fixed 10 x 10, any number of
// samples). Columns are in different units (kg, kg m, kg m²), so conditioning is judged on the
// column-scaled A_s = D A D, D = diag(A)^(−1/2) (Jacobi scaling, the usual identification
// practice): excitation = λ_min(A_s)/λ_max(A_s) (symmetric_eigen.h, 10 sweeps); π = D A_s⁻¹ D b.
// Per-parameter standard deviation (white-residual approximation): σ_i = σ̂ √((A⁻¹)_ii),
// σ̂² = SSR/(n N − 10). The filters colour the noise, so σ_i is a lower bound of the true
// spread (reported, used by the tests with their margin stated).
//
// Checks (estimate()):
//   fewer than min_samples accumulated          -> kNotInitialised + fault::kNotInitialised
//   excitation < min_excitation                 -> kIllConditioned + kIllConditioned + kEstimateRejected
//   m outside [min_mass, max_mass], ‖c‖ > max_com_distance, fit RMS > max_fit_rms, or I_c not
//   physical (a principal moment < −inertia_tolerance or the triangle inequality broken by
//   more than it)                               -> kIllConditioned + kEstimateRejected
//   (the estimate is reported, flagged, in every case; only an accepted one may be applied).
//
// Model update (PayloadDynamics::known_torque_implicit): with the payload's mass matrix and
// bias M_p = J_bᵀ M_sp J_b, h_p = Y(q, q̇, 0) π (M_sp the 6 x 6 spatial inertia at the body
// origin), the arm with payload obeys (M + M_p) q̈ = τ + τ_K − h − h_p. The torque that makes the
// payload-free model exact is the payload's push −τ_p = −(M_p q̈ + h_p); the q̈ it needs is the
// model's own, q̈ = (M + M_p)⁻¹(τ − h − h_p) (no collision), so
//   τ_known = −h_p − M_p (M + M_p)⁻¹ (τ − h − h_p),
// no acceleration measurement: with it as known torque the observer's M q̈ = τ + τ_known − h is
// the payload-carrying arm's (its velocity error loses the M⁻¹τ_p/k0 bias) and the residual's
// r sees τ_K only.
//
// Fixed-size, no heap; S = double or float (commissioning-time work, like payload.h).
#pragma once

#include <momenta/faults.h>
#include <momenta/identification/payload_least_squares.h>
#include <momenta/symmetric_eigen.h>
#include <momenta/scalar.h>

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include <cstdint>
#include <utility>

namespace momenta {

template <class Robot, class S = double>
struct PayloadDynamics {
  static constexpr int kDof = Robot::kDof;
  static constexpr int kParams = 10;
  using Vector = typename Robot::template Vector<S>;
  using Matrix = typename Robot::template Matrix<S>;
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  using Params10 = Eigen::Matrix<S, kParams, 1>;
  using Regressor = Eigen::Matrix<S, kDof, kParams>;
  using Wrench6x10 = Eigen::Matrix<S, 6, kParams>;

  static Matrix3 cross(const Vector3& v) {
    Matrix3 m;
    m << S(0), -v(2), v(1), v(2), S(0), -v(0), -v(1), v(0), S(0);
    return m;
  }
  // L(w): I_o w = L(w) (I_xx, I_xy, I_xz, I_yy, I_yz, I_zz).
  static Eigen::Matrix<S, 3, 6> inertia_map(const Vector3& w) {
    Eigen::Matrix<S, 3, 6> L;
    L << w(0), w(1), w(2), S(0), S(0), S(0),  //
        S(0), w(0), S(0), w(1), w(2), S(0),    //
        S(0), S(0), w(0), S(0), w(1), w(2);
    return L;
  }
  static Vector3 gravity() {
    return Vector3(scalar::from_double<S>(Robot::kGravity[0]), scalar::from_double<S>(Robot::kGravity[1]),
                   scalar::from_double<S>(Robot::kGravity[2]));
  }

  // π from mass [kg], CoM [m] and inertia about the CoM [kg m²] (body frame).
  static Params10 parameters(S mass, const Vector3& com, const Matrix3& inertia_com) {
    const Matrix3 Io = inertia_com + mass * (com.squaredNorm() * Matrix3::Identity() - com * com.transpose());
    Params10 p;
    p << mass, mass * com(0), mass * com(1), mass * com(2), Io(0, 0), Io(0, 1), Io(0, 2), Io(1, 1), Io(1, 2),
        Io(2, 2);
    return p;
  }
  static Matrix3 inertia_origin(const Params10& p) {
    Matrix3 I;
    I << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
    return I;
  }

  // Y(q, q̇, q̈) of the header comment (N x 10): τ_p = Y π. false (Y zeroed) for a body out
  // of range.
  static bool regressor(int body, const Vector& q, const Vector& qd, const Vector& qdd, Regressor& Y) {
    typename Robot::template Jacobian<S> J;
    typename Robot::template Vector6<S> Jdqd;
    const Vector3 origin = Vector3::Zero();
    if (!Robot::point_jacobian(body, origin, q, J) || !Robot::point_jacobian_dot_qd(body, origin, q, qd, Jdqd)) {
      Y.setZero();
      return false;
    }
    typename Robot::template BodyPoses<S> poses;
    Robot::forward_kinematics(q, poses);
    const Matrix3& R = poses[static_cast<std::size_t>(body)].R;
    const Vector3 a = R.transpose() * (J.template topRows<3>() * qdd + Jdqd.template head<3>() - gravity());
    const Vector3 w = R.transpose() * (J.template bottomRows<3>() * qd);
    const Vector3 wd = R.transpose() * (J.template bottomRows<3>() * qdd + Jdqd.template tail<3>());
    Wrench6x10 W = Wrench6x10::Zero();
    const Matrix3 wx = cross(w);
    W.template block<3, 1>(0, 0) = a;
    W.template block<3, 3>(0, 1) = cross(wd) + wx * wx;
    W.template block<3, 3>(3, 1) = -cross(a);
    W.template block<3, 6>(3, 4) = inertia_map(wd) + wx * inertia_map(w);
    Y.noalias() = J.template topRows<3>().transpose() * (R * W.template topRows<3>());
    Y.noalias() += J.template bottomRows<3>().transpose() * (R * W.template bottomRows<3>());
    return true;
  }

  // M_p = J_bᵀ M_sp J_b and h_p = Y(q, q̇, 0) π (header comment). false for a bad body.
  static bool mass_and_bias(int body, const Params10& p, const Vector& q, const Vector& qd, Matrix& Mp, Vector& hp) {
    Regressor Y;
    if (!regressor(body, q, qd, Vector::Zero(), Y)) {
      Mp.setZero();
      hp.setZero();
      return false;
    }
    hp.noalias() = Y * p;
    typename Robot::template Jacobian<S> J;
    const Vector3 origin = Vector3::Zero();
    Robot::point_jacobian(body, origin, q, J);
    typename Robot::template BodyPoses<S> poses;
    Robot::forward_kinematics(q, poses);
    const Matrix3& R = poses[static_cast<std::size_t>(body)].R;
    Eigen::Matrix<S, 6, kDof> Jb;
    Jb.template topRows<3>().noalias() = R.transpose() * J.template topRows<3>();
    Jb.template bottomRows<3>().noalias() = R.transpose() * J.template bottomRows<3>();
    Eigen::Matrix<S, 6, 6> Msp;
    const Vector3 mc = p.template segment<3>(1);
    Msp.template topLeftCorner<3, 3>() = p(0) * Matrix3::Identity();
    Msp.template topRightCorner<3, 3>() = -cross(mc);
    Msp.template bottomLeftCorner<3, 3>() = cross(mc);
    Msp.template bottomRightCorner<3, 3>() = inertia_origin(p);
    Mp.noalias() = Jb.transpose() * Msp * Jb;
    return true;
  }

  // τ_known = −h_p − M_p (M + M_p)⁻¹ (τ − h − h_p) (header comment), M and h = c + g of the
  // payload-free model at (q, q̇). false (τ_known zeroed) for a bad body or M + M_p not
  // positive definite.
  static bool known_torque_implicit(int body, const Params10& p, const Vector& q, const Vector& qd, const Matrix& M,
                                    const Vector& h, const Vector& tau, Vector& tau_known) {
    Matrix Mp;
    Vector hp;
    if (!mass_and_bias(body, p, q, qd, Mp, hp)) {
      tau_known.setZero();
      return false;
    }
    const Eigen::LDLT<Matrix> ldlt(Matrix(M + Mp));
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
      tau_known.setZero();
      return false;
    }
    const Vector qdd = ldlt.solve(Vector(tau - h - hp));
    tau_known.noalias() = -hp - Mp * qdd;
    return true;
  }
};

template <class Robot, class S = double>
class PayloadInertialEstimator {
 public:
  static constexpr int kDof = Robot::kDof;
  static constexpr int kParams = 10;
  using Dyn = PayloadDynamics<Robot, S>;
  using Vector = typename Robot::template Vector<S>;
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using Matrix3 = Eigen::Matrix<S, 3, 3>;
  using Params10 = Eigen::Matrix<S, kParams, 1>;
  using Normal = Eigen::Matrix<S, kParams, kParams>;
  using Regressor = typename Dyn::Regressor;

  struct Params {
    int body = Robot::kTipBody;                                 // 0..kDof-1
    S residual_gain_per_s = scalar::from_double<S>(25.0);       // K_I of the residual fed in, > 0
    S period_s = scalar::from_double<S>(1e-3);                   // T of every update, > 0
    S filter_rad_s = scalar::from_double<S>(60.0);               // ω_f of L(s), > 0, ω_f T < 0.5
    int min_samples = 1000;                                       // accumulated updates, >= 10
    S min_excitation = scalar::from_double<S>(1e-4);             // λ_min/λ_max of D A D, > 0
    S min_mass = scalar::from_double<S>(0.05);                   // [kg] >= 0
    S max_mass = scalar::from_double<S>(5.0);                    // [kg] > min_mass
    S max_com_distance = scalar::from_double<S>(0.3);            // [m] > 0
    S max_fit_rms = scalar::from_double<S>(0.3);                 // [Nm] > 0
    S inertia_tolerance = scalar::from_double<S>(2e-3);          // [kg m²] >= 0
    S observer_gain_per_s = S(0);                                // k0 of the velocity the residual uses, >= 0 (0: none)
    // kOk or kInvalidParameter + fault::kBadThreshold / kBadGain / kBadSampleTime.
    Status validate(FaultWord* faults = nullptr) const {
      std::uint32_t bits = 0;
      if (!positive(residual_gain_per_s) || !positive(filter_rad_s)) bits |= fault::kBadGain;
      if (!positive(period_s)) bits |= fault::kBadSampleTime;
      if (!scalar::isfinite(observer_gain_per_s) || observer_gain_per_s < S(0)) bits |= fault::kBadGain;
      if (bits == 0u && !(filter_rad_s * period_s < scalar::from_double<S>(0.5))) bits |= fault::kBadGain;
      bool ok = body >= 0 && body < kDof && min_samples >= kParams && positive(min_excitation);
      ok = ok && scalar::isfinite(min_mass) && !(min_mass < S(0)) && scalar::isfinite(max_mass) && min_mass < max_mass;
      ok = ok && positive(max_com_distance) && positive(max_fit_rms) && scalar::isfinite(inertia_tolerance) &&
           !(inertia_tolerance < S(0));
      if (!ok) bits |= fault::kBadThreshold;
      if (bits != 0u && faults != nullptr) faults->set(bits);
      return bits == 0u ? Status::kOk : Status::kInvalidParameter;
    }

   private:
    static bool positive(S x) { return scalar::isfinite(x) && S(0) < x; }
  };

  struct Estimate {
    Params10 pi = Params10::Zero();       // as solved (header comment's order)
    Params10 sigma = Params10::Zero();    // per-parameter standard deviation (white approx.)
    S mass = S(0);                        // [kg]
    Vector3 com = Vector3::Zero();        // [m] body frame
    Matrix3 inertia_com = Matrix3::Zero();  // [kg m²] about the CoM, body axes
    S excitation = S(0);                  // λ_min/λ_max of the column-scaled normal matrix
    S fit_rms = S(0);                     // [Nm] RMS of −L r − Y_F π over samples and joints
    int samples = 0;
    bool accepted = false;
  };

  PayloadInertialEstimator() { set_params(Params{}); }
  explicit PayloadInertialEstimator(const Params& p) { set_params(p); }

  Status set_params(const Params& p) {
    params_ = p;
    FaultWord bits;
    const Status st = p.validate(&bits);
    params_faults_ = bits.raw;
    if (st == Status::kOk) {
      a_ = scalar::exp(-p.residual_gain_per_s * p.period_s);
      b_obs_ = S(0) < p.observer_gain_per_s ? scalar::exp(-p.observer_gain_per_s * p.period_s) : S(0);
    }
    reset();
    return st;
  }
  const Params& params() const { return params_; }

  // Drop samples and filter states (the next update() anchors). Cannot fail.
  void reset() {
    normal_.reset();
    anchored_ = false;
    estimate_ = Estimate{};
  }

  // One control cycle (period T): q_m measured position, r the residual of the payload-free
  // model. use: accumulate this cycle into the normal equations. kOk, or kInvalidParameter;
  // NaN/Inf -> kInvalidInput + kNonFiniteInput (nothing changed).
  Status update(const Vector& q_m, const Vector& r, bool use, FaultWord& faults) {
    if (params_faults_ != 0u) {
      faults.set(params_faults_);
      return Status::kInvalidParameter;
    }
    bool finite = true;
    for (int j = 0; j < kDof; ++j) finite = finite && scalar::isfinite(q_m(j)) && scalar::isfinite(r(j));
    if (!finite) {
      faults.set(fault::kNonFiniteInput);
      return Status::kInvalidInput;
    }
    if (!anchored_) {
      q_f_ = q_m;
      qd_f_.setZero();
      r_f_ = r;
      rd_f_.setZero();
      Dyn::regressor(params_.body, q_m, Vector::Zero(), Vector::Zero(), Y_prev_);
      Y_O_ = Y_prev_;
      Y_O_prev_ = Y_prev_;
      Y_F_ = Y_prev_;
      anchored_ = true;
    } else {
      const Vector qdd_f = filter_step(q_m, q_f_, qd_f_);
      filter_step(r, r_f_, rd_f_);
      Regressor Y;
      Dyn::regressor(params_.body, q_f_, qd_f_, qdd_f, Y);
      const S half = scalar::from_double<S>(0.5);
      if (S(0) < params_.observer_gain_per_s) {
        Y_O_ = b_obs_ * Y_O_ + (S(1) - b_obs_) * half * (Y + Y_prev_);
      } else {
        Y_O_ = half * (Y + Y_prev_);
      }
      Y_F_ = S(0) < params_.observer_gain_per_s ? Regressor(a_ * Y_F_ + (S(1) - a_) * half * (Y_O_ + Y_O_prev_))
                                                 : Regressor(a_ * Y_F_ + (S(1) - a_) * Y_O_);
      Y_O_prev_ = Y_O_;
      Y_prev_ = Y;
    }
    if (use) normal_.add(Y_F_, Vector(-r_f_));
    return Status::kOk;
  }

  // Solve and check (header comment). The estimate is stored in every case, "accepted" only
  // on kOk.
  Status estimate(FaultWord& faults) {
    if (params_faults_ != 0u) {
      faults.set(params_faults_);
      return Status::kInvalidParameter;
    }
    Estimate e;
    e.samples = normal_.count;
    if (identification::too_few_samples(normal_.count, params_.min_samples, faults)) {
      estimate_ = e;
      return Status::kNotInitialised;
    }
    const Normal& A = normal_.A;
    Params10 d;
    for (int i = 0; i < kParams; ++i) d(i) = S(0) < A(i, i) ? S(1) / scalar::sqrt(A(i, i)) : S(0);
    const Normal As = d.asDiagonal() * A * d.asDiagonal();
    const identification::SymmetricEigen<S, kParams> eig = identification::symmetric_eigen<S, kParams>(As);
    const S lmin = eig.min_value(), lmax = eig.max_value();
    e.excitation = S(0) < lmax ? lmin / lmax : S(0);
    Params10 inv_values;
    for (int i = 0; i < kParams; ++i) inv_values(i) = S(0) < eig.values(i) ? S(1) / eig.values(i) : S(0);
    const Normal As_inv = eig.vectors * inv_values.asDiagonal() * eig.vectors.transpose();
    e.pi = d.asDiagonal() * (As_inv * d.cwiseProduct(normal_.b));
    const S ssr = normal_.residual_sum_of_squares(e.pi);
    const int dof_total = normal_.count * kDof;
    e.fit_rms = scalar::sqrt(ssr / S(dof_total));
    const S sigma2 = dof_total > kParams ? ssr / S(dof_total - kParams) : S(0);
    for (int i = 0; i < kParams; ++i) e.sigma(i) = scalar::sqrt(sigma2 * As_inv(i, i)) * d(i);
    e.mass = e.pi(0);
    if (S(0) < e.mass) {
      e.com = e.pi.template segment<3>(1) / e.mass;
      const Vector3 mc = e.pi.template segment<3>(1);
      e.inertia_com = Dyn::inertia_origin(e.pi) - (mc.squaredNorm() * Matrix3::Identity() - mc * mc.transpose()) / e.mass;
    }
    estimate_ = e;
    // the payload checks, plus a physical inertia about the CoM (header comment "Checks")
    bool plausible = identification::plausible_payload(params_, e.mass, e.com, e.fit_rms);
    if (plausible) {
      const identification::SymmetricEigen<S, 3> ei = identification::symmetric_eigen<S, 3>(e.inertia_com);
      S j0 = ei.values(0), j1 = ei.values(1), j2 = ei.values(2);  // sort ascending
      if (j1 < j0) std::swap(j0, j1);
      if (j2 < j1) std::swap(j1, j2);
      if (j1 < j0) std::swap(j0, j1);
      const S tol = params_.inertia_tolerance;
      plausible = !(j0 < -tol) && !(j0 + j1 < j2 - tol);
    }
    const Status verdict = identification::judge_estimate(e.excitation, params_.min_excitation, plausible, faults);
    estimate_.accepted = verdict == Status::kOk;
    return verdict;
  }

  const Estimate& last_estimate() const { return estimate_; }
  int samples() const { return normal_.count; }
  // The filtered velocity / acceleration estimate of the last update (L(s) on q).
  const Vector& filtered_velocity() const { return qd_f_; }

 private:
  // One semi-implicit Euler step of L(s) on u (x, ẋ updated); returns ẍ.
  Vector filter_step(const Vector& u, Vector& x, Vector& xd) const {
    const S w = params_.filter_rad_s, T = params_.period_s;
    const Vector xdd = (w * w) * (u - x) - (S(2) * w) * xd;
    xd += T * xdd;
    x += T * xd;
    return xdd;
  }

  Params params_;
  std::uint32_t params_faults_ = 0;
  S a_ = S(0);
  identification::NormalEquations<kParams, S> normal_;  // A = Σ Y_FᵀY_F, b = Σ Y_Fᵀ(−L r)
  bool anchored_ = false;
  Vector q_f_ = Vector::Zero(), qd_f_ = Vector::Zero(), r_f_ = Vector::Zero(), rd_f_ = Vector::Zero();
  S b_obs_ = S(0);
  Regressor Y_F_ = Regressor::Zero(), Y_prev_ = Regressor::Zero(), Y_O_ = Regressor::Zero(), Y_O_prev_ = Regressor::Zero();
  Estimate estimate_;
};

}  // namespace momenta
