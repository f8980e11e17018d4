// momenta-sil — elastic-joint scenarios: metrics after the detection, their expectations,
// the "versus" comparison run, the summary fields and the extra plot (elastic.h,
// elastic_spec.h, tests/sil/SCENARIO_FORMAT.md "Elastic joints").
#include <momenta/sim/runner/elastic.h>
#include <momenta/sim/runner/text_format.h>
#include <momenta/sim/runner/elastic_outputs.h>
#include <momenta/sim/runner/outputs.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

// a / b for "this run vs the versus run"; +inf when b is 0 and a is not (nothing to lower).
double ratio(double a, double b) {
  if (b > 0.0) return a / b;
  return a > 0.0 ? HUGE_VAL : 0.0;
}

}  // namespace

namespace elastic {

void finish_metrics(const ElasticExpect& e, const Samples& x, double t_detect_s, double admittance_gain,
                    bool admittance, ElasticMetrics& m) {
  if (t_detect_s < 0.0 || x.t.empty()) return;
  std::size_t i0 = 0;
  while (i0 < x.t.size() && x.t[i0] < t_detect_s - 1e-12) ++i0;
  if (i0 >= x.t.size()) return;
  const double band = e.band_rad_s;
  m.qd_at_detect_rad_s = x.qd[i0];
  const double sign = x.qd[i0] < 0.0 ? -1.0 : 1.0;  // the direction the joint was moving in
  // settling: the last sample outside the band; stopped from the next one on
  std::size_t last_out = x.t.size();
  for (std::size_t i = x.t.size(); i-- > i0;) {
    if (std::fabs(x.qd[i]) > band) {
      last_out = i;
      break;
    }
  }
  if (last_out == x.t.size()) {
    m.t_stop_ms = 0.0;
  } else if (last_out + 1 < x.t.size()) {
    m.t_stop_ms = 1e3 * (x.t[last_out + 1] - t_detect_s);
  }
  for (std::size_t i = i0; i < x.t.size(); ++i) {
    const double back = -sign * x.qd[i];
    m.max_reverse_speed_rad_s = std::max(m.max_reverse_speed_rad_s, back);
    if (m.t_reversal_ms < 0.0 && back > band) m.t_reversal_ms = 1e3 * (x.t[i] - t_detect_s);
  }
  if (admittance) {
    // strategy 4: the motor velocity should follow thetad_d = K_R,theta r_EJ
    double err2 = 0.0, ref2 = 0.0;
    const double from = t_detect_s + e.tracking_start_s, to = from + e.tracking_window_s;
    for (std::size_t i = i0; i < x.t.size() && x.t[i] <= to; ++i) {
      if (x.t[i] < from) continue;
      const double ref = admittance_gain * x.residual[i];
      err2 += (x.theta_dot[i] - ref) * (x.theta_dot[i] - ref);
      ref2 += ref * ref;
    }
    m.admittance_tracking_error = ref2 > 0.0 ? std::sqrt(err2 / ref2) : -1.0;
  }
}

void evaluate(const Scenario& s, const RunResult& r, std::vector<std::string>& f) {
  const ElasticExpect& e = s.expect.elastic;
  const ElasticMetrics& m = r.elastic;
  const std::string j = "joint " + std::to_string(e.joint);
  auto need_detection = [&](const char* key) {
    if (r.t_detect_s >= 0.0) return true;
    f.push_back(std::string("elastic.") + key + ": nothing was detected, so there is no motion after a detection");
    return false;
  };
  if (e.max_peak_head_acceleration_g && m.peak_head_acceleration_g > *e.max_peak_head_acceleration_g) {
    f.push_back("elastic.max_peak_head_acceleration_g: expected <= " + fmt(*e.max_peak_head_acceleration_g) +
                " g, got " + fmt(m.peak_head_acceleration_g) + " g");
  }
  if (e.min_peak_head_acceleration_g && m.peak_head_acceleration_g < *e.min_peak_head_acceleration_g) {
    f.push_back("elastic.min_peak_head_acceleration_g: expected >= " + fmt(*e.min_peak_head_acceleration_g) +
                " g, got " + fmt(m.peak_head_acceleration_g) + " g");
  }
  if (e.max_contact_time_s && m.contact_time_s > *e.max_contact_time_s) {
    f.push_back("elastic.max_contact_time_s: expected <= " + fmt(*e.max_contact_time_s) + " s, got " +
                fmt(m.contact_time_s) + " s");
  }
  if (e.max_stop_ms && need_detection("max_stop_ms")) {
    if (m.t_stop_ms < 0.0 || m.t_stop_ms > *e.max_stop_ms) {
      f.push_back("elastic.max_stop_ms: expected |qd| of " + j + " inside " + fmt(e.band_rad_s) + " rad/s within " +
                  fmt(*e.max_stop_ms) + " ms of the detection, got " +
                  (m.t_stop_ms < 0.0 ? std::string("never settled") : fmt(m.t_stop_ms) + " ms"));
    }
  }
  if (e.reverses && need_detection("reverses")) {
    const bool reversed = m.t_reversal_ms >= 0.0;
    if (reversed != *e.reverses) {
      f.push_back("elastic.reverses: expected " + j + (*e.reverses ? " to" : " not to") +
                  " move back faster than " + fmt(e.band_rad_s) + " rad/s after the detection, got " +
                  (reversed ? "a reversal after " + fmt(m.t_reversal_ms) + " ms (max " +
                                  fmt(m.max_reverse_speed_rad_s) + " rad/s)"
                            : std::string("no reversal")));
    }
  }
  if (e.max_reversal_ms && need_detection("max_reversal_ms")) {
    if (m.t_reversal_ms < 0.0 || m.t_reversal_ms > *e.max_reversal_ms) {
      f.push_back("elastic.max_reversal_ms: expected " + j + " to reverse within " + fmt(*e.max_reversal_ms) +
                  " ms, got " + (m.t_reversal_ms < 0.0 ? std::string("no reversal") : fmt(m.t_reversal_ms) + " ms"));
    }
  }
  if (e.min_reversal_ms && need_detection("min_reversal_ms") && m.t_reversal_ms >= 0.0 &&
      m.t_reversal_ms < *e.min_reversal_ms) {
    f.push_back("elastic.min_reversal_ms: expected " + j + " to reverse no sooner than " + fmt(*e.min_reversal_ms) +
                " ms after the detection (it must first lose its speed), got " + fmt(m.t_reversal_ms) + " ms");
  }
  if (e.min_reverse_speed_rad_s && m.max_reverse_speed_rad_s < *e.min_reverse_speed_rad_s) {
    f.push_back("elastic.min_reverse_speed_rad_s: expected >= " + fmt(*e.min_reverse_speed_rad_s) + " rad/s, got " +
                fmt(m.max_reverse_speed_rad_s) + " rad/s");
  }
  if (e.max_admittance_tracking_error && need_detection("max_admittance_tracking_error")) {
    if (m.admittance_tracking_error < 0.0 || m.admittance_tracking_error > *e.max_admittance_tracking_error) {
      f.push_back("elastic.max_admittance_tracking_error: expected RMS(thetad - K_R,theta r)/RMS(K_R,theta r) <= " +
                  fmt(*e.max_admittance_tracking_error) + ", got " +
                  (m.admittance_tracking_error < 0.0 ? std::string("undefined (no admittance reaction)")
                                                     : fmt(m.admittance_tracking_error)));
    }
  }
  if (e.max_gravity_free_deviation_rad || e.min_gravity_free_deviation_rad) {
    const double d = m.gravity_free_deviation_rad;
    if (d < 0.0) {
      f.push_back("elastic.*_gravity_free_deviation_rad: no gravity-free twin (needs controller.elastic_gravity "
                  "quasi_static or exact)");
    } else if (e.max_gravity_free_deviation_rad && d > *e.max_gravity_free_deviation_rad) {
      f.push_back("elastic.max_gravity_free_deviation_rad: expected max |q - q0| <= " +
                  fmt(*e.max_gravity_free_deviation_rad) + " rad, got " + fmt(d) + " rad");
    } else if (e.min_gravity_free_deviation_rad && d < *e.min_gravity_free_deviation_rad) {
      f.push_back("elastic.min_gravity_free_deviation_rad: expected max |q - q0| >= " +
                  fmt(*e.min_gravity_free_deviation_rad) + " rad, got " + fmt(d) + " rad");
    }
  }
  if (!e.versus_reaction) return;
  if (!r.versus.ran) {
    f.push_back("elastic.versus: the comparison run did not run");
    return;
  }
  const ElasticMetrics& v = r.versus.metrics;
  const std::string vs = " (this run / the " + r.versus.reaction + " run)";
  auto check_ratio = [&](const std::optional<double>& bound, const char* key, double a, double b, const char* unit) {
    if (!bound) return;
    const double x = ratio(a, b);
    if (!(x <= *bound)) {
      f.push_back(std::string("elastic.versus.") + key + ": expected <= " + fmt(*bound) + vs + ", got " + fmt(x) +
                  " (" + fmt(a) + " vs " + fmt(b) + " " + unit + ")");
    }
  };
  check_ratio(e.max_peak_head_acceleration_ratio, "max_peak_head_acceleration_ratio", r.elastic.peak_head_acceleration_g,
              v.peak_head_acceleration_g, "g");
  check_ratio(e.max_contact_time_ratio, "max_contact_time_ratio", r.elastic.contact_time_s, v.contact_time_s, "s");
  check_ratio(e.max_contact_impulse_ratio, "max_contact_impulse_ratio", r.elastic.contact_impulse_Ns,
              v.contact_impulse_Ns, "Ns");
  check_ratio(e.max_peak_contact_force_ratio, "max_peak_contact_force_ratio", r.peak_contact_force_N,
              r.versus.peak_contact_force_N, "N");
  if (e.min_reverse_speed_ratio) {
    const double x = ratio(r.elastic.max_reverse_speed_rad_s, v.max_reverse_speed_rad_s);
    if (!(x >= *e.min_reverse_speed_ratio)) {
      f.push_back("elastic.versus.min_reverse_speed_ratio: expected >= " + fmt(*e.min_reverse_speed_ratio) + vs +
                  ", got " + fmt(x) + " (" + fmt(r.elastic.max_reverse_speed_rad_s) + " vs " +
                  fmt(v.max_reverse_speed_rad_s) + " rad/s)");
    }
  }
  if (e.max_reversal_time_ratio) {
    if (r.elastic.t_reversal_ms < 0.0 || v.t_reversal_ms < 0.0) {
      f.push_back("elastic.versus.max_reversal_time_ratio: both runs must reverse " + j + ", got " +
                  (r.elastic.t_reversal_ms < 0.0 ? "no reversal here" : fmt(r.elastic.t_reversal_ms) + " ms here") +
                  ", " + (v.t_reversal_ms < 0.0 ? "none" : fmt(v.t_reversal_ms) + " ms") + " in the " +
                  r.versus.reaction + " run");
    } else {
      check_ratio(e.max_reversal_time_ratio, "max_reversal_time_ratio", r.elastic.t_reversal_ms, v.t_reversal_ms, "ms");
    }
  }
}

bool run_versus(const Scenario& s, RunResult& r, std::string& error) {
  if (!s.expect.elastic.versus_reaction) return true;
  Scenario v = s;
  v.reaction.strategy = *s.expect.elastic.versus_reaction;  // the loader refuses a portfolio here
  for (Strategy& by : v.reaction.by_severity) by = v.reaction.strategy;
  v.reaction.intentional = v.reaction.strategy;
  // Only the numbers are wanted: no expectations (no recursion), no trace, no plots. The
  // watched joint stays so that its metrics are measured the same way.
  const ElasticExpect keep = s.expect.elastic;
  v.expect = ExpectSpec{};
  v.expect.elastic.joint = keep.joint;
  v.expect.elastic.band_rad_s = keep.band_rad_s;
  v.expect.elastic.tracking_start_s = keep.tracking_start_s;
  v.expect.elastic.tracking_window_s = keep.tracking_window_s;
  v.output.plots = false;
  RunResult vr;
  if (!run_scenario(v, nullptr, vr, error)) {
    error = std::string("expect.elastic.versus (reaction ") + to_string(v.reaction.strategy) + "): " + error;
    return false;
  }
  r.versus.ran = true;
  r.versus.reaction = to_string(v.reaction.strategy);
  r.versus.metrics = vr.elastic;
  r.versus.peak_contact_force_N = vr.peak_contact_force_N;
  r.versus.t_detect_s = vr.t_detect_s;
  r.wall_time_s += vr.wall_time_s;
  return true;
}

}  // namespace elastic

