// momenta-sil — outputs (outputs.h): staging directory, CSV trace, summary.json, gnuplot plots.

#include <momenta/sim/runner/elastic_outputs.h>
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/outputs.h>
#include <momenta/sim/runner/staging_cleanup.h>
#include <momenta/sim/runner/text_format.h>
#include <momenta/sim/runner/vsa_spec.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace momenta::sil_runner {

namespace fs = std::filesystem;

class OutputStage::CsvSink : public TraceSink {
 public:
  bool open(const std::string& path, std::string& error) {
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) {
      error = path + ": cannot create: " + std::strerror(errno);
      return false;
    }
    return true;
  }
  ~CsvSink() override { close(); }
  void columns(const std::vector<std::string>& names) override {
    for (std::size_t i = 0; i < names.size(); ++i) std::fprintf(file_, "%s%s", i ? "," : "", names[i].c_str());
    std::fputc('\n', file_);
    names_ = names;
  }
  void row(const std::vector<double>& v) override {
    for (std::size_t i = 0; i < v.size(); ++i) std::fprintf(file_, "%s%.9g", i ? "," : "", v[i]);
    std::fputc('\n', file_);
  }
  bool close() {
    if (file_ == nullptr) return true;
    const bool ok = std::ferror(file_) == 0;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    return ok && closed;
  }
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::FILE* file_ = nullptr;
  std::vector<std::string> names_;
};

OutputStage::OutputStage() = default;

OutputStage::~OutputStage() {
  if (open_) abandon();
}

bool OutputStage::open(const std::string& dir, std::string& error) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    error = dir + ": cannot create the output directory: " + (ec ? ec.message() : "not a directory");
    return false;
  }
  dir_ = dir;
  stage_ = (fs::path(dir) / (".staging-" + std::to_string(::getpid()))).string();
  if (cleanup_slot_ < 0) cleanup_slot_ = register_staging_dir(stage_);  // before it exists
  fs::remove_all(stage_, ec);
  fs::create_directories(fs::path(stage_) / "plots", ec);
  if (ec) {
    error = stage_ + ": cannot create the staging directory: " + ec.message();
    abandon();
    return false;
  }
  csv_ = std::make_unique<CsvSink>();
  if (!csv_->open((fs::path(stage_) / "trace.csv").string(), error)) {
    abandon();
    return false;
  }
  open_ = true;
  return true;
}

TraceSink* OutputStage::trace() { return csv_.get(); }

void OutputStage::abandon() {
  if (csv_) csv_->close();
  std::error_code ec;
  if (!stage_.empty()) fs::remove_all(stage_, ec);
  unregister_staging_dir(cleanup_slot_);
  cleanup_slot_ = -1;
  open_ = false;
}

namespace {

// Length of the valid UTF-8 sequence at s[i] encoding a printable code point >= U+00A0
// (no C1 controls, no overlongs, no surrogates, <= U+10FFFF); 0 when there is none.
std::size_t printable_utf8_length(const std::string& s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char b0 = byte(i);
  std::size_t n = 0;
  unsigned cp = 0;
  if (b0 >= 0xC2 && b0 <= 0xDF) { n = 2; cp = b0 & 0x1Fu; }
  else if (b0 >= 0xE0 && b0 <= 0xEF) { n = 3; cp = b0 & 0x0Fu; }
  else if (b0 >= 0xF0 && b0 <= 0xF4) { n = 4; cp = b0 & 0x07u; }
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3Fu);
  }
  const unsigned min_cp[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF) || cp < 0xA0) return 0;
  return n;
}

}  // namespace

std::string gnuplot_string_literal(const std::string& text) {
  std::string out = "'";
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\'') {
      out += "''";
      ++i;
    } else if (c >= 0x20 && c < 0x7F) {
      out += static_cast<char>(c);
      ++i;
    } else if (c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r') {
      out += ' ';
      ++i;
    } else if (const std::size_t n = printable_utf8_length(text, i)) {
      out.append(text, i, n);
      i += n;
    } else {
      out += '?';
      ++i;
    }
  }
  return out + "'";
}

