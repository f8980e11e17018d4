// momenta-sil — threshold calibration (`./momenta calibrate SCENARIO... --out FILE`) and the
// thresholds file that scenarios read ("detector": {"thresholds_file": "..."}).
//
// Method (tools/sil/README.md "Threshold calibration"):
//  1. Each collision-free scenario is run over N seeds (seed_draw(): sensor noise today, the
//     truth plant's per-link parameter errors once the plant has them). A run is one block;
//     its maximum of |r_j| over the counted time (t >= detector.ignore_before_s) is the
//     block maximum M_j (RunResult::max_abs_residual_Nm).
//  2. Per joint a Gumbel distribution F(x) = exp(-exp(-(x - mu)/beta)) is fitted to the N
//     maxima by the method of moments: beta = s sqrt(6)/pi, mu = mean - gamma_E beta.
//     Why Gumbel: the residual is a filtered sum of Gaussian encoder noise and a bounded
//     model-error term; the maximum of many weakly dependent samples (a run holds D K_I >> 1
//     residual correlation times) with a Gaussian-like tail lies in the Gumbel domain of
//     attraction (Fisher-Tippett-Gnedenko, shape xi = 0). A full GEV fit estimates xi from
//     N ~ 20-50 maxima with a standard error of ~0.15, which dominates the far quantile; a
//     bounded tail (xi < 0, the deterministic part) makes the Gumbel quantile conservative.
//     Method of moments rather than maximum likelihood: closed form, no iteration that can
//     fail to converge; it is less efficient than ML for small N (the scale's relative
//     standard error is ~1.05/sqrt(N), Gumbel excess kurtosis 2.4), which is why N >= 20 is
//     advised and why the fit is checked on fresh seeds (tests/sil calibration test).
//  3. Bound: with blocks of D hours, independent (D >> 1/K_I), a false positive in one hour
//     of this motion needs some joint over its threshold in one of the 1/D blocks:
//        P_hour = 1 - (1 - sum_j (1 - F_j(x_j)))^(1/D)          (union bound over joints)
//     x_j is chosen with an equal share q for every joint:
//        q = (1 - (1 - P)^D) / n,  x_j = mu_j - beta_j ln(-ln(1 - q))   => P_hour <= P.
//     Several scenarios: the bound is computed per scenario and each joint takes the largest
//     threshold, so it holds for an hour of any of the motions. Collision = ratio x contact
//     (default 2: the seed's 5 % / 10 % of rated torque).
// Host tool: exceptions inside the JSON library are caught here.
#pragma once

#include <momenta/sim/runner/scenario.h>
#include <momenta/sim/runner/thresholds_file.h>

#include <cstdio>
#include <string>
#include <vector>

namespace momenta::sil_runner {

struct GumbelFit {
  double mu = 0.0, beta = 0.0;  // location, scale
  int n = 0;
  double mean = 0.0, stddev = 0.0, largest = 0.0;  // of the sample
};

// Method-of-moments Gumbel fit (header comment). Needs >= 2 values.
GumbelFit fit_gumbel_moments(const std::vector<double>& maxima);
double gumbel_cdf(const GumbelFit& f, double x);
double gumbel_quantile(const GumbelFit& f, double p);  // p in (0, 1)
// The per-joint block exceedance share q of a per-hour rate P, block D seconds, n joints.
double block_exceedance_share(double p_per_hour, double block_s, int n_channels);
// x with 1 - F(x) = q (q tiny: evaluated with log1p for accuracy).
double gumbel_upper_quantile(const GumbelFit& f, double q);
// P_hour of the union bound for thresholds x_j (fits f_j, block D seconds).
double false_positive_probability_per_hour(const std::vector<GumbelFit>& f, const std::vector<double>& x,
                                           double block_s);

// A Monte-Carlo draw of a scenario's random inputs. Today: the sensor-noise stream. The truth
// plant's seeded per-link errors (plant.truth) are seeded here too once they exist, so the
// calibration and the quality report vary them without further change.
void seed_draw(Scenario& s, unsigned seed);

// Makes `s` a collision-free calibration run: contacts removed, thresholds out of reach,
// no reaction, no expectations, no plots. Returns the number of contacts removed.
int prepare_calibration_run(Scenario& s);

struct CalibrationOptions {
  std::vector<std::string> scenario_files;
  int seeds = 20;
  unsigned first_seed = 1;
  double fp_rate_per_hour = 1e-3;
  double collision_ratio = 2.0;
  // Each seed also draws the plant (quality.h draw_plant: speed, mass_scale, friction,
  // noise), so the thresholds cover the model-error distribution the quality report draws.
  // The maxima are then a mixture over plants: the moment fit's scale includes the spread
  // between plants (a wider, more conservative tail), and the bound is per hour of motion
  // drawn from that distribution.
  bool draw_plant = false;
};

struct ChannelCalibration {  // one joint (or sigma)
  std::string name;
  std::vector<double> maxima;
  GumbelFit fit;
  double threshold = 0.0;       // x_j
  double block_exceedance = 0.0;  // 1 - F(x_j)
};

struct PhaseCalibration {
  std::string name;
  double block_s = 0.0;
  std::vector<ChannelCalibration> joints;
  double p_hour = 0.0;
};

struct ScenarioCalibration {
  std::string file, name;
  double block_s = 0.0;  // counted time of one run
  int contacts_removed = 0;
  std::vector<ChannelCalibration> joints;
  double p_hour = 0.0;  // union bound at this scenario's own thresholds
  std::vector<PhaseCalibration> phases;
  bool has_sigma = false;
  ChannelCalibration sigma;  // energy residual |sigma| [W], its own detector, rate P alone
  double wall_time_s = 0.0;
};

struct Calibration {
  CalibrationOptions options;
  std::string robot;
  std::vector<std::string> joint_names;
  std::vector<double> contact_Nm, collision_Nm;
  double p_hour_bound = 0.0;  // max over scenarios of P_hour at the final thresholds
  std::vector<ScenarioCalibration> scenarios;
  std::vector<std::string> warnings;
};

// Runs the calibration. false + error on bad input (exit 2: unreadable scenario, closed
// architecture, mixed robots, N < 2) or a run error. Progress lines go to `progress` if given.
bool calibrate(const CalibrationOptions& o, Calibration& out, std::string& error, bool& input_error,
               std::FILE* progress);
std::string calibration_json(const Calibration& c);
// The bound, one line per scenario (what `calibrate` prints).
std::string calibration_report(const Calibration& c);

// Reads a thresholds file for `robot`: contact_Nm / collision_Nm. false + why (missing file,
// not JSON, robot name or joint count mismatch, non-positive or non-increasing values).
bool read_thresholds_file(const std::string& path, const RobotInfo& robot, std::vector<double>& contact,
                          std::vector<double>& collision, std::string& why);
// `rel` relative to the folder of `file` (absolute paths unchanged).
std::string resolve_relative_to(const std::string& file, const std::string& rel);
// Writes `text` to `path` through a temporary file + rename: never a half-written file.
bool write_file_atomic(const std::string& path, const std::string& text, std::string& error);

// `momenta-sil calibrate ...` (argv[0] = "calibrate"). Exit 0 ok, 2 bad input, 3 run error.
int calibrate_main(int argc, char** argv);

}  // namespace momenta::sil_runner
