// momenta-sil — residuals as estimators of a missing term: expectations, comparison runs and
// the summary block (vsa.h, vsa_spec.h, tests/sil/SCENARIO_FORMAT.md "Variable stiffness and
// friction compensation").
#include <momenta/sim/runner/outputs.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>
#include <momenta/sim/runner/text_format.h>
#include <momenta/sim/runner/vsa_spec.h>

#include <nlohmann/json.hpp>

#include <sstream>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

// One comparison run of the variant v of s: the same file, no expectations, no trace/plots,
// the tracking joint kept. Its tracking RMS goes to tracking_rms_rad, its wall time is added
// to r's; `what` names the expectation in an error.
bool run_comparison(Scenario v, const Scenario& s, const char* what, double& tracking_rms_rad, RunResult& r,
                    std::string& error) {
  v.expect = ExpectSpec{};
  v.expect.vsa.tracking_joint = s.expect.vsa.tracking_joint;
  v.expect.vsa.from_s = s.expect.vsa.from_s;
  v.output.plots = false;
  RunResult vr;
  if (!run_scenario(v, nullptr, vr, error)) {
    error = std::string(what) + ": " + error;
    return false;
  }
  tracking_rms_rad = vr.vsa.tracking_rms_rad;
  r.wall_time_s += vr.wall_time_s;
  return true;
}

}  // namespace

namespace vsa {

bool needs_versus(const Scenario& s) {
  return s.expect.vsa.max_tracking_rms_ratio.has_value() || s.expect.vsa.max_estimate_control_rms_ratio.has_value();
}

bool run_versus(const Scenario& s, RunResult& r, std::string& error) {
  if (s.expect.vsa.max_tracking_rms_ratio) {
    Scenario v = s;
    v.controller.friction_compensation_gain_per_s = 0.0;
    if (!run_comparison(v, s, "expect.missing_terms.max_tracking_rms_ratio (run without compensation)",
                        r.vsa.versus_tracking_rms_rad, r, error))
      return false;
  }
  if (s.expect.vsa.max_estimate_control_rms_ratio) {
    Scenario v = s;
    v.vsa.controller_uses_estimate = false;
    if (!run_comparison(v, s, "expect.missing_terms.max_estimate_control_rms_ratio (run with the nominal K)",
                        r.vsa.versus_estimate_rms_rad, r, error))
      return false;
  }
  return true;
}

void evaluate(const Scenario& s, const RunResult& r, std::vector<std::string>& f) {
  const VsaExpect& e = s.expect.vsa;
  const VsaResult& m = r.vsa;
  for (const VsaJointResult& j : m.joints) {
    const std::string w = " (joint " + std::to_string(j.joint) + ", t >= " + fmt(e.from_s) + " s, truth " +
                          fmt(j.k_min) + ".." + fmt(j.k_max) + " Nm/rad)";
    if (e.max_stiffness_error_Nm_per_rad && !(j.max_error_Nm_per_rad <= *e.max_stiffness_error_Nm_per_rad)) {
      f.push_back("missing_terms.max_stiffness_error_Nm_per_rad: expected max |k_hat - k| <= " +
                  fmt(*e.max_stiffness_error_Nm_per_rad) + ", got " + fmt(j.max_error_Nm_per_rad) + w);
    }
    if (e.max_stiffness_rms_Nm_per_rad && !(j.rms_error_Nm_per_rad <= *e.max_stiffness_rms_Nm_per_rad)) {
      f.push_back("missing_terms.max_stiffness_rms_Nm_per_rad: expected RMS |k_hat - k| <= " +
                  fmt(*e.max_stiffness_rms_Nm_per_rad) + ", got " + fmt(j.rms_error_Nm_per_rad) + w);
    }
    if (e.min_excited_fraction && !(j.excited_fraction >= *e.min_excited_fraction)) {
      f.push_back("missing_terms.min_excited_fraction: expected >= " + fmt(*e.min_excited_fraction) + ", got " +
                  fmt(j.excited_fraction) + w);
    }
  }
  auto ratio_check = [&](const std::optional<double>& bound, double versus, const char* key, const char* what) {
    if (!bound) return;
    if (versus < 0.0) return;  // evaluated again once the comparison run has run (run.cpp)
    const double x = versus > 0.0 ? m.tracking_rms_rad / versus : HUGE_VAL;
    if (!(x <= *bound)) {
      f.push_back(std::string("missing_terms.") + key + ": expected RMS |q_d - q| of joint " +
                  std::to_string(m.tracking_joint) + " this run / " + what + " <= " + fmt(*bound) + ", got " + fmt(x) +
                  " (" + fmt(m.tracking_rms_rad) + " vs " + fmt(versus) + " rad)");
    }
  };
  ratio_check(e.max_tracking_rms_ratio, m.versus_tracking_rms_rad, "max_tracking_rms_ratio",
              "the run without friction compensation");
  ratio_check(e.max_estimate_control_rms_ratio, m.versus_estimate_rms_rad, "max_estimate_control_rms_ratio",
              "the run with the nominal stiffness");
  if (needs_versus(s) && ((e.max_tracking_rms_ratio && m.versus_tracking_rms_rad < 0.0) ||
                          (e.max_estimate_control_rms_ratio && m.versus_estimate_rms_rad < 0.0))) {
    f.push_back("missing_terms: the comparison run has not run");
  }
}

}  // namespace vsa

