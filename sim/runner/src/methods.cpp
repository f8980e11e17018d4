// momenta-sil — the "methods" block: expectation check and summary (methods.h).
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/methods.h>
#include <momenta/sim/runner/text_format.h>

#include <nlohmann/json.hpp>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

// Whether detector i ran: the four baselines with methods.baselines, the combinations with
// methods.combinations.
bool ran(const MethodsResult& r, int i) {
  if (r.baseline_results.size() != static_cast<std::size_t>(kBaselineCount)) return false;
  return i < kIndustrialBaselineCount ? r.baselines : r.combinations;
}

}  // namespace

const char* baseline_name(Baseline b) {
  switch (b) {
    case Baseline::kTorqueVariation: return "torque_variation";
    case Baseline::kNominalTorque: return "nominal_torque";
    case Baseline::kModelTorque: return "model_torque";
    case Baseline::kParallelSimulation: return "parallel_simulation";
    case Baseline::kEnergyOnly: return "energy_only";
    case Baseline::kEither: return "either";
    case Baseline::kBoth: return "both";
  }
  return "?";
}

void evaluate_methods_expectations(const MethodsExpect& e, const MethodsResult& r, std::vector<std::string>& all_failed,
                                   std::vector<std::string>& known_misses) {
  std::vector<std::string>& failed = all_failed;
  if (e.max_contact_force_error_N || e.min_contact_force_estimates) {
    int estimates = 0;
    for (const ContactForceEstimate& c : r.contact_forces) {
      if (c.error_N < 0.0) continue;
      ++estimates;
      if (e.max_contact_force_error_N && c.error_N > *e.max_contact_force_error_N) {
        failed.push_back("methods.max_contact_force_error_N: contact " + std::to_string(c.contact_index) + " (" + c.link +
                         ", |F| " + fmt(c.force_N) + " N at t = " + fmt(c.t_s) + " s): expected <= " +
                         fmt(*e.max_contact_force_error_N) + " N, got " + fmt(c.error_N) + " N (sigma_min " +
                         fmt(c.singular_min_m) + " m)");
      }
    }
    const int need = e.min_contact_force_estimates ? *e.min_contact_force_estimates : 1;
    if (estimates < need) {
      failed.push_back("methods.min_contact_force_estimates: expected >= " + std::to_string(need) + ", got " +
                       std::to_string(estimates) + " (an estimate needs a scripted contact with force on a link and "
                       "the momentum residual)");
    }
  }
  if (e.observer_within_theorem1_time || e.observer_max_error_after_rad_s || e.observer_final_gain_meets_theorem1) {
    const ObserverTheorem1Result& o = r.observer;
    const std::string figures = " (|e0| " + fmt(o.e0_rad_s) + " rad/s, k " + fmt(o.final_gain_per_s) + "/s, k0_min " +
                                fmt(o.k0_min) + "/s, rho " + fmt(o.rho_per_s) + "/s, converged at " +
                                fmt(o.t_converged_s) + " s, theorem " + fmt(o.t_predicted_s) + " s)";
    if (!o.enabled) {
      failed.push_back("methods.observer: the Theorem 1 run did not happen");
    } else {
      if (e.observer_within_theorem1_time) {
        const bool within = o.t_converged_s >= 0.0 && o.t_predicted_s >= 0.0 && o.t_converged_s <= o.t_predicted_s;
        if (within != *e.observer_within_theorem1_time) {
          failed.push_back(std::string("methods.observer.within_theorem1_time: expected ") +
                           (*e.observer_within_theorem1_time ? "true" : "false") + ", got " + (within ? "true" : "false") +
                           figures);
        }
      }
      if (e.observer_final_gain_meets_theorem1) {
        const bool meets = o.final_gain_per_s >= o.k0_min;
        if (meets != *e.observer_final_gain_meets_theorem1) {
          failed.push_back(std::string("methods.observer.final_gain_meets_theorem1: expected ") +
                           (*e.observer_final_gain_meets_theorem1 ? "true" : "false") + ", got " + (meets ? "true" : "false") +
                           " (" + std::to_string(o.switches) + " switches)" + figures);
        }
      }
      if (e.observer_max_error_after_rad_s &&
          (o.t_converged_s < 0.0 || o.max_error_after_rad_s > *e.observer_max_error_after_rad_s)) {
        failed.push_back("methods.observer.max_error_after_rad_s: expected <= " + fmt(*e.observer_max_error_after_rad_s) +
                         " rad/s after convergence, got " + (o.t_converged_s < 0.0 ? std::string("no convergence")
                                                                                    : fmt(o.max_error_after_rad_s)) +
                         figures);
      }
    }
  }
  for (int i = 0; i < kBaselineCount; ++i) {
    const MethodsExpect::Detector& x = e.detectors[static_cast<std::size_t>(i)];
    const std::string key = std::string("methods.detectors.") + baseline_name(static_cast<Baseline>(i));
    if (!x.worse_than_momentum && !x.max_false_positives && !x.min_false_positives && !x.min_detected_events &&
        !x.max_detected_events) {
      continue;
    }
    if (!ran(r, i)) {
      failed.push_back(key + ": that detector did not run");
      continue;
    }
    const BaselineResult& b = r.baseline_results[static_cast<std::size_t>(i)];
    std::vector<std::string> own;
    std::vector<std::string>& failed = x.known_miss ? own : all_failed;
    const std::string counts = " (false positives " + std::to_string(b.false_positives) + " vs " +
                               std::to_string(r.momentum_false_positives) + ", detected " +
                               std::to_string(b.detected_events) + " vs " + std::to_string(r.momentum_detected_events) +
                               ", mean delay " + fmt(b.mean_delay_ms) + " vs " + fmt(r.momentum_mean_delay_ms) +
                               " ms: this detector vs the momentum residual)";
    if (x.worse_than_momentum) {
      const bool more_fp = b.false_positives > r.momentum_false_positives;
      const bool fewer = b.detected_events < r.momentum_detected_events;
      const bool later = b.detected_events > 0 && r.momentum_mean_delay_ms >= 0.0 && b.mean_delay_ms > r.momentum_mean_delay_ms;
      const bool worse = more_fp || fewer || later;
      if (worse != *x.worse_than_momentum) {
        failed.push_back(key + ".worse_than_momentum: expected " + (*x.worse_than_momentum ? "true" : "false") +
                         ", got " + (worse ? "true" : "false") + counts);
      }
    }
    if (x.max_false_positives && b.false_positives > *x.max_false_positives) {
      failed.push_back(key + ".max_false_positives: expected <= " + std::to_string(*x.max_false_positives) + ", got " +
                       std::to_string(b.false_positives) + counts);
    }
    if (x.min_false_positives && b.false_positives < *x.min_false_positives) {
      failed.push_back(key + ".min_false_positives: expected >= " + std::to_string(*x.min_false_positives) + ", got " +
                       std::to_string(b.false_positives) + counts);
    }
    if (x.min_detected_events && b.detected_events < *x.min_detected_events) {
      failed.push_back(key + ".min_detected_events: expected >= " + std::to_string(*x.min_detected_events) + ", got " +
                       std::to_string(b.detected_events) + counts);
    }
    if (x.max_detected_events && b.detected_events > *x.max_detected_events) {
      failed.push_back(key + ".max_detected_events: expected <= " + std::to_string(*x.max_detected_events) + ", got " +
                       std::to_string(b.detected_events) + counts);
    }
    for (const std::string& m : own) known_misses.push_back(key + ": known miss (" + *x.known_miss + "): " + m);
  }
}