namespace {

// Vertical markers at the contact and detection times (and the reaction when different).
std::string markers(const RunResult& r) {
  std::ostringstream g;
  g << "unset arrow\n";
  if (r.t_contact_s >= 0.0) {
    g << "set arrow from " << r.t_contact_s << ", graph 0 to " << r.t_contact_s
      << ", graph 1 nohead lc rgb 'orange' dt 2 lw 1.5\n";
  }
  if (r.t_detect_s >= 0.0) {
    g << "set arrow from " << r.t_detect_s << ", graph 0 to " << r.t_detect_s
      << ", graph 1 nohead lc rgb 'red' dt 3 lw 1.5\n";
  }
  return g.str();
}

// gnuplot script for the three plots; column numbers follow run.cpp's trace layout.
std::string plot_script(const Scenario& s, const RunResult& r, int dof, const std::string& ext) {
  std::ostringstream g;
  const std::string term = s.output.plot_format == PlotFormat::kPng ? "pngcairo noenhanced size 1100,%d" : "svg noenhanced size 1100,%d dynamic";
  auto terminal = [&](int height) {
    char buf[80];
    std::snprintf(buf, sizeof buf, term.c_str(), height);
    return std::string(buf);
  };
  const int q0 = 2, qd0 = q0 + dof, qdest0 = qd0 + dof, tau0 = qdest0 + dof, r0 = tau0 + dof, thc0 = r0 + dof,
            thk0 = thc0 + dof, flags0 = thk0 + dof;
  const int force_col = flags0 + 6;
  g << "set datafile separator ','\nset key outside right top\nset grid\nset xlabel 't [s]'\n";
  g << "title_base = " << gnuplot_string_literal(s.name) << "\n";
  // The thresholds are piecewise constant (they change only with the motion phase), so their
  // lines are drawn from every `stride`-th row: >= 4000 points over the run, i.e. more than 3
  // per pixel of the 1100-px plot, so a phase change is drawn within a pixel of where it is.
  // The residual, force and velocity lines keep every row (a short peak must stay visible).
  // Why: in the 1-hour scenario (36,000 rows) the 28 threshold lines were 80 % of the
  // residual plot's points (a 19.5 MB SVG) and of gnuplot's time (9.6 s of CPU -> 3.7 s).
  const long long rows = r.cycles / std::max(1, s.output.trace_decimation) + 1;
  const long long stride = std::max(1LL, rows / 4000);
  const std::string every_th = "every " + (stride > 1 ? std::to_string(stride) : std::string()) + "::1";
  // residuals vs thresholds, one panel per joint
  g << "set terminal " << terminal(180 * dof + 80) << "\nset output " << gnuplot_string_literal("plots/residuals." + ext) << "\n";
  g << "set multiplot layout " << dof << ",1 title title_base.': momentum residual r_j vs thresholds (orange: contact, red: detection)'\n";
  g << markers(r);
  for (int j = 0; j < dof; ++j) {
    g << "set ylabel 'r_" << j + 1 << " [Nm]'\n";
    g << "plot 'trace.csv' every ::1 using 1:" << r0 + j << " with lines lw 1.2 lc rgb 'black' title 'r_" << j + 1
      << "', '' " << every_th << " using 1:" << thc0 + j << " with lines dt 2 lc rgb 'blue' title 'contact', '' "
      << every_th << " using 1:(-$" << thc0 + j << ") with lines dt 2 lc rgb 'blue' notitle, '' " << every_th
      << " using 1:" << thk0 + j << " with lines dt 4 lc rgb 'purple' title 'collision', '' " << every_th
      << " using 1:(-$" << thk0 + j
      << ") with lines dt 4 lc rgb 'purple' notitle\n";
  }
  g << "unset multiplot\n";
  // contact force
  g << "set terminal " << terminal(400) << "\nset output " << gnuplot_string_literal("plots/contact_force." + ext) << "\n";
  // a collision-free run has an all-zero force: give it a range instead of gnuplot's warning
  g << "set title title_base.': total contact force on the robot'\nset ylabel '|F| [N]'\n"
    << (r.peak_contact_force_N > 0.0 ? "set yrange [0:*]\n" : "set yrange [0:1]\n") << markers(r);
  g << "plot 'trace.csv' every ::1 using 1:" << force_col << " with lines lw 1.5 lc rgb 'dark-green' title '|F_K|'\n";
  // joint velocity
  g << "set terminal " << terminal(500) << "\nset output " << gnuplot_string_literal("plots/joint_velocity." + ext) << "\n";
  g << "set title title_base.': joint velocity (plant)'\nset ylabel 'qd [rad/s]'\nset autoscale y\n" << markers(r);
  g << "plot ";
  for (int j = 0; j < dof; ++j) {
    g << (j ? ", " : "") << "'trace.csv' every ::1 using 1:" << qd0 + j << " with lines title 'qd_" << j + 1 << "'";
  }
  g << "\nunset output\n";
  return g.str();
}

bool write_file(const std::string& path, const std::string& text, std::string& error) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

// Runs gnuplot on the script in `dir` (its working directory). "" on success, else why not.
std::string run_gnuplot(const std::string& dir, const std::string& script) {
  const pid_t pid = ::fork();
  if (pid < 0) return std::string("fork failed: ") + std::strerror(errno);
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    std::FILE* devnull = std::freopen("/dev/null", "w", stdout);
    (void)devnull;
    ::execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return std::string("waitpid failed: ") + std::strerror(errno);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    return "gnuplot not found (Debian package gnuplot-nox)";
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "gnuplot failed (see its messages above)";
  return "";
}

}  // namespace

