// Shared fixture of the static payload tests (test_payload_identify.cpp,
// test_payload_checks.cpp): the true payload, the ten poses, the detector thresholds. Split
// out of one test_payload.cpp whose single translation unit took ~720 s to compile.
#pragma once

#include <momenta/detection/collision_detector.h>
#include <momenta/identification/payload.h>
#include <momenta/robots/panda.h>

#include <Eigen/Dense>

namespace payload_test {
using Panda = momenta::robots::panda;
using momenta::CollisionDetector;
using V = Panda::Vector<double>;
using M7 = Panda::Matrix<double>;

// The true payload: 1.2 kg, CoM 2 cm / -1 cm / 15 cm from the last body's origin (the
// flange is at 0.107 m: a gripper-sized tool).
constexpr double kMass = 1.2;
const Eigen::Vector3d kCom(0.02, -0.01, 0.15);
constexpr int kBody = Panda::kTipBody;

inline V ready_pose() {
  V q;
  q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  return q;
}
// Ten poses around the ready pose, mostly wrist motions (the wrist orientation is what
// makes m c observable).
inline V pose(int i) {
  static const double d[10][7] = {
      {0, 0, 0, 0, 0, 0, 0},           {0, 0, 0, 0, 0.6, 0, 0},         {0, 0, 0, 0, -0.6, 0.3, 0},
      {0, 0.2, 0, 0.2, 0, -0.5, 0.8},  {0, 0, 0, 0, 1.0, 0.5, -0.8},    {0.3, -0.2, 0, 0, 0, 0.8, 1.2},
      {0, 0, 0, 0.3, -1.0, -0.4, 0.4}, {0, 0.1, 0, 0, 0.4, 1.0, -1.2},  {-0.3, 0, 0.3, 0, -0.3, -0.8, 0},
      {0, -0.1, 0, -0.2, 1.2, 0.2, 1.5}};
  V q = ready_pose();
  for (int j = 0; j < 7; ++j) q(j) += d[i][j];
  return q;
}

using Detector = CollisionDetector<Panda, double>;
inline Detector::Params detector_params() {
  // 5 % / 10 % of the rated torque (the seed's "5-10 % of max rated torque")
  V rated;
  for (int j = 0; j < 7; ++j) rated(j) = Panda::kEffortLimit[static_cast<std::size_t>(j)];
  return Detector::Params::from_rated_torque(rated, 0.05, 0.10, 0.5, 1.0);
}

}  // namespace payload_test
