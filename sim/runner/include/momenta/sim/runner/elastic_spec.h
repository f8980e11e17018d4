// momenta-sil — elastic-joint scenarios as plain data: the expectations of the elastic-joint
// experiments (seed: "Experiments with LWR-III robot 'dummy' head", "... balloon impact",
// "Experimental comparison of strategies") and the numbers a run reports for them
// (summary.json "elastic", tests/sil/SCENARIO_FORMAT.md "expect.elastic").
//
// The metrics are measured on the plant (ground truth), after the first detection t_d:
//   peak_head_acceleration_g  max |a_head| / 9.80665 over the run (dummy heads only)
//   contact_time_s            total time with a contact force > 0 (all contacts)
//   contact_impulse_Ns        integral of |F| over the run
//   watched joint j (1-based), s = sign of qd_j at t_d:
//   t_stop_ms                 from t_d until |qd_j| stays inside the band for good
//   t_reversal_ms             from t_d until s qd_j < -band (the joint moves back)
//   max_reverse_speed_rad_s   max(-s qd_j) after t_d
//   admittance_tracking_error RMS(thetad_j - K_R,theta r_j) / RMS(K_R,theta r_j) over
//                             [t_d + tracking_start_s, + tracking_window_s] (strategy 4:
//                             thetad_d = K_R,theta r_EJ; the start skips the motor loop's
//                             pick-up of the new reference, a few B/K_D)
// A "versus" run repeats the scenario with only reaction.strategy replaced, and the
// ratios this run / versus run are checked (the seed's comparison of strategies).
#pragma once

#include <momenta/reaction/strategies.h>

#include <optional>
#include <string>

namespace momenta::sil_runner {

struct ElasticExpect {
  std::optional<double> min_peak_head_acceleration_g, max_peak_head_acceleration_g;
  std::optional<double> max_contact_time_s;
  int joint = 0;             // watched joint, 1-based (0: none given)
  double band_rad_s = 0.05;  // |qd| below this counts as stopped / above -this as not reversed
  std::optional<double> max_stop_ms;
  std::optional<bool> reverses;
  std::optional<double> min_reversal_ms, max_reversal_ms;
  std::optional<double> min_reverse_speed_rad_s;
  std::optional<double> max_admittance_tracking_error;
  // controller.elastic_gravity quasi_static | exact: max_t |q(t) − q₀(t)|_∞ against the
  // gravity-free twin plant (elastic.h) — at most / at least
  std::optional<double> max_gravity_free_deviation_rad, min_gravity_free_deviation_rad;
  double tracking_start_s = 0.02, tracking_window_s = 0.15;
  // comparison with the same scenario under another strategy
  std::optional<Strategy> versus_reaction;
  std::optional<double> max_peak_head_acceleration_ratio, max_contact_time_ratio, max_contact_impulse_ratio,
      max_peak_contact_force_ratio, max_reversal_time_ratio, min_reverse_speed_ratio;

  bool needs_watched_joint() const {
    return max_stop_ms || reverses || min_reversal_ms || max_reversal_ms || min_reverse_speed_rad_s || max_admittance_tracking_error ||
           max_reversal_time_ratio || min_reverse_speed_ratio;
  }
};

struct ElasticMetrics {
  bool has_head = false;
  double peak_head_acceleration_g = 0.0;
  double contact_time_s = 0.0;
  double contact_impulse_Ns = 0.0;
  int joint = 0;                    // watched joint (1-based), 0 when none
  double qd_at_detect_rad_s = 0.0;  // qd_j at the first detection
  double t_stop_ms = -1.0;          // -1: never settled
  double t_reversal_ms = -1.0;      // -1: never reversed
  double max_reverse_speed_rad_s = 0.0;
  double admittance_tracking_error = -1.0;  // -1: not an admittance run / nothing detected
  double gravity_free_deviation_rad = -1.0;  // max_t |q − q₀|_∞ vs the gravity-free twin; -1: no twin
};

struct ElasticVersus {
  bool ran = false;
  std::string reaction;
  ElasticMetrics metrics;
  double peak_contact_force_N = 0.0;
  double t_detect_s = -1.0;
};

}  // namespace momenta::sil_runner
