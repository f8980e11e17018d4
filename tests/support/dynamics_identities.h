// Physics-by-identities checks for any generated robot model (codegen/README.md "The
// generated API"). Each check evaluates the generated functions on seeded random states
// and fails the running CppUTest test with the robot, the check, the state and both sides
// of the identity when it does not hold. Nothing here knows a robot's numbers: the
// identities hold for every rigid-body chain, so the same checks run on the shipped robots
// and on the random URDFs of tests/dynamics/.
//
//   #include <momenta/robots/panda.h>       // robot header first (Eigen before CppUTest)
//   #include "dynamics_identities.h"
//   MOMENTA_DYNAMICS_IDENTITY_TESTS(panda, momenta::robots::panda, /*seed=*/7, /*states=*/20)
//
// Every generated call runs inside momenta_test::NoHeapScope, so any Eigen heap use in the
// generated code fails the test. The checks themselves only use fixed-size Eigen types.
//
// Tolerances (namespace `tolerance` below) are derived from the finite-difference step and
// the floating-point precision, not fitted to the generator. Comparisons are normwise,
//   |a - b| <= rel * (|a| + |b| + scale),
// where `scale` is the natural size of the quantity at that state (Scales below), so that a
// quantity that happens to be near zero is not compared against its own rounding noise;
// float vs double is element by element. Environment: MOMENTA_IDENTITY_MARGINS=1 prints, per
// robot and check, the worst |a-b|/tolerance; MOMENTA_IDENTITY_STATES=N overrides the number
// of random states (soak runs).
#pragma once

#include "momenta_test_eigen.h"  // NoHeapScope (also force-included by tests/CMakeLists.txt)

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <momenta/model_types.h>

// CppUTest last: its operator-new macros break Eigen's placement new (docs/STYLE.md).
#include <CppUTest/TestHarness.h>

namespace momenta_test::dynamics {

namespace tolerance {
// Central differences f'(x) ~ (f(x+h) - f(x-h)) / 2h: truncation error h^2/6 |f'''| and
// rounding error ~ eps_f / h, eps_f the absolute rounding error of one evaluation of f.
// With h = 1e-5 (rad or m per joint; s along a velocity of at most 2 rad/s or 1 m/s):
//   truncation ~ 1e-10 * |f'''|/|f| * |qd|^3 <~ 1e-9 relative for the trigonometric and
//   polynomial dependence of rigid-body quantities on q,
//   rounding   ~ 50 ulp * |f| / h ~ 1e-14 / 1e-5 = 1e-9 relative.
// Accepted: 1e-7 relative to the quantity's scale, >= 30x above the expected error and
// 1e4x below the 1e-3 relative error of a corrupted term.
constexpr double kFdStep = 1e-5;
constexpr double kFiniteDifference = 1e-7;
// Identities between generated functions that hold exactly in real arithmetic
// (c == S qd, tau == M qdd + c + g, p == M qd, T == qd'M qd / 2, ...): both sides are sums
// of a few hundred to a few thousand rounded terms, ~1e-14 relative. Accepted: 1e-11.
constexpr double kAlgebraic = 1e-11;
// Round trips through forward dynamics (a solve with M): relative error <= cond(M) * eps
// times the size of the right-hand side. Accepted: 1e-12 (~4500 eps) times
// cond(M)|qdd| + |M^-1| (|tau| + |c| + |g|), cond and |M^-1| from LLT::rcond (1-norm).
constexpr double kSolve = 1e-12;
// float instantiation vs double on the same (float-representable) inputs, normwise relative
// to the quantity's scale: the generated expressions are <~ 100 operations deep, so <~ 100
// float roundings (6e-8 each) of terms that are rarely much larger than the result; measured
// <= 3.3e-7 on the shipped and random robots. Accepted: 2e-5 (~170 float ulp); forward
// dynamics additionally x cond(M).
constexpr double kFloat = 2e-5;
// ... compared element by element, with an absolute floor of kFloorShare * kFloat * (the
// quantity's norm + scale) for elements that are small by cancellation of larger terms.
constexpr double kFloorShare = 0.1;
// Energy balance in a free simulation: E(t) - E(0) == integral of qd' tau dt. RK4 with
// step dt has a global error ~ (w dt)^4 relative to the energy exchanged, w the fastest
// motion frequency; the input keeps w <~ 10 rad/s (see check_energy_balance), so with
// dt = 5e-4 s: ~6e-10. Accepted: 1e-8 of the energy scale, at dt and at dt/2; in addition the
// residual must shrink by >= 4x from dt to dt/2 (a model error does not shrink) unless it is
// already at the rounding floor of 1e-11 of the energy scale (~ steps * eps * 10).
constexpr double kEnergyStep = 5e-4;      // [s]
constexpr double kEnergyDuration = 1.0;   // [s]
constexpr double kEnergy = 1e-8;
constexpr double kEnergyRoundingFloor = 1e-11;
}  // namespace tolerance

// Ranges of the random states. Positions: within the joint limits (clipped to +-pi rad /
// +-1 m), [-pi, pi] for continuous joints, [-0.5, 0.5] m for unlimited prismatic joints.
constexpr double kMaxJointSpeedRevolute = 2.0;   // [rad/s], or the velocity limit if lower
constexpr double kMaxJointSpeedPrismatic = 1.0;  // [m/s], or the velocity limit if lower
constexpr double kMaxJointAcceleration = 3.0;    // [rad/s^2] / [m/s^2]

// ---------------------------------------------------------------------------------------
// Deterministic random numbers (splitmix64): the same seed gives the same states on every
// platform and standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(next() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }

 private:
  std::uint64_t state_;
};

template <class Robot>
struct State {
  using Vector = typename Robot::template Vector<double>;
  Vector q, qd, qdd;
};

template <class Robot>
bool is_prismatic(int i) {
  return Robot::kJointTypes[static_cast<std::size_t>(i)] == momenta::JointType::kPrismatic;
}

template <class Robot>
void joint_position_range(int i, double& lo, double& hi) {
  const auto k = static_cast<std::size_t>(i);
  const double range = is_prismatic<Robot>(i) ? 1.0 : M_PI;
  if (Robot::kHasPositionLimits[k] && Robot::kPositionUpper[k] > Robot::kPositionLower[k]) {
    lo = std::max(Robot::kPositionLower[k], -range);
    hi = std::min(Robot::kPositionUpper[k], range);
    if (hi <= lo) {  // limits entirely outside +-range: use them as they are
      lo = Robot::kPositionLower[k];
      hi = Robot::kPositionUpper[k];
    }
  } else {
    lo = is_prismatic<Robot>(i) ? -0.5 : -M_PI;
    hi = -lo;
  }
}