namespace {
nlohmann::ordered_json metrics_json(const ElasticMetrics& m) {
  using json = nlohmann::ordered_json;
  json j;
  j["peak_head_acceleration_g"] = m.has_head ? json(m.peak_head_acceleration_g) : json(nullptr);
  j["contact_time_s"] = m.contact_time_s;
  j["contact_impulse_Ns"] = m.contact_impulse_Ns;
  j["joint"] = m.joint > 0 ? json(m.joint) : json(nullptr);
  if (m.joint > 0) {
    j["qd_at_detect_rad_s"] = m.qd_at_detect_rad_s;
    j["t_stop_ms"] = text::or_null(m.t_stop_ms);
    j["t_reversal_ms"] = text::or_null(m.t_reversal_ms);
    j["max_reverse_speed_rad_s"] = m.max_reverse_speed_rad_s;
    j["admittance_tracking_error"] = text::or_null(m.admittance_tracking_error);
  }
  j["gravity_free_deviation_rad"] = text::or_null(m.gravity_free_deviation_rad);
  return j;
}
}  // namespace

void add_elastic_summary(const Scenario& s, const RunResult& r, nlohmann::ordered_json& j) {
  if (!s.plant.elastic) return;
  nlohmann::ordered_json e = metrics_json(r.elastic);
  if (r.versus.ran) {
    nlohmann::ordered_json v = metrics_json(r.versus.metrics);
    v["reaction"] = r.versus.reaction;
    v["peak_contact_force_N"] = r.versus.peak_contact_force_N;
    v["t_detect_s"] = r.versus.t_detect_s >= 0.0 ? nlohmann::ordered_json(r.versus.t_detect_s) : nullptr;
    auto put = [&](const char* key, double a, double b) {
      const double x = ratio(a, b);
      v[key] = std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
    };
    if (r.elastic.has_head) {
      put("peak_head_acceleration_ratio", r.elastic.peak_head_acceleration_g, r.versus.metrics.peak_head_acceleration_g);
    }
    put("contact_time_ratio", r.elastic.contact_time_s, r.versus.metrics.contact_time_s);
    put("contact_impulse_ratio", r.elastic.contact_impulse_Ns, r.versus.metrics.contact_impulse_Ns);
    put("peak_contact_force_ratio", r.peak_contact_force_N, r.versus.peak_contact_force_N);
    if (r.elastic.joint > 0) {
      put("reverse_speed_ratio", r.elastic.max_reverse_speed_rad_s, r.versus.metrics.max_reverse_speed_rad_s);
    }
    if (r.elastic.t_reversal_ms >= 0.0 && r.versus.metrics.t_reversal_ms >= 0.0) {
      put("reversal_time_ratio", r.elastic.t_reversal_ms, r.versus.metrics.t_reversal_ms);
    }
    e["versus"] = v;
  }
  j["elastic"] = e;
}

