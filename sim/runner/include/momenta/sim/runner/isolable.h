// momenta-sil — the one definition of the "isolable link" (tests/sil/SCENARIO_FORMAT.md
// "Per-event evidence"), used by the scenario runner (run.cpp: per event) and, through the
// runner's events, by the quality report (quality.cpp).
//
// The isolation rule (isolation.h, seed "Momentum-based isolation": the contact is on the
// link of the most distal joint whose residual exceeds its threshold) applied to the truth:
// the joints whose true external torque |tau_ext,j| reaches the detector's contact threshold
// gamma_j, OR-ed over the isolation window that starts at the analytic detection. A force on
// link k loads no joint beyond k, and a force through joint k's axis gives tau_ext,k = 0, so
// this is the best answer any residual-based isolation can give ("none": nothing over a
// threshold, or no analytic detection).
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <string>

#include <momenta/detection/isolation.h>

namespace momenta::sil_runner {

// Bit j set when |x_j| >= threshold_j (x: a torque or a residual, threshold: gamma).
template <int N>
std::uint32_t over_threshold_mask(const Eigen::Matrix<double, N, 1>& x, const Eigen::Matrix<double, N, 1>& threshold) {
  static_assert(N <= 32, "over_threshold_mask: one bit per joint");
  std::uint32_t m = 0;
  for (int j = 0; j < N; ++j) m |= std::fabs(x(j)) >= threshold(j) ? 1u << static_cast<std::uint32_t>(j) : 0u;
  return m;
}

// The isolation rule on a joint mask, as the body's link name ("none" for an empty mask).
template <class Robot>
std::string link_of_mask(std::uint32_t mask) {
  const IsolationResult iso = CollisionIsolator<Robot>::isolate_from_mask(mask);
  return iso.body >= 0 ? std::string(iso.link_name) : std::string("none");
}

}  // namespace momenta::sil_runner