// State `index` of the sequence `seed`: reproducible on its own (messages name both).
template <class Robot>
State<Robot> random_state(std::uint64_t seed, int index) {
  Random rng(seed * 0xD1B54A32D192ED03ull + static_cast<std::uint64_t>(index) * 0x8CB92BA72F3D8DD7ull + 1);
  State<Robot> s;
  for (int i = 0; i < Robot::kDof; ++i) {
    double lo = 0, hi = 0;
    joint_position_range<Robot>(i, lo, hi);
    s.q[i] = rng.uniform(lo, hi);
    double vmax = is_prismatic<Robot>(i) ? kMaxJointSpeedPrismatic : kMaxJointSpeedRevolute;
    const double vlim = Robot::kVelocityLimit[static_cast<std::size_t>(i)];
    if (vlim > 0.0) vmax = std::min(vmax, vlim);
    s.qd[i] = rng.uniform(-vmax, vmax);
    s.qdd[i] = rng.uniform(-kMaxJointAcceleration, kMaxJointAcceleration);
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// Reporting.
struct Setup {
  const char* robot;   // name used in messages (the test group)
  std::uint64_t seed;  // state sequence
  int n_states;        // MOMENTA_IDENTITY_STATES=N in the environment overrides it (soak runs)
};

inline int state_count(const Setup& setup) {
  const char* text = std::getenv("MOMENTA_IDENTITY_STATES");
  const int n = text != nullptr ? std::atoi(text) : 0;
  return n > 0 ? n : setup.n_states;
}

inline std::string format_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

template <class Derived>
std::string format_matrix(const Eigen::MatrixBase<Derived>& m) {
  std::string out;
  const bool is_vector = m.cols() == 1;
  out += "[";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    if (!is_vector) out += (r == 0 ? "[" : " [");
    for (Eigen::Index c = 0; c < m.cols(); ++c) {
      if (c > 0) out += ", ";
      out += format_number(static_cast<double>(m(r, c)));
    }
    if (!is_vector) out += (r + 1 < m.rows() ? "],\n      " : "]");
    else if (r + 1 < m.rows()) out += ", ";
  }
  out += "]";
  return out;
}
inline std::string format_matrix(double x) { return format_number(x); }

template <class A>
double difference_norm(const A& a, const A& b) { return (a - b).norm(); }
inline double difference_norm(double a, double b) { return std::abs(a - b); }
template <class A>
double norm_of(const A& a) { return a.norm(); }
inline double norm_of(double a) { return std::abs(a); }

// Collects the context of one check and fails the current test with it.
class Report {
 public:
  Report(const Setup& setup, const char* check) : setup_(setup), check_(check) {}
  ~Report() {
    if (std::getenv("MOMENTA_IDENTITY_MARGINS") != nullptr)
      std::printf("\n  [margin] %-10s %-48s worst |a-b|/tol = %.3g", setup_.robot, check_, worst_);
  }
  Report(const Report&) = delete;
  Report& operator=(const Report&) = delete;

  template <class Robot>
  void at_state(int index, const State<Robot>& s) {
    state_ = index;
    n_ = Robot::kDof;
    q_ = s.q.data();
    qd_ = s.qd.data();
    qdd_ = s.qdd.data();
  }
  void set_detail(const char* detail) { detail_ = detail; }
  double worst() const { return worst_; }

  // |a - b| <= tol, normwise; NaN fails.
  template <class A, class B>
  void expect_close(const char* name_a, const A& a, const char* name_b, const B& b, double tol,
                    const char* file, int line) {
    const double err = difference_norm(a, B(b));
    note_ratio(err, tol);
    if (err <= tol) return;
    std::string text = header();
    text += ": " + std::string(name_a) + " != " + name_b + "\n  |difference| = " +
            format_number(err) + " > tolerance " + format_number(tol) +
            " (|a| = " + format_number(norm_of(a)) + ")\n  " + name_a + " = " +
            format_matrix(a) + "\n  " + name_b + " = " + format_matrix(B(b)) + state_text();
    fail(text, file, line);
  }

  // Element by element: |a_ij - b_ij| <= rel (|a_ij| + |b_ij|) + floor; NaN fails.
  template <class A, class B>
  void expect_close_elementwise(const char* name_a, const A& a, const char* name_b, const B& b, double rel,
                                double floor, const char* file, int line) {
    double worst = -1;
    Eigen::Index wr = 0, wc = 0;
    double werr = 0, wtol = 0;
    for (Eigen::Index r = 0; r < a.rows(); ++r)
      for (Eigen::Index c = 0; c < a.cols(); ++c) {
        const double x = static_cast<double>(a(r, c)), y = static_cast<double>(b(r, c));
        const double err = std::abs(x - y), tol = rel * (std::abs(x) + std::abs(y)) + floor;
        const double ratio = tol > 0.0 ? err / tol : (err > 0.0 ? 1e300 : 0.0);
        if (!(ratio <= worst)) {
          worst = ratio;
          wr = r;
          wc = c;
          werr = err;
          wtol = tol;
        }
      }
    note_ratio(werr, wtol);
    if (werr <= wtol) return;
    std::string text = header();
    text += ": " + std::string(name_a) + " != " + name_b + " at (" + std::to_string(wr) + ", " +
            std::to_string(wc) + ")\n  |difference| = " + format_number(werr) + " > tolerance " +
            format_number(wtol) + " = " + format_number(rel) + " (|a_ij| + |b_ij|) + " + format_number(floor) +
            "\n  " + name_a + " = " + format_matrix(a) + "\n  " + name_b + " = " + format_matrix(b) + state_text();
    fail(text, file, line);
  }

  void expect_true(bool ok, const std::string& what, const char* file, int line) {
    if (ok) return;
    fail(header() + ": " + what + state_text(), file, line);
  }

  void note_ratio(double err, double tol) {
    const double ratio = tol > 0.0 ? err / tol : (err > 0.0 ? 1e300 : 0.0);
    if (!(ratio <= worst_)) worst_ = ratio;  // also records NaN
  }

  [[noreturn]] static void fail(const std::string& text, const char* file, int line) {
    Eigen::internal::set_is_malloc_allowed(true);  // the failure report may allocate
    UtestShell::getCurrent()->fail(text.c_str(), file, static_cast<size_t>(line));
    std::abort();  // fail() does not return
  }

 private:
  std::string header() const {
    std::string h = std::string("robot '") + setup_.robot + "', check '" + check_ + "'";
    if (state_ >= 0)
      h += ", state " + std::to_string(state_) + " of seed " + std::to_string(setup_.seed);
    if (detail_ != nullptr) h += std::string(" (") + detail_ + ")";
    return h;
  }
  std::string state_text() const {
    if (q_ == nullptr) return "";
    auto vec = [this](const double* v) {
      return format_matrix(Eigen::Map<const Eigen::VectorXd>(v, n_));  // allocation-free view
    };
    return "\n  q   = " + vec(q_) + "\n  qd  = " + vec(qd_) + "\n  qdd = " + vec(qdd_);
  }

  const Setup& setup_;
  const char* check_;
  const char* detail_ = nullptr;
  int state_ = -1;
  int n_ = 0;
  const double* q_ = nullptr;
  const double* qd_ = nullptr;
  const double* qdd_ = nullptr;
  double worst_ = 0.0;
};

#define MOMENTA_EXPECT_CLOSE(report, name_a, a, name_b, b, tol) \
  (report).expect_close(name_a, a, name_b, b, tol, __FILE__, __LINE__)
#define MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, name_a, a, name_b, b, rel, floor) \
  (report).expect_close_elementwise(name_a, a, name_b, b, rel, floor, __FILE__, __LINE__)
#define MOMENTA_EXPECT_TRUE(report, ok, what) (report).expect_true(ok, what, __FILE__, __LINE__)

// ---------------------------------------------------------------------------------------
// Small helpers.
template <class Robot>
using VectorD = typename Robot::template Vector<double>;
template <class Robot>
using MatrixD = typename Robot::template Matrix<double>;
template <class Robot>
using JacobianD = typename Robot::template Jacobian<double>;
using Vector3d = Eigen::Matrix<double, 3, 1>;
using Matrix3d = Eigen::Matrix<double, 3, 3>;

// Angular velocity w from a rotation derivative: Rdot R^T = [w]x (its skew part).
inline Vector3d vee_of_skew_part(const Matrix3d& W) {
  return Vector3d(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
}

// kTipOffset (plain ConstPose, row-major) as Eigen.
template <class Robot>
Matrix3d tip_offset_rotation() {
  Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = Robot::kTipOffset.R[r][c];
  return R;
}
template <class Robot>
Vector3d tip_offset_position() {
  return Vector3d(Robot::kTipOffset.p[0], Robot::kTipOffset.p[1], Robot::kTipOffset.p[2]);
}

template <class Robot>
VectorD<Robot> unit_vector(int j) {
  VectorD<Robot> e = VectorD<Robot>::Zero();
  e[j] = 1.0;
  return e;
}

// Natural sizes of the quantities at one state, used as floors in the tolerances.
template <class Robot>
struct Scales {
  double length = 0;   // L: 0.1 m + farthest body frame or tip from the root [m]
  double inertia = 0;  // |M|_F
  double speed = 0;    // |qd|
  double accel = 0;    // |qdd|
  double weight_moment = 0;  // G: |gravity| * sum(mass) * L [N m]

  static Scales at(const State<Robot>& s) {
    Scales k;
    typename Robot::template BodyPoses<double> poses;
    typename Robot::template Pose<double> tip;
    MatrixD<Robot> M;
    {
      NoHeapScope no_heap;
      Robot::forward_kinematics(s.q, poses);
      Robot::tip_pose(s.q, tip);
      Robot::mass_matrix(s.q, M);
    }
    double reach = tip.p.norm();
    for (const auto& pose : poses) reach = std::max(reach, pose.p.norm());
    k.length = 0.1 + reach;
    k.inertia = M.norm();
    k.speed = s.qd.norm();
    k.accel = s.qdd.norm();
    double mass = 0;
    for (double m : Robot::kBodyMass) mass += m;
    const double g = std::sqrt(Robot::kGravity[0] * Robot::kGravity[0] +
                               Robot::kGravity[1] * Robot::kGravity[1] +
                               Robot::kGravity[2] * Robot::kGravity[2]);
    k.weight_moment = g * mass * k.length;
    return k;
  }
  double torque_velocity_squared() const { return inertia * speed * speed; }  // c, S qd, dT/dq
};

template <class Robot>
Vector3d gravity_vector() {
  return Vector3d(Robot::kGravity[0], Robot::kGravity[1], Robot::kGravity[2]);
}

// ---------------------------------------------------------------------------------------
// Checks. Each runs over setup.n_states random states.

// Dimensions and constants: what the rest of the checks rely on.
template <class Robot>
void check_constants(const Setup& setup) {
  Report report(setup, "constants are consistent");
  static_assert(Robot::kDof >= 1, "a generated robot has at least one movable joint");
  static_assert(Robot::kNumBodies == Robot::kDof, "body i is moved by joint i");
  static_assert(Robot::kTipBody >= -1 && Robot::kTipBody < Robot::kNumBodies,
                "kTipBody out of [-1, kNumBodies): the other checks would index out of range");
  double total_mass = 0;
  for (int i = 0; i < Robot::kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const std::string joint = std::string("joint ") + std::to_string(i) + " '" +
                              Robot::kJointNames[k] + "'";
    MOMENTA_EXPECT_TRUE(report, Robot::kBodyMass[k] >= 0.0 && std::isfinite(Robot::kBodyMass[k]),
                        joint + ": body mass " + format_number(Robot::kBodyMass[k]));
    total_mass += Robot::kBodyMass[k];
    if (Robot::kHasPositionLimits[k])
      MOMENTA_EXPECT_TRUE(report, Robot::kPositionLower[k] <= Robot::kPositionUpper[k],
                          joint + ": lower limit above upper limit");
    MOMENTA_EXPECT_TRUE(report, Robot::kVelocityLimit[k] >= 0.0 && Robot::kEffortLimit[k] >= 0.0,
                        joint + ": negative velocity or effort limit");
  }
  MOMENTA_EXPECT_TRUE(report, total_mass > 0.0, "the moving bodies have no mass");
  for (double g : Robot::kGravity)
    MOMENTA_EXPECT_TRUE(report, std::isfinite(g), "gravity is not finite");
}

// M symmetric, positive definite (Cholesky succeeds).
template <class Robot>
void check_mass_matrix_spd(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "M symmetric positive definite");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    report.at_state(k, s);
    NoHeapScope no_heap;
    MatrixD<Robot> M;
    Robot::mass_matrix(s.q, M);
    const MatrixD<Robot> Mt = M.transpose();
    MOMENTA_EXPECT_CLOSE(report, "M", M, "M^T", Mt, kAlgebraic * M.norm());
    const Eigen::LLT<MatrixD<Robot>> llt(M);
    MOMENTA_EXPECT_TRUE(report, llt.info() == Eigen::Success && M.allFinite(),
                        "Cholesky (LLT) of M failed: M is not positive definite\n  M = " +
                            format_matrix(M));
  }
}

