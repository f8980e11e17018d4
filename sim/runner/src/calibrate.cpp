// momenta-sil — threshold calibration (calibrate.h has the method and the bound's formula).
#include <momenta/sim/runner/calibrate.h>
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/text_format.h>
#include <momenta/sim/runner/quality.h>
#include <momenta/sim/runner/run.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace momenta::sil_runner {
namespace {

using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kEulerGamma = 0.57721566490153286061;  // mean of the standard Gumbel

using text::fmt;  // text_format.h

// Fits one channel and sets its threshold for the share q.
void fit_channel(ChannelCalibration& c, double q, std::vector<std::string>& warnings, const std::string& where) {
  c.fit = fit_gumbel_moments(c.maxima);
  c.threshold = gumbel_upper_quantile(c.fit, q);
  // No spread at all: every seed gave the same maximum (no noise in the scenario). The fit
  // says nothing about a tail then; the threshold is put just above the observed maximum.
  if (!(c.fit.beta > 1e-12 * std::max(1.0, std::fabs(c.fit.mean)))) {
    warnings.push_back(where + " " + c.name + ": the block maxima do not vary over the seeds (noise-free run?): "
                       "threshold = the largest maximum, no statistical bound");
    c.threshold = c.fit.largest * (1.0 + 1e-6) + 1e-12;
  }
  c.block_exceedance = 1.0 - gumbel_cdf(c.fit, c.threshold);
}

json channel_json(const ChannelCalibration& c, const char* unit) {
  json j;
  j["name"] = c.name;
  j[std::string("threshold_") + unit] = c.threshold;
  j["gumbel_mu"] = c.fit.mu;
  j["gumbel_beta"] = c.fit.beta;
  j["block_exceedance_probability"] = c.block_exceedance;
  j["maxima_mean"] = c.fit.mean;
  j["maxima_stddev"] = c.fit.stddev;
  j["maxima_largest"] = c.fit.largest;
  j["maxima"] = c.maxima;
  return j;
}

// The per-joint channels [Nm] of a scenario or of one of its phases.
json joint_channels_json(const std::vector<ChannelCalibration>& joints) {
  json a = json::array();
  for (const ChannelCalibration& ch : joints) a.push_back(channel_json(ch, "Nm"));
  return a;
}

}  // namespace

GumbelFit fit_gumbel_moments(const std::vector<double>& x) {
  GumbelFit f;
  f.n = static_cast<int>(x.size());
  if (x.size() < 2) return f;
  double sum = 0.0;
  for (double v : x) sum += v;
  f.mean = sum / static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - f.mean) * (v - f.mean);
  f.stddev = std::sqrt(ss / static_cast<double>(x.size() - 1));
  f.largest = *std::max_element(x.begin(), x.end());
  // Gumbel: mean = mu + gamma_E beta, variance = pi^2 beta^2 / 6.
  f.beta = f.stddev * std::sqrt(6.0) / kPi;
  f.mu = f.mean - kEulerGamma * f.beta;
  return f;
}

double gumbel_cdf(const GumbelFit& f, double x) {
  if (!(f.beta > 0.0)) return x >= f.mu ? 1.0 : 0.0;
  const double z = (x - f.mu) / f.beta;
  // beyond these the result is 0 or 1 to double precision (and exp would underflow)
  if (z < -6.0) return 0.0;   // exp(-e^6) ~ 1e-175
  if (z > 700.0) return 1.0;  // 1 - exp(-e^-700) ~ 1e-304
  return std::exp(-std::exp(-z));
}

double gumbel_quantile(const GumbelFit& f, double p) { return f.mu - f.beta * std::log(-std::log(p)); }

double gumbel_upper_quantile(const GumbelFit& f, double q) {
  // 1 - F(x) = q  <=>  exp(-(x - mu)/beta) = -ln(1 - q)
  return f.mu - f.beta * std::log(-std::log1p(-q));
}

double block_exceedance_share(double p_per_hour, double block_s, int n_channels) {
  // (1 - n q)^(1/D) = 1 - P  <=>  q = (1 - (1 - P)^D) / n, D in hours (calibrate.h)
  const double d_h = block_s / 3600.0;
  return -std::expm1(d_h * std::log1p(-p_per_hour)) / static_cast<double>(n_channels);
}