std::string elastic_plot_script(const Scenario& s, const RunResult& r, const std::string& ext,
                                std::vector<std::string>& files) {
  if (!s.plant.elastic) return "";
  const int jn = s.expect.elastic.joint > 0 ? s.expect.elastic.joint : 1;
  const std::string j = std::to_string(jn);
  std::ostringstream g;
  const bool head = r.elastic.has_head;
  const int panels = head ? 3 : 2;
  g << "\n# elastic joints: residual, link/motor velocity of the watched joint, contact (elastic.cpp)\n";
  g << "set terminal " << (s.output.plot_format == PlotFormat::kPng ? "pngcairo noenhanced" : "svg noenhanced dynamic") << " size 1100,"
    << 300 * panels + 80 << "\nset output " << gnuplot_string_literal("plots/elastic_joint" + j + "." + ext) << "\n";
  // strings from the scenario/run reach gnuplot only as literals (outputs.h)
  g << "set multiplot layout " << panels << ",1 title title_base." << gnuplot_string_literal(": joint " + j + " (" + r.reaction + " after the detection)") << "\n";
  g << "unset title\nset autoscale y\nset ylabel 'r_" << j << " [Nm]'\n";
  g << "plot 'trace.csv' using 't_s':'r" << j << "' with lines lw 1.2 lc rgb 'black' title 'r_" << j
    << "', '' using 't_s':'th_contact" << j << "' with lines dt 2 lc rgb 'blue' title 'contact threshold', ''"
    << " using 't_s':(-column('th_contact" << j << "')) with lines dt 2 lc rgb 'blue' notitle, '' using 't_s':'tau_J"
    << j << "' with lines lc rgb 'gray' title 'tau_J" << j << " (measured)'\n";
  g << "set ylabel 'velocity [rad/s]'\n";
  g << "plot 'trace.csv' using 't_s':'qd" << j << "' with lines lw 1.5 lc rgb 'dark-green' title 'qd_" << j
    << " (link)', '' using 't_s':'thetad" << j << "' with lines lc rgb 'orange' title 'thetad_" << j << " (motor)'";
  if (r.reaction_strategy == Strategy::kAdmittance && s.reaction.admittance_gain > 0.0) {
    g << ", '' using 't_s':(" << s.reaction.admittance_gain << "*column('r" << j
      << "')*column('reaction_active')) with lines dt 2 lc rgb 'red' title 'K_R,theta r_" << j << "'";
  }
  g << "\n";
  if (head) {
    g << "set ylabel 'head acceleration [g]'\nset y2label '|F| [N]'\nset y2tics\n";
    g << "plot 'trace.csv' using 't_s':'head_acceleration_g' with lines lw 1.5 lc rgb 'purple' title 'head "
         "acceleration', '' using 't_s':'contact_force_N' axes x1y2 with lines lc rgb 'dark-green' title '|F_K|'\n";
    g << "unset y2tics\nunset y2label\n";
  }
  g << "unset multiplot\nunset output\n";
  files.push_back("plots/elastic_joint" + j + "." + ext);
  return g.str();
}

}  // namespace momenta::sil_runner
