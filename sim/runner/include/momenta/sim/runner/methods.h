// momenta-sil — methods of core/ that the rest of the runner does not use, exercised on the
// SIL plant (issue 15 item 7): the top-level "methods" block of a scenario.
//
//   contact_force  contact-force identification (seed "Isolation and identification":
//                  r ≈ τ_K = J_Kᵀ(q) F_K, F̂ = (J_Kᵀ)# r; core detection/contact_wrench.h)
//                  at a KNOWN contact point: the plant's true link and point of each scripted
//                  contact; the residual tared at the sample before the contact (as the
//                  contact point estimate, run.cpp), taken at the last sample of the peak
//                  force; error |F̂ − F| against the force the plant applied, and σ_min(J_K)
//                  (the bound |F̂ − F| <= |δr| / σ_min that a scenario states).
//   baselines      the four detectors of industrial controllers (seed slide "Collision
//                  detection in industrial robots"; core detection/industrial_baselines.h)
//                  run beside the momentum residual on the same measurements and collision
//                  set: per detector, events detected, detection delays and false positives
//                  counted as the momentum residual's (run.cpp): a detection onset inside a
//                  contact episode detects it, one outside every episode after
//                  detector.ignore_before_s is a false positive.
//   combinations   the momentum residual r and the energy residual σ together (seed
//                  "Simultaneous use of two residuals": "with different thresholds", σ "less
//                  sensitive at slow speed", the pair "more robust to dynamic uncertainties
//                  (in particular, to unmodeled friction)"): core CollisionDetector on the
//                  run's r and σ with ResidualCombination kEnergyOnly, kEither, kBoth, the
//                  momentum thresholds of the run and σ's energy_residual.threshold_W;
//                  counted as the baselines.
//   observer       Theorem 1 of the reduced-order velocity observer (seed, last slide;
//                  core estimation/observer_gain_bound.h): c0, lambda_min(M) over the
//                  reference's configurations (sampled every pose_step_s), the gain
//                  k0_min = (c0 v_max + eta) / lambda_min; the observer then runs with
//                  k0 = max(estimator.gain_per_s, k0_min) (set_gain), or with the switching
//                  ladder from estimator.gain_per_s and velocity_bound_rad_s = the speed its
//                  lowest gain handles by Theorem 1 (switching); it starts with an error e0 on
//                  the velocity, and the run reports when |qd − qd_hat| first falls to
//                  converge_fraction |e0| against the theorem's time: the M-norm decays at
//                  least at rho = k − c0 (v_max + |e0|) / lambda_min, so
//                  |e(t)| <= sqrt(lambda_max / lambda_min) |e0| exp(−rho t).
// Plain data + non-template parts; the per-cycle part is methods_monitor.h.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

// The detectors run beside the momentum residual (names in summary.json "methods.detectors"
// and in expect.methods.detectors): the four baselines, then the r/σ combinations.
enum class Baseline : int {
  kTorqueVariation = 0,
  kNominalTorque = 1,
  kModelTorque = 2,
  kParallelSimulation = 3,
  kEnergyOnly = 4,
  kEither = 5,
  kBoth = 6,
};
inline constexpr int kBaselineCount = 7;
inline constexpr int kIndustrialBaselineCount = 4;  // the first four
const char* baseline_name(Baseline b);

struct BaselinesSpec {
  bool enabled = false;
  // thresholds, per joint, as multiples of the detector's contact thresholds [Nm]
  double torque_variation_scale = 1.0;  // eps_i per sample = scale * contact_i
  double nominal_torque_scale = 1.0;
  double model_torque_scale = 1.0;
  double model_torque_cutoff_rad_s = 0.0;  // 0: no low-pass on tau - tau_N
  // parallel simulation: uniform thresholds on |qd - qd_C| and |q - q_C|, re-synchronised
  double parallel_velocity_rad_s = 0.05;
  double parallel_position_rad = 0.005;
  double parallel_resync_s = 0.5;
};

struct ObserverTheorem1Spec {
  bool enabled = false;
  double eta = 1.0;                // Theorem 1's eta > 0
  double v_max_rad_s = 0.0;        // bound on |qd| (2-norm); 0: the robot's velocity limits' 2-norm
  double pose_step_s = 0.01;       // reference sampled every pose_step_s for the configurations
  bool switching = false;          // false: fixed k0 = max(estimator gain, k0_min)
  std::vector<double> initial_error_rad_s;  // e0 = qd(0) − qd_hat(0), per joint
  double converge_fraction = 0.01;  // |e| <= fraction |e0|
};

