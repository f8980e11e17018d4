// control/trajectory.h: the quintic's boundary conditions, derivative consistency by central
// finite differences (d/ds and d²/ds² must be the derivatives of the position the same
// object returns), waypoint continuity, the line's geometry, time scaling's chain rule, and
// bad input. double and float; no heap in evaluate().
//
// Tolerances: boundary values are exact polynomials at u = 0/1 (1e-12 double, 1e-5 float);
// central differences with h = 1e-5 s have truncation error h²/6 · x‴ ≈ 1e-10 · |Δq|·60/T³
// and rounding 1e-16/h: 1e-6 relative bound in double. Float: h = 1e-2, error h²x‴/6 ~ 1e-3.
#include <Eigen/Dense>

#include <momenta/control/trajectory.h>
#include <momenta/robots/planar2r.h>
#include <momenta/robots/ur5.h>

#include <cmath>

#include <CppUTest/TestHarness.h>

using momenta::FaultWord;
using momenta::Status;
using momenta::robots::planar2r;
using momenta::robots::ur5;

namespace {

template <class S>
struct Tol;
template <>
struct Tol<double> {
  static constexpr double exact = 1e-12, fd_step = 1e-5, fd_rel = 1e-6;
};
template <>
struct Tol<float> {
  static constexpr double exact = 2e-5, fd_step = 1e-2, fd_rel = 5e-3;
};

template <class Robot, class S>
void check_quintic() {
  using V = typename Robot::template Vector<S>;
  using D = typename Robot::template Vector<double>;
  V q0, q1;
  for (int j = 0; j < Robot::kDof; ++j) {
    q0(j) = static_cast<S>(0.1 * j - 0.3);
    q1(j) = static_cast<S>(0.5 - 0.2 * j);
  }
  const S T = static_cast<S>(1.7);
  momenta::JointQuintic<Robot, S> path;
  FaultWord faults;
  CHECK(path.set(q0, q1, T, &faults) == Status::kOk);
  typename momenta::JointQuintic<Robot, S>::Sample a, b, c;
  {
    momenta_test::NoHeapScope no_heap;
    CHECK(path.evaluate(S(0), a, faults) == Status::kOk);
    CHECK(path.evaluate(T, b, faults) == Status::kOk);
  }
  const double scale = D((q1 - q0).template cast<double>()).cwiseAbs().maxCoeff();
  CHECK((a.position - q0).template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  CHECK((b.position - q1).template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  CHECK(a.d_ds.template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  CHECK(b.d_ds.template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  CHECK(a.d2_ds2.template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  CHECK(b.d2_ds2.template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  // Midpoint: σ(½) = ½ by symmetry of the blend.
  CHECK(path.evaluate(T / S(2), a, faults) == Status::kOk);
  CHECK((a.position - (q0 + q1) / S(2)).template cast<double>().cwiseAbs().maxCoeff() <= 10 * Tol<S>::exact * scale);
  // Beyond the ends: clamped at rest.
  CHECK(path.evaluate(T + S(1), a, faults) == Status::kOk);
  CHECK((a.position - q1).template cast<double>().cwiseAbs().maxCoeff() <= Tol<S>::exact * scale);
  CHECK(a.d_ds.template cast<double>().cwiseAbs().maxCoeff() == 0.0);
  // Derivative consistency.
  const S h = static_cast<S>(Tol<S>::fd_step);
  double worst1 = 0.0, worst2 = 0.0, max_d1 = 0.0, max_d2 = 0.0;
  for (int k = 1; k < 20; ++k) {
    const S s = T * static_cast<S>(k) / S(20);
    CHECK(path.evaluate(s - h, a, faults) == Status::kOk);
    CHECK(path.evaluate(s, b, faults) == Status::kOk);
    CHECK(path.evaluate(s + h, c, faults) == Status::kOk);
    const D fd1 = (c.position - a.position).template cast<double>() / (2.0 * static_cast<double>(h));
    const D fd2 = (c.d_ds - a.d_ds).template cast<double>() / (2.0 * static_cast<double>(h));
    worst1 = std::fmax(worst1, (fd1 - b.d_ds.template cast<double>()).cwiseAbs().maxCoeff());
    worst2 = std::fmax(worst2, (fd2 - b.d2_ds2.template cast<double>()).cwiseAbs().maxCoeff());
    max_d1 = std::fmax(max_d1, b.d_ds.template cast<double>().cwiseAbs().maxCoeff());
    max_d2 = std::fmax(max_d2, b.d2_ds2.template cast<double>().cwiseAbs().maxCoeff());
  }
  CHECK(worst1 <= Tol<S>::fd_rel * max_d1);
  CHECK(worst2 <= Tol<S>::fd_rel * max_d2);
  // Peak velocity of the quintic: 15/8 Δq/T at the midpoint (independent closed form).
  CHECK(path.evaluate(T / S(2), a, faults) == Status::kOk);
  CHECK(std::fabs(a.d_ds.template cast<double>().cwiseAbs().maxCoeff() - 15.0 / 8.0 * scale / static_cast<double>(T)) <=
        1e3 * Tol<S>::exact * scale);
  CHECK_FALSE(faults.any());
}

TEST_GROUP(Trajectory){};

TEST(Trajectory, QuinticBoundaryAndDerivativesDouble) {
  check_quintic<planar2r, double>();
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
  check_quintic<ur5, double>();
#endif
}
TEST(Trajectory, QuinticBoundaryAndDerivativesFloat) {
  check_quintic<planar2r, float>();
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
  check_quintic<ur5, float>();
#endif
}

// Waypoints: passes through every waypoint at its time, at rest there (x′ = x″ = 0), and the
// derivatives are consistent across a segment boundary (C² join).
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(Trajectory, WaypointsPassThroughAtRestAndJoinSmoothly) {
  using V = ur5::Vector<double>;
  momenta::JointWaypoints<ur5, double, 3> path;
  FaultWord faults;
  const V w0 = V::Zero(), w1 = V::Constant(0.5), w2 = V::Constant(-0.2), w3 = V::Constant(0.1);
  CHECK(path.reset(w0, &faults) == Status::kOk);
  CHECK(path.append(w1, 1.0, &faults) == Status::kOk);
  CHECK(path.append(w2, 0.5, &faults) == Status::kOk);
  CHECK(path.append(w3, 2.0, &faults) == Status::kOk);
  CHECK(path.append(w0, 1.0, &faults) == Status::kInvalidParameter);  // capacity 3
  CHECK(faults.has(momenta::fault::kSensorRange));
  faults.raw = 0;
  DOUBLES_EQUAL(3.5, path.s_end(), 1e-15);
  LONGS_EQUAL(3, path.segment_count());
  momenta::JointWaypoints<ur5, double, 3>::Sample a, b, c;
  const double times[] = {0.0, 1.0, 1.5, 3.5};
  const V points[] = {w0, w1, w2, w3};
  for (int i = 0; i < 4; ++i) {
    momenta_test::NoHeapScope no_heap;
    CHECK(path.evaluate(times[i], a, faults) == Status::kOk);
    CHECK((a.position - points[i]).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(a.d_ds.cwiseAbs().maxCoeff() < 1e-12);
    CHECK(a.d2_ds2.cwiseAbs().maxCoeff() < 1e-10);
  }
  const double h = 1e-5;
  for (double s : {0.3, 0.99, 1.01, 1.2, 1.49, 1.51, 3.0}) {
    CHECK(path.evaluate(s - h, a, faults) == Status::kOk);
    CHECK(path.evaluate(s, b, faults) == Status::kOk);
    CHECK(path.evaluate(s + h, c, faults) == Status::kOk);
    CHECK(((c.position - a.position) / (2 * h) - b.d_ds).cwiseAbs().maxCoeff() < 1e-6);
    CHECK(((c.d_ds - a.d_ds) / (2 * h) - b.d2_ds2).cwiseAbs().maxCoeff() < 1e-5);
  }
  CHECK_FALSE(faults.any());
}
#endif

// Line: the tip stays on the segment, at fraction σ(s); orientation constant.
#ifndef MOMENTA_SANITIZER_SUBSET  // 6/7-DoF cases: not in the sanitizer build (tests/sanitize/README.md)
TEST(Trajectory, CartesianLineStaysOnTheSegment) {
  using V3 = ur5::Vector3<double>;
  momenta::CartesianLine<ur5, double> line;
  FaultWord faults;
  const V3 p0(0.3, -0.1, 0.4), p1(0.5, 0.2, 0.3);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, V3(1, 2, 3).normalized()).toRotationMatrix();
  CHECK(line.set(p0, p1, R, 2.0, &faults) == Status::kOk);
  momenta::CartesianLine<ur5, double>::Sample a, b, c;
  for (int k = 0; k <= 10; ++k) {
    const double s = 0.2 * k;
    CHECK(line.evaluate(s, a, faults) == Status::kOk);
    const V3 along = a.position - p0;
    const double fraction = along.dot(p1 - p0) / (p1 - p0).squaredNorm();
    CHECK((along - fraction * (p1 - p0)).norm() < 1e-14);  // on the line
    CHECK(fraction >= -1e-15 && fraction <= 1.0 + 1e-15);
    CHECK((a.rotation - R).cwiseAbs().maxCoeff() == 0.0);
    CHECK(line.evaluate(s - 1e-5, b, faults) == Status::kOk);
    CHECK(line.evaluate(s + 1e-5, c, faults) == Status::kOk);
    if (k > 0 && k < 10) CHECK(((c.position - b.position) / 2e-5 - a.d_ds).norm() < 1e-8);
  }
}
#endif

// q̇_d = q′ṡ, q̈_d = q″ṡ² + q′s̈ is the chain rule: check against finite differences in t of
// q(s(t)) for a smooth timing law s(t) = t + 0.1 sin(3t).
TEST(Trajectory, TimeScalingChainRuleMatchesFiniteDifferencesInTime) {
  using V = planar2r::Vector<double>;
  momenta::JointQuintic<planar2r, double> path;
  FaultWord faults;
  CHECK(path.set(V(0.1, -0.4), V(1.2, 0.8), 2.0, &faults) == Status::kOk);
  auto s_of = [](double t) { return t + 0.1 * std::sin(3 * t); };
  auto sd_of = [](double t) { return 1 + 0.3 * std::cos(3 * t); };
  auto sdd_of = [](double t) { return -0.9 * std::sin(3 * t); };
  momenta::JointQuintic<planar2r, double>::Sample a, b, c;
  const double h = 1e-4;
  for (double t : {0.3, 0.8, 1.1, 1.6}) {
    CHECK(path.evaluate(s_of(t - h), a, faults) == Status::kOk);
    CHECK(path.evaluate(s_of(t), b, faults) == Status::kOk);
    CHECK(path.evaluate(s_of(t + h), c, faults) == Status::kOk);
    V qd_d, qdd_d;
    momenta::scale_in_time(b, sd_of(t), sdd_of(t), qd_d, qdd_d);
    CHECK(((c.position - a.position) / (2 * h) - qd_d).cwiseAbs().maxCoeff() < 1e-6);
    CHECK(((c.position - 2 * b.position + a.position) / (h * h) - qdd_d).cwiseAbs().maxCoeff() < 1e-4);
  }
}

TEST(Trajectory, BadInputIsRejectedWithFaultBits) {
  using V = planar2r::Vector<double>;
  const double nan = std::nan("");
  momenta::JointQuintic<planar2r, double> path;
  momenta::JointQuintic<planar2r, double>::Sample out;
  FaultWord faults;
  CHECK(path.evaluate(0.0, out, faults) == Status::kNotInitialised);
  CHECK(faults.has(momenta::fault::kNotInitialised));
  faults.raw = 0;
  CHECK(path.set(V::Zero(), V::Ones(), 0.0, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadSampleTime));
  faults.raw = 0;
  CHECK(path.set(V(nan, 0.0), V::Ones(), 1.0, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kNonFiniteInput));
  CHECK_FALSE(path.ready());
  CHECK(path.set(V::Zero(), V::Ones(), 1.0, &faults) == Status::kOk);
  faults.raw = 0;
  out.position = V::Constant(7.0);
  CHECK(path.evaluate(nan, out, faults) == Status::kInvalidInput);
  CHECK(faults.has(momenta::fault::kNonFiniteInput));
  CHECK(out.position(0) == 7.0);  // untouched
  momenta::JointWaypoints<planar2r, double, 2> waypoints;
  faults.raw = 0;
  CHECK(waypoints.append(V::Ones(), 1.0, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kNotInitialised));
  momenta::CartesianLine<planar2r, double> line;
  faults.raw = 0;
  CHECK(line.set(planar2r::Vector3<double>::Zero(), planar2r::Vector3<double>::Ones(), Eigen::Matrix3d::Identity(),
                 -1.0, &faults) == Status::kInvalidParameter);
  CHECK(faults.has(momenta::fault::kBadSampleTime));
}

}  // namespace
