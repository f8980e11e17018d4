// Momenta SIL — variable-stiffness (VSA) joints: the truth the controller does not know
// (seed: "next generation with variable stiffness actuation devices"; "Other uses of
// residuals": the residual estimates "the time-varying nonlinear stiffness of a VSA device").
//
// On an elastic plant (plant.h), joint i with a preset replaces K_i (θ − q) by
//     τ_e,i = k_i(t) δ + k₃,i δ³,        δ = θ_i − q_i
// k_i(t): the stiffness preset of the VSA's second motor, piecewise linear between the table
// points (t, k) and held outside them (the preset motor is not modelled beyond its effect);
// k₃,i ≥ 0: the hardening of the spring (antagonistic springs with a nonlinear profile).
// Tangent stiffness σ = ∂τ_e/∂δ = k(t) + 3 k₃ δ². The joint damping D(θ̇ − q̇) stays.
// Energy: U_e = ½ k(t) δ² + ¼ k₃ δ⁴; dU_e/dt = τ_e δ̇ + ½ k̇ δ²: the second term is the work
// of the preset motor, booked as actuator work so the plant's energy balance still closes —
// to RK4's order between the table's breakpoints; at a breakpoint (a substep boundary) the
// first stage of the next substep takes the left slope, an error (h/6) ½ |Δk̇| δ² each.
// Plain data, no heap (fixed tables); host only.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace momenta::sil {

template <int N>
struct VariableStiffness {
  static constexpr int kMaxPoints = 16;
  struct Joint {
    int points = 0;  // 0: not a VSA joint (K of the elastic options)
    std::array<double, kMaxPoints> t_s{}, k_Nm_per_rad{};
    double cubic_Nm_per_rad3 = 0.0;
  };
  std::array<Joint, N> joints{};

  bool any() const {
    for (const Joint& j : joints) {
      if (j.points > 0) return true;
    }
    return false;
  }
  bool active(int i) const { return joints[static_cast<std::size_t>(i)].points > 0; }

  // k_i(t) [Nm/rad] and its slope k̇_i(t) (0 outside the table; the left slope at a point).
  double stiffness(int i, double t) const {
    double slope = 0.0;
    return stiffness_and_rate(i, t, slope);
  }
  double stiffness_and_rate(int i, double t, double& rate) const {
    const Joint& j = joints[static_cast<std::size_t>(i)];
    rate = 0.0;
    if (t <= j.t_s[0]) return j.k_Nm_per_rad[0];
    for (int p = 1; p < j.points; ++p) {
      const auto u = static_cast<std::size_t>(p);
      if (t <= j.t_s[u]) {
        const double dt = j.t_s[u] - j.t_s[u - 1];
        rate = (j.k_Nm_per_rad[u] - j.k_Nm_per_rad[u - 1]) / dt;
        return j.k_Nm_per_rad[u - 1] + rate * (t - j.t_s[u - 1]);
      }
    }
    return j.k_Nm_per_rad[static_cast<std::size_t>(j.points - 1)];
  }
  // τ_e and the preset's power ½ k̇ δ² of joint i at deflection d.
  double torque(int i, double t, double d, double* preset_power) const {
    double rate = 0.0;
    const double k = stiffness_and_rate(i, t, rate);
    const double k3 = joints[static_cast<std::size_t>(i)].cubic_Nm_per_rad3;
    if (preset_power != nullptr) *preset_power = 0.5 * rate * d * d;
    return k * d + k3 * d * d * d;
  }
  double energy(int i, double t, double d) const {
    const double k3 = joints[static_cast<std::size_t>(i)].cubic_Nm_per_rad3;
    return 0.5 * stiffness(i, t) * d * d + 0.25 * k3 * d * d * d * d;
  }
  double tangent_stiffness(int i, double t, double d) const {
    return stiffness(i, t) + 3.0 * joints[static_cast<std::size_t>(i)].cubic_Nm_per_rad3 * d * d;
  }
  // δ with τ_e(δ) = tau at time t (Newton from the linear solution; τ_e is monotone).
  double deflection_for(int i, double t, double tau) const {
    const double k = stiffness(i, t);
    const double k3 = joints[static_cast<std::size_t>(i)].cubic_Nm_per_rad3;
    double d = tau / k;
    for (int it = 0; it < 50 && k3 > 0.0; ++it) {
      const double f = k * d + k3 * d * d * d - tau;
      d -= f / (k + 3.0 * k3 * d * d);
    }
    return d;
  }
  // The largest stiffness of joint i over the table (for the RK4 stability check).
  double max_table_stiffness(int i) const {
    const Joint& j = joints[static_cast<std::size_t>(i)];
    double m = 0.0;
    for (int p = 0; p < j.points; ++p) m = std::max(m, j.k_Nm_per_rad[static_cast<std::size_t>(p)]);
    return m;
  }

  // Table checks: 1..kMaxPoints points, times finite and strictly increasing, k finite > 0,
  // k₃ finite >= 0. false + why.
  bool validate(std::string& why) const {
    for (int i = 0; i < N; ++i) {
      const Joint& j = joints[static_cast<std::size_t>(i)];
      const std::string w = "variable_stiffness.joints[" + std::to_string(i) + "]: ";
      if (j.points == 0) continue;
      if (j.points < 0 || j.points > kMaxPoints) {
        why = w + "1.." + std::to_string(kMaxPoints) + " table points";
        return false;
      }
      for (int p = 0; p < j.points; ++p) {
        const auto u = static_cast<std::size_t>(p);
        if (!std::isfinite(j.t_s[u]) || !(std::isfinite(j.k_Nm_per_rad[u]) && j.k_Nm_per_rad[u] > 0.0)) {
          why = w + "times must be finite and stiffness finite and > 0";
          return false;
        }
        if (p > 0 && !(j.t_s[u] > j.t_s[u - 1])) {
          why = w + "times must increase strictly";
          return false;
        }
      }
      if (!(std::isfinite(j.cubic_Nm_per_rad3) && j.cubic_Nm_per_rad3 >= 0.0)) {
        why = w + "cubic_Nm_per_rad3 must be finite and >= 0";
        return false;
      }
    }
    return true;
  }
};

}  // namespace momenta::sil
