// momenta-sil — named time phases of a scenario and the energy residual σ (seed "Collision
// detection experiment with a 6R robot": six phases A–F, "Monitoring collisions": σ).
//
// Plain data (what the loader fills and the run reports) and the non-template parts: the
// check of the per-phase expectations and the summary section. The per-cycle bookkeeping is
// energy_phases_monitor.h (templated on the robot, used by run.cpp).
//
// A phase is a window [t_start_s, t_end_s) of the run with a name. Per phase the run records
//   r_detected       the momentum detector's output was `detected` at some sample;
//   sigma_detected   |σ| >= energy_residual.threshold_W at some sample (σ enabled only);
//   detected_s       time with `detected` in the phase (a continuous false alarm is one
//                    rising edge but a long detected_s);
//   false_positives  rising edges of `detected` outside every contact episode (the runner's
//                    false-positive definition, counted per phase);
//   max_abs_sigma_W, max_residual_over_contact_threshold (max_j |r_j| / contact_j),
//   max_speed_rad_s  (max_j |q̇_j| of the plant).
// σ: core EnergyResidual (residuals/energy_residual.h), σ̇ = −k_D σ + k_D q̇ᵀτ_K, fed with the
// same q, velocity estimate and held motor torque as the momentum residual. A scalar power
// monitor: blind at rest (q̇ = 0) and for forces ⟂ to the contact velocity (seed).
#pragma once

#include <momenta/sim/runner/scenario_enums.h>

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct EnergyResidualSpec {
  bool enabled = false;          // "energy_residual" given
  double gain_per_s = 25.0;      // k_D
  double threshold_W = 1.0;      // |σ| >= threshold: σ detects
  EnergyResidualForm form = EnergyResidualForm::kTotal;  // total (E = T + U) | kinetic (T and −q̇ᵀg)
};

struct PhaseSpec {
  std::string name, description;
  double t_start_s = 0.0, t_end_s = 0.0;
};

// expect.phases.<name>: each key optional, each one given is checked.
struct PhaseExpect {
  std::string name;
  std::optional<bool> r_detected, sigma_detected;
  std::optional<int> min_false_positives, max_false_positives;
  std::optional<double> max_speed_rad_s;
};

struct PhaseResult {
  std::string name;
  double t_start_s = 0.0, t_end_s = 0.0;
  bool r_detected = false;
  double t_r_detect_s = -1.0;      // first sample with `detected` in the phase
  bool sigma_detected = false;
  double t_sigma_detect_s = -1.0;  // first sample with |σ| >= threshold in the phase
  int false_positives = 0;
  double detected_s = 0.0;         // time with `detected` (samples x T)
  double max_abs_sigma_W = 0.0;
  double max_residual_ratio = 0.0;
  double max_speed_rad_s = 0.0;
  long long samples = 0;
};

// Appends "phase <name>: key: expected …, got …" lines for every failed expectation.
void evaluate_phase_expectations(const std::vector<PhaseExpect>& expect, const std::vector<PhaseResult>& results,
                                 std::vector<std::string>& failed);

// summary.json "phases" array and "energy_residual" object (nothing when unused).
void add_phase_summary(const EnergyResidualSpec& energy, const std::vector<PhaseResult>& results,
                       nlohmann::ordered_json& summary);

}  // namespace momenta::sil_runner
