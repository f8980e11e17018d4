// Agreement of a generated robot model with Orocos KDL (tests/reference, our own
// urdfdom -> KDL converter), for any robot: shipped, user-supplied or randomly generated.
//
//   #include <momenta/robots/myarm.h>
//   #include "kdl_agreement.h"        // after Eigen/std headers, includes CppUTest itself
//   TEST(Kdl, MyArm) {
//     momenta_test::check_against_kdl<momenta::robots::myarm>(
//         "path/myarm.urdf", "base", "tool0", {{"finger", 0.02}}, {0, 0, -9.81}, 200, 1);
//   }
//
// Link with momenta_kdl_reference (its PUBLIC include dirs bring this folder and its
// dependencies: urdfdom, KDL, Eigen). `urdf` is a file path, or the URDF text itself if it
// starts with '<'. `gravity` must be the gravity the model was generated with (checked
// against Robot::kGravity). States: q = 0, q = lower limits, q = upper limits first
// (where n_states allows; exact zeros and limit values catch special cases), then
// seeded-random q uniform within the joint limits ([-pi, pi] for continuous joints); qd
// always random within +-the velocity limit (+-2 if none), qdd in [-10, 10].
//
// Compared on every state, element by element, with
//     |generated - kdl| <= 1e-9 * max(1, |kdl|)          ("1e-9 relative", floor 1)
// M (mass_matrix vs ChainDynParam::JntToMass), g (gravity_torque vs JntToGravity),
// c (coriolis_torque vs JntToCoriolis), tau (inverse_dynamics vs ChainIdSolver_RNE),
// tip pose p and R (tip_pose vs ChainFkSolverPos_recursive), J (tip_jacobian vs
// ChainJntToJacSolver, tip origin, root frame, linear rows first) and Jdot qd
// (tip_jacobian_dot_qd vs ChainJntToJacDotSolver, hybrid). Also checked once: DoF, joint
// names and types in order, gravity, and the total merged mass (sum of kBodyMass vs the
// KDL chain's segment masses) to 1e-12 relative. gravity_jacobian / gravity_rate_terms
// (dg/dq, G qd, sum_i d2g/dq dq_i qd qd_i) against finite differences of JntToGravity
// (tolerances at the check).
//
// The generated functions run with Eigen's heap check on (EIGEN_RUNTIME_NO_MALLOC, as
// the test support force-includes). On the first disagreeing state the current CppUTest
// test fails with one message listing every disagreeing quantity (worst element, both
// values, the state); the failure location is the caller's line.
#pragma once

#include "momenta_kdl/kdl_reference.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <random>
#include <string>

#include <CppUTest/TestHarness.h>

namespace momenta_test {

constexpr double kKdlAgreementTolerance = 1e-9;

namespace kdl_agreement_detail {

// Worst element of one quantity over a state.
struct Worst {
  double ratio = 0.0;  // |a - b| / (tol * max(1, |b|)); > 1 fails
  double actual = 0.0, expected = 0.0;
  int row = 0, col = 0;
};

template <class A, class B>
Worst compare(const A& actual, const B& expected) {
  Worst w;
  for (Eigen::Index r = 0; r < expected.rows(); ++r) {
    for (Eigen::Index c = 0; c < expected.cols(); ++c) {
      const double a = static_cast<double>(actual(r, c)), b = expected(r, c);
      double ratio = std::abs(a - b) / (kKdlAgreementTolerance * std::max(1.0, std::abs(b)));
      if (std::isnan(ratio)) ratio = INFINITY;
      if (ratio > w.ratio) w = {ratio, a, b, static_cast<int>(r), static_cast<int>(c)};
    }
  }
  return w;
}

inline std::string format_vector(const Eigen::VectorXd& v) {
  std::string s = "[";
  char buf[32];
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%.17g", i ? ", " : "", v(i));
    s += buf;
  }
  return s + "]";
}

inline std::string describe(const std::string& urdf, const std::string& root, const std::string& tip) {
  const std::string where = !urdf.empty() && urdf[0] == '<' ? std::string("<inline URDF>") : urdf;
  return "KDL agreement " + where + " (" + root + " -> " + tip + ")";
}

}  // namespace kdl_agreement_detail

