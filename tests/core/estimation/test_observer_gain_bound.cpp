// Theorem 1's gain condition (core estimation/observer_gain_bound.h) against a hand case:
// the planar 2R of robots/planar2r (l1 = 1 m, m2 = 1.5 kg, c2 = 0.4 m: the URDF's header),
// whose Christoffel matrix is known in closed form (Spong, Hutchinson & Vidyasagar, "Robot
// Modeling and Control", planar elbow arm):
//   h = m2 l1 c2 sin q2 = 0.6 sin q2,   S(q, x) = h [[-x2, -(x1 + x2)], [x1, 0]],
//   M = [[d11, d12], [d12, d22]],  d11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2),
//   d12 = I2 + m2 (c2² + l1 c2 cos q2),  d22 = I2 + m2 c2²,  I_i the links' inertia about y.
// By hand: S(q, e1) = h [[0, -1], [1, 0]], S(q, e2) = h [[-1, -1], [0, 0]], both of Frobenius
// norm² 2 h², so the function's c0(q) = sqrt(4 h²) = 2 |h| = 1.2 |sin q2|.
#include <momenta/estimation/observer_gain_bound.h>
#include <momenta/robots/planar2r.h>

#include <Eigen/Dense>

#include <cmath>

#include <CppUTest/TestHarness.h>

namespace {

using momenta::FaultWord;
using momenta::Status;
using Robot = momenta::robots::planar2r;
using V = Robot::Vector<double>;
namespace est = momenta::estimation;

constexpr double kM1 = 2.0, kM2 = 1.5, kL1 = 1.0, kC1 = 0.5, kC2 = 0.4;
constexpr double kI1 = 0.16791666666666666, kI2 = 0.0809375;  // URDF iyy (about the joint axis direction)

double hand_h(double q2) { return kM2 * kL1 * kC2 * std::sin(q2); }

Eigen::Matrix2d hand_M(double q2) {
  const double c = std::cos(q2);
  Eigen::Matrix2d M;
  M(0, 0) = kI1 + kI2 + kM1 * kC1 * kC1 + kM2 * (kL1 * kL1 + kC2 * kC2 + 2.0 * kL1 * kC2 * c);
  M(0, 1) = M(1, 0) = kI2 + kM2 * (kC2 * kC2 + kL1 * kC2 * c);
  M(1, 1) = kI2 + kM2 * kC2 * kC2;
  return M;
}

double hand_lambda_min(double q2) {
  const Eigen::Matrix2d M = hand_M(q2);
  const double tr = M.trace(), det = M.determinant();
  return 0.5 * tr - std::sqrt(0.25 * tr * tr - det);
}

Eigen::Matrix2d hand_S(double q2, const Eigen::Vector2d& x) {
  const double h = hand_h(q2);
  Eigen::Matrix2d S;
  S << -h * x(1), -h * (x(0) + x(1)), h * x(0), 0.0;
  return S;
}

}  // namespace

TEST_GROUP(ObserverGainBound){};

// c0(q) = 2 |h(q2)| (header), at several elbow angles and shoulder angles (q1 must not matter)
TEST(ObserverGainBound, ChristoffelBoundIsTheHandValue) {
  for (double q1 : {0.0, 1.3, -2.0}) {
    for (double q2 : {0.0, 0.3, 1.5707963267948966, 2.5, -1.0}) {
      V q;
      q << q1, q2;
      DOUBLES_EQUAL(2.0 * std::fabs(hand_h(q2)), est::christoffel_bound<Robot>(q), 1e-12);
    }
  }
}

// The bound holds: |S(q, x)|_2 <= c0(q) |x| for every unit x (hand S, spectral norm by SVD),
// and is not loose by more than 2: x = e2 alone gives sqrt(2) |h| = c0 / sqrt(2).
TEST(ObserverGainBound, BoundsTheSpectralNormOfTheHandChristoffelMatrix) {
  for (double q2 : {0.3, 1.5707963267948966, 2.5}) {
    V q;
    q << 0.0, q2;
    const double c0 = est::christoffel_bound<Robot>(q);
    double worst = 0.0;
    for (int k = 0; k < 720; ++k) {
      const double a = 2.0 * 3.141592653589793 * k / 720.0;
      const Eigen::Vector2d x(std::cos(a), std::sin(a));
      const double s = Eigen::JacobiSVD<Eigen::Matrix2d>(hand_S(q2, x)).singularValues()(0);
      CHECK(s <= c0 * (1.0 + 1e-12));
      worst = s > worst ? s : worst;
    }
    CHECK(worst >= 0.5 * c0);
  }
}

TEST(ObserverGainBound, LambdaMinIsTheHandValue) {
  for (double q2 : {0.0, 0.7, 1.5707963267948966, 3.0}) {
    V q;
    q << 0.4, q2;
    DOUBLES_EQUAL(hand_lambda_min(q2), est::mass_lambda_min<Robot>(q), 1e-12);
  }
}

// Theorem 1 over three configurations: c0 is the largest (q2 = pi/2: 1.2), lambda_min the
// smallest of the three (by hand), k0 >= (c0 v_max + eta) / lambda_min with v_max the 2-norm
// of the URDF's velocity limits (5, 5 rad/s) and eta = 1.
TEST(ObserverGainBound, Theorem1GainOverPoses) {
  V poses[3];
  poses[0] << 0.0, 0.0;
  poses[1] << 0.0, 1.5707963267948966;
  poses[2] << 0.0, 3.0;
  const double v_max = std::sqrt(50.0), eta = 1.0;
  est::ObserverGainBound b;
  FaultWord f;
  CHECK(est::theorem1_gain<Robot>(poses, 3, v_max, eta, b, f) == Status::kOk);
  CHECK_EQUAL(0u, f.raw);
  DOUBLES_EQUAL(1.2, b.c0, 1e-12);
  const double lmin = std::fmin(hand_lambda_min(0.0), std::fmin(hand_lambda_min(1.5707963267948966), hand_lambda_min(3.0)));
  DOUBLES_EQUAL(lmin, b.lambda_min, 1e-12);
  DOUBLES_EQUAL((1.2 * v_max + eta) / lmin, b.k0_min, 1e-9);
  // the speed a gain handles inverts it
  DOUBLES_EQUAL(v_max, est::theorem1_speed(b, b.k0_min, eta), 1e-9);
  DOUBLES_EQUAL(0.0, est::theorem1_speed(b, 0.5 * eta / b.lambda_min, eta), 0.0);
}

TEST(ObserverGainBound, RefusesBadInput) {
  V poses[1];
  poses[0] << 0.0, 1.0;
  est::ObserverGainBound b;
  b.k0_min = 123.0;
  FaultWord f;
  CHECK(est::theorem1_gain<Robot>(poses, 0, 1.0, 1.0, b, f) == Status::kInvalidInput);
  CHECK(est::theorem1_gain<Robot>(poses, 1, -1.0, 1.0, b, f) == Status::kInvalidInput);
  CHECK(est::theorem1_gain<Robot>(poses, 1, 1.0, 0.0, b, f) == Status::kInvalidInput);
  CHECK(est::theorem1_gain<Robot>(nullptr, 1, 1.0, 1.0, b, f) == Status::kInvalidInput);
  CHECK(f.has(momenta::fault::kBadGain));
  poses[0](1) = std::nan("");
  FaultWord g;
  CHECK(est::theorem1_gain<Robot>(poses, 1, 1.0, 1.0, b, g) == Status::kInvalidInput);
  CHECK(g.has(momenta::fault::kNonFiniteInput));
  DOUBLES_EQUAL(123.0, b.k0_min, 0.0);  // held
}