// Mdot - 2S skew-symmetric, Mdot by central differences of M along qd; S linear in qd.
template <class Robot>
void check_christoffel_skew(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "Mdot - 2S skew-symmetric (Mdot by FD)");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    const double h = kFdStep;
    const VectorD<Robot> q_plus = s.q + h * s.qd, q_minus = s.q - h * s.qd;
    MatrixD<Robot> M_plus, M_minus, Sm;
    Robot::mass_matrix(q_plus, M_plus);
    Robot::mass_matrix(q_minus, M_minus);
    Robot::christoffel_matrix(s.q, s.qd, Sm);
    const MatrixD<Robot> Mdot = (M_plus - M_minus) / (2 * h);
    const MatrixD<Robot> N = Mdot - 2 * Sm;
    const MatrixD<Robot> minus_Nt = -N.transpose();
    MOMENTA_EXPECT_CLOSE(report, "Mdot - 2S", N, "-(Mdot - 2S)^T", minus_Nt,
                         kFiniteDifference * (Mdot.norm() + 2 * Sm.norm() +
                                              scale.inertia * scale.speed));
    // S(q, .) is linear: S(qd + 2w) == S(qd) + 2 S(w)
    const VectorD<Robot> w = random_state<Robot>(setup.seed ^ 0x5A5Aull, k).qd;
    const VectorD<Robot> qd_mix = s.qd + 2 * w;
    MatrixD<Robot> S_w, S_mix;
    Robot::christoffel_matrix(s.q, w, S_w);
    Robot::christoffel_matrix(s.q, qd_mix, S_mix);
    const MatrixD<Robot> S_sum = Sm + 2 * S_w;
    report.set_detail("linearity in qd");
    MOMENTA_EXPECT_CLOSE(report, "S(q, qd + 2w)", S_mix, "S(q, qd) + 2 S(q, w)", S_sum,
                         kAlgebraic * (S_mix.norm() + S_sum.norm() + scale.inertia * (scale.speed + 2 * w.norm())));
    report.set_detail(nullptr);
  }
}

// c == S(q, qd) qd, and c == inverse_dynamics(q, qd, 0) - g.
template <class Robot>
void check_coriolis(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "c == S(q,qd) qd");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> c, g, tau0;
    MatrixD<Robot> Sm;
    Robot::coriolis_torque(s.q, s.qd, c);
    Robot::christoffel_matrix(s.q, s.qd, Sm);
    Robot::gravity_torque(s.q, g);
    const VectorD<Robot> zero = VectorD<Robot>::Zero();
    Robot::inverse_dynamics(s.q, s.qd, zero, tau0);
    const VectorD<Robot> Sqd = Sm * s.qd;
    const double floor = scale.torque_velocity_squared() + Sm.norm() * scale.speed;
    MOMENTA_EXPECT_CLOSE(report, "c (coriolis_torque)", c, "S qd", Sqd,
                         kAlgebraic * (c.norm() + Sqd.norm() + floor));
    const VectorD<Robot> c_rnea = tau0 - g;
    MOMENTA_EXPECT_CLOSE(report, "c", c, "inverse_dynamics(q, qd, 0) - g", c_rnea,
                         kAlgebraic * (c.norm() + tau0.norm() + g.norm() + floor));
  }
}

// RNEA: inverse_dynamics(q, qd, qdd) == M qdd + c + g; inverse_dynamics(q, 0, 0) == g.
template <class Robot>
void check_inverse_dynamics(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "inverse_dynamics == M qdd + c + g");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> tau, c, g, tau_static;
    MatrixD<Robot> M;
    Robot::inverse_dynamics(s.q, s.qd, s.qdd, tau);
    Robot::mass_matrix(s.q, M);
    Robot::coriolis_torque(s.q, s.qd, c);
    Robot::gravity_torque(s.q, g);
    const VectorD<Robot> sum = M * s.qdd + c + g;
    const double floor = scale.inertia * scale.accel + scale.torque_velocity_squared() +
                         scale.weight_moment;
    MOMENTA_EXPECT_CLOSE(report, "inverse_dynamics", tau, "M qdd + c + g", sum,
                         kAlgebraic * (tau.norm() + sum.norm() + floor));
    const VectorD<Robot> zero = VectorD<Robot>::Zero();
    Robot::inverse_dynamics(s.q, zero, zero, tau_static);
    MOMENTA_EXPECT_CLOSE(report, "inverse_dynamics(q, 0, 0)", tau_static, "g", g,
                         kAlgebraic * (g.norm() + scale.weight_moment));
  }
}

// S^T qd == dT/dq (central differences of kinetic_energy), and == (christoffel_matrix)^T qd.
template <class Robot>
void check_christoffel_transpose(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "S^T qd == dT/dq (FD)");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> STqd, dT;
    MatrixD<Robot> Sm;
    Robot::christoffel_transpose_qd(s.q, s.qd, STqd);
    Robot::christoffel_matrix(s.q, s.qd, Sm);
    const double T = Robot::kinetic_energy(s.q, s.qd);
    for (int j = 0; j < Robot::kDof; ++j) {
      const VectorD<Robot> q_plus = s.q + kFdStep * unit_vector<Robot>(j);
      const VectorD<Robot> q_minus = s.q - kFdStep * unit_vector<Robot>(j);
      dT[j] = (Robot::kinetic_energy(q_plus, s.qd) - Robot::kinetic_energy(q_minus, s.qd)) /
              (2 * kFdStep);
    }
    const double floor = scale.torque_velocity_squared() + std::abs(T);
    MOMENTA_EXPECT_CLOSE(report, "christoffel_transpose_qd", STqd, "dT/dq (FD)", dT,
                         kFiniteDifference * (STqd.norm() + dT.norm() + floor));
    const VectorD<Robot> StQd = Sm.transpose() * s.qd;
    MOMENTA_EXPECT_CLOSE(report, "christoffel_transpose_qd", STqd, "christoffel_matrix^T qd", StQd,
                         kAlgebraic * (STqd.norm() + StQd.norm() + Sm.norm() * scale.speed + floor));
  }
}

// g == dU/dq (central differences of potential_energy).
template <class Robot>
void check_gravity_gradient(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "g == dU/dq (FD)");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> g, dU;
    Robot::gravity_torque(s.q, g);
    const double U = Robot::potential_energy(s.q);
    for (int j = 0; j < Robot::kDof; ++j) {
      const VectorD<Robot> q_plus = s.q + kFdStep * unit_vector<Robot>(j);
      const VectorD<Robot> q_minus = s.q - kFdStep * unit_vector<Robot>(j);
      dU[j] = (Robot::potential_energy(q_plus) - Robot::potential_energy(q_minus)) / (2 * kFdStep);
    }
    MOMENTA_EXPECT_CLOSE(report, "gravity_torque", g, "dU/dq (FD)", dU,
                         kFiniteDifference * (g.norm() + dU.norm() + std::abs(U) + scale.weight_moment));
  }
}