double false_positive_probability_per_hour(const std::vector<GumbelFit>& f, const std::vector<double>& x,
                                           double block_s) {
  double per_block = 0.0;  // union bound over the channels
  for (std::size_t j = 0; j < f.size(); ++j) per_block += 1.0 - gumbel_cdf(f[j], x[j]);
  per_block = std::min(per_block, 1.0);
  const double d_h = block_s / 3600.0;
  return -std::expm1(std::log1p(-per_block) / d_h);
}

void seed_draw(Scenario& s, unsigned seed) {
  s.sensors.seed = seed;
  // plant.truth: each seed is also a new truth plant (per-link inertial errors, motor torque
  // constants and ripple phases drawn from it; another stream than the sensor noise), so a
  // calibration covers the family of plants the stated sigmas describe.
  s.plant.truth.seed = 0x7472757468ULL ^ static_cast<unsigned long long>(seed);
}

int prepare_calibration_run(Scenario& s) {
  const int removed = static_cast<int>(s.contacts.size());
  s.contacts.clear();
  for (double& c : s.detector.contact_Nm) c = 1e6;  // no flag: the motion is not changed by a reaction
  for (double& c : s.detector.collision_Nm) c = 2e6;
  s.reaction.portfolio = false;
  s.reaction.strategy = Strategy::kNone;
  s.reaction.by_severity.fill(Strategy::kNone);
  s.reaction.intentional = Strategy::kNone;
  s.expect = ExpectSpec{};
  s.output.plots = false;
  return removed;
}

