// momenta-sil — phase-dependent thresholds: parsing, expectation check, summary
// (phase_thresholds.h).
#include <momenta/sim/runner/phase_thresholds.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <set>

namespace momenta::sil_runner {
namespace {

using json = nlohmann::json;

using text::fmt;  // text_format.h

void keys(const json& o, const std::string& file, const std::string& path, const std::set<std::string>& known,
          std::vector<std::string>& errors) {
  for (auto it = o.begin(); it != o.end(); ++it) {
    if (known.count(it.key()) != 0) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    errors.push_back(file + ": " + path + "." + it.key() + ": unknown key (known: " + list + ")");
  }
}

bool number(const json& o, const char* key, const std::string& file, const std::string& path, double lo, double hi,
            bool lo_open, double& x, std::vector<std::string>& errors) {
  const auto it = o.find(key);
  if (it == o.end()) return false;
  const double v = it->is_number() ? it->get<double>() : std::nan("");
  if (!std::isfinite(v) || (lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
    errors.push_back(file + ": " + path + "." + key + ": expected a number in " + (lo_open ? "(" : "[") + fmt(lo) + ", " +
                     fmt(hi) + "]");
    return false;
  }
  x = v;
  return true;
}

}  // namespace

void read_phase_threshold_spec(const json& v, const std::string& file, const std::string& path, PhaseThresholdSpec& s,
                               std::vector<std::string>& errors) {
  if (!v.is_object()) {
    errors.push_back(file + ": " + path + ": expected an object {contact_scale, collision_scale, qdd_norm_rad_s2, hold_s}");
    return;
  }
  keys(v, file, path, {"contact_scale", "collision_scale", "qdd_norm_rad_s2", "hold_s"}, errors);
  s.enabled = true;
  if (!number(v, "contact_scale", file, path, 1.0, 1e3, false, s.contact_scale, errors) && !v.contains("contact_scale"))
    errors.push_back(file + ": " + path + ".contact_scale: required key missing (>= 1: accelerating = scale x cruising)");
  if (!number(v, "collision_scale", file, path, 1.0, 1e3, false, s.collision_scale, errors) && !v.contains("collision_scale"))
    errors.push_back(file + ": " + path + ".collision_scale: required key missing (>= 1)");
  if (!number(v, "qdd_norm_rad_s2", file, path, 0.0, 1e4, true, s.qdd_norm_rad_s2, errors) && !v.contains("qdd_norm_rad_s2"))
    errors.push_back(file + ": " + path + ".qdd_norm_rad_s2: required key missing (> 0)");
  number(v, "hold_s", file, path, 0.0, 100.0, false, s.hold_s, errors);
}

void read_phase_threshold_expect(const json& v, const std::string& file, PhaseThresholdExpect& e,
                                 std::vector<std::string>& errors) {
  const std::string path = "expect.phase_thresholds";
  if (!v.is_object()) {
    errors.push_back(file + ": " + path + ": expected an object");
    return;
  }
  keys(v, file, path, {"min_cruising_only_false_positives", "max_cruising_only_false_positives", "min_accelerating_s"},
       errors);
  double x = 0.0;
  if (number(v, "min_cruising_only_false_positives", file, path, 0.0, 1e6, false, x, errors))
    e.min_cruising_only_false_positives = static_cast<int>(x);
  if (number(v, "max_cruising_only_false_positives", file, path, 0.0, 1e6, false, x, errors))
    e.max_cruising_only_false_positives = static_cast<int>(x);
  if (number(v, "min_accelerating_s", file, path, 0.0, 1e6, false, x, errors)) e.min_accelerating_s = x;
}

void evaluate_phase_thresholds(const PhaseThresholdExpect& e, const PhaseThresholdResult& r, bool enabled,
                               std::vector<std::string>& f) {
  const bool any = e.min_cruising_only_false_positives || e.max_cruising_only_false_positives || e.min_accelerating_s;
  if (!any) return;
  if (!enabled) {
    f.push_back("phase_thresholds: needs detector.accelerating");
    return;
  }
  if (e.min_cruising_only_false_positives && r.cruising_only_false_positives < *e.min_cruising_only_false_positives)
    f.push_back("phase_thresholds.min_cruising_only_false_positives: expected >= " +
                std::to_string(*e.min_cruising_only_false_positives) + ", got " +
                std::to_string(r.cruising_only_false_positives));
  if (e.max_cruising_only_false_positives && r.cruising_only_false_positives > *e.max_cruising_only_false_positives)
    f.push_back("phase_thresholds.max_cruising_only_false_positives: expected <= " +
                std::to_string(*e.max_cruising_only_false_positives) + ", got " +
                std::to_string(r.cruising_only_false_positives));
  if (e.min_accelerating_s && r.accelerating_s < *e.min_accelerating_s)
    f.push_back("phase_thresholds.min_accelerating_s: expected >= " + fmt(*e.min_accelerating_s) + " s, got " +
                fmt(r.accelerating_s) + " s");
}

void add_phase_threshold_summary(const PhaseThresholdResult& r, nlohmann::ordered_json& j) {
  if (!r.enabled) return;
  j["phase_thresholds"] = {{"cruising_only_false_positives", r.cruising_only_false_positives},
                           {"accelerating_s", r.accelerating_s}};
}

}  // namespace momenta::sil_runner
