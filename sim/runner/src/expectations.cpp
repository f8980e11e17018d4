// momenta-sil — the check of a run's results against the scenario's "expect" block
// (tests/sil/SCENARIO_FORMAT.md "Expectations", "Per-event expectations"); the extensions'
// keys are checked by their own files (suite.cpp, elastic.cpp, energy_phases.cpp,
// closed_arch.cpp, payload_id.cpp).
#include <momenta/sim/runner/closed_arch.h>
#include <momenta/sim/runner/elastic.h>
#include <momenta/sim/runner/energy_phases.h>
#include <momenta/sim/runner/payload_id.h>
#include <momenta/sim/runner/phase_thresholds.h>
#include <momenta/sim/runner/reaction_checks.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/text_format.h>
#include <momenta/sim/runner/vsa.h>

#include <cstdio>
#include <string>
#include <vector>

namespace momenta::sil_runner {
namespace {

using text::fmt;  // text_format.h

// expect.events (SCENARIO_FORMAT.md "Per-event expectations"). Two kinds of failure per
// event: `physics` (the expectation contradicts the analytic figures: it can never be right,
// known_miss or not) and `code` (the run did not meet it; with known_miss these become
// known misses, and a known miss that no longer misses is a failure).
void evaluate_event_expectations(const std::vector<EventExpect>& expected, RunResult& out, std::vector<std::string>& f) {
  if (expected.empty()) return;
  if (expected.size() != out.events.size()) {
    f.push_back("events: expected " + std::to_string(expected.size()) + " contact events, got " +
                std::to_string(out.events.size()));
  }
  for (std::size_t i = 0; i < expected.size() && i < out.events.size(); ++i) {
    const EventExpect& x = expected[i];
    const ContactEvent& ev = out.events[i];
    const std::string at = "events[" + std::to_string(i) + "].";
    const std::string links =
        " (isolated " + ev.isolated_link + ", isolable " + ev.isolable_link + ", true " + ev.true_link + ")";
    std::vector<std::string> physics, code;
    if (x.detected) {
      if (*x.detected && ev.min_delay_ms < 0.0) {
        physics.push_back(at + "detected: expected true, which is physically impossible: the ideal residual of the true "
                               "tau_ext never reaches a contact threshold in this episode");
      } else if (*x.detected != ev.detected) {
        code.push_back(at + "detected: expected " + (*x.detected ? "true" : "false") + ", got " +
                       (ev.detected ? "true (delay " + fmt(ev.delay_ms) + " ms)" : "false"));
      }
    }
    if (x.isolated_link) {
      const std::string& want = *x.isolated_link;
      if (want == "isolable") {
        if (ev.isolable_link == "none") {
          physics.push_back(at + "isolated_link: expected the isolable link, but none is isolable (no analytic detection)");
        } else if (ev.isolated_link != ev.isolable_link) {
          code.push_back(at + "isolated_link: expected the isolable link " + ev.isolable_link + ", got " + ev.isolated_link + links);
        }
      } else if (want != "none") {
        const std::string name = want == "true_link" ? ev.true_link : want;
        if (ev.isolable_link != name) {
          physics.push_back(at + "isolated_link: expected " + name + ", which is not physically isolable here: the isolable "
                                 "link is " + ev.isolable_link + links);
        } else if (ev.isolated_link != name) {
          code.push_back(at + "isolated_link: expected " + name + ", got " + ev.isolated_link + links);
        }
      } else if (ev.isolated_link != "none") {
        code.push_back(at + "isolated_link: expected none, got " + ev.isolated_link + links);
      }
    }
    if (x.false_isolation && *x.false_isolation != ev.false_isolation) {
      code.push_back(at + "false_isolation: expected " + (*x.false_isolation ? "true" : "false") + ", got " +
                     (ev.false_isolation ? "true" : "false") + links);
    }
    if (x.max_delay_ms) {
      if (ev.min_delay_ms > *x.max_delay_ms) {
        physics.push_back(at + "max_delay_ms: expected <= " + fmt(*x.max_delay_ms) + " ms, below the analytic minimum delay " +
                          fmt(ev.min_delay_ms) + " ms: physically impossible");
      } else if (!ev.detected) {
        code.push_back(at + "max_delay_ms: expected a detection within " + fmt(*x.max_delay_ms) + " ms, nothing detected");
      } else if (ev.delay_ms > *x.max_delay_ms) {
        code.push_back(at + "max_delay_ms: expected <= " + fmt(*x.max_delay_ms) + " ms, got " + fmt(ev.delay_ms) + " ms");
      }
    }
    if (x.max_delay_over_min_ms) {
      if (ev.min_delay_ms < 0.0) {
        physics.push_back(at + "max_delay_over_min_ms: no analytic minimum delay (the ideal residual never reaches a threshold)");
      } else if (!ev.detected) {
        code.push_back(at + "max_delay_over_min_ms: expected a detection within " + fmt(*x.max_delay_over_min_ms) +
                       " ms of the minimum " + fmt(ev.min_delay_ms) + " ms, nothing detected");
      } else if (ev.delay_ms - ev.min_delay_ms > *x.max_delay_over_min_ms) {
        code.push_back(at + "max_delay_over_min_ms: expected <= " + fmt(*x.max_delay_over_min_ms) + " ms, got " +
                       fmt(ev.delay_ms - ev.min_delay_ms) + " ms (delay " + fmt(ev.delay_ms) + " ms, minimum " +
                       fmt(ev.min_delay_ms) + " ms)");
      }
    }
    if (x.max_contact_point_error_m) {
      if (ev.contact_point_error_m < 0.0) {
        // too few joints up to the link, or a link without geometry: no code can estimate it
        const bool impossible = ev.contact_point_outcome == "chain_too_short" || ev.contact_point_outcome == "no_geometry";
        (impossible ? physics : code)
            .push_back(at + "max_contact_point_error_m: expected a contact point estimate, got none (" +
                       ev.contact_point_outcome + ")");
      } else if (ev.contact_point_error_m > *x.max_contact_point_error_m) {
        code.push_back(at + "max_contact_point_error_m: expected <= " + fmt(1e3 * *x.max_contact_point_error_m) +
                       " mm, got " + fmt(1e3 * ev.contact_point_error_m) + " mm");
      }
    }
    if (x.within_iso_limits) {
      if (ev.body_region.empty()) {
        physics.push_back(at + "within_iso_limits: the contact is not a human body region (type human)");
      } else if (*x.within_iso_limits != ev.iso.within_limits) {
        const sil::BodyRegionVerdict& v = ev.iso;
        code.push_back(at + "within_iso_limits: expected " + (*x.within_iso_limits ? "true" : "false") + ", got " +
                       (v.within_limits ? "true" : "false") + " (" + ev.body_region + ": transient " +
                       fmt(v.peak_force_transient_N) + " N / limit " + fmt(v.limit_force_transient_N) + " N, " +
                       fmt(v.peak_pressure_transient_N_per_cm2) + " / " + fmt(v.limit_pressure_transient_N_per_cm2) +
                       " N/cm^2; quasi-static " + fmt(v.peak_force_quasi_static_N) + " N / " +
                       fmt(v.limit_force_quasi_static_N) + " N, " + fmt(v.peak_pressure_quasi_static_N_per_cm2) + " / " +
                       fmt(v.limit_pressure_quasi_static_N_per_cm2) + " N/cm^2)");
      }
    }
    f.insert(f.end(), physics.begin(), physics.end());
    if (x.known_miss.empty()) {
      f.insert(f.end(), code.begin(), code.end());
    } else if (code.empty() && physics.empty()) {
      f.push_back(at + "known_miss: every expectation of the event held, so it is no longer a miss: remove known_miss ('" +
                  x.known_miss + "')");
    } else {
      for (const std::string& c : code) out.known_misses.push_back("known miss (" + x.known_miss + "): " + c);
    }
  }
}

}  // namespace

void evaluate_expectations(const Scenario& s, RunResult& out) {
  const ExpectSpec& e = s.expect;
  std::vector<std::string>& f = out.failed_expectations;
  f.clear();
  out.known_misses.clear();
  if (e.detected && *e.detected != out.detected) {
    f.push_back(std::string("detected: expected ") + (*e.detected ? "true" : "false") + ", got " +
                (out.detected ? "true" : "false"));
  }
  if (e.isolated_link) {
    // the first event's isolation; a named link must also be the physically isolable one
    if (*e.isolated_link != "none" && out.isolable_link != "none" && out.isolable_link != *e.isolated_link) {
      f.push_back("isolated_link: expected " + *e.isolated_link + ", which is not physically isolable for the first event: " +
                  "the isolable link is " + out.isolable_link + " (true link " + out.true_link + ")");
    } else if (*e.isolated_link != out.isolated_link) {
      f.push_back("isolated_link: expected " + *e.isolated_link + ", got " + out.isolated_link + " (true link " +
                  out.true_link + ", isolable link " + out.isolable_link + ")");
    }
  }
  if (e.max_delay_ms) {
    if (!out.detected) {
      f.push_back("max_delay_ms: expected a detection within " + fmt(*e.max_delay_ms) + " ms, nothing detected");
    } else if (out.worst_delay_ms > *e.max_delay_ms) {
      f.push_back("max_delay_ms: expected <= " + fmt(*e.max_delay_ms) + " ms, got " + fmt(out.worst_delay_ms) +
                  " ms (worst of " + std::to_string(out.detected_events) + " detected events)");
    }
  }
  evaluate_event_expectations(e.events, out, f);
  if (e.max_false_positives && out.false_positives > *e.max_false_positives) {
    f.push_back("max_false_positives: expected <= " + std::to_string(*e.max_false_positives) + ", got " +
                std::to_string(out.false_positives));
  }
  if (e.max_false_isolations && out.false_isolations > *e.max_false_isolations) {
    f.push_back("max_false_isolations: expected <= " + std::to_string(*e.max_false_isolations) + ", got " +
                std::to_string(out.false_isolations));
  }
  if (e.min_false_isolations && out.false_isolations < *e.min_false_isolations) {
    f.push_back("min_false_isolations: expected >= " + std::to_string(*e.min_false_isolations) + ", got " +
                std::to_string(out.false_isolations));
  }
  if (e.min_detected_events && out.detected_events < *e.min_detected_events) {
    f.push_back("min_detected_events: expected >= " + std::to_string(*e.min_detected_events) + ", got " +
                std::to_string(out.detected_events) + " of " + std::to_string(out.events.size()));
  }
  if (e.min_peak_contact_force_N && out.peak_contact_force_N < *e.min_peak_contact_force_N) {
    f.push_back("min_peak_contact_force_N: expected >= " + fmt(*e.min_peak_contact_force_N) + " N, got " +
                fmt(out.peak_contact_force_N) + " N");
  }
  if (e.max_peak_contact_force_N && out.peak_contact_force_N > *e.max_peak_contact_force_N) {
    f.push_back("max_peak_contact_force_N: expected <= " + fmt(*e.max_peak_contact_force_N) + " N, got " +
                fmt(out.peak_contact_force_N) + " N");
  }
  if (e.reaction && *e.reaction != out.reaction) {
    f.push_back("reaction: expected " + *e.reaction + ", got " + out.reaction);
  }
  evaluate_suite_expectations(s, out, f);  // suite.cpp: per-event, sequences, task error
  elastic::evaluate(s, out, f);            // elastic.cpp: head acceleration, joint velocity, versus
  vsa::evaluate(s, out, f);                // vsa.cpp: stiffness estimate, compensation versus runs
  if (out.can_rejected_samples > 0) {
    f.push_back("sensors.through_can: " + out.can_first_rejection + "; " + std::to_string(out.can_rejected_samples) +
                " samples refused by the CAN codec");
  }
  if (out.rejected_updates > 0) {
    f.push_back("core updates rejected: " + std::to_string(out.rejected_updates) + " (fault word 0x" + [&] {
      char b[16];
      std::snprintf(b, sizeof b, "%x", out.fault_word);
      return std::string(b);
    }() + ")");
  }
  evaluate_phase_expectations(e.phases, out.phases, f);              // energy_phases.h
  evaluate_closed_arch_expectations(e.closed_arch, out.closed_arch, f);  // closed_arch.h
  evaluate_payload_expectations(e.payload, out.payload, f);           // payload_id.h
  evaluate_methods_expectations(e.methods, out.methods, f, out.known_misses);  // methods.h
  evaluate_reaction_checks(e.reaction_checks, out.reaction_checks, f);  // reaction_checks.h
  evaluate_phase_thresholds(e.phase_thresholds, out.phase_thresholds, s.detector.accelerating.enabled, f);
  out.passed = f.empty();
}


}  // namespace momenta::sil_runner