std::string run_gnuplot_script(const std::string& dir, const std::string& script) { return run_gnuplot(dir, script); }

std::string summary_json(const Scenario& s, const RunResult& r, const std::string& plots_reason, bool plots_written) {
  using json = nlohmann::ordered_json;
  json j;
  j["scenario"] = s.name;
  MOMENTA_JSON_MEMBERS(j, s, file, robot);
  MOMENTA_JSON_MEMBERS(j, r, detected);
  // delay_ms: the first event's own (SCENARIO_FORMAT.md "Outputs")
  MOMENTA_JSON_MEMBERS_OR_NULL(j, r, t_contact_s, t_detect_s, delay_ms, min_delay_ms, worst_delay_ms, median_delay_ms);
  j["worst_delay_over_min_ms"] = r.worst_delay_over_min_ms ? json(*r.worst_delay_over_min_ms) : json(nullptr);
  MOMENTA_JSON_MEMBERS(j, r, isolated_link, isolable_link, true_link, peak_contact_force_N, reaction);
  MOMENTA_JSON_MEMBERS_OR_NULL(j, r, t_reaction_s);
  MOMENTA_JSON_MEMBERS(j, r, false_positives, false_isolations, false_isolations_vs_true_link, detected_events, passed);
  j["failure_reason"] = r.failure_reason.empty() ? json(nullptr) : json(r.failure_reason);
  MOMENTA_JSON_MEMBERS(j, r, failed_expectations, known_misses);
  json events = json::array();
  for (const ContactEvent& e : r.events) {
    json x;
    x["contact"] = e.contact_index;
    MOMENTA_JSON_MEMBERS(x, e, true_link, t_contact_s, t_release_s, detected);
    MOMENTA_JSON_MEMBERS_OR_NULL(x, e, t_detect_s, delay_ms, t_min_detect_s, min_delay_ms);
    MOMENTA_JSON_MEMBERS(x, e, isolable_link, isolated_link, isolated_link_at_detection, false_isolation,
                         false_isolation_vs_true_link, false_isolation_vs_isolable_link, peak_force_N);
    MOMENTA_JSON_MEMBERS_OR_NULL(x, e, contact_point_error_m);  // -1: no estimate
    MOMENTA_JSON_MEMBERS(x, e, contact_point_outcome);
    MOMENTA_JSON_MEMBERS_OR_NULL(x, e, contact_point_t_s);
    if (!e.body_region.empty()) {
      const sil::BodyRegionVerdict& v = e.iso;
      x["body_region"] = {{"region", e.body_region},
                          {"peak_pressure_N_per_cm2", e.peak_pressure_N_per_cm2},
                          {"transient", {{"peak_force_N", v.peak_force_transient_N},
                                         {"limit_force_N", v.limit_force_transient_N},
                                         {"peak_pressure_N_per_cm2", v.peak_pressure_transient_N_per_cm2},
                                         {"limit_pressure_N_per_cm2", v.limit_pressure_transient_N_per_cm2}}},
                          {"quasi_static", {{"peak_force_N", v.peak_force_quasi_static_N},
                                            {"limit_force_N", v.limit_force_quasi_static_N},
                                            {"peak_pressure_N_per_cm2", v.peak_pressure_quasi_static_N_per_cm2},
                                            {"limit_pressure_N_per_cm2", v.limit_pressure_quasi_static_N_per_cm2}}},
                          {"within_iso_limits", v.within_limits}};
    }
    MOMENTA_JSON_MEMBERS(x, e, classification, reaction);
    events.push_back(x);
  }
  j["events"] = events;
  MOMENTA_JSON_MEMBERS(j, r, strategy_sequence, supervisor_sequence);
  MOMENTA_JSON_MEMBERS_OR_NULL(j, r, max_task_error_m);
  MOMENTA_JSON_MEMBERS(j, r, guided_displacement_m);
  j["max_residual_over_contact_threshold"] = r.max_abs_residual_ratio;
  MOMENTA_JSON_MEMBERS(j, r, fault_word);
  j["rejected_core_updates"] = r.rejected_updates;
  if (s.sensors.through_can != CanBus::kOff) {
    j["through_can"] = {{"mode", name_of(s.sensors.through_can)}, {"frames", r.can_frames},
                        {"rejected_samples", r.can_rejected_samples}, {"first_rejection", r.can_first_rejection}};
  }
  j["control_cycles"] = r.cycles;
  MOMENTA_JSON_MEMBERS(j, r, wall_time_s);
  add_elastic_summary(s, r, j);  // "elastic": elastic-joint metrics (elastic_outputs.h)
  add_phase_summary(s.energy_residual, r.phases, j);                   // "phases", "energy_residual" (energy_phases.h)
  add_closed_arch_summary(s.expect.closed_arch, r.closed_arch, j);    // "closed_architecture" (closed_arch.h)
  add_payload_summary(r.payload, j);                                  // "payload" (payload_id.h)
  add_methods_summary(r.methods, j);                                  // "methods" (methods.h)
  add_reaction_checks_summary(r.reaction_checks, j);
  add_phase_threshold_summary(r.phase_thresholds, j);  // "phase_thresholds" (phase_thresholds.h)  // "reaction_phases", "floating", "impedance", "time_scaling" (reaction_checks.h)
  add_vsa_summary(r, j);                                              // "missing_terms" (vsa.h)
  j["plots"] = {{"written", plots_written}, {"reason", plots_reason}};
  return j.dump(2) + "\n";
}

