// momenta-sil — closed architecture: expectation check and summary (closed_arch.h).
#include <momenta/sil_runner/closed_arch.h>

#include <nlohmann/json.hpp>

#include <cstdio>

namespace momenta::sil_runner {
namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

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
}

void add_closed_arch_summary(const ClosedArchExpect& e, const ClosedArchResult& r, nlohmann::ordered_json& summary) {
  using json = nlohmann::ordered_json;
  if (!r.enabled) return;
  auto or_null = [](double t) { return t >= 0.0 ? json(t) : json(nullptr); };
  json x;
  x["t_stop_s"] = or_null(r.t_stop_s);
  x["classification"] = r.classification;
  x["speed_at_stop_rad_s"] = r.speed_at_stop_rad_s;
  x["settle_s"] = e.settle_s;
  x["max_speed_after_stop_rad_s"] = or_null(r.max_speed_after_stop_rad_s);
  x["final_speed_rad_s"] = r.final_speed_rad_s;
  x["max_reference_travel_after_stop_rad"] = or_null(r.max_reference_travel_after_stop_rad);
  x["max_current_high_pass_over_threshold"] = r.max_high_pass_over_threshold;
  x["max_current_low_pass_over_threshold"] = r.max_low_pass_over_threshold;
  x["max_abs_current_A"] = r.max_abs_current_A;
  summary["closed_architecture"] = x;
}

}  // namespace momenta::sil_runner