bool calibrate(const CalibrationOptions& o, Calibration& out, std::string& error, bool& input_error,
               std::FILE* progress) {
  out = Calibration{};
  out.options = o;
  input_error = true;
  if (o.scenario_files.empty()) {
    error = "no scenario given";
    return false;
  }
  if (o.seeds < 2) {
    error = "--seeds must be >= 2 (a fit needs a spread; >= 20 advised), got " + std::to_string(o.seeds);
    return false;
  }
  if (!(o.fp_rate_per_hour > 0.0 && o.fp_rate_per_hour < 1.0)) {
    error = "--false-positive-rate must be in (0, 1) per hour, got " + fmt(o.fp_rate_per_hour);
    return false;
  }
  if (!(o.collision_ratio > 1.0)) {
    error = "--collision-ratio must be > 1, got " + fmt(o.collision_ratio);
    return false;
  }
  std::vector<Scenario> scenarios;
  for (const std::string& f : o.scenario_files) {
    Scenario s;
    std::vector<std::string> errors;
    if (!load_scenario(f, s, errors)) {
      error.clear();
      for (const std::string& e : errors) error += (error.empty() ? "" : "\n") + e;
      return false;
    }
    if (s.controller.type == ControllerType::kPositionLoop) {
      error = f + ": closed architecture: its detector works on motor currents, not on thresholds of r";
      return false;
    }
    if (!out.robot.empty() && s.robot != out.robot) {
      error = f + ": robot '" + s.robot + "' differs from '" + out.robot + "' of " + scenarios.front().file +
              ": one thresholds file is for one robot";
      return false;
    }
    if (!(s.duration_s > s.detector.ignore_before_s)) {
      error = f + ": nothing is counted: detector.ignore_before_s >= duration_s";
      return false;
    }
    out.robot = s.robot;
    scenarios.push_back(s);
  }
  const RobotInfo* robot = find_robot(out.robot);
  const int n = robot->dof;
  out.joint_names = robot->joint_names;
  input_error = false;
  out.contact_Nm.assign(static_cast<std::size_t>(n), 0.0);

  for (Scenario& base : scenarios) {
    const auto wall0 = std::chrono::steady_clock::now();
    ScenarioCalibration sc;
    sc.file = base.file;
    sc.name = base.name;
    sc.contacts_removed = prepare_calibration_run(base);
    if (sc.contacts_removed > 0) {
      out.warnings.push_back(base.file + ": " + std::to_string(sc.contacts_removed) +
                             " contact(s) removed: calibration runs are collision-free");
    }
    sc.block_s = base.duration_s - base.detector.ignore_before_s;
    if (base.detector.ignore_before_s <= 0.0) {
      out.warnings.push_back(base.file + ": detector.ignore_before_s is 0: the estimators' start-up transient is "
                             "part of every block maximum (thresholds too high for the motion itself)");
    }
    sc.joints.resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) sc.joints[static_cast<std::size_t>(j)].name = robot->joint_names[static_cast<std::size_t>(j)];
    sc.has_sigma = base.energy_residual.enabled;
    sc.sigma.name = "energy_residual_sigma";
    sc.phases.resize(base.phases.size());
    for (std::size_t p = 0; p < base.phases.size(); ++p) {
      sc.phases[p].name = base.phases[p].name;
      sc.phases[p].block_s = std::min(base.phases[p].t_end_s, base.duration_s) -
                             std::max(base.phases[p].t_start_s, base.detector.ignore_before_s);
      sc.phases[p].joints = sc.joints;
    }
    for (int k = 0; k < o.seeds; ++k) {
      Scenario s = base;
      const unsigned seed = o.first_seed + static_cast<unsigned>(k);
      if (o.draw_plant) {
        apply_plant_draw(s, draw_plant(seed, s.trajectory.type == TrajectoryType::kJointSinusoid));
      } else {
        seed_draw(s, seed);
      }
      RunResult r;
      if (!run_scenario(s, nullptr, r, error)) {
        error = base.file + " (seed " + std::to_string(o.first_seed + static_cast<unsigned>(k)) + "): " + error;
        return false;
      }
      if (r.max_abs_residual_Nm.size() != static_cast<std::size_t>(n)) {
        error = base.file + ": the run recorded no residual maxima";
        return false;
      }
      for (int j = 0; j < n; ++j) {
        const auto u = static_cast<std::size_t>(j);
        sc.joints[u].maxima.push_back(r.max_abs_residual_Nm[u]);
        for (std::size_t p = 0; p < sc.phases.size(); ++p)
          sc.phases[p].joints[u].maxima.push_back(r.phase_max_abs_residual_Nm[p][u]);
      }
      if (sc.has_sigma) sc.sigma.maxima.push_back(r.max_abs_sigma_W);
      if (progress != nullptr && ((k + 1) % 10 == 0 || k + 1 == o.seeds)) {
        std::fprintf(progress, "calibrate: %s: %d/%d seeds\n", base.name.c_str(), k + 1, o.seeds);
        std::fflush(progress);
      }
    }
    const double q = block_exceedance_share(o.fp_rate_per_hour, sc.block_s, n);
    std::vector<GumbelFit> fits;
    std::vector<double> x;
    for (ChannelCalibration& c : sc.joints) {
      fit_channel(c, q, out.warnings, base.file);
      fits.push_back(c.fit);
      x.push_back(c.threshold);
    }
    sc.p_hour = false_positive_probability_per_hour(fits, x, sc.block_s);
    for (PhaseCalibration& p : sc.phases) {
      if (!(p.block_s > 0.0)) continue;  // phase entirely in the ignored start-up
      const double qp = block_exceedance_share(o.fp_rate_per_hour, p.block_s, n);
      std::vector<GumbelFit> pf;
      std::vector<double> px;
      for (ChannelCalibration& c : p.joints) {
        fit_channel(c, qp, out.warnings, base.file + " phase " + p.name);
        pf.push_back(c.fit);
        px.push_back(c.threshold);
      }
      p.p_hour = false_positive_probability_per_hour(pf, px, p.block_s);
    }
    if (sc.has_sigma) {
      // sigma is a separate detector (a monitor): it gets the whole rate P
      fit_channel(sc.sigma, block_exceedance_share(o.fp_rate_per_hour, sc.block_s, 1), out.warnings, base.file);
    }
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      out.contact_Nm[u] = std::max(out.contact_Nm[u], sc.joints[u].threshold);
    }
    sc.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    out.scenarios.push_back(sc);
  }
  out.collision_Nm.clear();
  for (double c : out.contact_Nm) out.collision_Nm.push_back(o.collision_ratio * c);
  // The bound at the final thresholds (each joint the largest over the scenarios), per scenario.
  for (const ScenarioCalibration& sc : out.scenarios) {
    std::vector<GumbelFit> fits;
    for (const ChannelCalibration& c : sc.joints) fits.push_back(c.fit);
    out.p_hour_bound = std::max(out.p_hour_bound, false_positive_probability_per_hour(fits, out.contact_Nm, sc.block_s));
  }
  return true;
}

