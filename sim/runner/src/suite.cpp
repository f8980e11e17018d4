// momenta-sil — the scenario suite (suite.h), the strategy names of the format, and the
// suite's expectation keys.
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/outputs.h>
#include <momenta/sim/runner/suite.h>
#include <momenta/sim/runner/suite_control.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace momenta::sil_runner {

namespace fs = std::filesystem;

namespace suite {

namespace {
// Built at program start-up (not on first use): a lazily built static would be allocated
// inside whichever test first loads a scenario, which CppUTest's leak check reports.
const std::vector<std::string> kStrategyNames = [] {
  std::vector<std::string> v;
  for (int i = 0; i < kStrategyCount; ++i) v.emplace_back(to_string(static_cast<Strategy>(i)));
  return v;
}();
}  // namespace

const std::vector<std::string>& strategy_names() { return kStrategyNames; }

bool strategy_from_name(const std::string& name, Strategy& out) {
  for (int i = 0; i < kStrategyCount; ++i) {
    if (name == to_string(static_cast<Strategy>(i))) {
      out = static_cast<Strategy>(i);
      return true;
    }
  }
  return false;
}

}  // namespace suite

namespace {

// the suite table: 4 significant digits unless a call names its format (text_format.h)
std::string fmt(double v, const char* f = "%.4g") { return text::fmt(v, f); }

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s.empty() ? "(none)" : s;
}

// A list expectation: element i of `expected` against element i of `got`.
void compare_lists(const char* key, const std::vector<std::string>& expected, const std::vector<std::string>& got,
                   std::vector<std::string>& failed) {
  if (expected != got) {
    failed.push_back(std::string(key) + ": expected [" + join(expected) + "], got [" + join(got) + "]");
  }
}

}  // namespace

void evaluate_suite_expectations(const Scenario& s, const RunResult& out, std::vector<std::string>& failed) {
  const ExpectSpec& e = s.expect;
  if (!e.event_classifications.empty()) {
    std::vector<std::string> got;
    for (const ContactEvent& ev : out.events) got.push_back(ev.detected ? ev.classification : "none");
    compare_lists("event_classifications", e.event_classifications, got, failed);
  }
  if (!e.event_reactions.empty()) {
    std::vector<std::string> got;
    for (const ContactEvent& ev : out.events) got.push_back(ev.detected ? ev.reaction : "none");
    compare_lists("event_reactions", e.event_reactions, got, failed);
  }
  if (e.strategy_sequence) compare_lists("strategy_sequence", *e.strategy_sequence, out.strategy_sequence, failed);
  if (e.supervisor_sequence) compare_lists("supervisor_sequence", *e.supervisor_sequence, out.supervisor_sequence, failed);
  if (e.max_task_error_m || e.min_task_error_m) {
    if (out.max_task_error_m < 0.0) {
      failed.push_back("max/min_task_error_m: no reaction was active with a Cartesian task (nothing measured)");
    } else {
      if (e.max_task_error_m && out.max_task_error_m > *e.max_task_error_m)
        failed.push_back("max_task_error_m: expected <= " + fmt(*e.max_task_error_m) + " m, got " +
                         fmt(out.max_task_error_m) + " m");
      if (e.min_task_error_m && out.max_task_error_m < *e.min_task_error_m)
        failed.push_back("min_task_error_m: expected the task error to reach >= " + fmt(*e.min_task_error_m) +
                         " m, got " + fmt(out.max_task_error_m) + " m");
    }
  }
  if (e.min_guided_displacement_m && out.guided_displacement_m < *e.min_guided_displacement_m)
    failed.push_back("min_guided_displacement_m: expected the tip to follow the push by >= " +
                     fmt(*e.min_guided_displacement_m) + " m, got " + fmt(out.guided_displacement_m) + " m");
}

