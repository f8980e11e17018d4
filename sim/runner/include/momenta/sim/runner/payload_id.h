// momenta-sil — an unknown payload, its identification and the model update (seed "Need for
// a good dynamic model …": an unknown payload limits model-based detection; "~10 small
// motions are sufficient to capture the mass and CoM of a payload"; Gaz & De Luca, IROS 2017).
//
// The plant carries a point mass on the tip body (sim/plant Payload) that the controller
// and the residual do not know: the momentum residual sees its gravity (and inertia) as an
// external torque, hence false positives. At the scenario's sample times (the arm resting in
// ~10 different poses) the runner feeds the residual and the velocity estimate, both averaged
// over average_s (the static check is on the mean velocity), to the core
// PayloadEstimator (identification/payload.h: y = τ − g(q) = −r = Y(q) θ, θ = (m, m c));
// at apply_at_s it solves, and if the estimate is accepted the residual (and σ) get the
// payload as a known torque (PayloadCompensation, gravity + translational inertia at the
// desired acceleration) from then on: the model update.
// Plain data + non-template parts; the per-cycle part is payload_id_monitor.h.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct PayloadSpec {
  bool enabled = false;                  // "payload" given
  double mass_kg = 1.0;                  // the truth (plant)
  std::array<double, 3> com_m{{0.0, 0.0, 0.0}};  // in the tip body frame (Robot::kTipBody)
  double attach_s = 0.0;
  // identification
  bool identify = false;                 // "payload.identification" given
  std::vector<double> sample_times_s;    // increasing; the arm should rest there
  // optional: one time per sample, before attach_s, at which the arm rests at the same pose
  // without the payload: the residual there (the arm's own model error at that pose) is
  // subtracted from the sample's (payload_id_monitor.h: "identified arm")
  std::vector<double> tare_times_s;
  double average_s = 0.1;                // r averaged over [t_k - average_s, t_k]
  double apply_at_s = 0.0;               // solve + model update (after the last sample)
  double max_static_speed_rad_s = 0.01;  // PayloadEstimator::Params::max_static_speed
  bool compensate_inertia = true;        // known torque with the desired acceleration
  // truth: rotational inertia about the CoM [kg m^2], tip-body axes, {ixx, iyy, izz, ixy, ixz, iyz}
  std::array<double, 6> inertia_com_kgm2{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
  // "static" (the above, payload.h) or "dynamic" (payload_dynamic_id.h: the ten inertial
  // parameters from the residual during small motions, core payload_dynamic.h)
  std::string method = "static";
  double anchor_s = 0.0;                 // dynamic: the estimator starts (arm resting, r settled)
  double excitation_start_s = 0.0, excitation_end_s = 0.0;  // dynamic: cycles accumulated
  double filter_rad_s = 60.0;            // dynamic: state-variable filter ω_f
  // velocity error RMS windows [start, end] (dynamic): the arm alone, payload unknown, model updated
  std::array<double, 2> bare_window_s{{-1.0, -1.0}}, unknown_window_s{{-1.0, -1.0}}, identified_window_s{{-1.0, -1.0}};
};

// expect.payload
struct PayloadExpect {
  std::optional<bool> accepted;
  std::optional<double> max_mass_error_kg, max_com_error_mm;
  // dynamic: max |Î_c − I_c| element; velocity error RMS ratios to the bare window's
  std::optional<double> max_inertia_error_kgm2, max_velocity_error_ratio_identified, min_velocity_error_ratio_unknown;
};

struct PayloadResult {
  bool enabled = false, identify = false;
  double true_mass_kg = 0.0;
  std::array<double, 3> true_com_m{{0.0, 0.0, 0.0}};
  int samples = 0, rejected_samples = 0;
  bool solved = false, accepted = false;
  std::string status = "not solved";
  double mass_kg = 0.0;
  std::array<double, 3> com_m{{0.0, 0.0, 0.0}};
  double mass_error_kg = -1.0, com_error_mm = -1.0;
  double excitation = 0.0, fit_rms_Nm = 0.0;
  double t_applied_s = -1.0;             // model updated (-1: never)
  // dynamic method
  bool dynamic = false;
  std::array<double, 6> inertia_com_kgm2{{0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};  // estimate, as the spec's
  double inertia_error_kgm2 = -1.0;      // max |Î_c − I_c| element
  std::array<double, 10> pi{}, pi_true{}, pi_sigma{};
  double velocity_error_rms_bare = -1.0, velocity_error_rms_unknown = -1.0, velocity_error_rms_identified = -1.0;
};

void evaluate_payload_expectations(const PayloadExpect& e, const PayloadResult& r, std::vector<std::string>& failed);
void add_payload_summary(const PayloadResult& r, nlohmann::ordered_json& summary);

}  // namespace momenta::sil_runner