std::string calibration_json(const Calibration& c) {
  json j;
  j["format"] = "momenta-thresholds/1";
  MOMENTA_JSON_MEMBERS(j, c, robot, joint_names, contact_Nm, collision_Nm);
  j["collision_over_contact"] = c.options.collision_ratio;
  j["false_positive_rate_per_hour"] = c.options.fp_rate_per_hour;
  j["false_positive_probability_per_hour_bound"] = c.p_hour_bound;
  j["bound"] =
      "P(false positive in one hour of any of these motions) <= 1 - (1 - sum_j (1 - F_j(x_j)))^(1/D), "
      "F_j = Gumbel fit of the per-run maxima of |r_j| (method of moments), D = counted run time in hours, "
      "runs taken as independent blocks; thresholds chosen with 1 - F_j(x_j) = (1 - (1 - P)^D)/n";
  j["model"] = "gumbel, method of moments";
  j["plant_draws"] = c.options.draw_plant;
  MOMENTA_JSON_MEMBERS(j, c.options, seeds, first_seed);
  json scen = json::array();
  for (const ScenarioCalibration& s : c.scenarios) {
    json x;
    MOMENTA_JSON_MEMBERS(x, s, file, name, block_s, contacts_removed);
    x["false_positive_probability_per_hour_own_thresholds"] = s.p_hour;
    x["joints"] = joint_channels_json(s.joints);
    if (!s.phases.empty()) {
      json phases = json::array();
      for (const PhaseCalibration& p : s.phases) {
        json y;
        MOMENTA_JSON_MEMBERS(y, p, name, block_s);
        y["false_positive_probability_per_hour"] = p.p_hour;
        y["joints"] = joint_channels_json(p.joints);
        phases.push_back(y);
      }
      x["phases"] = phases;
    }
    if (s.has_sigma) x["energy_residual"] = channel_json(s.sigma, "W");
    MOMENTA_JSON_MEMBERS(x, s, wall_time_s);
    scen.push_back(x);
  }
  j["scenarios"] = scen;
  MOMENTA_JSON_MEMBERS(j, c, warnings);
  return j.dump(2) + "\n";
}

std::string calibration_report(const Calibration& c) {
  std::ostringstream o;
  o << "calibrate: " << c.robot << ", " << c.options.seeds << " seeds per scenario, target P = "
    << fmt(c.options.fp_rate_per_hour) << " false positives per hour\n";
  for (const ScenarioCalibration& s : c.scenarios) {
    std::vector<GumbelFit> fits;
    for (const ChannelCalibration& ch : s.joints) fits.push_back(ch.fit);
    o << "  " << s.name << ": block " << fmt(s.block_s) << " s; P(false positive per hour) <= "
      << fmt(false_positive_probability_per_hour(fits, c.contact_Nm, s.block_s)) << " at the final thresholds\n";
    if (s.has_sigma) o << "    energy residual: threshold " << fmt(s.sigma.threshold) << " W\n";
  }
  o << "  contact_Nm:";
  for (std::size_t j = 0; j < c.contact_Nm.size(); ++j) o << " " << c.joint_names[j] << "=" << fmt(c.contact_Nm[j]);
  o << "\n  collision_Nm = " << fmt(c.options.collision_ratio) << " x contact\n";
  o << "  bound: P(false positive in one hour) <= " << fmt(c.p_hour_bound)
    << " (Gumbel fit of per-run maxima, union bound over joints, runs as independent blocks)\n";
  for (const std::string& w : c.warnings) o << "  warning: " << w << "\n";
  return o.str();
}