std::string vsa_plot_script(const Scenario& s, const std::string& ext, std::vector<std::string>& files) {
  if (!s.vsa.enabled || s.vsa.joints.empty()) return "";
  std::ostringstream g;
  const auto panels = s.vsa.joints.size();
  g << "\n# VSA stiffness: truth k(t) and the residual-based estimate (vsa.cpp)\n";
  g << "set terminal " << (ext == "png" ? "pngcairo noenhanced" : "svg noenhanced dynamic") << " size 1100,"
    << 300 * panels + 80 << "\nset output " << gnuplot_string_literal("plots/stiffness." + ext) << "\n";
  g << "set multiplot layout " << panels << ",1 title title_base." << gnuplot_string_literal(": VSA stiffness") << "\n";
  g << "unset title\nset autoscale y\nset xlabel 't [s]'\n";
  for (const VsaJointSpec& j : s.vsa.joints) {
    const std::string n = std::to_string(j.joint);
    g << "set ylabel 'k_" << n << " [Nm/rad]'\n";
    g << "plot 'trace.csv' using 't_s':'k_true" << n << "' with lines lw 2 lc rgb 'black' title 'k_" << n
      << " (plant)', '' using 't_s':'k_hat" << n << "' with lines lw 1.2 lc rgb 'red' title 'k_hat_" << n
      << " (residual + RLS)'\n";
  }
  g << "unset multiplot\nunset output\nunset xlabel\n";
  files.push_back("plots/stiffness." + ext);
  return g.str();
}

void add_vsa_summary(const RunResult& r, nlohmann::ordered_json& summary) {
  using json = nlohmann::ordered_json;
  const VsaResult& m = r.vsa;
  if (!m.stiffness && !m.friction_compensation && m.tracking_joint == 0) return;
  auto or_null = [](double x) { return x >= 0.0 ? json(x) : json(nullptr); };
  json x;
  json joints = json::array();
  for (const VsaJointResult& j : m.joints) {
    joints.push_back({{"joint", j.joint},
                      {"max_error_Nm_per_rad", j.max_error_Nm_per_rad},
                      {"rms_error_Nm_per_rad", j.rms_error_Nm_per_rad},
                      {"excited_fraction", j.excited_fraction},
                      {"truth_min_Nm_per_rad", j.k_min},
                      {"truth_max_Nm_per_rad", j.k_max},
                      {"final_estimate_Nm_per_rad", j.final_estimate},
                      {"final_truth_Nm_per_rad", j.final_truth}});
  }
  x["stiffness"] = joints;
  x["friction_compensation"] = m.friction_compensation;
  x["tracking_joint"] = m.tracking_joint > 0 ? json(m.tracking_joint) : json(nullptr);
  x["tracking_rms_rad"] = or_null(m.tracking_rms_rad);
  x["tracking_max_rad"] = or_null(m.tracking_max_rad);
  x["versus_without_compensation_tracking_rms_rad"] = or_null(m.versus_tracking_rms_rad);
  x["versus_nominal_stiffness_tracking_rms_rad"] = or_null(m.versus_estimate_rms_rad);
  summary["missing_terms"] = x;
}

}  // namespace momenta::sil_runner