std::string expectation_text(const Scenario& s) {
  const ExpectSpec& e = s.expect;
  std::vector<std::string> parts;
  if (e.detected && !*e.detected) parts.push_back("no detection");
  if (e.min_detected_events) parts.push_back(std::to_string(*e.min_detected_events) + " events");
  if (e.max_delay_ms) parts.push_back("<=" + fmt(*e.max_delay_ms, "%.0f") + " ms");
  if (e.isolated_link) parts.push_back(*e.isolated_link);
  if (e.max_false_isolations && *e.max_false_isolations == 0) parts.push_back("0 false iso");
  if (e.min_false_isolations) parts.push_back(">=" + std::to_string(*e.min_false_isolations) + " false iso");
  if (e.max_false_positives && *e.max_false_positives == 0 && e.detected && !*e.detected) parts.push_back("0 FP");
  if (!e.event_classifications.empty()) parts.push_back(join(e.event_classifications, "/"));
  if (!e.event_reactions.empty()) {
    parts.push_back(join(e.event_reactions, "/"));
  } else if (e.reaction && *e.reaction != "none") {
    parts.push_back(*e.reaction);
  }
  if (!e.events.empty()) {
    // per-event keys in words: "events: 6 det, 4 iso, 2 false iso (2 known miss)"
    int det = 0, iso = 0, false_iso = 0, delay = 0, miss = 0;
    for (const EventExpect& x : e.events) {
      det += x.detected && *x.detected ? 1 : 0;
      iso += x.isolated_link && *x.isolated_link != "none" ? 1 : 0;
      false_iso += x.false_isolation && *x.false_isolation ? 1 : 0;
      delay += x.max_delay_ms || x.max_delay_over_min_ms ? 1 : 0;
      miss += x.known_miss.empty() ? 0 : 1;
    }
    std::string t = "events: " + std::to_string(det) + " det";
    if (iso > 0) t += ", " + std::to_string(iso) + " iso";
    if (false_iso > 0) t += ", " + std::to_string(false_iso) + " false iso";
    if (delay > 0) t += ", " + std::to_string(delay) + " delay";
    if (miss > 0) t += " (" + std::to_string(miss) + " known miss)";
    parts.push_back(t);
  }
  if (e.supervisor_sequence) parts.push_back(join(*e.supervisor_sequence, ">"));
  if (e.max_task_error_m) parts.push_back("tip err<=" + fmt(1e3 * *e.max_task_error_m, "%.0f") + "mm");
  if (e.min_task_error_m) parts.push_back("tip err>=" + fmt(1e3 * *e.min_task_error_m, "%.0f") + "mm");
  std::string t;
  for (const auto& p : parts) t += (t.empty() ? "" : ", ") + p;
  return t.empty() ? "(runs)" : t;
}

