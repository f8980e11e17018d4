// momenta-sil — running a validated Scenario: the per-cycle loop, its results, and the
// check of the results against the scenario's "expect" block.
#pragma once

#include <momenta/sil_runner/elastic_spec.h>
#include <momenta/sil_runner/scenario.h>

#include <cstdint>
#include <string>
#include <vector>

namespace momenta::sil_runner {

// Receives the trace: the column names once, then one row per traced control cycle.
class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void columns(const std::vector<std::string>& names) = 0;
  virtual void row(const std::vector<double>& values) = 0;
};

// One contact episode: from the first sample with force > 0 until the force has been zero
// for the isolation window (5 / K_I + 0.1 s: the residual has decayed to < 1 % by then).
struct ContactEvent {
  int contact_index = -1;          // into Scenario::contacts
  std::string true_link;           // body link the contact point moves with
  double t_contact_s = 0.0;        // first force > 0
  double t_release_s = 0.0;        // force back to 0 (end of the run if never)
  bool detected = false;           // a detector flag inside the episode window
  double t_detect_s = -1.0;
  double delay_ms = -1.0;          // t_detect - t_contact
  std::string isolated_link;       // isolation on the joints significant in the window ("none")
  bool false_isolation = false;    // detected, isolated on another link than true_link
  double peak_force_N = 0.0;
  // suite: intent classifier verdict and the strategy latched at the episode's detection
  std::string classification = "none";  // intentional, collision (none: not detected)
  std::string reaction = "none";
};

struct RunResult {
  // summary.json (tests/sil/SCENARIO_FORMAT.md "Outputs")
  bool detected = false;           // any true detection (a flag inside a contact episode)
  double t_contact_s = -1.0;       // first contact force > 0 (-1: no contact)
  double t_detect_s = -1.0;        // first detector flag at or after t_contact (-1: none)
  double delay_ms = -1.0;          // t_detect_s - t_contact_s
  std::string isolated_link = "none", true_link = "none";  // of the first contact episode
  double peak_contact_force_N = 0.0;
  std::string reaction = "none";   // strategy engaged (none when nothing was detected)
  double t_reaction_s = -1.0;
  int false_positives = 0;         // detection onsets outside every contact episode
  int false_isolations = 0;
  int detected_events = 0;
  std::vector<ContactEvent> events;
  double max_abs_residual_ratio = 0.0;  // max_j |r_j| / contact threshold_j over the run
  std::uint32_t fault_word = 0;    // core fault bits seen (faults.h)
  long long rejected_updates = 0;  // core updates that returned a status other than kOk
  long long cycles = 0;
  double wall_time_s = 0.0;
  ElasticMetrics elastic;          // elastic-joint numbers (elastic_spec.h)
  ElasticVersus versus;            // the expect.elastic.versus run, when asked for
  // suite: reaction records (suite_control.h ReactionPath)
  std::vector<std::string> strategy_sequence;    // strategies latched, in order
  std::vector<std::string> supervisor_sequence;  // task preservation idle/relax/abort, in order
  double max_task_error_m = -1.0;                // max ‖p_d − p‖ while a reaction is active (-1: none)
  double guided_displacement_m = 0.0;            // tip travel along the push while in collaboration
  std::vector<PhaseResult> phases;  // per scenario phase (energy_phases.h)
  ClosedArchResult closed_arch;     // closed_arch.h
  PayloadResult payload;            // payload_id.h
  // expectation check
  bool passed = false;
  std::vector<std::string> failed_expectations;  // "key: expected ..., got ..."
  // Why the simulation itself is invalid whatever the expectations say (passed = false):
  // "plant diverged: ..." when the plant's state became non-finite. Empty otherwise.
  std::string failure_reason;
};

// Runs `s` (already validated by load_scenario) on its robot. Returns false with `error`
// when the run could not be carried out (a core component rejected its parameters);
// otherwise fills `out` (expectations evaluated) and streams the trace to `trace` if given.
bool run_scenario(const Scenario& s, TraceSink* trace, RunResult& out, std::string& error);

// Compares `out` with s.expect; sets out.passed and out.failed_expectations.
void evaluate_expectations(const Scenario& s, RunResult& out);
// The suite's expectation keys (event_classifications, event_reactions, strategy_sequence,
// supervisor_sequence, max/min_task_error_m, min_guided_displacement_m); appends failures.
void evaluate_suite_expectations(const Scenario& s, const RunResult& out, std::vector<std::string>& failed);

}  // namespace momenta::sil_runner
