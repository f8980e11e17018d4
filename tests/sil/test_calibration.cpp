// Threshold calibration (sim/runner calibrate.h): the stated bound holds on fresh seeds.
//
//   - calibrate on seeds 1..N of a 3 s collision-free Panda motion (P = 1e-3 per hour), write
//     the thresholds file, read it back through a scenario's "thresholds_file";
//   - (a) fresh seeds with those thresholds: zero false positives, where the bound predicts an
//     expected count M * D * P_hour << 1;
//   - (b) the fitted exceedance model against fresh block maxima: per joint, the number K of
//     fresh maxima above the fitted 90 % quantile must lie in K = M p +- z sd with
//       sd^2 = M p (1 - p) + M^2 var(p_hat),  var(p_hat) = 0.0645 / N        (p = 0.1)
//     Source of var(p_hat) (delta method, Gumbel, method of moments): q90_hat = mean + c s,
//     c = (sqrt 6 / pi)(-ln(-ln 0.9) - gamma_E) = 1.3046; var(mean) = sigma^2/N,
//     var(s) = sigma^2 (kurtosis - 1)/(4N) = 1.1 sigma^2/N (kurtosis 5.4), cov(mean, s) =
//     mu_3/(2 sigma N) = 0.570 sigma^2/N (skewness 1.1395) => var(q90_hat) = 4.36 sigma^2/N;
//     density at q90 f = 0.1217/sigma, so var(p_hat) = f^2 var(q90_hat) = 0.0645/N.
//     z = 3.8: two-sided 1e-3 / 7 (Bonferroni over the joints), normal approximation.
//   - negative controls: the same checks reject thresholds at the mean of the maxima (a) and
//     a fit whose scale is a third of the fitted one (b) — the test can fail.
//   - the Gumbel helpers against closed forms; the loader's thresholds_file errors.
#include <momenta/sim/runner/calibrate.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <CppUTest/TestHarness.h>

namespace {

namespace fs = std::filesystem;
using namespace momenta::sil_runner;

const bool kWarm = [] {
  (void)known_robots();
  return true;
}();

const std::string kScenario = std::string(MOMENTA_SIL_CALIBRATION_DIR) + "/panda_short_free_motion.json";

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::trunc);
  f << text;
}

std::string temp_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / ("momenta_calib_" + std::string(name) + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// The scenario's JSON with the detector's thresholds replaced by a thresholds_file.
std::string with_thresholds_file(const std::string& scenario_text, const std::string& rel) {
  nlohmann::json j = nlohmann::json::parse(scenario_text, nullptr, true, true);
  j["detector"].erase("contact_fraction_of_rated");
  j["detector"].erase("collision_fraction_of_rated");
  j["detector"]["thresholds_file"] = rel;
  return j.dump(2);
}

struct Fresh {
  std::vector<std::vector<double>> maxima;  // [joint][run]
  int false_positives = 0;
  double counted_s = 0.0;
};

Fresh run_fresh(const Scenario& base, unsigned first, int runs) {
  Fresh f;
  for (int k = 0; k < runs; ++k) {
    Scenario s = base;
    seed_draw(s, first + static_cast<unsigned>(k));
    RunResult r;
    std::string error;
    CHECK_TEXT(run_scenario(s, nullptr, r, error), error.c_str());
    f.false_positives += r.false_positives;
    f.counted_s += s.duration_s - s.detector.ignore_before_s;
    f.maxima.resize(r.max_abs_residual_Nm.size());
    for (std::size_t j = 0; j < f.maxima.size(); ++j) f.maxima[j].push_back(r.max_abs_residual_Nm[j]);
  }
  return f;
}

// Check (b) for one joint: K fresh maxima above the fitted 90 % quantile (header formula).
bool quantile_consistent(const GumbelFit& fit, const std::vector<double>& fresh, int n_calibration, int& k_out,
                         double& lo, double& hi) {
  const double p = 0.1;
  const double x90 = gumbel_quantile(fit, 0.9);
  int k = 0;
  for (double m : fresh) k += m > x90 ? 1 : 0;
  const double M = static_cast<double>(fresh.size());
  const double sd = std::sqrt(M * p * (1.0 - p) + M * M * 0.0645 / n_calibration);
  lo = M * p - 3.8 * sd;
  hi = M * p + 3.8 * sd;
  k_out = k;
  return k >= lo && k <= hi;
}

}  // namespace

TEST_GROUP(Gumbel){};

