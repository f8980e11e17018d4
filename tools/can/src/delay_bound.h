// momenta tools/can — the detection-delay bound of a step contact (tools/can/README.md).
//
// At rest, the momentum residual fed with the reduced-order observer's velocity responds to
// an external torque as the cascade K_I/(s + K_I) · k0/(s + k0) (seed: momentum residual
// ṙ = −K_I r + K_I τ_K; observer error M e ≈ τ_K/k0 filtered by k0). Step response
//   y(t) = 1 − (k0 e^{−K_I t} − K_I e^{−k0 t}) / (k0 − K_I).
// Detection needs |r_j| >= γ_j on some joint: t_c = min_j y⁻¹(γ_j / |τ_K,j|), with a 10 %
// allowance on τ_K for the arm yielding under the push, plus 2 periods (the first sample
// that shows the force comes one period after it starts; detection is on the sample grid).
// The first-order t_d = −ln(1 − γ/τ_K)/K_I (no observer) is a lower bound.
#pragma once

#include <algorithm>
#include <cmath>

namespace momenta {
namespace tools {

struct DelayBound {
  double bound_s = 1e9;        // upper bound of the delay (1e9: the contact cannot be detected)
  double first_order_s = 1e9;  // lower bound
};

inline double cascade_step_crossing_s(double level, double K_I, double k0) {
  auto y = [&](double t) { return 1.0 - (k0 * std::exp(-K_I * t) - K_I * std::exp(-k0 * t)) / (k0 - K_I); };
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (y(mid) < level ? lo : hi) = mid;
  }
  return hi;
}

template <class Robot, class V>
DelayBound detection_delay_bound(const V& tau_K, const V& gamma, double K_I, double k0, double period_s) {
  DelayBound b;
  for (int j = 0; j < Robot::kDof; ++j) {
    const double tau = std::fabs(tau_K(j));
    if (0.9 * tau > gamma(j)) b.bound_s = std::min(b.bound_s, cascade_step_crossing_s(gamma(j) / (0.9 * tau), K_I, k0));
    if (tau > gamma(j)) b.first_order_s = std::min(b.first_order_s, -std::log(1.0 - gamma(j) / tau) / K_I);
  }
  if (b.bound_s < 1e9) b.bound_s += 2.0 * period_s;
  return b;
}

}  // namespace tools
}  // namespace momenta