bool OutputStage::commit(const Scenario& s, const RunResult& result, std::string& warning, std::string& error) {
  if (!open_) {
    error = "output stage not open";
    return false;
  }
  if (!csv_->close()) {
    error = stage_ + "/trace.csv: write failed (disk full?)";
    abandon();
    return false;
  }
  std::vector<std::string> files = {"trace.csv"};
  bool plots_written = false;
  std::string plots_reason = s.output.plots ? "" : "disabled (output.plots = false)";
  if (s.output.plots) {
    const RobotInfo* robot = find_robot(s.robot);
    const std::string ext = name_of(s.output.plot_format);
    std::vector<std::string> extra_plots;  // elastic joints: plots/elastic_joint<j> (elastic_outputs.h)
    const std::string script =
        plot_script(s, result, robot->dof, ext) + elastic_plot_script(s, result, ext, extra_plots) +
        vsa_plot_script(s, ext, extra_plots);  // plots/stiffness.<ext> (vsa.cpp)
    if (!write_file((fs::path(stage_) / "plots.gp").string(), script, error)) {
      abandon();
      return false;
    }
    plots_reason = run_gnuplot(stage_, "plots.gp");
    plots_written = plots_reason.empty();
    if (plots_written) {
      for (const char* p : {"residuals", "contact_force", "joint_velocity"}) files.push_back(std::string("plots/") + p + "." + ext);
      files.insert(files.end(), extra_plots.begin(), extra_plots.end());
    } else {
      warning = "plots not written: " + plots_reason;
    }
    files.push_back("plots.gp");
  }
  if (!write_file((fs::path(stage_) / "summary.json").string(), summary_json(s, result, plots_reason, plots_written), error)) {
    abandon();
    return false;
  }
  files.push_back("summary.json");  // last: its presence means the run completed
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "plots", ec);
  for (const std::string& f : files) {
    fs::rename(fs::path(stage_) / f, fs::path(dir_) / f, ec);
    if (ec) {
      error = (fs::path(dir_) / f).string() + ": cannot move into place: " + ec.message();
      abandon();
      return false;
    }
  }
  abandon();  // removes the (now empty) staging directory
  return true;
}

}  // namespace momenta::sil_runner