TEST(Gumbel, MomentsFitRecoversTheClosedFormOfASample) {
  // A sample that is exactly {mu + beta * -ln(-ln u_i)} for u_i = (i - 0.5)/n has mean and
  // variance close to the Gumbel's mu + gamma beta, pi^2 beta^2/6 (quadrature of the quantile).
  const double mu = 2.0, beta = 0.5;
  std::vector<double> x;
  const int n = 20000;
  for (int i = 1; i <= n; ++i) x.push_back(mu - beta * std::log(-std::log((i - 0.5) / n)));
  const GumbelFit f = fit_gumbel_moments(x);
  DOUBLES_EQUAL(mu, f.mu, 5e-3);
  DOUBLES_EQUAL(beta, f.beta, 5e-3);
  // quantile and cdf are inverse; the upper quantile is the quantile at 1 - q
  DOUBLES_EQUAL(0.9, gumbel_cdf(f, gumbel_quantile(f, 0.9)), 1e-12);
  DOUBLES_EQUAL(gumbel_quantile(f, 1.0 - 1e-3), gumbel_upper_quantile(f, 1e-3), 1e-9);
  // far tail: 1 - F(x) ~ exp(-(x - mu)/beta) for large x (first-order expansion)
  const double q = 1e-9;
  DOUBLES_EQUAL(f.mu - f.beta * std::log(q), gumbel_upper_quantile(f, q), 1e-6 * f.beta);
}

TEST(Gumbel, ShareAndPerHourBoundAreInverse) {
  // q = (1 - (1 - P)^D)/n, and P_hour(x_j with share q) = P again (union bound equality).
  const double P = 1e-3, block_s = 2.5;
  const int n = 7;
  const double q = block_exceedance_share(P, block_s, n);
  // 1 - (1 - P)^D = D P (1 + (1 - D) P / 2 + O(P^2)): the series to second order
  const double D = block_s / 3600.0;
  DOUBLES_EQUAL(D * P * (1.0 + 0.5 * (1.0 - D) * P) / n, q, 1e-6 * q);
  std::vector<GumbelFit> fits(n);
  std::vector<double> x;
  for (int j = 0; j < n; ++j) {
    fits[static_cast<std::size_t>(j)].mu = 1.0 + j;
    fits[static_cast<std::size_t>(j)].beta = 0.1 * (j + 1);
    x.push_back(gumbel_upper_quantile(fits[static_cast<std::size_t>(j)], q));
  }
  DOUBLES_EQUAL(P, false_positive_probability_per_hour(fits, x, block_s), 1e-6 * P);
}

TEST_GROUP(Calibration){};

TEST(Calibration, BoundHoldsOnFreshSeeds) {
  const int N = 100;  // calibration seeds 1..N
  const int M = 100;  // fresh seeds 1001..1000+M
  CalibrationOptions o;
  o.scenario_files = {kScenario};
  o.seeds = N;
  o.first_seed = 1;
  o.fp_rate_per_hour = 1e-3;
  Calibration c;
  std::string error;
  bool input_error = false;
  CHECK_TEXT(calibrate(o, c, error, input_error, nullptr), error.c_str());
  CHECK(c.p_hour_bound <= o.fp_rate_per_hour * (1.0 + 1e-9));
  const std::size_t n = c.contact_Nm.size();
  LONGS_EQUAL(7, n);
  for (std::size_t j = 0; j < n; ++j) DOUBLES_EQUAL(2.0 * c.contact_Nm[j], c.collision_Nm[j], 1e-12);

  // thresholds file -> scenario "thresholds_file" (relative path) -> loader
  const std::string dir = temp_dir("bound");
  std::string werr;
  CHECK_TEXT(write_file_atomic(dir + "/thresholds.json", calibration_json(c), werr), werr.c_str());
  write_text(dir + "/fresh.json", with_thresholds_file(read_text(kScenario), "thresholds.json"));
  Scenario fresh_scenario;
  std::vector<std::string> errors;
  CHECK_TEXT(load_scenario(dir + "/fresh.json", fresh_scenario, errors), errors.empty() ? "" : errors[0].c_str());
  for (std::size_t j = 0; j < n; ++j) {
    DOUBLES_EQUAL(c.contact_Nm[j], fresh_scenario.detector.contact_Nm[j], 1e-12 * c.contact_Nm[j]);
    DOUBLES_EQUAL(c.collision_Nm[j], fresh_scenario.detector.collision_Nm[j], 1e-12 * c.collision_Nm[j]);
  }

  const Fresh f = run_fresh(fresh_scenario, 1001, M);
  // (a) expected false positives over the fresh runs, from the stated bound: << 1
  const double expected_fp = c.p_hour_bound * f.counted_s / 3600.0;
  CHECK(expected_fp < 1e-3);
  LONGS_EQUAL(0, f.false_positives);
  // and directly on the maxima (a flag is |r_j| >= threshold_j): none reached
  for (std::size_t j = 0; j < n; ++j) {
    for (double m : f.maxima[j]) CHECK(m < c.contact_Nm[j]);
  }
  // (b) the fitted exceedance model, per joint
  const ScenarioCalibration& sc = c.scenarios.front();
  for (std::size_t j = 0; j < n; ++j) {
    int k = 0;
    double lo = 0.0, hi = 0.0;
    const bool ok = quantile_consistent(sc.joints[j].fit, f.maxima[j], N, k, lo, hi);
    const std::string why = sc.joints[j].name + ": " + std::to_string(k) + " of " + std::to_string(M) +
                            " fresh maxima above the fitted 90 % quantile, expected in [" + std::to_string(lo) + ", " +
                            std::to_string(hi) + "]";
    CHECK_TEXT(ok, why.c_str());
  }

  // Negative control (a): thresholds at the mean of the calibration maxima must give false
  // positives on the same fresh seeds (about half the runs exceed the mean of a Gumbel).
  Scenario wrong = fresh_scenario;
  for (std::size_t j = 0; j < n; ++j) {
    wrong.detector.contact_Nm[j] = sc.joints[j].fit.mean;
    wrong.detector.collision_Nm[j] = 2.0 * sc.joints[j].fit.mean;
  }
  const Fresh g = run_fresh(wrong, 1001, 20);
  CHECK(g.false_positives > 0);
  // Negative control (b): a fit with a third of the scale puts its 90 % quantile near the
  // median, and the consistency check must reject it on at least one joint.
  int rejected = 0;
  for (std::size_t j = 0; j < n; ++j) {
    GumbelFit narrow = sc.joints[j].fit;
    narrow.beta /= 3.0;
    narrow.mu = narrow.mean - 0.5772156649 * narrow.beta;
    int k = 0;
    double lo = 0.0, hi = 0.0;
    rejected += quantile_consistent(narrow, f.maxima[j], N, k, lo, hi) ? 0 : 1;
  }
  CHECK(rejected > 0);
  fs::remove_all(dir);
}

