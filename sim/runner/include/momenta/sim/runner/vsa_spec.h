// momenta-sil — residuals as estimators of a missing term (seed "Other uses of residuals"),
// as plain data: the variable-stiffness joints of the plant, the stiffness estimator's
// settings, the motor-side friction compensation check, their expectations and the numbers
// a run reports (tests/sil/SCENARIO_FORMAT.md "Variable stiffness and friction
// compensation"; the per-cycle part is vsa.h).
//
// Metrics (on the plant, ground truth):
//   per VSA joint j, over t >= expect.stiffness.from_s:
//     max_error_Nm_per_rad   max_t |k̂_j(t) − k_j(t)|   (the tangent stiffness σ when the
//                            estimator is cubic; the linear coefficient k otherwise)
//     rms_error_Nm_per_rad   its RMS; excited_fraction: share of the cycles that passed the
//                            estimator's persistence guard
//   tracking (every joint): RMS and max over the run of |q_d − q| (link side), for the
//   compensation comparison with the same scenario without it (versus run).
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct VsaJointSpec {
  int joint = 0;  // 1-based
  std::vector<std::array<double, 2>> table;  // (t_s, k_Nm_per_rad), times increasing
  double cubic_Nm_per_rad3 = 0.0;
};

struct VsaSpec {
  bool enabled = false;  // top-level "variable_stiffness" given
  std::vector<VsaJointSpec> joints;
  // core StiffnessEstimator (identification/stiffness_estimator.h)
  double residual_gain_per_s = 50.0;
  double forgetting_time_s = 0.2;
  double min_deflection_rad = 1e-3;
  double max_deflection_rad = 0.3;
  double initial_stiffness_std_Nm_per_rad = 1e4;
  bool cubic = false;
  double deflection_scale_rad = 0.01;
  // elastic_pd's K for the VSA joints := k̂ (the seed's "estimate (and control)"); false: the
  // controller's nominal plant.stiffness_Nm_per_rad
  bool controller_uses_estimate = false;
};

struct VsaExpect {
  double from_s = 0.0;
  std::optional<double> max_stiffness_error_Nm_per_rad;   // every VSA joint
  std::optional<double> max_stiffness_rms_Nm_per_rad;
  std::optional<double> min_excited_fraction;
  // the same scenario with controller.friction_compensation_gain_per_s = 0: RMS tracking
  // error of `tracking_joint` with / without compensation at most this
  std::optional<double> max_tracking_rms_ratio;
  // the same scenario with variable_stiffness.controller_uses_estimate = false: RMS tracking
  // error ratio with / without k̂ in the controller at most this
  std::optional<double> max_estimate_control_rms_ratio;
  int tracking_joint = 0;  // 1-based; 0: none
  bool any() const {
    return max_stiffness_error_Nm_per_rad || max_stiffness_rms_Nm_per_rad || min_excited_fraction ||
           max_tracking_rms_ratio || max_estimate_control_rms_ratio;
  }
};

struct VsaJointResult {
  int joint = 0;
  double max_error_Nm_per_rad = 0.0, rms_error_Nm_per_rad = 0.0, excited_fraction = 0.0;
  double k_min = 0.0, k_max = 0.0;  // the truth's range over the window
  double final_estimate = 0.0, final_truth = 0.0;
};

struct VsaResult {
  bool stiffness = false;  // a stiffness estimator ran
  std::vector<VsaJointResult> joints;
  bool friction_compensation = false;  // motor-side r_F in the command (elastic plant)
  int tracking_joint = 0;
  double tracking_rms_rad = -1.0, tracking_max_rad = -1.0;  // tracking_joint, over the run
  // versus runs (-1: not run)
  double versus_tracking_rms_rad = -1.0;   // without friction compensation
  double versus_estimate_rms_rad = -1.0;   // with the controller's nominal K
};

struct Scenario;
struct RunResult;

// Non-template parts (vsa.cpp).
namespace vsa {
// Adds the failed expect.missing_terms keys ("key: expected ..., got ...") to `failed`.
void evaluate(const Scenario& s, const RunResult& r, std::vector<std::string>& failed);
// Whether expect.missing_terms asks for a comparison run; the runs themselves (without the
// compensation / with the nominal K), their figures in r.vsa. false + error when one could
// not run.
bool needs_versus(const Scenario& s);
bool run_versus(const Scenario& s, RunResult& r, std::string& error);
}  // namespace vsa
// gnuplot commands for plots/stiffness.<ext>: k(t) and k̂(t) per VSA joint (trace columns
// k_true<j>, k_hat<j>); empty without variable_stiffness. The file goes into `files`.
std::string vsa_plot_script(const Scenario& s, const std::string& ext, std::vector<std::string>& files);
// summary["missing_terms"] (only when a stiffness estimator or an elastic compensation ran).
void add_vsa_summary(const RunResult& r, nlohmann::ordered_json& summary);

}  // namespace momenta::sil_runner