// Gravity's derivatives for the exact elastic-joint gravity cancellation (gravity_jacobian,
// gravity_rate_terms) against finite differences of the generated gravity_torque:
//   G == dg/dq (Richardson-extrapolated central differences), G == G^T (the Hessian of U),
//   gravity_rate_terms' G == gravity_jacobian, gdot == G qd,
//   g2 == d^2/ds^2 g(q + s u) |qd|^2 at s = 0, u = qd/|qd| (g2 = sum_ij d^2g/dq_i dq_j qd_i qd_j).
// Error budget (step h along a unit direction, g's derivatives along it ~ weight moment W,
// eps_g ~ 50 ulp W ~ 1e-14 W the rounding of one g):
//   first derivative D1 = (4 d(h) - d(2h)) / 3, d(h) = (g(+h) - g(-h)) / 2h, h = 1e-3:
//     truncation h^4/30 |g^(5)| ~ 3e-14 W, rounding ~ 1.5 eps_g / h ~ 2e-11 W;
//   second derivative D2 = (4 e(h) - e(2h)) / 3, e(h) = (g(+h) - 2 g(0) + g(-h)) / h^2,
//     h = 2e-3: truncation ~ h^4/90 |g^(6)| ~ 2e-13 W, rounding ~ 6 eps_g / h^2 ~ 2e-8 W.
// Accepted: 1e-9 W for G (50x the rounding), 1e-6 W |qd|^2 for g2 (50x); a dropped or
// mis-signed term is O(W).
template <class Robot>
VectorD<Robot> gravity_first_difference(const VectorD<Robot>& q, const VectorD<Robot>& u, double h) {
  auto d = [&](double step) {
    VectorD<Robot> gp, gm;
    const VectorD<Robot> qp = q + step * u, qm = q - step * u;
    Robot::gravity_torque(qp, gp);
    Robot::gravity_torque(qm, gm);
    return VectorD<Robot>((gp - gm) / (2 * step));
  };
  return (4.0 * d(h) - d(2 * h)) / 3.0;
}
template <class Robot>
VectorD<Robot> gravity_second_difference(const VectorD<Robot>& q, const VectorD<Robot>& u, double h) {
  VectorD<Robot> g0;
  Robot::gravity_torque(q, g0);
  auto e = [&](double step) {
    VectorD<Robot> gp, gm;
    const VectorD<Robot> qp = q + step * u, qm = q - step * u;
    Robot::gravity_torque(qp, gp);
    Robot::gravity_torque(qm, gm);
    return VectorD<Robot>((gp - 2.0 * g0 + gm) / (step * step));
  };
  return (4.0 * e(h) - e(2 * h)) / 3.0;
}

template <class Robot>
void check_gravity_derivatives(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "G == dg/dq, g2 == d2g/dq2 qd qd (FD)");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    MatrixD<Robot> G, G2, G_fd;
    VectorD<Robot> gdot, g2;
    {
      NoHeapScope no_heap;
      Robot::gravity_jacobian(s.q, G);
      Robot::gravity_rate_terms(s.q, s.qd, G2, gdot, g2);
    }
    for (int j = 0; j < Robot::kDof; ++j) G_fd.col(j) = gravity_first_difference<Robot>(s.q, unit_vector<Robot>(j), 1e-3);
    const double W = scale.weight_moment;
    MOMENTA_EXPECT_CLOSE(report, "gravity_jacobian", G, "dg/dq (FD of gravity_torque)", G_fd, 1e-9 * W * Robot::kDof);
    const MatrixD<Robot> Gt = G.transpose();
    MOMENTA_EXPECT_CLOSE(report, "gravity_jacobian", G, "its transpose (Hessian of U)", Gt, kAlgebraic * (G.norm() + W));
    MOMENTA_EXPECT_CLOSE(report, "gravity_rate_terms G", G2, "gravity_jacobian", G, kAlgebraic * (G.norm() + W));
    const VectorD<Robot> Gqd = G * s.qd;
    MOMENTA_EXPECT_CLOSE(report, "gravity_rate_terms gdot", gdot, "G qd", Gqd, kAlgebraic * (G.norm() + W) * (1.0 + scale.speed));
    const double v = s.qd.norm();
    if (v > 0.0) {
      const VectorD<Robot> u = s.qd / v;
      const VectorD<Robot> g2_fd = v * v * gravity_second_difference<Robot>(s.q, u, 2e-3);
      MOMENTA_EXPECT_CLOSE(report, "gravity_rate_terms g2", g2, "d2/ds2 g(q + s qd) (FD)", g2_fd,
                           1e-6 * W * std::max(1.0, v * v));
    }
  }
}

// p == M qd, T == qd^T M qd / 2 (and T >= 0).
template <class Robot>
void check_momentum_and_energy(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "p == M qd, T == qd'M qd/2");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> p;
    MatrixD<Robot> M;
    Robot::momentum(s.q, s.qd, p);
    Robot::mass_matrix(s.q, M);
    const double T = Robot::kinetic_energy(s.q, s.qd);
    const VectorD<Robot> Mqd = M * s.qd;
    MOMENTA_EXPECT_CLOSE(report, "momentum", p, "M qd", Mqd,
                         kAlgebraic * (p.norm() + Mqd.norm() + scale.inertia * scale.speed));
    const double half_qMq = 0.5 * s.qd.dot(Mqd);
    MOMENTA_EXPECT_CLOSE(report, "kinetic_energy", T, "qd'M qd/2", half_qMq,
                         kAlgebraic * (std::abs(T) + std::abs(half_qMq) + scale.torque_velocity_squared()));
    MOMENTA_EXPECT_TRUE(report, T >= 0.0, "kinetic energy " + format_number(T) + " < 0");
  }
}

// forward_dynamics(q, qd, inverse_dynamics(q, qd, qdd)) == qdd and
// inverse_dynamics(q, qd, forward_dynamics(q, qd, tau)) == tau.
template <class Robot>
void check_forward_dynamics(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "forward_dynamics o inverse_dynamics == id");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> tau, qdd_back, c, g;
    MatrixD<Robot> M;
    Robot::mass_matrix(s.q, M);
    Robot::coriolis_torque(s.q, s.qd, c);
    Robot::gravity_torque(s.q, g);
    Robot::inverse_dynamics(s.q, s.qd, s.qdd, tau);
    Robot::forward_dynamics(s.q, s.qd, tau, qdd_back);
    const Eigen::LLT<MatrixD<Robot>> llt(M);
    const double rcond = llt.rcond();
    MOMENTA_EXPECT_TRUE(report, llt.info() == Eigen::Success && rcond > 0.0,
                        "M is not positive definite");
    const double norm1_M = M.cwiseAbs().colwise().sum().maxCoeff();
    const double cond = 1.0 / rcond;
    const double norm_Minv = 1.0 / (rcond * norm1_M);
    const double rhs = tau.norm() + c.norm() + g.norm();
    MOMENTA_EXPECT_CLOSE(report, "forward_dynamics(inverse_dynamics(qdd))", qdd_back, "qdd", s.qdd,
                         kSolve * (cond * s.qdd.norm() + norm_Minv * rhs) + kAlgebraic * s.qdd.norm());
    // and the other way round, with a random torque of the size of the one above
    const VectorD<Robot> tau_in = tau + random_state<Robot>(setup.seed ^ 0xF00Dull, k).qdd * (1.0 + g.norm());
    VectorD<Robot> qdd_out, tau_back;
    Robot::forward_dynamics(s.q, s.qd, tau_in, qdd_out);
    Robot::inverse_dynamics(s.q, s.qd, qdd_out, tau_back);
    const VectorD<Robot> M_qdd = M * qdd_out;
    MOMENTA_EXPECT_CLOSE(report, "inverse_dynamics(forward_dynamics(tau))", tau_back, "tau", tau_in,
                         kSolve * cond * (tau_in.norm() + c.norm() + g.norm() + M_qdd.norm()));
  }
}

