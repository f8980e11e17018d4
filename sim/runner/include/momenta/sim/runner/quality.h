// momenta-sil — the Monte-Carlo quality report (`./momenta quality [--runs N] [--shard i/n]
// [--out DIR] [--merge DIR...]`; tools/sil/README.md "Quality report").
//
// Draw k of N (its own seed, derived from the master seed and k only, so a shard computes
// exactly the draws it would compute in a single process) takes a collision-free base
// scenario (tests/sil/quality/panda_base.json unless --base) and draws
//   a link (uniform over the moving bodies), a point on one of its collision primitives
//   (uniform on the surface), a direction into the surface (uniform in a 45 deg cone around
//   the inward normal, at the reference pose of the onset), a magnitude (log-uniform
//   3-150 N), a rectangular pulse length (log-uniform 0.05-0.4 s) and onset time, a speed
//   factor of the motion (periods / f, f in [0.5, 1.5]), and the plant/sensor draw: sensor
//   seed, encoder noise (0.25-1 counts), mass_scale (uniform 0.95-1.05), friction on/off
//   (p = 0.5). (The truth plant's seeded per-link errors go into QualityDraw/apply_draw when
//   the plant has them.)
// Each draw runs through run_scenario() twice: velocity observer and numerical
// differentiation (same draw, same noise stream); each run also carries the energy residual
// sigma as a monitor, so one run gives momentum and energy verdicts on the same event.
// Per run: detected, delay (and the analytic minimum delay of a step, -ln(1 - g_j/|tau_j|)/K_I
// minimised over the joints with |tau_j| > g_j, tau = J_p^T F at the reference pose),
// isolated vs true link, false positives over the collision-free time, peak force.
#pragma once

#include <momenta/sim/runner/scenario.h>

#include <string>
#include <vector>