namespace {

std::string detected_text(const RunResult& r) {
  if (r.events.empty()) return r.false_positives > 0 ? "FP " + std::to_string(r.false_positives) : "no";
  std::string t = std::to_string(r.detected_events) + "/" + std::to_string(r.events.size());
  if (r.false_positives > 0) t += " +" + std::to_string(r.false_positives) + "FP";
  return t;
}

std::string reaction_text(const RunResult& r) {
  if (r.strategy_sequence.size() > 1) return join(r.strategy_sequence, ">");
  return r.reaction;
}

// panda_link6 -> link6 (the robot has its own column); other names (ur5 wrist_1_link,
// planar2r link2) are kept whole.
std::string short_link(const std::string& l, const std::string& robot) {
  const std::string prefix = robot + "_";
  return l.compare(0, prefix.size(), prefix) == 0 ? l.substr(prefix.size()) : l;
}

std::string ms_text(double ms) { return ms >= 0.0 ? fmt(ms, "%.1f") : "-"; }

// Scenario row: over the events (median / worst delay, false isolations vs physics and vs
// the true link); one event: its own figures.
std::string delay_text(const RunResult& r) {
  if (r.events.size() > 1 && r.worst_delay_ms >= 0.0)
    return "med " + ms_text(r.median_delay_ms) + ", worst " + ms_text(r.worst_delay_ms);
  return ms_text(r.delay_ms);
}

std::string isolated_text(const SuiteRow& row) {
  const RunResult& r = row.result;
  if (r.events.empty()) return "-";
  if (r.events.size() > 1) {
    return std::to_string(r.false_isolations) + " false (" + std::to_string(r.false_isolations_vs_true_link) +
           " vs true link)";
  }
  return short_link(r.isolated_link, row.robot) + " / " + short_link(r.isolable_link, row.robot) + " / " +
         short_link(r.true_link, row.robot) + (r.events.front().false_isolation ? " FALSE" : "");
}

std::string pass_text(const SuiteRow& row) {
  if (!row.ran) return "ERROR";
  std::string t = row.result.passed ? "pass" : "FAIL";
  if (!row.result.known_misses.empty()) t += " (" + std::to_string(row.result.known_misses.size()) + " known miss)";
  return t;
}

const std::vector<std::string> kHeader = {"scenario", "robot", "expected", "detected", "delay ms", "min ms",
                                          "isolated / isolable / true link", "peak N", "reaction", "pass"};

// The table rows of one scenario: its row, then one row per contact event when there are
// several (a single event's figures are on the scenario row already).
// Peak force, and for a human body region the ISO/TS 15066 verdict of the event.
std::string iso_suffix(const ContactEvent& e) {
  if (e.body_region.empty()) return "";
  return " " + e.body_region + (e.iso.within_limits ? " ISO ok" : " ISO EXCEEDED");
}

std::vector<std::vector<std::string>> cells(const SuiteRow& row) {
  const RunResult& r = row.result;
  if (!row.ran) return {{row.stem, row.robot, row.expected, "-", "-", "-", "-", "-", "-", "ERROR"}};
  std::vector<std::vector<std::string>> out;
  out.push_back({row.stem, row.ideal ? row.robot + " IDEAL" : row.robot, row.expected, detected_text(r), delay_text(r),
                 r.events.size() == 1 ? ms_text(r.min_delay_ms) : "", isolated_text(row),
                 r.events.empty() ? "-" : fmt(r.peak_contact_force_N, "%.1f") + (r.events.size() == 1 ? iso_suffix(r.events[0]) : ""),
                 reaction_text(r), pass_text(row)});
  if (r.events.size() < 2) return out;
  for (std::size_t i = 0; i < r.events.size(); ++i) {
    const ContactEvent& e = r.events[i];
    out.push_back({"  #" + std::to_string(i + 1) + " at " + fmt(e.t_contact_s, "%.3f") + " s", "", "",
                   e.detected ? "yes" : "NO", ms_text(e.delay_ms), ms_text(e.min_delay_ms),
                   short_link(e.isolated_link, row.robot) + " / " + short_link(e.isolable_link, row.robot) + " / " +
                       short_link(e.true_link, row.robot) + (e.false_isolation ? " FALSE" : ""),
                   fmt(e.peak_force_N, "%.1f") + iso_suffix(e), e.detected ? e.reaction : "-", ""});
  }
  return out;
}

bool write_atomic(const fs::path& path, const std::string& text, std::string& error) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) {
      error = tmp.string() + ": write failed";
      std::error_code ec;
      fs::remove(tmp, ec);
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    error = path.string() + ": cannot move into place: " + ec.message();
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

std::string suite_json(const std::vector<SuiteRow>& rows) {
  using json = nlohmann::ordered_json;
  json j;
  int passed = 0;
  json list = json::array();
  for (const SuiteRow& row : rows) {
    passed += row.passed() ? 1 : 0;
    json x;
    x["scenario"] = row.stem;
    MOMENTA_JSON_MEMBERS(x, row, name, robot, file, expected, ran);
    if (!row.ran) {
      MOMENTA_JSON_MEMBERS(x, row, error);
    } else {
      const RunResult& r = row.result;
      MOMENTA_JSON_MEMBERS(x, r, detected, detected_events);
      x["contact_events"] = r.events.size();
      MOMENTA_JSON_MEMBERS(x, r, false_positives, false_isolations, false_isolations_vs_true_link);
      MOMENTA_JSON_MEMBERS_OR_NULL(x, r, delay_ms, min_delay_ms, median_delay_ms, worst_delay_ms);
      MOMENTA_JSON_MEMBERS(x, r, isolated_link, isolable_link, true_link);
      json events = json::array();
      for (const ContactEvent& e : r.events) {
        events.push_back({{"t_contact_s", e.t_contact_s}, {"detected", e.detected}, {"delay_ms", text::or_null(e.delay_ms)},
                          {"min_delay_ms", text::or_null(e.min_delay_ms)}, {"isolated_link", e.isolated_link},
                          {"isolable_link", e.isolable_link}, {"true_link", e.true_link},
                          {"false_isolation", e.false_isolation}, {"peak_force_N", e.peak_force_N}});
      }
      x["events"] = events;
      MOMENTA_JSON_MEMBERS(x, r, known_misses, peak_contact_force_N, reaction, strategy_sequence, failed_expectations);
      if (!r.failure_reason.empty()) MOMENTA_JSON_MEMBERS(x, r, failure_reason);
      MOMENTA_JSON_MEMBERS(x, r, wall_time_s);
      x["summary"] = (fs::path(row.out_dir) / "summary.json").string();
      x["plots"] = (fs::path(row.out_dir) / "plots").string();
    }
    x["passed"] = row.passed();
    list.push_back(x);
  }
  j["scenarios"] = list;
  j["passed"] = passed;
  j["total"] = rows.size();
  j["all_passed"] = passed == static_cast<int>(rows.size());
  return j.dump(2) + "\n";
}

std::string suite_markdown(const std::vector<SuiteRow>& rows) {
  std::ostringstream m;
  m << "# Momenta SIL suite\n\n| " << join(kHeader, " | ") << " |\n|";
  for (std::size_t i = 0; i < kHeader.size(); ++i) m << "---|";
  m << "\n";
  for (const SuiteRow& row : rows)
    for (const auto& c : cells(row)) m << "| " << join(c, " | ") << " |\n";
  m << "\n";
  for (const SuiteRow& row : rows) {
    if (!row.ran) m << "- **" << row.stem << "**: " << row.error << "\n";
    if (!row.result.failure_reason.empty()) m << "- **" << row.stem << "**: " << row.result.failure_reason << "\n";
    for (const std::string& f : row.result.failed_expectations) m << "- **" << row.stem << "**: " << f << "\n";
    for (const std::string& k : row.result.known_misses) m << "- **" << row.stem << "**: " << k << "\n";
  }
  m << "\nPer scenario: `<out>/<scenario>/summary.json`, `trace.csv`, `plots/`.\n";
  return m.str();
}

}  // namespace