// The per-cycle workspace functions equal the single-quantity ones they replace in the
// collision pipeline (algebraic identities; tolerances as above):
//   residual_terms(q, qd) == (momentum, gravity_torque, christoffel_transpose_qd) — S^T qd
//     by the O(N) recursion (dynamics_algorithms.h) against the symbolic gradient of T;
//   cycle_terms(q, qd): its p, g, S^T qd == residual_terms; g == gravity_torque (composite
//     first moments against the RNEA at rest); h == inverse_dynamics(q, qd, 0) and h - g ==
//     coriolis_torque (the subtree-momentum rate against the RNEA, codegen dynamics_algorithms.h);
//     L diag(1/d_inv) L^T == mass_matrix (L unit lower triangular);
//   forward_dynamics_from_terms(cycle_terms(q, qd), tau) == forward_dynamics(q, qd, tau).
template <class Robot>
void check_cycle_terms(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "workspace == single-quantity functions");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    VectorD<Robot> p, g, STqd, p1, g1, STqd1, h, tau, qdd_ref, qdd_w;
    MatrixD<Robot> M;
    typename Robot::template CycleTerms<double> w;
    Robot::residual_terms(s.q, s.qd, p, g, STqd);
    Robot::momentum(s.q, s.qd, p1);
    Robot::gravity_torque(s.q, g1);
    Robot::christoffel_transpose_qd(s.q, s.qd, STqd1);
    const double floor_p = scale.inertia * scale.speed;
    const double floor_w = scale.torque_velocity_squared() + scale.weight_moment;
    MOMENTA_EXPECT_CLOSE(report, "residual_terms p", p, "momentum", p1, kAlgebraic * (p.norm() + p1.norm() + floor_p));
    MOMENTA_EXPECT_CLOSE(report, "residual_terms g", g, "gravity_torque", g1,
                         kAlgebraic * (g.norm() + g1.norm() + scale.weight_moment));
    MOMENTA_EXPECT_CLOSE(report, "residual_terms STqd (recursion)", STqd, "christoffel_transpose_qd (dT/dq)", STqd1,
                         kAlgebraic * (STqd.norm() + STqd1.norm() + floor_w));
    Robot::cycle_terms(s.q, s.qd, w);
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms p", w.p, "residual_terms p", p, kAlgebraic * (p.norm() + floor_p));
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms g", w.g, "residual_terms g", g, kAlgebraic * (g.norm() + scale.weight_moment));
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms STqd", w.STqd, "residual_terms STqd", STqd,
                         kAlgebraic * (STqd.norm() + floor_w));
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms g", w.g, "gravity_torque", g1, kAlgebraic * (g1.norm() + scale.weight_moment));
    const VectorD<Robot> zero = VectorD<Robot>::Zero();
    Robot::inverse_dynamics(s.q, s.qd, zero, h);
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms h", w.h, "inverse_dynamics(q, qd, 0)", h,
                         kAlgebraic * (h.norm() + floor_w));
    VectorD<Robot> c_rnea;
    Robot::coriolis_torque(s.q, s.qd, c_rnea);
    const VectorD<Robot> c_w = w.h - w.g;
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms h - g", c_w, "coriolis_torque", c_rnea,
                         kAlgebraic * (c_rnea.norm() + h.norm() + w.g.norm() + floor_w));  // h - g cancels g
    Robot::mass_matrix(s.q, M);
    MatrixD<Robot> L = w.L.template triangularView<Eigen::StrictlyLower>();
    L.diagonal().setOnes();
    const MatrixD<Robot> LDLt = L * w.d_inv.cwiseInverse().asDiagonal() * L.transpose();
    MOMENTA_EXPECT_CLOSE(report, "cycle_terms L D L^T", LDLt, "mass_matrix", M, kAlgebraic * (M.norm() + LDLt.norm()));
    const VectorD<Robot> tau_in = h + random_state<Robot>(setup.seed ^ 0xBEEFull, k).qdd * (1.0 + g.norm());
    Robot::forward_dynamics(s.q, s.qd, tau_in, qdd_ref);
    Robot::forward_dynamics_from_terms(w, tau_in, qdd_w);
    const Eigen::LLT<MatrixD<Robot>> llt(M);
    const double rcond = llt.rcond();
    const double norm1_M = M.cwiseAbs().colwise().sum().maxCoeff();
    const double norm_Minv = 1.0 / (rcond * norm1_M);
    MOMENTA_EXPECT_CLOSE(report, "forward_dynamics_from_terms", qdd_w, "forward_dynamics", qdd_ref,
                         kSolve * (qdd_ref.norm() / rcond + norm_Minv * (tau_in.norm() + h.norm())) +
                             kAlgebraic * qdd_ref.norm());
    tau = tau_in;  // in place (tau and qdd the same vector)
    Robot::forward_dynamics_from_terms(w, tau, tau);
    MOMENTA_EXPECT_TRUE(report, tau == qdd_w, "forward_dynamics_from_terms in place differs");
  }
}

// Forward kinematics and Jacobians.
//   - every rotation orthonormal with det +1;
//   - tip_pose_and_jacobian == tip_pose + tip_jacobian;
//   - tip_jacobian column j == d/dq_j of the tip position (linear rows) and vee(dR/dq_j R^T)
//     (angular rows), by central differences;
//   - point_jacobian(b, r) the same for a random point r on every body b, from
//     forward_kinematics; body -1 gives zeros; out-of-range bodies return false;
//   - point_jacobian(kTipBody, tip origin in that body) == tip_jacobian;
//   - tip_pose == forward_kinematics[kTipBody] * kTipOffset.
template <class Robot>
void check_jacobians(const Setup& setup) {
  using namespace tolerance;
  using Pose = typename Robot::template Pose<double>;
  using Poses = typename Robot::template BodyPoses<double>;
  Report report(setup, "Jacobians == FD of forward kinematics");
  auto expect_rotation = [&report](const Matrix3d& R, const char* what) {
    report.set_detail(what);
    const Matrix3d RtR = R.transpose() * R;
    const Matrix3d I = Matrix3d::Identity();
    MOMENTA_EXPECT_CLOSE(report, "R^T R", RtR, "I", I, kAlgebraic);
    MOMENTA_EXPECT_CLOSE(report, "det R", R.determinant(), "1", 1.0, kAlgebraic);
    report.set_detail(nullptr);
  };
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    const double L = scale.length;
    report.at_state(k, s);
    NoHeapScope no_heap;
    Pose tip, tip2;
    JacobianD<Robot> J, J2;
    Poses poses;
    Robot::tip_pose(s.q, tip);
    Robot::tip_jacobian(s.q, J);
    Robot::tip_pose_and_jacobian(s.q, tip2, J2);
    Robot::forward_kinematics(s.q, poses);
    expect_rotation(tip.R, "tip_pose rotation");
    for (int b = 0; b < Robot::kNumBodies; ++b) expect_rotation(poses[static_cast<std::size_t>(b)].R, "forward_kinematics rotation");
    report.set_detail("tip_pose_and_jacobian vs tip_pose, tip_jacobian");
    MOMENTA_EXPECT_CLOSE(report, "tip_pose_and_jacobian R", tip2.R, "tip_pose R", tip.R, kAlgebraic);
    MOMENTA_EXPECT_CLOSE(report, "tip_pose_and_jacobian p", tip2.p, "tip_pose p", tip.p, kAlgebraic * L);
    MOMENTA_EXPECT_CLOSE(report, "tip_pose_and_jacobian J", J2, "tip_jacobian", J, kAlgebraic * (J.norm() + L));
    // tip frame = body frame(kTipBody) * kTipOffset
    {
      Matrix3d R_body = Matrix3d::Identity();
      Vector3d p_body = Vector3d::Zero();
      if (Robot::kTipBody >= 0) {
        R_body = poses[static_cast<std::size_t>(Robot::kTipBody)].R;
        p_body = poses[static_cast<std::size_t>(Robot::kTipBody)].p;
      }
      const Matrix3d R_offset = tip_offset_rotation<Robot>();
      const Vector3d p_offset = tip_offset_position<Robot>();
      report.set_detail("tip_pose vs forward_kinematics[kTipBody] * kTipOffset");
      const Matrix3d R_expected = R_body * R_offset;
      const Vector3d p_expected = R_body * p_offset + p_body;
      MOMENTA_EXPECT_CLOSE(report, "tip_pose R", tip.R, "R_body kTipOffset.R", R_expected, kAlgebraic);
      MOMENTA_EXPECT_CLOSE(report, "tip_pose p", tip.p, "R_body kTipOffset.p + p_body", p_expected, kAlgebraic * L);
    }
    report.set_detail(nullptr);

    // Random points on every body (and the root), one per body.
    Random rng(setup.seed * 31 + static_cast<std::uint64_t>(k));
    std::array<Vector3d, Robot::kNumBodies + 1> points;
    for (auto& r : points) r = Vector3d(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
    std::array<JacobianD<Robot>, Robot::kNumBodies + 1> Jp;
    for (int b = -1; b < Robot::kNumBodies; ++b) {
      const bool ok = Robot::point_jacobian(b, points[static_cast<std::size_t>(b + 1)], s.q,
                                            Jp[static_cast<std::size_t>(b + 1)]);
      MOMENTA_EXPECT_TRUE(report, ok, "point_jacobian(body " + std::to_string(b) + ") returned false");
    }
    const JacobianD<Robot> zero = JacobianD<Robot>::Zero();
    report.set_detail("root body -1");
    MOMENTA_EXPECT_CLOSE(report, "point_jacobian(-1, r)", Jp[0], "0", zero, 0.0);
    report.set_detail(nullptr);
    JacobianD<Robot> J_bad;
    MOMENTA_EXPECT_TRUE(report, !Robot::point_jacobian(Robot::kNumBodies, points[0], s.q, J_bad),
                        "point_jacobian(kNumBodies, ...) did not return false");
    MOMENTA_EXPECT_TRUE(report, !Robot::point_jacobian(-2, points[0], s.q, J_bad),
                        "point_jacobian(-2, ...) did not return false");

    // Tip Jacobian == point Jacobian of the tip origin on the tip body.
    {
      JacobianD<Robot> J_tip_point;
      Vector3d r_tip = tip.p;  // tip origin in the tip body frame
      if (Robot::kTipBody >= 0) {
        const Pose& body = poses[static_cast<std::size_t>(Robot::kTipBody)];
        r_tip = body.R.transpose() * (tip.p - body.p);
      }
      Robot::point_jacobian(Robot::kTipBody, r_tip, s.q, J_tip_point);
      report.set_detail("point_jacobian(kTipBody, tip origin)");
      MOMENTA_EXPECT_CLOSE(report, "point_jacobian", J_tip_point, "tip_jacobian", J,
                           kAlgebraic * (J.norm() + J_tip_point.norm() + L));
      report.set_detail(nullptr);
    }

    // Column by column against central differences.
    for (int j = 0; j < Robot::kDof; ++j) {
      const VectorD<Robot> q_plus = s.q + kFdStep * unit_vector<Robot>(j);
      const VectorD<Robot> q_minus = s.q - kFdStep * unit_vector<Robot>(j);
      Pose tip_plus, tip_minus;
      Poses poses_plus, poses_minus;
      Robot::tip_pose(q_plus, tip_plus);
      Robot::tip_pose(q_minus, tip_minus);
      Robot::forward_kinematics(q_plus, poses_plus);
      Robot::forward_kinematics(q_minus, poses_minus);
      char detail[96];
      std::snprintf(detail, sizeof detail, "tip_jacobian column %d", j);
      report.set_detail(detail);
      const Vector3d v_fd = (tip_plus.p - tip_minus.p) / (2 * kFdStep);
      const Vector3d v = J.template block<3, 1>(0, j);
      MOMENTA_EXPECT_CLOSE(report, "J linear", v, "d tip.p/dq_j (FD)", v_fd,
                           kFiniteDifference * (v.norm() + v_fd.norm() + L));
      const Vector3d w_fd = vee_of_skew_part((tip_plus.R - tip_minus.R) / (2 * kFdStep) * tip.R.transpose());
      const Vector3d w = J.template block<3, 1>(3, j);
      MOMENTA_EXPECT_CLOSE(report, "J angular", w, "vee(dR/dq_j R^T) (FD)", w_fd,
                           kFiniteDifference * (w.norm() + w_fd.norm() + 1.0));
      for (int b = 0; b < Robot::kNumBodies; ++b) {
        const auto ib = static_cast<std::size_t>(b);
        const Vector3d& r = points[ib + 1];
        std::snprintf(detail, sizeof detail, "point_jacobian body %d column %d", b, j);
        report.set_detail(detail);
        const Vector3d pv_fd = ((poses_plus[ib].R * r + poses_plus[ib].p) -
                                (poses_minus[ib].R * r + poses_minus[ib].p)) / (2 * kFdStep);
        const Vector3d pv = Jp[ib + 1].template block<3, 1>(0, j);
        MOMENTA_EXPECT_CLOSE(report, "J linear", pv, "d(T_b r)/dq_j (FD)", pv_fd,
                             kFiniteDifference * (pv.norm() + pv_fd.norm() + L));
        const Vector3d pw_fd = vee_of_skew_part((poses_plus[ib].R - poses_minus[ib].R) / (2 * kFdStep) *
                                                poses[ib].R.transpose());
        const Vector3d pw = Jp[ib + 1].template block<3, 1>(3, j);
        MOMENTA_EXPECT_CLOSE(report, "J angular", pw, "vee(dR_b/dq_j R_b^T) (FD)", pw_fd,
                             kFiniteDifference * (pw.norm() + pw_fd.norm() + 1.0));
      }
      report.set_detail(nullptr);
    }
  }
}