namespace momenta::sil_runner {

// The plant / sensor / motion part of a draw (shared with `calibrate --draw-plant`, so the
// thresholds can be calibrated over the same model-error distribution the report draws).
struct PlantDraw {
  double speed_factor = 1.0;  // joint_sinusoid periods / f, f in [0.5, 1.5] (1 for other paths)
  double mass_scale = 1.0;    // uniform [0.95, 1.05]
  bool friction = false;      // p = 0.5
  double noise_counts = 0.5;  // uniform [0.25, 1] counts
  unsigned sensor_seed = 1;
};
PlantDraw draw_plant(unsigned long long seed, bool sinusoid);
// Applies it to a scenario (plant block, sensors, motion speed). The truth block goes here.
void apply_plant_draw(Scenario& s, const PlantDraw& p);

// ISO/TS 15066 Annex A transient impact of a robot part of effective mass m_R moving at
// speed v (>= 0, towards the region) into a free body region of effective mass m_H behind
// the tissue spring K_H (Table A.2/A.3 values in body_regions.h): the kinetic energy of the
// relative motion 1/2 mu v^2, mu = (1/m_R + 1/m_H)^-1, is stored in the spring at the peak,
// 1/2 F^2 / K_H, so F = v sqrt(mu K_H) (Annex A, eq. A.1-A.3 in form). Pressure = F / area
// (1 cm^2: the sharp-edge worst case, body_regions.h). The verdict is the region's transient
// limits (2x quasi-static; transient contact with skull/forehead/face not permitted) through
// sil::BodyRegionMonitor. v = 0: no impact, nothing to judge (passes, counted apart).
struct RegionImpact {
  double speed_m_s = 0.0;
  double robot_effective_mass_kg = 0.0;
  double force_N = 0.0;
  double pressure_N_per_cm2 = 0.0;
  double limit_force_N = 0.0, limit_pressure_N_per_cm2 = 0.0;  // transient limits
  bool within_limits = true;
};
// false + error when the region name is unknown or m_R / v are not finite and >= 0.
bool annex_a_impact(const std::string& region, double robot_effective_mass_kg, double speed_m_s,
                    double contact_area_cm2, RegionImpact& out, std::string& error);

struct QualityDraw {
  int index = 0;
  unsigned long long seed = 0;
  std::string link;  // URDF link of the primitive
  int body = -1;
  Vec3 point_in_link{{0.0, 0.0, 0.0}};
  Vec3 direction_root{{1.0, 0.0, 0.0}};
  double magnitude_N = 0.0, duration_s = 0.0, t0_s = 0.0;
  double speed_factor = 1.0, mass_scale = 1.0, noise_counts = 0.5;
  bool friction = false;
  unsigned sensor_seed = 1;
  // analytic: max_j |tau_j| (1 - exp(-K_I D)) / contact_j (>= 1: the pulse can reach a
  // threshold), and the step's minimum delay (-1: no joint over its threshold)
  double visibility = 0.0;
  double min_delay_ms = -1.0;
  // Body-region family (drawn on a stream of its own, seed ^ kRegionStream, so the draws
  // above are those of the report without regions): an ISO/TS 15066 body region
  // (sim/plant body_regions.h, uniform over the 12 regions) struck at the drawn point and
  // direction by the reference motion at t0. The contact is the Annex A model (a free region:
  // transient impact, see annex_a_impact): robot effective mass at the point along the
  // direction, relative speed = the point's reference velocity towards the region.
  std::string region = "hand_finger";
  RegionImpact impact;
};

struct QualityRun {  // one estimator on one draw
  std::string estimator;  // observer | numerical_differentiation
  bool detected = false;
  double delay_ms = -1.0;
  std::string true_link, isolated_link = "none";
  // the run's event isolable_link (isolable.h: the one definition, on the plant's true
  // tau_ext over the isolation window; "none": nothing isolable)
  std::string isolable_link = "none";
  bool false_isolation = false;
  int false_positives = 0;
  double collision_free_s = 0.0;
  double peak_force_N = 0.0;
  bool sigma_detected = false;
  double sigma_delay_ms = -1.0;
  int sigma_false_positives = 0;
  double wall_time_s = 0.0;
  // The run's scripted pulse (peak_force_N, all of it inside the 0.5 s transient window:
  // pulses are <= 0.4 s) against the draw's region limits, 1 cm^2 (the scripted force is not
  // a human; this is the stated comparison next to the Annex A impact of the draw).
  bool scripted_within_region_limits = true;
};

struct QualityRecord {
  QualityDraw draw;
  std::vector<QualityRun> runs;
};

struct QualityShard {
  int runs_total = 0, shard_index = 0, shard_count = 1;
  unsigned long long master_seed = 1;
  std::string base_file;
  std::vector<double> contact_Nm;  // the thresholds used
  double sigma_threshold_W = 0.0;
  std::vector<QualityRecord> records;
};

struct QualityOptions {
  int runs = 40;
  int shard_index = 0, shard_count = 1;
  unsigned long long master_seed = 1;
  std::string base_file;       // collision-free base scenario
  std::string thresholds_file;  // optional: calibrated thresholds (calibrate.h) override the base's
  std::string out_dir;
};

// The draws of shard i/n (indices k with k % n == i), run. false + error (input_error: exit 2).
bool run_quality_shard(const QualityOptions& o, QualityShard& out, std::string& error, bool& input_error,
                       std::FILE* progress);
// Shard file <-> JSON (format momenta-quality-shard/2).
std::string quality_shard_json(const QualityShard& s);
bool parse_quality_shard(const std::string& text, const std::string& where, QualityShard& out, std::string& error);
// Combines shards: same runs_total, seed, base, thresholds; no draw twice. Missing draws are
// allowed (reported as coverage).
bool merge_quality_shards(const std::vector<QualityShard>& shards, QualityShard& merged, std::string& error);

// The aggregates (quality.json "aggregate"), from the records only.
struct DetectorAggregate {
  std::string name;  // momentum/observer, momentum/numerical_differentiation, energy/...
  int events = 0, detected = 0, visible = 0, visible_detected = 0;
  std::vector<int> bin_events, bin_detected;  // per force bin
  std::vector<double> delays_ms;
  std::vector<int> delay_hist;  // per delay bin
  double delay_median_ms = -1.0, delay_p90_ms = -1.0, delay_max_ms = -1.0;
  double excess_delay_median_ms = -1.0;  // delay - analytic minimum (momentum, detected, a minimum exists)
  int excess_count = 0;
  int false_isolations = -1;  // -1: no isolation (energy residual)
  int isolable_detected = 0, isolable_mismatch = 0;  // detected events with an isolable link; isolated != it
  int false_positives = 0;
  double collision_free_h = 0.0;
  int fp_friction = 0, fp_no_friction = 0;
  double free_h_friction = 0.0, free_h_no_friction = 0.0;
};
// Per body region (and "all"): draws, of them impacts (v > 0), impacts within the transient
// limits (ISO pass rate = (draws - impacts + impacts_within) / draws: a draw without impact
// passes), the scripted pulses of the observer run within the same limits, worst impact force.
struct RegionAggregate {
  std::string region;
  int draws = 0, impacts = 0, impacts_within = 0, scripted_within = 0;
  double max_impact_force_N = 0.0, max_impact_ratio = 0.0;  // max F / transient force limit (0 limit: inf)
  double pass_rate() const { return draws > 0 ? static_cast<double>(draws - impacts + impacts_within) / draws : -1.0; }
};
struct QualityAggregate {
  std::vector<RegionAggregate> regions;  // body_regions.h order, only regions drawn; "all" last
  int draws = 0, runs_total = 0;
  std::vector<double> force_bin_edges_N, delay_bin_edges_ms;
  std::vector<DetectorAggregate> detectors;
  std::vector<int> missed_visible;  // draw indices of visible events the momentum/observer missed
};
QualityAggregate aggregate_quality(const QualityShard& s);
// Poisson 95 % upper bound of a rate with k events over T (k = 0: 3.0/T), per hour.
double poisson_upper95(int k, double hours);

std::string quality_json(const QualityShard& s, const QualityAggregate& a);
std::string quality_markdown(const QualityShard& s, const QualityAggregate& a);

// `momenta-sil quality ...` (argv[0] = "quality"). Exit 0 ok, 2 bad input, 3 run/output error.
int quality_main(int argc, char** argv);

}  // namespace momenta::sil_runner