struct MethodsSpec {
  bool contact_force = false;  // "methods.contact_force": true
  BaselinesSpec baselines;     // "methods.baselines"
  bool combinations = false;   // "methods.combinations": true (needs "energy_residual")
  ObserverTheorem1Spec observer;  // "methods.observer"
};

// expect.methods
struct MethodsExpect {
  std::optional<double> max_contact_force_error_N;  // every scripted contact's estimate
  std::optional<int> min_contact_force_estimates;
  // expect.methods.detectors.<name>:
  //   worse_than_momentum: the baseline has more false positives, or detects fewer events,
  //   or detects later on average than the momentum residual on the same run (the seed's
  //   qualitative ranking); and plain bounds on its counts
  struct Detector {
    std::optional<bool> worse_than_momentum;
    std::optional<int> max_false_positives, min_false_positives, min_detected_events, max_detected_events;
    // the seed's expectation the code does not meet here: its failures are listed as known
    // misses (RunResult::known_misses), not failures
    std::optional<std::string> known_miss;
  };
  std::array<Detector, kBaselineCount> detectors{};
  // expect.methods.observer: converged (|e| reached converge_fraction |e0|) no later than the
  // theorem's time; and/or |e| after convergence stays under a bound
  std::optional<bool> observer_within_theorem1_time;
  std::optional<double> observer_max_error_after_rad_s;
  std::optional<bool> observer_final_gain_meets_theorem1;  // the observer's last gain >= k0_min
};

struct ObserverTheorem1Result {
  bool enabled = false, switching = false;
  double c0 = 0.0, lambda_min = 0.0, lambda_max = 0.0, v_max_rad_s = 0.0, eta = 0.0;
  double k0_min = 0.0;               // Theorem 1's gain
  double k0_used = 0.0;              // the observer's (lowest) gain
  double speed_bound_rad_s = 0.0;    // switching: velocity_bound_rad_s given to the observer
  double final_gain_per_s = 0.0;
  int switches = 0;
  double e0_rad_s = 0.0;             // |e0|
  double rho_per_s = 0.0;            // k − c0 (v_max + |e0|) / lambda_min (k: the final gain)
  double t_predicted_s = -1.0;       // ln(sqrt(kappa) / fraction) / rho (-1: rho <= 0)
  double t_converged_s = -1.0;       // first |e| <= fraction |e0| (-1: never)
  double max_error_after_rad_s = 0.0;  // max |e| from t_converged on
  int poses = 0;
};

struct ContactForceEstimate {
  int contact_index = -1;
  std::string link;
  double t_s = -1.0;                  // sample of the estimate (-1: none)
  std::array<double, 3> applied_N{{0.0, 0.0, 0.0}}, estimated_N{{0.0, 0.0, 0.0}};
  double error_N = -1.0;              // |F̂ − F|
  double force_N = 0.0;               // |F|
  double singular_min_m = 0.0, condition_number = 0.0, fit_error_Nm = 0.0;
  std::string outcome = "none";       // ok, ill_conditioned, rejected, not_momentum_residual
};

struct BaselineResult {
  std::string name;
  int detected_events = 0;
  int false_positives = 0;
  std::vector<double> delays_ms;      // per contact episode, -1 when missed
  double mean_delay_ms = -1.0;        // over detected events (-1: none)
  double max_abs_signal = 0.0;        // the monitored signal's peak over its threshold (ratio)
};

struct MethodsResult {
  bool contact_force = false, baselines = false, combinations = false;
  std::vector<ContactForceEstimate> contact_forces;
  std::vector<BaselineResult> baseline_results;  // kBaselineCount entries (enabled: baselines, combinations)
  // the momentum residual on the same run (for the comparison)
  int momentum_detected_events = 0, momentum_false_positives = 0;
  double momentum_mean_delay_ms = -1.0;
  ObserverTheorem1Result observer;
};

void evaluate_methods_expectations(const MethodsExpect& e, const MethodsResult& r, std::vector<std::string>& failed,
                                   std::vector<std::string>& known_misses);
void add_methods_summary(const MethodsResult& r, nlohmann::ordered_json& summary);

}  // namespace momenta::sil_runner