// point_jacobian_dot_qd(b, r) == (J(q + h qd) - J(q - h qd)) / 2h * qd on every body;
// tip_jacobian_dot_qd the same for tip_jacobian, and == point_jacobian_dot_qd(kTipBody,
// kTipOffset.p).
template <class Robot>
void check_jacobian_dot(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "Jdot qd == FD of J along qd");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    Random rng(setup.seed * 17 + static_cast<std::uint64_t>(k));
    const VectorD<Robot> q_plus = s.q + kFdStep * s.qd, q_minus = s.q - kFdStep * s.qd;
    for (int b = -1; b < Robot::kNumBodies; ++b) {
      const Vector3d r(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
      typename Robot::template Vector6<double> Jdqd;
      JacobianD<Robot> J_plus, J_minus;
      const bool ok = Robot::point_jacobian_dot_qd(b, r, s.q, s.qd, Jdqd);
      MOMENTA_EXPECT_TRUE(report, ok, "point_jacobian_dot_qd(body " + std::to_string(b) + ") returned false");
      Robot::point_jacobian(b, r, q_plus, J_plus);
      Robot::point_jacobian(b, r, q_minus, J_minus);
      const typename Robot::template Vector6<double> fd = (J_plus - J_minus) / (2 * kFdStep) * s.qd;
      char detail[64];
      std::snprintf(detail, sizeof detail, "body %d", b);
      report.set_detail(detail);
      MOMENTA_EXPECT_CLOSE(report, "point_jacobian_dot_qd", Jdqd, "dJ/dt qd (FD)", fd,
                           kFiniteDifference * (Jdqd.norm() + fd.norm() +
                                                (scale.length + 1.0) * scale.speed * scale.speed));
    }
    // Tip: tip_jacobian_dot_qd == FD of tip_jacobian == point_jacobian_dot_qd at the tip origin.
    {
      typename Robot::template Vector6<double> tip_dqd, point_dqd;
      JacobianD<Robot> J_plus, J_minus;
      Robot::tip_jacobian_dot_qd(s.q, s.qd, tip_dqd);
      Robot::tip_jacobian(q_plus, J_plus);
      Robot::tip_jacobian(q_minus, J_minus);
      const typename Robot::template Vector6<double> fd = (J_plus - J_minus) / (2 * kFdStep) * s.qd;
      const double floor = (scale.length + 1.0) * scale.speed * scale.speed;
      report.set_detail("tip");
      MOMENTA_EXPECT_CLOSE(report, "tip_jacobian_dot_qd", tip_dqd, "d(tip_jacobian)/dt qd (FD)", fd,
                           kFiniteDifference * (tip_dqd.norm() + fd.norm() + floor));
      Robot::point_jacobian_dot_qd(Robot::kTipBody, tip_offset_position<Robot>(), s.q, s.qd, point_dqd);
      MOMENTA_EXPECT_CLOSE(report, "tip_jacobian_dot_qd", tip_dqd, "point_jacobian_dot_qd(kTipBody, kTipOffset.p)",
                           point_dqd, kAlgebraic * (tip_dqd.norm() + point_dqd.norm() + floor));
    }
    report.set_detail(nullptr);
    typename Robot::template Vector6<double> bad;
    const Vector3d r0 = Vector3d::Zero();
    MOMENTA_EXPECT_TRUE(report, !Robot::point_jacobian_dot_qd(Robot::kNumBodies, r0, s.q, s.qd, bad),
                        "point_jacobian_dot_qd(kNumBodies, ...) did not return false");
    MOMENTA_EXPECT_TRUE(report, !Robot::point_jacobian_dot_qd(-2, r0, s.q, s.qd, bad),
                        "point_jacobian_dot_qd(-2, ...) did not return false");
  }
}

// Energy balance in a free simulation. The state (q, qd, W) is integrated with classic RK4,
// qdd = forward_dynamics(q, qd, tau), dW/dt = qd' tau, under the smooth input
//   tau(t, q, qd) = 0.9 g(q) + M(q0) (a(t) - 2 qd),   a_i(t) = A_i sin(w_i t + phi_i),
// A_i in [0.5, 2] rad/s^2, w_i in [2, 8] rad/s: 90 % gravity compensation keeps the arm from
// whipping around (the remaining 10 % still does work), the M(q0)-weighted damping (rate
// ~2/s, positive definite) bounds the speeds. RK4's weights 1/6, 2/6, 2/6, 1/6 at the
// substeps make the power integral W Simpson's rule on the RK4 stages. Checked at every
// step: |E(t) - E(0) - W(t)| <= kEnergy * E_scale, E_scale = max T + max |U - U(0)| + int|P|.
template <class Robot>
struct EnergyRun {
  double worst_residual = 0;  // max over steps of |E - E0 - W|
  double energy_scale = 0;
  double worst_time = 0;
};

