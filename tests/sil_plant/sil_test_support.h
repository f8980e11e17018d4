// Helpers shared by the SIL plant tests: random states, finite-difference kinematics (an
// independent route to J_K, from forward_kinematics only), and small numeric utilities.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <momenta/sim/plant/plant.h>

namespace sil_test {

template <class Robot>
using Vec = Eigen::Matrix<double, Robot::kDof, 1>;

// A joint position inside the limits (continuous joints: [-pi, pi]), shrunk by `margin`.
template <class Robot>
Vec<Robot> random_q(std::mt19937_64& rng, double margin = 0.1) {
  Vec<Robot> q;
  for (int i = 0; i < Robot::kDof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    double lo = -M_PI, hi = M_PI;
    if (Robot::kHasPositionLimits[k]) {
      lo = Robot::kPositionLower[k];
      hi = Robot::kPositionUpper[k];
    }
    const double m = std::min(margin, 0.25 * (hi - lo));
    q(i) = std::uniform_real_distribution<double>(lo + m, hi - m)(rng);
  }
  return q;
}

template <class Robot>
Vec<Robot> random_vec(std::mt19937_64& rng, double amplitude) {
  Vec<Robot> v;
  for (int i = 0; i < Robot::kDof; ++i) {
    v(i) = std::uniform_real_distribution<double>(-amplitude, amplitude)(rng);
  }
  return v;
}

// Position (root frame) of a point fixed in a chain body, from forward_kinematics only.
template <class Robot>
Eigen::Vector3d point_position(int body, const Eigen::Vector3d& point_in_body, const Vec<Robot>& q) {
  typename Robot::template BodyPoses<double> poses;
  Robot::forward_kinematics(q, poses);
  const auto& p = poses[static_cast<std::size_t>(body)];
  return p.p + p.R * point_in_body;
}

// dp/dq by 4th-order central differences of point_position (h = 1e-4: truncation ~1e-16,
// round-off ~1e-12): an independent check of J_K that never calls point_jacobian.
template <class Robot>
Eigen::Matrix<double, 3, Robot::kDof> fd_point_jacobian(int body, const Eigen::Vector3d& point_in_body,
                                                        const Vec<Robot>& q) {
  Eigen::Matrix<double, 3, Robot::kDof> J;
  const double h = 1e-4;
  for (int i = 0; i < Robot::kDof; ++i) {
    auto at = [&](double d) {
      Vec<Robot> qq = q;
      qq(i) += d;
      return point_position<Robot>(body, point_in_body, qq);
    };
    J.col(i) = (-at(2 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2 * h)) / (12.0 * h);
  }
  return J;
}

// Point given in a URDF link's frame -> body frame, through Robot::kLinks (test-side lookup).
template <class Robot>
bool link_point_in_body(const char* link, const Eigen::Vector3d& p_link, int& body,
                        Eigen::Vector3d& p_body) {
  for (const auto& l : Robot::kLinks) {
    if (std::string(link) != l.name) continue;
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) R(i, j) = l.offset.R[i][j];
      p(i) = l.offset.p[i];
    }
    body = l.body;
    p_body = p + R * p_link;
    return true;
  }
  return false;
}

inline double rel_err(double got, double want, double floor = 1.0) {
  return std::abs(got - want) / std::max(std::abs(want), floor);
}

template <class A, class B>
double rel_err_vec(const A& got, const B& want, double floor = 1.0) {
  return (got - want).cwiseAbs().maxCoeff() / std::max(want.cwiseAbs().maxCoeff(), floor);
}

}  // namespace sil_test