TEST(Calibration, ContactsAreRemovedAndCountedAndInputErrorsAreClear) {
  // a scenario with contacts: removed (a warning), the run is collision-free
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(kScenario, s, errors));
  ContactSpec c;
  c.type = ContactType::kForce;
  s.contacts.push_back(c);
  LONGS_EQUAL(1, prepare_calibration_run(s));
  CHECK(s.contacts.empty());
  // too few seeds, bad rate: input errors, nothing computed
  CalibrationOptions o;
  o.scenario_files = {kScenario};
  o.seeds = 1;
  Calibration out;
  std::string error;
  bool input_error = false;
  CHECK_FALSE(calibrate(o, out, error, input_error, nullptr));
  CHECK(input_error);
  CHECK(error.find("--seeds") != std::string::npos);
  o.seeds = 5;
  o.fp_rate_per_hour = 0.0;
  CHECK_FALSE(calibrate(o, out, error, input_error, nullptr));
  CHECK(error.find("--false-positive-rate") != std::string::npos);
}

TEST_GROUP(ThresholdsFile){};

TEST(ThresholdsFile, LoaderReportsMissingFileWrongDofAndRobotMismatch) {
  const std::string dir = temp_dir("loader");
  const std::string scenario = with_thresholds_file(read_text(kScenario), "t.json");
  write_text(dir + "/s.json", scenario);
  auto load_errors = [&](std::vector<std::string>& errors) {
    Scenario s;
    errors.clear();
    return load_scenario(dir + "/s.json", s, errors);
  };
  std::vector<std::string> errors;
  // missing file
  CHECK_FALSE(load_errors(errors));
  CHECK(!errors.empty());
  CHECK(errors[0].find("detector.thresholds_file") != std::string::npos);
  CHECK(errors[0].find("cannot open") != std::string::npos);
  // wrong joint count
  write_text(dir + "/t.json", R"({"robot": "panda", "contact_Nm": [1, 1, 1], "collision_Nm": [2, 2, 2]})");
  CHECK_FALSE(load_errors(errors));
  CHECK(errors[0].find("3 values") != std::string::npos);
  CHECK(errors[0].find("7 joints") != std::string::npos);
  // another robot
  write_text(dir + "/t.json", R"({"robot": "ur5", "contact_Nm": [1, 1, 1, 1, 1, 1], "collision_Nm": [2, 2, 2, 2, 2, 2]})");
  CHECK_FALSE(load_errors(errors));
  CHECK(errors[0].find("'ur5'") != std::string::npos);
  CHECK(errors[0].find("'panda'") != std::string::npos);
  // collision not above contact
  write_text(dir + "/t.json", R"({"robot": "panda", "contact_Nm": [1, 1, 1, 1, 1, 1, 1], "collision_Nm": [2, 2, 2, 2, 2, 2, 1]})");
  CHECK_FALSE(load_errors(errors));
  CHECK(errors[0].find("collision_Nm[6]") != std::string::npos);
  // not JSON
  write_text(dir + "/t.json", "{");
  CHECK_FALSE(load_errors(errors));
  CHECK(errors[0].find("not valid JSON") != std::string::npos);
  // thresholds given twice
  nlohmann::json j = nlohmann::json::parse(scenario);
  j["detector"]["contact_Nm"] = 1.0;
  write_text(dir + "/s.json", j.dump());
  write_text(dir + "/t.json", R"({"robot": "panda", "contact_Nm": [1, 1, 1, 1, 1, 1, 1], "collision_Nm": [2, 2, 2, 2, 2, 2, 2]})");
  CHECK_FALSE(load_errors(errors));
  CHECK(errors[0].find("not several") != std::string::npos);
  // a good file, relative to the scenario's folder
  write_text(dir + "/s.json", scenario);
  CHECK(load_errors(errors));
  fs::remove_all(dir);
}