template <class Robot>
void check_against_kdl(const std::string& urdf, const std::string& root, const std::string& tip,
                       const std::map<std::string, double>& locks, const Eigen::Vector3d& gravity, int n_states,
                       unsigned seed, const char* file = __builtin_FILE(), int line = __builtin_LINE()) {
  namespace ref_ns = momenta::kdl_reference;
  using namespace kdl_agreement_detail;
  constexpr int N = Robot::kDof;
  const std::string who = describe(urdf, root, tip);
  auto fail = [&](const std::string& msg) { FAIL_TEST_LOCATION((who + ": " + msg).c_str(), file, static_cast<size_t>(line)); };

  ref_ns::Request request;
  (!urdf.empty() && urdf[0] == '<' ? request.urdf_xml : request.urdf_path) = urdf;
  request.root_link = root;
  request.tip_link = tip;
  request.locked_joints = locks;
  request.gravity = gravity;
  std::unique_ptr<ref_ns::KdlReference> ref;
  try {
    ref = std::make_unique<ref_ns::KdlReference>(request);
  } catch (const std::exception& e) {
    fail(e.what());
  }

  // Structure: same joints, same gravity, same merged mass.
  if (ref->dof() != N) fail("DoF " + std::to_string(N) + " generated vs " + std::to_string(ref->dof()) + " in KDL");
  for (int i = 0; i < N; ++i) {
    const ref_ns::JointInfo& j = ref->joints()[static_cast<size_t>(i)];
    if (j.name != Robot::kJointNames[static_cast<size_t>(i)]) {
      fail("joint " + std::to_string(i) + " is '" + Robot::kJointNames[static_cast<size_t>(i)] + "' generated vs '" +
           j.name + "' in KDL");
    }
    const bool prismatic = Robot::kJointTypes[static_cast<size_t>(i)] == momenta::JointType::kPrismatic;
    if (prismatic != j.prismatic) fail("joint '" + j.name + "': revolute/prismatic mismatch");
  }
  for (int k = 0; k < 3; ++k) {
    if (std::abs(Robot::kGravity[static_cast<size_t>(k)] - gravity(k)) > 1e-12 * std::max(1.0, std::abs(gravity(k)))) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "model generated with gravity (%g, %g, %g), test asks for (%g, %g, %g)",
                    Robot::kGravity[0], Robot::kGravity[1], Robot::kGravity[2], gravity(0), gravity(1), gravity(2));
      fail(buf);
    }
  }
  double mass = 0.0;
  for (double m : Robot::kBodyMass) mass += m;
  if (std::abs(mass - ref->moving_mass()) > 1e-12 * std::max(1.0, ref->moving_mass())) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "total moving mass %.17g generated vs %.17g in KDL", mass, ref->moving_mass());
    fail(buf);
  }

  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  for (int s = 0; s < n_states; ++s) {
    typename Robot::template Vector<double> q, qd, qdd;
    for (int i = 0; i < N; ++i) {
      const ref_ns::JointInfo& j = ref->joints()[static_cast<size_t>(i)];
      const double v = j.velocity_limit > 0 ? j.velocity_limit : 2.0;
      q(i) = j.has_position_limits ? uniform(j.lower, j.upper) : uniform(-M_PI, M_PI);
      if (s == 0) q(i) = 0.0;
      if (s == 1 && j.has_position_limits) q(i) = j.lower;
      if (s == 2 && j.has_position_limits) q(i) = j.upper;
      qd(i) = uniform(-v, v);
      qdd(i) = uniform(-10.0, 10.0);
    }

    typename Robot::template Matrix<double> M;
    typename Robot::template Vector<double> g, c, tau;
    typename Robot::template Pose<double> pose;
    typename Robot::template Jacobian<double> J;
    typename Robot::template Vector6<double> Jdqd;
    {
#if defined(EIGEN_RUNTIME_NO_MALLOC)
      Eigen::internal::set_is_malloc_allowed(false);
#endif
      Robot::mass_matrix(q, M);
      Robot::gravity_torque(q, g);
      Robot::coriolis_torque(q, qd, c);
      Robot::inverse_dynamics(q, qd, qdd, tau);
      Robot::tip_pose(q, pose);
      Robot::tip_jacobian(q, J);
      Robot::tip_jacobian_dot_qd(q, qd, Jdqd);
#if defined(EIGEN_RUNTIME_NO_MALLOC)
      Eigen::internal::set_is_malloc_allowed(true);
#endif
    }

    const Eigen::VectorXd qx = q, qdx = qd, qddx = qdd;
    const ref_ns::Pose kdl_pose = ref->tip_pose(qx);
    const struct {
      const char* name;
      Worst worst;
    } results[] = {
        {"M", compare(M, ref->mass_matrix(qx))},
        {"g", compare(g, ref->gravity_torque(qx))},
        {"c", compare(c, ref->coriolis_torque(qx, qdx))},
        {"tau", compare(tau, ref->inverse_dynamics(qx, qdx, qddx))},
        {"tip p", compare(pose.p, kdl_pose.p)},
        {"tip R", compare(pose.R, kdl_pose.R)},
        {"J", compare(J, ref->tip_jacobian(qx))},
        {"Jdot qd", compare(Jdqd, ref->tip_jacobian_dot_qd(qx, qdx))},
    };
    std::string msg;
    for (const auto& r : results) {
      if (r.worst.ratio <= 1.0) continue;
      char buf[256];
      std::snprintf(buf, sizeof buf, "\n  %s(%d,%d): generated %.17g, KDL %.17g (|diff| = %.3g x allowed)", r.name,
                    r.worst.row, r.worst.col, r.worst.actual, r.worst.expected, r.worst.ratio);
      msg += buf;
    }
    // Gravity's derivatives (gravity_jacobian, gravity_rate_terms: the exact elastic-joint
    // gravity cancellation's dg/dq and sum_i d2g/dq dq_i qd qd_i) against Richardson-
    // extrapolated finite differences of KDL's JntToGravity, an independent reference (the
    // error budget is the one of tests/support/dynamics_identities.h, check_gravity_derivatives:
    // rounding ~2e-11 W for G, ~2e-8 W |qd|^2 for g2, W = |gravity| * total mass * reach).
    // Accepted, element by element: 1e-9 W (G, gdot x (1 + |qd|)), 1e-6 W max(1, |qd|^2) (g2).
    {
      typename Robot::template Matrix<double> G;
      typename Robot::template Vector<double> gdot, g2;
      typename Robot::template BodyPoses<double> poses;
      Robot::gravity_rate_terms(q, qd, G, gdot, g2);
      Robot::forward_kinematics(q, poses);
      double reach = pose.p.norm(), total_mass = 0.0;
      for (const auto& bp : poses) reach = std::max(reach, bp.p.norm());
      for (double m : Robot::kBodyMass) total_mass += m;
      const double W = ref->gravity().norm() * total_mass * (0.1 + reach);
      auto g_kdl = [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(ref->gravity_torque(x)); };
      auto d1 = [&](const Eigen::VectorXd& u, double h) {
        auto d = [&](double st) { return Eigen::VectorXd((g_kdl(qx + st * u) - g_kdl(qx - st * u)) / (2 * st)); };
        return Eigen::VectorXd((4.0 * d(h) - d(2 * h)) / 3.0);
      };
      const Eigen::VectorXd g0 = g_kdl(qx);
      auto d2 = [&](const Eigen::VectorXd& u, double h) {
        auto e = [&](double st) { return Eigen::VectorXd((g_kdl(qx + st * u) - 2.0 * g0 + g_kdl(qx - st * u)) / (st * st)); };
        return Eigen::VectorXd((4.0 * e(h) - e(2 * h)) / 3.0);
      };
      Eigen::MatrixXd G_kdl(N, N);
      for (int j = 0; j < N; ++j) G_kdl.col(j) = d1(Eigen::VectorXd::Unit(N, j), 1e-3);
      const double v = qdx.norm();
      const Eigen::VectorXd g2_kdl = v > 0.0 ? Eigen::VectorXd(v * v * d2(qdx / v, 2e-3)) : Eigen::VectorXd::Zero(N);
      const Eigen::VectorXd gdot_kdl = G_kdl * qdx;
      struct Fd {
        const char* name;
        double worst, allowed;
      };
      auto worst_abs = [](const auto& a, const auto& b) {
        double w = 0.0;
        for (Eigen::Index r = 0; r < b.rows(); ++r)
          for (Eigen::Index c = 0; c < b.cols(); ++c) {
            const double d = std::abs(static_cast<double>(a(r, c)) - b(r, c));
            w = std::isnan(d) ? INFINITY : std::max(w, d);
          }
        return w;
      };
      const Fd fd[] = {
          {"dg/dq", worst_abs(G, G_kdl), 1e-9 * W},
          {"gdot", worst_abs(gdot, gdot_kdl), 1e-9 * W * (1.0 + v)},
          {"g2", worst_abs(g2, g2_kdl), 1e-6 * W * std::max(1.0, v * v)},
      };
      for (const auto& r : fd) {
        if (r.worst <= r.allowed) continue;
        char buf[256];
        std::snprintf(buf, sizeof buf, "\n  %s vs FD of KDL gravity: worst |diff| %.3g > allowed %.3g", r.name, r.worst,
                      r.allowed);
        msg += buf;
      }
    }
    if (!msg.empty()) {
      fail("state " + std::to_string(s) + " (seed " + std::to_string(seed) + ") differs by more than " +
           "1e-9 * max(1, |KDL|):" + msg + "\n  q   = " + format_vector(qx) + "\n  qd  = " + format_vector(qdx) +
           "\n  qdd = " + format_vector(qddx));
    }
  }
}

}  // namespace momenta_test