std::string suite_table(const std::vector<SuiteRow>& rows) {
  std::vector<std::vector<std::string>> t = {kHeader};
  for (const SuiteRow& row : rows)
    for (const auto& c : cells(row)) t.push_back(c);
  std::vector<std::size_t> width(kHeader.size(), 0);
  for (const auto& r : t)
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  std::ostringstream o;
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (std::size_t c = 0; c < t[i].size(); ++c) {
      o << t[i][c] << std::string(width[c] - t[i][c].size(), ' ') << (c + 1 < t[i].size() ? "  " : "");
    }
    o << "\n";
    if (i == 0) {
      for (std::size_t c = 0; c < width.size(); ++c) o << std::string(width[c], '-') << (c + 1 < width.size() ? "  " : "");
      o << "\n";
    }
  }
  int passed = 0;
  for (const SuiteRow& row : rows) passed += row.passed() ? 1 : 0;
  o << passed << "/" << rows.size() << " scenarios passed\n";
  return o.str();
}

bool run_suite(const SuiteOptions& options, std::FILE* progress, std::vector<SuiteRow>& rows, std::string& error) {
  rows.clear();
  std::error_code ec;
  std::vector<fs::path> files;
  for (fs::directory_iterator it(options.dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".json") files.push_back(it->path());
  }
  if (ec) {
    error = options.dir + ": cannot list the scenario folder: " + ec.message();
    return false;
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    error = options.dir + ": no *.json scenario in this folder";
    return false;
  }
  fs::create_directories(options.out, ec);
  if (ec || !fs::is_directory(options.out)) {
    error = options.out + ": cannot create the output folder" + (ec ? ": " + ec.message() : std::string());
    return false;
  }
  std::size_t index = 0;
  for (const fs::path& f : files) {
    SuiteRow row;
    row.file = f.string();
    row.stem = f.stem().string();
    Scenario s;
    std::vector<std::string> errors;
    if (!load_scenario(row.file, s, errors)) {
      row.error = errors.empty() ? "cannot load" : errors.front() + (errors.size() > 1 ? " (+" + std::to_string(errors.size() - 1) + " more)" : "");
    } else if (!options.robot.empty() && s.robot != options.robot) {
      continue;  // another robot's scenario
    } else {
      row.name = s.name;
      row.robot = s.robot;
      row.ideal = s.plant.ideal;
      row.expected = expectation_text(s);
      row.out_dir = (fs::path(options.out) / row.stem).string();
      ++index;
      if (progress != nullptr) {
        std::fprintf(progress, "[%2zu] %-58s ... ", index, row.stem.c_str());
        std::fflush(progress);
      }
      OutputStage stage;
      std::string why;
      if (!stage.open(row.out_dir, why)) {
        row.error = why;
      } else if (!run_scenario(s, stage.trace(), row.result, why)) {
        stage.abandon();
        row.error = why;
      } else {
        std::string warning;
        if (!stage.commit(s, row.result, warning, why)) {
          row.error = why;
        } else {
          row.ran = true;
        }
      }
      if (progress != nullptr) {
        if (row.ran) {
          std::fprintf(progress, "%s  (%.1f s)\n", pass_text(row).c_str(), row.result.wall_time_s);
        } else {
          std::fprintf(progress, "ERROR\n");
        }
        if (!row.result.failure_reason.empty()) std::fprintf(progress, "       %s\n", row.result.failure_reason.c_str());
        for (const std::string& x : row.result.failed_expectations) std::fprintf(progress, "       %s\n", x.c_str());
        for (const std::string& x : row.result.known_misses) std::fprintf(progress, "       %s\n", x.c_str());
        if (!row.ran) std::fprintf(progress, "       %s\n", row.error.c_str());
      }
      rows.push_back(row);
      continue;
    }
    if (progress != nullptr) std::fprintf(progress, "[--] %-58s ... ERROR\n       %s\n", row.stem.c_str(), row.error.c_str());
    rows.push_back(row);
  }
  if (!write_atomic(fs::path(options.out) / "suite_summary.json", suite_json(rows), error)) return false;
  if (!write_atomic(fs::path(options.out) / "suite_summary.md", suite_markdown(rows), error)) return false;
  return true;
}

}  // namespace momenta::sil_runner