template <class Robot>
EnergyRun<Robot> simulate_energy_balance(const State<Robot>& start, std::uint64_t seed, double dt) {
  using V = VectorD<Robot>;
  Random rng(seed);
  V amplitude, frequency, phase;
  for (int i = 0; i < Robot::kDof; ++i) {
    amplitude[i] = rng.uniform(0.5, 2.0) * (rng.uniform(0, 1) < 0.5 ? -1 : 1);
    frequency[i] = rng.uniform(2.0, 8.0);
    phase[i] = rng.uniform(-M_PI, M_PI);
  }
  MatrixD<Robot> M0;
  Robot::mass_matrix(start.q, M0);
  auto torque = [&](double t, const V& q, const V& qd) {
    V g, a;
    Robot::gravity_torque(q, g);
    for (int i = 0; i < Robot::kDof; ++i) a[i] = amplitude[i] * std::sin(frequency[i] * t + phase[i]);
    V tau = 0.9 * g + M0 * (a - 2.0 * qd);
    return tau;
  };
  struct Derivative { V dq, dqd; double dW; };
  auto derivative = [&](double t, const V& q, const V& qd) {
    Derivative d;
    const V tau = torque(t, q, qd);
    d.dq = qd;
    Robot::forward_dynamics(q, qd, tau, d.dqd);
    d.dW = qd.dot(tau);
    return d;
  };
  V q = start.q, qd = 0.5 * start.qd;
  double W = 0, t = 0;
  const double U0 = Robot::potential_energy(q);
  const double E0 = Robot::kinetic_energy(q, qd) + U0;
  double max_T = Robot::kinetic_energy(q, qd), max_dU = 0, abs_work = 0;
  EnergyRun<Robot> run;
  const int steps = static_cast<int>(std::lround(tolerance::kEnergyDuration / dt));
  for (int n = 0; n < steps; ++n) {
    const Derivative k1 = derivative(t, q, qd);
    const Derivative k2 = derivative(t + dt / 2, q + dt / 2 * k1.dq, qd + dt / 2 * k1.dqd);
    const Derivative k3 = derivative(t + dt / 2, q + dt / 2 * k2.dq, qd + dt / 2 * k2.dqd);
    const Derivative k4 = derivative(t + dt, q + dt * k3.dq, qd + dt * k3.dqd);
    q += dt / 6 * (k1.dq + 2 * k2.dq + 2 * k3.dq + k4.dq);
    qd += dt / 6 * (k1.dqd + 2 * k2.dqd + 2 * k3.dqd + k4.dqd);
    const double dW = dt / 6 * (k1.dW + 2 * k2.dW + 2 * k3.dW + k4.dW);
    W += dW;
    abs_work += dt / 6 * (std::abs(k1.dW) + 2 * std::abs(k2.dW) + 2 * std::abs(k3.dW) + std::abs(k4.dW));
    t += dt;
    const double T = Robot::kinetic_energy(q, qd), U = Robot::potential_energy(q);
    max_T = std::max(max_T, T);
    max_dU = std::max(max_dU, std::abs(U - U0));
    const double residual = std::abs(T + U - E0 - W);
    if (!(residual <= run.worst_residual)) {
      run.worst_residual = residual;
      run.worst_time = t;
    }
  }
  run.energy_scale = max_T + max_dU + abs_work;
  return run;
}

template <class Robot>
void check_energy_balance(const Setup& setup) {
  using namespace tolerance;
  Report report(setup, "energy balance E(t)-E(0) == int qd'tau dt");
  const int runs = std::max(1, std::min(state_count(setup), 3));
  for (int k = 0; k < runs; ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed ^ 0xE4E4ull, k);
    report.at_state(k, s);
    NoHeapScope no_heap;
    const EnergyRun<Robot> coarse = simulate_energy_balance<Robot>(s, setup.seed + static_cast<std::uint64_t>(k), kEnergyStep);
    const EnergyRun<Robot> fine = simulate_energy_balance<Robot>(s, setup.seed + static_cast<std::uint64_t>(k), kEnergyStep / 2);
    const double scale = fine.energy_scale;
    MOMENTA_EXPECT_TRUE(report, scale > 0.0 && std::isfinite(scale),
                        "the simulation exchanged no energy (or diverged): scale " + format_number(scale));
    char detail[160];
    std::snprintf(detail, sizeof detail,
                  "RK4 dt = %g s over %g s; worst residual at t = %.4f s; E_scale = %.6g J; dt/2 residual %.3g",
                  kEnergyStep, kEnergyDuration, coarse.worst_time, scale, fine.worst_residual);
    report.set_detail(detail);
    MOMENTA_EXPECT_CLOSE(report, "max_t |E(t) - E(0) - W(t)| at dt", coarse.worst_residual, "0", 0.0,
                         kEnergy * scale);
    MOMENTA_EXPECT_CLOSE(report, "max_t |E(t) - E(0) - W(t)| at dt/2", fine.worst_residual, "0", 0.0,
                         kEnergy * scale);
    // Integration error shrinks ~16x when dt halves; a model inconsistency does not.
    const double floor = kEnergyRoundingFloor * scale;
    MOMENTA_EXPECT_TRUE(report, fine.worst_residual <= coarse.worst_residual / 4 + floor,
                        "the energy residual does not converge with the step: " +
                            format_number(coarse.worst_residual) + " at dt, " +
                            format_number(fine.worst_residual) + " at dt/2 (rounding floor " +
                            format_number(floor) + ")");
    report.set_detail(nullptr);
    if (std::getenv("MOMENTA_IDENTITY_MARGINS") != nullptr)
      std::printf("\n  [energy] %-10s run %d: E_scale %.4g J, residual %.3g (dt) %.3g (dt/2), ratio %.3g",
                  setup.robot, k, scale, coarse.worst_residual, fine.worst_residual,
                  fine.worst_residual > 0 ? coarse.worst_residual / fine.worst_residual : 0.0);
  }
}

// The float instantiation agrees with the double one on the same (float) inputs.
template <class Robot>
void check_float_agrees_with_double(const Setup& setup) {
  using namespace tolerance;
  using VF = typename Robot::template Vector<float>;
  using MF = typename Robot::template Matrix<float>;
  using JF = typename Robot::template Jacobian<float>;
  using V6F = typename Robot::template Vector6<float>;
  using V3F = typename Robot::template Vector3<float>;
  Report report(setup, "float agrees with double");
  const int n_states = state_count(setup);
  for (int k = 0; k < n_states; ++k) {
    State<Robot> s = random_state<Robot>(setup.seed, k);
    const VF qf = s.q.template cast<float>(), qdf = s.qd.template cast<float>(),
             qddf = s.qdd.template cast<float>();
    s.q = qf.template cast<double>();  // identical inputs: only arithmetic differs
    s.qd = qdf.template cast<double>();
    s.qdd = qddf.template cast<double>();
    const Scales<Robot> scale = Scales<Robot>::at(s);
    report.at_state(k, s);
    NoHeapScope no_heap;
    MatrixD<Robot> M, Sm;
    VectorD<Robot> g, c, STqd, p, tau, qdd_fd;
    MF Mf, Smf;
    VF gf, cf, STqdf, pf, tauf, qdd_fdf;
    Robot::mass_matrix(s.q, M);            Robot::mass_matrix(qf, Mf);
    Robot::gravity_torque(s.q, g);         Robot::gravity_torque(qf, gf);
    Robot::coriolis_torque(s.q, s.qd, c);  Robot::coriolis_torque(qf, qdf, cf);
    Robot::christoffel_matrix(s.q, s.qd, Sm);          Robot::christoffel_matrix(qf, qdf, Smf);
    Robot::christoffel_transpose_qd(s.q, s.qd, STqd);  Robot::christoffel_transpose_qd(qf, qdf, STqdf);
    Robot::momentum(s.q, s.qd, p);                     Robot::momentum(qf, qdf, pf);
    Robot::inverse_dynamics(s.q, s.qd, s.qdd, tau);    Robot::inverse_dynamics(qf, qdf, qddf, tauf);
    const VF tau_inf = tau.template cast<float>();
    const VectorD<Robot> tau_in = tau_inf.template cast<double>();
    Robot::forward_dynamics(s.q, s.qd, tau_in, qdd_fd);
    Robot::forward_dynamics(qf, qdf, tau_inf, qdd_fdf);
    const double T = Robot::kinetic_energy(s.q, s.qd);
    const double U = Robot::potential_energy(s.q);
    const double Tf = static_cast<double>(Robot::kinetic_energy(qf, qdf));
    const double Uf = static_cast<double>(Robot::potential_energy(qf));
    const double cv2 = scale.torque_velocity_squared();
    auto D = [](const auto& x) { return x.template cast<double>().eval(); };
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "M<float>", D(Mf), "M<double>", M, kFloat, kFloorShare * kFloat * M.norm());
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "g<float>", D(gf), "g<double>", g, kFloat, kFloorShare * kFloat * (g.norm() + scale.weight_moment));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "c<float>", D(cf), "c<double>", c, kFloat, kFloorShare * kFloat * (c.norm() + cv2));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "S<float>", D(Smf), "S<double>", Sm, kFloat, kFloorShare * kFloat * (Sm.norm() + scale.inertia * scale.speed));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "S^T qd<float>", D(STqdf), "S^T qd<double>", STqd, kFloat, kFloorShare * kFloat * (STqd.norm() + cv2));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "p<float>", D(pf), "p<double>", p, kFloat, kFloorShare * kFloat * (p.norm() + scale.inertia * scale.speed));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "tau<float>", D(tauf), "tau<double>", tau, kFloat,
                                     kFloorShare * kFloat * (tau.norm() + scale.inertia * scale.accel + cv2 + scale.weight_moment));
    MOMENTA_EXPECT_CLOSE(report, "T<float>", Tf, "T<double>", T, kFloat * (2 * std::abs(T) + cv2));
    MOMENTA_EXPECT_CLOSE(report, "U<float>", Uf, "U<double>", U, kFloat * (2 * std::abs(U) + scale.weight_moment));
    {
      const Eigen::LLT<MatrixD<Robot>> llt(M);
      const double rcond = llt.rcond();
      const double norm1_M = M.cwiseAbs().colwise().sum().maxCoeff();
      const double cond = rcond > 0 ? 1.0 / rcond : 1e300;
      const double norm_Minv = rcond > 0 ? 1.0 / (rcond * norm1_M) : 1e300;
      MOMENTA_EXPECT_CLOSE(report, "forward_dynamics<float>", D(qdd_fdf), "forward_dynamics<double>", qdd_fd,
                           kFloat * (cond * qdd_fd.norm() + norm_Minv * (tau_in.norm() + c.norm() + g.norm())));
    }
    // Kinematics.
    typename Robot::template BodyPoses<double> poses;
    typename Robot::template BodyPoses<float> posesf;
    typename Robot::template Pose<double> tip;
    typename Robot::template Pose<float> tipf;
    JacobianD<Robot> J, Jp;
    JF Jf, Jpf;
    typename Robot::template Vector6<double> Jdqd;
    V6F Jdqdf;
    Robot::forward_kinematics(s.q, poses);   Robot::forward_kinematics(qf, posesf);
    Robot::tip_pose_and_jacobian(s.q, tip, J);  Robot::tip_pose_and_jacobian(qf, tipf, Jf);
    const V3F rf(0.1f, -0.05f, 0.2f);
    const Vector3d r = rf.template cast<double>();
    const int b = Robot::kNumBodies - 1;
    Robot::point_jacobian(b, r, s.q, Jp);            Robot::point_jacobian(b, rf, qf, Jpf);
    Robot::point_jacobian_dot_qd(b, r, s.q, s.qd, Jdqd);  Robot::point_jacobian_dot_qd(b, rf, qf, qdf, Jdqdf);
    const double L = scale.length;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "body R<float>", D(posesf[i].R), "body R<double>", poses[i].R, kFloat, kFloorShare * kFloat);
      MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "body p<float>", D(posesf[i].p), "body p<double>", poses[i].p, kFloat, kFloorShare * kFloat * L);
    }
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "tip R<float>", D(tipf.R), "tip R<double>", tip.R, kFloat, kFloorShare * kFloat);
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "tip p<float>", D(tipf.p), "tip p<double>", tip.p, kFloat, kFloorShare * kFloat * L);
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "tip J<float>", D(Jf), "tip J<double>", J, kFloat, kFloorShare * kFloat * (J.norm() + L));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "point J<float>", D(Jpf), "point J<double>", Jp, kFloat, kFloorShare * kFloat * (Jp.norm() + L));
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "Jdot qd<float>", D(Jdqdf), "Jdot qd<double>", Jdqd, kFloat,
                                     kFloorShare * kFloat * (Jdqd.norm() + (L + 1) * scale.speed * scale.speed));
    Robot::tip_jacobian_dot_qd(s.q, s.qd, Jdqd);
    Robot::tip_jacobian_dot_qd(qf, qdf, Jdqdf);
    MOMENTA_EXPECT_CLOSE_ELEMENTWISE(report, "tip Jdot qd<float>", D(Jdqdf), "tip Jdot qd<double>", Jdqd, kFloat,
                                     kFloorShare * kFloat * (Jdqd.norm() + (L + 1) * scale.speed * scale.speed));
  }
}