void add_methods_summary(const MethodsResult& r, nlohmann::ordered_json& summary) {
  using json = nlohmann::ordered_json;
  if (!r.contact_force && !r.baselines && !r.combinations && !r.observer.enabled) return;
  json x = json::object();
  if (r.observer.enabled) {
    const ObserverTheorem1Result& o = r.observer;
    json e;
    MOMENTA_JSON_MEMBERS(e, o, switching, poses, c0, lambda_min, lambda_max, v_max_rad_s, eta);
    e["k0_min_per_s"] = o.k0_min;
    e["k0_used_per_s"] = o.k0_used;
    MOMENTA_JSON_MEMBERS(e, o, speed_bound_rad_s, final_gain_per_s, switches, e0_rad_s, rho_per_s);
    MOMENTA_JSON_MEMBERS_OR_NULL(e, o, t_predicted_s, t_converged_s);
    MOMENTA_JSON_MEMBERS(e, o, max_error_after_rad_s);
    x["observer"] = e;
  }
  if (r.contact_force) {
    json a = json::array();
    for (const ContactForceEstimate& c : r.contact_forces) {
      json e;
      MOMENTA_JSON_MEMBERS(e, c, contact_index, link, outcome);
      MOMENTA_JSON_MEMBERS_OR_NULL(e, c, t_s);
      MOMENTA_JSON_MEMBERS(e, c, applied_N, estimated_N, force_N);
      MOMENTA_JSON_MEMBERS_OR_NULL(e, c, error_N);
      MOMENTA_JSON_MEMBERS(e, c, singular_min_m, condition_number, fit_error_Nm);
      a.push_back(e);
    }
    x["contact_force"] = a;
  }
  if (r.baselines || r.combinations) {
    json b = json::object();
    json m;
    m["detected_events"] = r.momentum_detected_events;
    m["false_positives"] = r.momentum_false_positives;
    m["mean_delay_ms"] = text::or_null(r.momentum_mean_delay_ms);
    b["momentum_residual"] = m;
    for (int i = 0; i < static_cast<int>(r.baseline_results.size()); ++i) {
      if (!ran(r, i)) continue;
      const BaselineResult& d = r.baseline_results[static_cast<std::size_t>(i)];
      json e;
      MOMENTA_JSON_MEMBERS(e, d, detected_events, false_positives);
      MOMENTA_JSON_MEMBERS_OR_NULL(e, d, mean_delay_ms);
      json delays = json::array();
      for (double v : d.delays_ms) delays.push_back(text::or_null(v));
      e["delays_ms"] = delays;
      e["peak_signal_over_threshold"] = d.max_abs_signal;
      b[d.name] = e;
    }
    x["detectors"] = b;
  }
  summary["methods"] = x;
}

}  // namespace momenta::sil_runner
