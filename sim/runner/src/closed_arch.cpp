// momenta-sil — closed architecture: expectation check and summary (closed_arch.h).
#include <momenta/sim/runner/closed_arch.h>
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

#include <cstdio>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

}  // namespace

void evaluate_closed_arch_expectations(const ClosedArchExpect& e, const ClosedArchResult& r,
                                       std::vector<std::string>& failed) {
  if (!r.enabled) return;
  if (e.max_speed_after_stop_rad_s) {
    if (r.t_stop_s < 0.0) {
      failed.push_back("closed_architecture.max_speed_after_stop_rad_s: expected a stop, the reference was never frozen");
    } else if (r.max_speed_after_stop_rad_s < 0.0) {
      failed.push_back("closed_architecture.max_speed_after_stop_rad_s: the run ended before t_stop + settle_s (" +
                       fmt(r.t_stop_s) + " + " + fmt(e.settle_s) + " s)");
    } else if (r.max_speed_after_stop_rad_s > *e.max_speed_after_stop_rad_s) {
      failed.push_back("closed_architecture.max_speed_after_stop_rad_s: expected <= " +
                       fmt(*e.max_speed_after_stop_rad_s) + " rad/s from " + fmt(e.settle_s) +
                       " s after the stop, got " + fmt(r.max_speed_after_stop_rad_s) + " rad/s");
    }
  }
  if (e.max_reference_travel_after_stop_rad) {
    if (r.max_reference_travel_after_stop_rad < 0.0) {
      failed.push_back("closed_architecture.max_reference_travel_after_stop_rad: expected a stop, none happened");
    } else if (r.max_reference_travel_after_stop_rad > *e.max_reference_travel_after_stop_rad) {
      failed.push_back("closed_architecture.max_reference_travel_after_stop_rad: expected <= " +
                       fmt(*e.max_reference_travel_after_stop_rad) + " rad, got " +
                       fmt(r.max_reference_travel_after_stop_rad) + " rad (the reference was not frozen)");
    }
  }
  if (e.classification && *e.classification != r.classification) {
    failed.push_back("closed_architecture.classification: expected " + *e.classification + ", got " +
                     r.classification);
  }
  const std::string u = "closed_architecture.unknown_sign.";
  const bool any_u = e.unknown_sign_detected || e.unknown_sign_max_delay_ms || e.unknown_sign_isolated_body ||
                     e.unknown_sign_max_free_ratio || e.all_segment_signs_right || e.min_segments;
  if (any_u && !r.unknown_sign) {
    failed.push_back(u + "*: expected, but closed_architecture has no \"unknown_sign\" block");
    return;
  }
  const bool detected = r.unknown_sign_t_detect_s >= 0.0;
  if (e.unknown_sign_detected && *e.unknown_sign_detected != detected) {
    failed.push_back(u + "detected: expected " + (*e.unknown_sign_detected ? "true" : "false") + ", got " +
                     (detected ? "true" : "false"));
  }
  if (e.unknown_sign_max_delay_ms) {
    if (!detected || r.t_contact_s < 0.0) {
      failed.push_back(u + "max_delay_ms: no contact and detection pair to time");
    } else if ((r.unknown_sign_t_detect_s - r.t_contact_s) * 1e3 > *e.unknown_sign_max_delay_ms) {
      failed.push_back(u + "max_delay_ms: expected <= " + fmt(*e.unknown_sign_max_delay_ms) + " ms, got " +
                       fmt((r.unknown_sign_t_detect_s - r.t_contact_s) * 1e3) + " ms");
    }
  }
  if (e.unknown_sign_isolated_body && *e.unknown_sign_isolated_body != r.unknown_sign_isolated_body) {
    failed.push_back(u + "isolated_body: expected " + std::to_string(*e.unknown_sign_isolated_body) + ", got " +
                     std::to_string(r.unknown_sign_isolated_body));
  }
  if (e.unknown_sign_max_free_ratio && r.unknown_sign_max_free_ratio > *e.unknown_sign_max_free_ratio) {
    failed.push_back(u + "max_free_motion_ratio: expected <= " + fmt(*e.unknown_sign_max_free_ratio) + ", got " +
                     fmt(r.unknown_sign_max_free_ratio) + " (|r_u|/threshold before the contact)");
  }
  if (e.all_segment_signs_right && *e.all_segment_signs_right != (r.segments_right == r.segments && r.segment_overflow == 0)) {
    failed.push_back(u + "all_segment_signs_right: expected " + (*e.all_segment_signs_right ? "true" : "false") + ", got " +
                     std::to_string(r.segments_right) + "/" + std::to_string(r.segments) + " right, " +
                     std::to_string(r.segment_overflow) + " not recorded");
  }
  if (e.min_segments && r.segments < *e.min_segments) {
    failed.push_back(u + "min_segments: expected >= " + std::to_string(*e.min_segments) + ", got " +
                     std::to_string(r.segments));
  }
}

void add_closed_arch_summary(const ClosedArchExpect& e, const ClosedArchResult& r, nlohmann::ordered_json& summary) {
  using json = nlohmann::ordered_json;
  if (!r.enabled) return;
  json x;
  MOMENTA_JSON_MEMBERS_OR_NULL(x, r, t_stop_s);
  MOMENTA_JSON_MEMBERS(x, r, classification, speed_at_stop_rad_s);
  MOMENTA_JSON_MEMBERS(x, e, settle_s);
  MOMENTA_JSON_MEMBERS_OR_NULL(x, r, max_speed_after_stop_rad_s);
  MOMENTA_JSON_MEMBERS(x, r, final_speed_rad_s);
  MOMENTA_JSON_MEMBERS_OR_NULL(x, r, max_reference_travel_after_stop_rad);
  x["max_current_high_pass_over_threshold"] = r.max_high_pass_over_threshold;
  x["max_current_low_pass_over_threshold"] = r.max_low_pass_over_threshold;
  MOMENTA_JSON_MEMBERS(x, r, max_abs_current_A);
  if (r.unknown_sign) {
    json u;
    MOMENTA_JSON_MEMBERS_OR_NULL(u, r, t_contact_s);
    u["t_detect_s"] = text::or_null(r.unknown_sign_t_detect_s);
    u["delay_ms"] = r.unknown_sign_t_detect_s >= 0.0 && r.t_contact_s >= 0.0
                        ? json((r.unknown_sign_t_detect_s - r.t_contact_s) * 1e3)
                        : json(nullptr);
    u["isolated_body"] = r.unknown_sign_isolated_body;
    u["max_free_motion_ratio"] = r.unknown_sign_max_free_ratio;
    MOMENTA_JSON_MEMBERS(u, r, segments, segments_right, min_segment_confidence);
    u["segments_not_recorded"] = r.segment_overflow;
    x["unknown_sign"] = u;
  }
  summary["closed_architecture"] = x;
}

}  // namespace momenta::sil_runner