// Every generated function, in double and in float, with Eigen's heap forbidden. (The other
// checks also run inside NoHeapScope; this one makes sure nothing is left out.)
template <class Robot, class S>
void call_every_function(const typename Robot::template Vector<S>& q,
                         const typename Robot::template Vector<S>& qd,
                         const typename Robot::template Vector<S>& qdd) {
  typename Robot::template BodyPoses<S> poses;
  typename Robot::template Pose<S> tip;
  typename Robot::template Jacobian<S> J;
  typename Robot::template Vector6<S> Jdqd;
  typename Robot::template Matrix<S> M, Sm;
  typename Robot::template Vector<S> g, c, STqd, p, tau, qdd_out;
  const typename Robot::template Vector3<S> r(S(0.1), S(0.2), S(-0.1));
  Robot::forward_kinematics(q, poses);
  Robot::tip_pose(q, tip);
  Robot::tip_jacobian(q, J);
  Robot::tip_pose_and_jacobian(q, tip, J);
  Robot::tip_jacobian_dot_qd(q, qd, Jdqd);
  for (int b = -1; b < Robot::kNumBodies; ++b) {
    Robot::point_jacobian(b, r, q, J);
    Robot::point_jacobian_dot_qd(b, r, q, qd, Jdqd);
  }
  Robot::mass_matrix(q, M);
  Robot::gravity_torque(q, g);
  Robot::coriolis_torque(q, qd, c);
  Robot::christoffel_matrix(q, qd, Sm);
  Robot::christoffel_transpose_qd(q, qd, STqd);
  Robot::momentum(q, qd, p);
  const S T = Robot::kinetic_energy(q, qd);
  const S U = Robot::potential_energy(q);
  Robot::inverse_dynamics(q, qd, qdd, tau);
  Robot::forward_dynamics(q, qd, tau, qdd_out);
  typename Robot::template CycleTerms<S> w;
  Robot::residual_terms(q, qd, p, g, STqd);
  Robot::cycle_terms(q, qd, w);
  Robot::forward_dynamics_from_terms(w, tau, qdd_out);
  (void)T;
  (void)U;
}

template <class Robot>
void check_no_heap(const Setup& setup) {
  Report report(setup, "no heap in generated code");
  for (int k = 0; k < std::min(state_count(setup), 3); ++k) {
    const State<Robot> s = random_state<Robot>(setup.seed, k);
    report.at_state(k, s);
    const typename Robot::template Vector<float> qf = s.q.template cast<float>(),
                                                 qdf = s.qd.template cast<float>(),
                                                 qddf = s.qdd.template cast<float>();
    NoHeapScope no_heap;  // an Eigen allocation in here fails the test via eigen_assert
    call_every_function<Robot, double>(s.q, s.qd, s.qdd);
    call_every_function<Robot, float>(qf, qdf, qddf);
  }
}

// Everything above, one call (e.g. for a test that wants a single entry per robot).
template <class Robot>
void check_all_identities(const Setup& setup) {
  check_constants<Robot>(setup);
  check_no_heap<Robot>(setup);
  check_mass_matrix_spd<Robot>(setup);
  check_christoffel_skew<Robot>(setup);
  check_coriolis<Robot>(setup);
  check_inverse_dynamics<Robot>(setup);
  check_christoffel_transpose<Robot>(setup);
  check_gravity_gradient<Robot>(setup);
  check_gravity_derivatives<Robot>(setup);
  check_momentum_and_energy<Robot>(setup);
  check_forward_dynamics<Robot>(setup);
  check_cycle_terms<Robot>(setup);
  check_jacobians<Robot>(setup);
  check_jacobian_dot<Robot>(setup);
  check_energy_balance<Robot>(setup);
  check_float_agrees_with_double<Robot>(setup);
}

}  // namespace momenta_test::dynamics

// One CppUTest group GROUP with one test per identity for the generated robot ROBOT, over
// N_STATES random states from SEED.
#define MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, NAME, CHECK, ROBOT)                      \
  TEST(GROUP, NAME) { ::momenta_test::dynamics::CHECK<ROBOT>(momenta_identity_setup_##GROUP); }

#define MOMENTA_DYNAMICS_IDENTITY_TESTS(GROUP, ROBOT, SEED, N_STATES)                              \
  static const ::momenta_test::dynamics::Setup momenta_identity_setup_##GROUP = {#GROUP, SEED,     \
                                                                                 N_STATES};        \
  TEST_GROUP(GROUP){};                                                                             \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, ConstantsAreConsistent, check_constants, ROBOT)            \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, NoHeapInAnyGeneratedFunction, check_no_heap, ROBOT)        \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, MassMatrixSymmetricPositiveDefinite,                       \
                                 check_mass_matrix_spd, ROBOT)                                     \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, MdotMinus2SIsSkew, check_christoffel_skew, ROBOT)          \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, CoriolisIsChristoffelTimesQd, check_coriolis, ROBOT)       \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, InverseDynamicsIsMqddPlusCPlusG, check_inverse_dynamics,   \
                                 ROBOT)                                                            \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, ChristoffelTransposeQdIsGradientOfT,                       \
                                 check_christoffel_transpose, ROBOT)                               \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, GravityIsGradientOfU, check_gravity_gradient, ROBOT)       \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, GravityDerivativesMatchFd, check_gravity_derivatives, ROBOT) \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, MomentumAndKineticEnergy, check_momentum_and_energy,       \
                                 ROBOT)                                                            \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, ForwardDynamicsInvertsInverseDynamics,                     \
                                 check_forward_dynamics, ROBOT)                                    \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, WorkspaceEqualsSingleFunctions, check_cycle_terms, ROBOT)  \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, JacobiansMatchForwardKinematics, check_jacobians, ROBOT)   \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, JacobianDotQdMatchesFd, check_jacobian_dot, ROBOT)         \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, EnergyBalanceInFreeSimulation, check_energy_balance,       \
                                 ROBOT)                                                            \
  MOMENTA_DYNAMICS_IDENTITY_TEST(GROUP, FloatAgreesWithDouble, check_float_agrees_with_double,     \
                                 ROBOT)
