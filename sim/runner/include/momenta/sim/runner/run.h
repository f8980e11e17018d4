// momenta-sil — running a validated Scenario: the per-cycle loop, its results, and the
// check of the results against the scenario's "expect" block.
#pragma once

#include <momenta/sim/plant/body_regions.h>
#include <momenta/sim/runner/elastic_spec.h>
#include <momenta/sim/runner/scenario.h>

#include <cstdint>
#include <optional>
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
// for the episode window (5 / K_I + 0.1 s: the residual has decayed to < 1 % by then).
// Definitions: run.cpp header comment and tests/sil/SCENARIO_FORMAT.md "Per-event evidence".
struct ContactEvent {
  int contact_index = -1;          // into Scenario::contacts
  std::string true_link;           // body link the contact point moves with
  double t_contact_s = 0.0;        // first sample with force > 0
  double t_release_s = 0.0;        // force back to 0 (end of the run if never)
  bool detected = false;           // a detector flag inside the episode window
  double t_detect_s = -1.0;        // first such flag (-1: not detected)
  double delay_ms = -1.0;          // t_detect - t_contact of THIS event (-1: not detected)
  // Analytic minimum: the ideal residual (exact ZOH of r' = K_I (tau_ext - r) on the plant's
  // true tau_ext) first reaches a contact threshold, + (debounce_on - 1) samples.
  double t_min_detect_s = -1.0;    // -1: the ideal residual never reaches a threshold in the episode
  double min_delay_ms = -1.0;      // t_min_detect - t_contact (-1: as above)
  // Most distal joint with |tau_ext,j| >= its contact (isolation) threshold at a sample of the
  // isolation window that starts at t_min_detect ("none" when there is no analytic detection).
  std::string isolable_link = "none";
  // Isolation rule on the OR of the detector's contact masks over the isolation window that
  // starts at t_detect (the window: kIsolationWindow in run.cpp, one residual time constant).
  std::string isolated_link = "none";
  std::string isolated_link_at_detection = "none";  // the detection cycle alone (what ReactionManager latches)
  // Judged against the physically right answer: isolable_link, or true_link when nothing is
  // isolable. Both comparisons are reported.
  bool false_isolation = false;
  bool false_isolation_vs_true_link = false;      // detected, isolated_link != true_link
  bool false_isolation_vs_isolable_link = false;  // detected, isolable != none, isolated_link != isolable_link
  double peak_force_N = 0.0;
  // Contact point estimate (core detection/contact_point.h) on the isolated link from the
  // residual change since the sample before the contact (the tare removes the model-error
  // bias of a resting arm), taken at the last sample of the episode's peak force while
  // detected. contact_point_error_m: |estimate - true point| in the true body's frame, -1
  // when there is no estimate (outcome says why: not_detected, chain_too_short,
  // ill_conditioned, no_force, no_geometry, misses_geometry, other_link, invalid_input).
  double contact_point_error_m = -1.0;
  std::string contact_point_outcome = "not_detected";
  double contact_point_t_s = -1.0;
  // Human body region contacts (sim/plant body_regions.h): the region, its peak force and
  // pressure in the transient (first 0.5 s of the event) and quasi-static phases against the
  // ISO/TS 15066 Table A.2 limits. body_region empty: not a human contact, nothing judged.
  std::string body_region;
  double peak_pressure_N_per_cm2 = 0.0;
  sil::BodyRegionVerdict iso;
  // suite: intent classifier verdict and the strategy latched at the episode's detection
  std::string classification = "none";  // intentional, collision (none: not detected)
  std::string reaction = "none";
};

struct RunResult {
  // summary.json (tests/sil/SCENARIO_FORMAT.md "Outputs")
  bool detected = false;           // any true detection (a flag inside a contact episode)
  // The FIRST contact episode's own figures (-1 / "none" when there is no contact or the
  // first event was not detected); the other events are in `events`.
  double t_contact_s = -1.0;       // first contact force > 0 (-1: no contact)
  double t_detect_s = -1.0;        // the first event's detection (-1: it was not detected)
  double delay_ms = -1.0;          // the first event's delay
  double min_delay_ms = -1.0;      // the first event's analytic minimum delay
  std::string isolated_link = "none", true_link = "none", isolable_link = "none";
  // Over the detected events (-1 when none was detected)
  double worst_delay_ms = -1.0, median_delay_ms = -1.0;
  // max over the detected events that have a minimum of delay - min_delay (may be < 0:
  // noise or model error can bring a detection forward); empty when there is none
  std::optional<double> worst_delay_over_min_ms;
  double peak_contact_force_N = 0.0;
  std::string reaction = "none";   // strategy engaged (none when nothing was detected)
  Strategy reaction_strategy = Strategy::kNone;  // the same as the enum
  double t_reaction_s = -1.0;
  int false_positives = 0;         // detection onsets outside every contact episode
  int false_isolations = 0;               // events with false_isolation (vs the physical answer)
  int false_isolations_vs_true_link = 0;  // events with false_isolation_vs_true_link
  int detected_events = 0;
  std::vector<ContactEvent> events;
  double max_abs_residual_ratio = 0.0;  // max_j |r_j| / contact threshold_j over the run
  // Block maxima for threshold calibration (calibrate.h), over the counted time t >= detector.
  // ignore_before_s: per joint max |r_j| [Nm]; the same per scenario phase (index = Scenario::
  // phases); max |sigma| of the energy residual (0 when disabled); the counted control-cycle
  // time outside every contact episode (collision-free time of the false-positive rate).
  std::vector<double> max_abs_residual_Nm;
  std::vector<std::vector<double>> phase_max_abs_residual_Nm;
  double max_abs_sigma_W = 0.0;
  double collision_free_s = 0.0;
  std::uint32_t fault_word = 0;    // core fault bits seen (faults.h)
  long long rejected_updates = 0;  // core updates that returned a status other than kOk
  // sensors.through_can (can_path.h): drive frames sent + decoded, samples the codec refused
  // (also counted in rejected_updates) and the first refusal's reason
  long long can_frames = 0;
  long long can_rejected_samples = 0;
  std::string can_first_rejection;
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
  MethodsResult methods;            // methods.h
  ReactionChecksResult reaction_checks;  // reaction_checks.h
  PhaseThresholdResult phase_thresholds;  // phase_thresholds.h
  VsaResult vsa;                    // vsa.h: stiffness estimate, friction compensation
  // expectation check
  bool passed = false;
  std::vector<std::string> failed_expectations;  // "key: expected ..., got ..."
  // Why the simulation itself is invalid whatever the expectations say (passed = false):
  // "plant diverged: ..." when the plant's state became non-finite. Empty otherwise.
  std::string failure_reason;
  // expect.events[i] with known_miss: the seed's expectation the code does not meet, each
  // "events[i]: known miss (reason): key: expected ..., got ..." (not failures)
  std::vector<std::string> known_misses;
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
