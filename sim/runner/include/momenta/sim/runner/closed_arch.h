// momenta-sil — closed control architecture (seed "pHRI in closed control architectures KUKA
// KR5 Sixx R650"; Geravand, Flacco, De Luca, ICRA 2013): the drive runs its own stiff
// position loop, the user sends only joint position references q_ref and reads encoders and
// motor currents. Detection is signal-based: high-pass filtered motor currents against
// thresholds that vary along the desired trajectory (core CurrentSignalDetector); the
// reaction is the seed's strategy 1 "stop": the reference is frozen (core PositionReference
// freeze_at the measured position), so the drive brings the arm to rest.
//
// Selected by controller.type = "position_loop" (controller.kp/kd are the DRIVE's PD gains,
// plant DriveMode::kPositionLoop), configured by the top-level "closed_architecture" block.
// Plain data + the non-template parts; the per-cycle part is closed_arch_loop.h.
#pragma once

#include <momenta/sim/runner/scenario_enums.h>

#include <nlohmann/json_fwd.hpp>

#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct ClosedArchSpec {
  bool enabled = false;                   // controller.type == position_loop
  // the drive (plant): tau_m = Kp (q_ref - q) - Kd qd [+ g_model(q_ref)]
  std::vector<double> drive_kp, drive_kd;  // from controller.kp / kd
  bool gravity_feedforward = true;
  std::vector<double> max_velocity_rad_s;  // PositionReference rate limit (default: URDF velocity limits)
  // motor current sensing (plant SensorModel): i = sign tau_m / (k_t gear) + noise
  std::vector<double> torque_constant_Nm_per_A;
  double current_noise_std_A = 0.0;
  int current_sign = 1;          // -1: the drive's sign convention is unknown to the detector
  bool absolute_value = false;   // the detector sees |i| only (the KR5 gives absolute values)
  NominalCurrent nominal_current = NominalCurrent::kZero;  // zero | gravity_model: i_nom = sign g(q_d)/(k_t gear)
  // CurrentSignalDetector (per joint; the velocity/acceleration coefficients are diagonal)
  std::vector<double> high_pass_cutoff_rad_s, low_pass_cutoff_rad_s;
  std::vector<double> collision_base_A, collision_per_velocity_A_s_rad, collision_per_acceleration_A_s2_rad;
  std::vector<double> contact_base_A, contact_per_velocity_A_s_rad, contact_per_acceleration_A_s2_rad;
  double collision_hold_s = 0.2;
  DetectOn detect_on = DetectOn::kCollision;  // collision (high-pass channel) | any (collision or contact)
  // closed_architecture.unknown_sign (optional; core unsigned_current_residual.h,
  // current_sign_retrieval.h): the sign-free residual on |i| and the per-segment sign
  // retrieval, run beside the current detector (reported, never replacing its verdict).
  bool unknown_sign = false;
  double unknown_sign_gain_per_s = 100.0;              // K_I of w and m
  std::vector<double> unknown_sign_threshold_Nm;       // |r_u,j| above: contact on j
  std::vector<double> sign_zero_level_Nm, sign_start_level_Nm;  // ε_off, ε_on per joint
};

// expect.closed_architecture
struct ClosedArchExpect {
  std::optional<double> max_speed_after_stop_rad_s;  // max_j |q̇_j| from t_stop + settle_s to the end
  std::optional<double> max_reference_travel_after_stop_rad;  // max_j |q_ref,j − q_ref,j(before the stop)|
  double settle_s = 0.5;
  std::optional<std::string> classification;         // at the first detection: collision | intentional_contact
  // expect.closed_architecture.unknown_sign
  std::optional<bool> unknown_sign_detected;          // r_u over a threshold after the first contact
  std::optional<double> unknown_sign_max_delay_ms;    // from the first τ_ext ≠ 0 to that detection
  std::optional<int> unknown_sign_isolated_body;      // highest joint over threshold at the detection
  std::optional<double> unknown_sign_max_free_ratio;  // max |r_u|/threshold before the contact (< 1: no false alarm)
  std::optional<bool> all_segment_signs_right;        // the seed's criterion on the free-motion segments
  std::optional<int> min_segments;                    // the criterion is not empty
};

struct ClosedArchResult {
  bool enabled = false;
  double t_stop_s = -1.0;                 // reference frozen (reaction engaged)
  std::string classification = "none";    // at the first detection
  double max_speed_after_stop_rad_s = -1.0;  // over [t_stop + settle_s, end]; -1: no stop
  double speed_at_stop_rad_s = 0.0;
  double max_reference_travel_after_stop_rad = -1.0;  // from the last reference before the stop; -1: no stop
  double final_speed_rad_s = 0.0;
  double max_high_pass_over_threshold = 0.0;  // max_i |h_i| / eps_collision,i over the run
  double max_low_pass_over_threshold = 0.0;   // max_i |l_i| / eps_contact,i
  double max_abs_current_A = 0.0;
  // unknown_sign (when enabled)
  bool unknown_sign = false;
  double t_contact_s = -1.0;            // first τ_ext ≠ 0 (truth)
  double unknown_sign_t_detect_s = -1.0;
  int unknown_sign_isolated_body = -1;
  double unknown_sign_max_free_ratio = 0.0;  // max_j |r_u,j|/threshold_j before t_contact (after 2/K_I)
  int segments = 0, segments_right = 0;
  double min_segment_confidence = 1.0;
  int segment_overflow = 0;
};

void evaluate_closed_arch_expectations(const ClosedArchExpect& e, const ClosedArchResult& r,
                                       std::vector<std::string>& failed);
void add_closed_arch_summary(const ClosedArchExpect& e, const ClosedArchResult& r, nlohmann::ordered_json& summary);

}  // namespace momenta::sil_runner
