// momenta-sil — phases and energy residual: expectation check and summary (energy_phases.h).
#include <momenta/sim/runner/energy_phases.h>
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <cstdio>

namespace momenta::sil_runner {
namespace {

std::string yes_no(bool b) { return b ? "true" : "false"; }

using text::fmt;  // text_format.h

}  // namespace

void evaluate_phase_expectations(const std::vector<PhaseExpect>& expect, const std::vector<PhaseResult>& results,
                                 std::vector<std::string>& failed) {
  for (const PhaseExpect& e : expect) {
    const PhaseResult* r = nullptr;
    for (const PhaseResult& x : results) r = x.name == e.name ? &x : r;
    const std::string where = "phase " + e.name + ": ";
    if (r == nullptr) {  // the loader checks the names; kept as a guard, never silent
      failed.push_back(where + "no such phase in the run");
      continue;
    }
    if (r->samples == 0) failed.push_back(where + "no control cycle fell inside the phase window");
    if (e.r_detected && *e.r_detected != r->r_detected) {
      failed.push_back(where + "r_detected: expected " + yes_no(*e.r_detected) + ", got " + yes_no(r->r_detected) +
                       " (max |r_j|/contact_j " + fmt(r->max_residual_ratio) + ")");
    }
    if (e.sigma_detected && *e.sigma_detected != r->sigma_detected) {
      failed.push_back(where + "sigma_detected: expected " + yes_no(*e.sigma_detected) + ", got " +
                       yes_no(r->sigma_detected) + " (max |sigma| " + fmt(r->max_abs_sigma_W) + " W)");
    }
    if (e.min_false_positives && r->false_positives < *e.min_false_positives) {
      failed.push_back(where + "min_false_positives: expected >= " + std::to_string(*e.min_false_positives) +
                       ", got " + std::to_string(r->false_positives));
    }
    if (e.max_false_positives && r->false_positives > *e.max_false_positives) {
      failed.push_back(where + "max_false_positives: expected <= " + std::to_string(*e.max_false_positives) +
                       ", got " + std::to_string(r->false_positives));
    }
    if (e.max_speed_rad_s && r->max_speed_rad_s > *e.max_speed_rad_s) {
      failed.push_back(where + "max_speed_rad_s: expected <= " + fmt(*e.max_speed_rad_s) + " rad/s, got " +
                       fmt(r->max_speed_rad_s) + " rad/s");
    }
  }
}

void add_phase_summary(const EnergyResidualSpec& energy, const std::vector<PhaseResult>& results,
                       nlohmann::ordered_json& summary) {
  using json = nlohmann::ordered_json;
  if (energy.enabled) {
    summary["energy_residual"] = {{"gain_per_s", energy.gain_per_s},
                                  {"threshold_W", energy.threshold_W},
                                  {"form", name_of(energy.form)}};
  }
  if (results.empty()) return;
  json phases = json::array();
  for (const PhaseResult& p : results) {
    json x;
    MOMENTA_JSON_MEMBERS(x, p, name, t_start_s, t_end_s, r_detected);
    MOMENTA_JSON_MEMBERS_OR_NULL(x, p, t_r_detect_s);
    if (energy.enabled) {
      MOMENTA_JSON_MEMBERS(x, p, sigma_detected);
      MOMENTA_JSON_MEMBERS_OR_NULL(x, p, t_sigma_detect_s);
      MOMENTA_JSON_MEMBERS(x, p, max_abs_sigma_W);
    }
    MOMENTA_JSON_MEMBERS(x, p, false_positives, detected_s);
    x["max_residual_over_contact_threshold"] = p.max_residual_ratio;
    MOMENTA_JSON_MEMBERS(x, p, max_speed_rad_s);
    phases.push_back(x);
  }
  summary["phases"] = phases;
}

}  // namespace momenta::sil_runner