std::string resolve_relative_to(const std::string& file, const std::string& rel) {
  const fs::path p(rel);
  if (p.is_absolute()) return rel;
  return (fs::path(file).parent_path() / p).lexically_normal().string();
}

bool read_thresholds_file(const std::string& path, const RobotInfo& robot, std::vector<double>& contact,
                          std::vector<double>& collision, std::string& why) {
  return read_thresholds_file(path, robot.name, robot.dof, contact, collision, why);
}

bool write_file_atomic(const std::string& path, const std::string& text, std::string& error) {
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) {
      fs::remove(tmp, ec);
      error = path + ": cannot write";
      return false;
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    error = path + ": cannot move the file into place: " + ec.message();
    return false;
  }
  return true;
}

namespace {

int calibrate_usage(const std::string& why) {
  std::fprintf(stderr,
               "momenta-sil calibrate: %s\n"
               "usage: momenta-sil calibrate SCENARIO.json... --out FILE [--seeds N] [--first-seed S]\n"
               "                             [--false-positive-rate P_per_hour] [--collision-ratio R] [--draw-plant]\n"
               "  runs each collision-free scenario over N seeds (default 20, from S = 1), fits a Gumbel\n"
               "  distribution to the per-run maxima of |r_j| and writes per-joint thresholds with\n"
               "  P(false positive per hour) <= P (default 1e-3); collision = R x contact (default 2).\n"
               "  --draw-plant: each seed also draws speed, mass_scale, friction, noise as the quality report does.\n",
               why.c_str());
  return 2;
}

bool parse_number(const char* text, double& out) {
  char* end = nullptr;
  out = std::strtod(text, &end);
  return end != text && *end == '\0' && std::isfinite(out);
}

}  // namespace

int calibrate_main(int argc, char** argv) {
  CalibrationOptions o;
  std::string out_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](double& v) {
      if (i + 1 >= argc || !parse_number(argv[i + 1], v)) return false;
      ++i;
      return true;
    };
    double v = 0.0;
    if (a == "--out") {
      if (i + 1 >= argc) return calibrate_usage("--out needs a file");
      out_file = argv[++i];
    } else if (a == "--seeds") {
      if (!value(v) || v != std::floor(v) || v < 2 || v > 1e6) return calibrate_usage("--seeds needs an integer >= 2");
      o.seeds = static_cast<int>(v);
    } else if (a == "--first-seed") {
      if (!value(v) || v != std::floor(v) || v < 0 || v > 4e9) return calibrate_usage("--first-seed needs an integer >= 0");
      o.first_seed = static_cast<unsigned>(v);
    } else if (a == "--false-positive-rate") {
      if (!value(v)) return calibrate_usage("--false-positive-rate needs a number (per hour)");
      o.fp_rate_per_hour = v;
    } else if (a == "--collision-ratio") {
      if (!value(v)) return calibrate_usage("--collision-ratio needs a number > 1");
      o.collision_ratio = v;
    } else if (a == "--draw-plant") {
      o.draw_plant = true;
    } else if (a == "-h" || a == "--help") {
      calibrate_usage("help");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return calibrate_usage("unknown option " + a);
    } else {
      o.scenario_files.push_back(a);
    }
  }
  if (o.scenario_files.empty()) return calibrate_usage("no scenario given");
  if (out_file.empty()) return calibrate_usage("--out FILE is required");
  Calibration c;
  std::string error;
  bool input_error = false;
  if (!calibrate(o, c, error, input_error, stderr)) {
    std::fprintf(stderr, "momenta-sil calibrate: %s\nnothing was written\n", error.c_str());
    return input_error ? 2 : 3;
  }
  if (!write_file_atomic(out_file, calibration_json(c), error)) {
    std::fprintf(stderr, "momenta-sil calibrate: %s\n", error.c_str());
    return 3;
  }
  std::printf("%sthresholds: %s\n", calibration_report(c).c_str(), out_file.c_str());
  return 0;
}

}  // namespace momenta::sil_runner
