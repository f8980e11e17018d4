// momenta-sil runner library (sim/runner): loader, expectation check, outputs and one
// physics identity of the whole loop.
//   - every shipped scenario loads (the suite's files are valid against the format);
//   - a file with several problems reports all of them, each "FILE: key.path: reason";
//   - evaluate_expectations names each failed expectation with expected and actual values;
//   - detection delay on a step contact = the residual's first-order dynamics,
//     t_d = -ln(1 - gamma/tau_K)/K_I (SPEC "What good means"), within one sample, with
//     tau_K = J_K^T F computed here independently from the generated Jacobian;
//   - the trace has the documented columns and honours trace_decimation;
//   - an abandoned output stage leaves nothing behind; a committed one has every file.
#include <momenta/faults.h>
#include <momenta/robots/planar2r.h>
#include <momenta/sim/runner/member_lists.h>
#include <momenta/sim/runner/outputs.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>

#include <Eigen/Dense>

#include <cfenv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <unistd.h>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

namespace {

namespace fs = std::filesystem;
using namespace momenta::sil_runner;

// Function-local statics of the library allocate on first use: do it before the leak
// checker starts watching the first test.
const bool kWarm = [] {
  (void)known_robots();
  return true;
}();

class MemorySink : public TraceSink {
 public:
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  void columns(const std::vector<std::string>& n) override { names = n; }
  void row(const std::vector<double>& v) override { rows.push_back(v); }
};

std::string read(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines) {
    if (l.find(text) != std::string::npos) return true;
  }
  return false;
}

int column(const MemorySink& sink, const std::string& name) {
  for (std::size_t i = 0; i < sink.names.size(); ++i) {
    if (sink.names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

TEST_GROUP(SilLoader){};

TEST(SilLoader, EveryShippedScenarioLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(MOMENTA_SIL_SCENARIO_DIR)) {
    if (entry.path().extension() != ".json") continue;
    Scenario s;
    std::vector<std::string> errors;
    const bool ok = load_scenario(entry.path().string(), s, errors);
    CHECK_TEXT(ok, (entry.path().string() + ": " + (errors.empty() ? "" : errors.front())).c_str());
    ++count;
  }
  CHECK(count >= 4);
}

TEST(SilLoader, ReportsEveryProblemWithFileKeyAndReason) {
  const std::string text = R"({
    // comments are allowed
    "name": "two problems", "robot": "planar2r", "duration_s": 1.0,
    "trajectory": {"type": "hold", "q": [0.1, 0.2], "speed": 3},
    "controller": {"type": "pd_gravity", "kp": -1.0, "kd": 1.0},
    "detector": {"contact_Nm": 1.0, "collision_Nm": 2.0},
    "expect": {}
  })";
  Scenario s;
  std::vector<std::string> errors;
  CHECK_FALSE(parse_scenario(text, "mem.json", s, errors));
  LONGS_EQUAL(2, errors.size());
  CHECK(contains(errors, "mem.json: trajectory.speed: unknown key"));
  CHECK(contains(errors, "mem.json: controller.kp: must be in (0, 1e+07], got -1"));
}

TEST(SilLoader, ForcePointIsInTheLinkFrameAndThresholdsFromRatedTorque) {
  const std::string text = R"({
    "name": "x", "robot": "planar2r", "duration_s": 1.0,
    "trajectory": {"type": "hold", "q": [0.1, 0.2]},
    "controller": {"type": "pd_gravity", "kp": 10, "kd": 1},
    "contacts": [{"type": "force", "link": "tip", "point": [0.1, 0, 0], "direction_mode": "loading",
                  "sign": -1, "profile": {"shape": "ramp", "t0_s": 0.2, "rise_s": 0.1, "peak_N": 3}}],
    "detector": {"contact_fraction_of_rated": 0.05, "collision_fraction_of_rated": 0.1},
    "expect": {"isolated_link": "link2"}
  })";
  Scenario s;
  std::vector<std::string> errors;
  CHECK_TEXT(parse_scenario(text, "mem.json", s, errors), errors.empty() ? "" : errors.front().c_str());
  LONGS_EQUAL(1, s.contacts[0].body);  // "tip" moves with body 1 (link2)
  DOUBLES_EQUAL(0.05 * momenta::robots::planar2r::kEffortLimit[0], s.detector.contact_Nm[0], 1e-12);
  DOUBLES_EQUAL(0.10 * momenta::robots::planar2r::kEffortLimit[1], s.detector.collision_Nm[1], 1e-12);
}

TEST_GROUP(SilExpectations){};

TEST(SilExpectations, EachFailedExpectationIsNamedWithExpectedAndActual) {
  // on the heap: GCC 12 at -O1 reports a false maybe-uninitialized for an optional<string>
  // member of a large local Scenario being assigned
  auto owned = std::make_unique<Scenario>();
  Scenario& s = *owned;
  s.expect.detected = true;
  s.expect.isolated_link = "link2";
  s.expect.max_delay_ms = 20.0;
  s.expect.max_false_positives = 0;
  s.expect.min_peak_contact_force_N = 5.0;
  RunResult r;
  r.detected = true;
  r.isolated_link = "link1";
  r.true_link = "link2";
  r.delay_ms = 35.0;
  r.worst_delay_ms = 35.0;  // max_delay_ms bounds every detected event's delay
  r.detected_events = 1;
  r.false_positives = 2;
  r.peak_contact_force_N = 4.0;
  evaluate_expectations(s, r);
  CHECK_FALSE(r.passed);
  LONGS_EQUAL(4, r.failed_expectations.size());
  CHECK(contains(r.failed_expectations, "isolated_link: expected link2, got link1"));
  CHECK(contains(r.failed_expectations, "max_delay_ms: expected <= 20 ms, got 35 ms"));
  CHECK(contains(r.failed_expectations, "max_false_positives: expected <= 0, got 2"));
  CHECK(contains(r.failed_expectations, "min_peak_contact_force_N: expected >= 5 N, got 4 N"));
  r.isolated_link = "link2";
  r.delay_ms = 20.0;
  r.worst_delay_ms = 20.0;
  r.false_positives = 0;
  r.peak_contact_force_N = 5.0;
  evaluate_expectations(s, r);
  CHECK(r.passed);  // the bounds are inclusive
}

TEST_GROUP(SilRun){};

// Step response of the residual to tau_K, as a fraction of tau_K, at time t after the step.
// Seed: with the true velocity r_j(s)/tau_K,j(s) = K_I/(s + K_I). Fed by the reduced-order
// observer (k0), whose error obeys M e' = -k0 M e + tau_K near rest, the residual sees
// k0 M e instead of tau_K: a cascade K_I k0 / ((s + K_I)(s + k0)).
double step_response(double t, double K_I, double k0) {
  if (k0 <= 0.0) return 1.0 - std::exp(-K_I * t);
  return 1.0 - (k0 * std::exp(-K_I * t) - K_I * std::exp(-k0 * t)) / (k0 - K_I);
}

// Detection time of the first joint whose response reaches its threshold (bisection on the
// monotone step response). Ideal sensors, exact model, stiff hold: the arm barely moves, so
// tau_K stays J_K^T F at the hold pose, computed here from the generated point Jacobian.
double predicted_delay_s(const Scenario& s, double k0) {
  using Robot = momenta::robots::planar2r;
  Robot::Vector<double> q;
  q << s.trajectory.q0[0], s.trajectory.q0[1];
  Robot::Jacobian<double> J;
  const Eigen::Vector3d point(s.contacts[0].point_in_link[0], s.contacts[0].point_in_link[1], s.contacts[0].point_in_link[2]);
  Robot::point_jacobian(s.contacts[0].body, point, q, J);
  const Eigen::Vector3d F = s.contacts[0].profile.peak_N * Eigen::Vector3d(s.contacts[0].direction.data());
  const Robot::Vector<double> tau_K = J.topRows<3>().transpose() * F;
  double best = 1e9;
  for (int j = 0; j < Robot::kDof; ++j) {
    const double ratio = s.detector.contact_Nm[static_cast<std::size_t>(j)] / std::fabs(tau_K(j));
    if (!(ratio < 1.0)) continue;
    double lo = 0.0, hi = 10.0;
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (step_response(mid, s.detector.residual_gain_per_s, k0) < ratio ? lo : hi) = mid;
    }
    best = std::fmin(best, hi);
  }
  return best;
}

void check_delay(Scenario& s, double k0) {
  RunResult r;
  std::string error;
  CHECK_TEXT(run_scenario(s, nullptr, r, error), error.c_str());
  const double t_d = predicted_delay_s(s, k0);
  CHECK(t_d > 2.0 * s.control_dt_s && t_d < 0.5);
  CHECK(r.detected);
  // Detection is checked at the samples: the first sample at or after t_d, one more for the
  // step falling inside a sample interval (and ND's half-sample lag).
  CHECK_TEXT(r.delay_ms >= 1e3 * t_d - 1e-6, ("delay " + std::to_string(r.delay_ms) + " ms, t_d " + std::to_string(1e3 * t_d)).c_str());
  CHECK_TEXT(r.delay_ms <= 1e3 * (t_d + 2.0 * s.control_dt_s) + 1e-6,
             ("delay " + std::to_string(r.delay_ms) + " ms, t_d " + std::to_string(1e3 * t_d)).c_str());
  STRCMP_EQUAL("link2", r.isolated_link.c_str());
  STRCMP_EQUAL("link2", r.true_link.c_str());
  LONGS_EQUAL(0, r.false_positives);
}

TEST(SilRun, DetectionDelayWithNumericalDifferentiationIsTheFirstOrderResidualResponse) {
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  s.estimator.type = VelocitySource::kNumericalDifferentiation;
  s.estimator.low_pass = false;  // raw backward difference: exact for ideal encoders up to T/2
  check_delay(s, 0.0);
}

TEST(SilRun, DetectionDelayWithTheObserverIsTheCascadeResponse) {
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  CHECK(s.estimator.type == VelocitySource::kObserver);
  check_delay(s, s.estimator.gain_per_s);
}

TEST(SilRun, ResidualSettlesAtTheContactTorque) {
  using Robot = momenta::robots::planar2r;
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  MemorySink sink;
  RunResult r;
  std::string error;
  CHECK(run_scenario(s, &sink, r, error));
  CHECK(r.passed);
  // unit DC gain: 1 s after the step r = tau_K = J_K^T F at the (barely moved) pose
  const int q1 = column(sink, "q1"), r1 = column(sink, "r1");
  const std::vector<double>& last = sink.rows.back();
  Robot::Vector<double> q;
  q << last[static_cast<std::size_t>(q1)], last[static_cast<std::size_t>(q1 + 1)];
  Robot::Jacobian<double> J;
  Robot::point_jacobian(s.contacts[0].body, Eigen::Vector3d(s.contacts[0].point_in_link.data()), q, J);
  const Robot::Vector<double> tau_K =
      J.topRows<3>().transpose() * (s.contacts[0].profile.peak_N * Eigen::Vector3d(s.contacts[0].direction.data()));
  for (int j = 0; j < Robot::kDof; ++j) DOUBLES_EQUAL(tau_K(j), last[static_cast<std::size_t>(r1 + j)], 1e-3 * tau_K.norm());
}

// Parameters the pipeline refuses (here past the loader, which checks the same ranges) stop
// the run with the reasons in the fault word: the word the runner prints is the one
// CollisionPipeline::set_params filled (it used to print a word nothing ever set: 0).
// Expected bits from faults.h: a threshold <= 0 is kBadThreshold, an observer gain <= 0 kBadGain.
TEST(SilRun, RejectedPipelineParametersNameTheirFaultBits) {
  struct Case {
    const char* what;
    std::uint32_t bit;
  };
  const Case cases[] = {{"contact threshold", momenta::fault::kBadThreshold}, {"observer gain", momenta::fault::kBadGain}};
  for (const Case& c : cases) {
    Scenario s;
    std::vector<std::string> errors;
    CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
    if (c.bit == momenta::fault::kBadThreshold) s.detector.contact_Nm[1] = -1.0;
    if (c.bit == momenta::fault::kBadGain) s.estimator.gain_per_s = 0.0;
    RunResult r;
    std::string error;
    CHECK_FALSE_TEXT(run_scenario(s, nullptr, r, error), c.what);
    const std::string key = "fault word ";
    const std::size_t at = error.find(key);
    CHECK_TEXT(at != std::string::npos, error.c_str());
    const unsigned long word = std::stoul(error.substr(at + key.size()));
    CHECK_TEXT((word & c.bit) != 0u, error.c_str());
  }
}

TEST(SilRun, TraceHasTheDocumentedColumnsAndHonoursDecimation) {
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  s.output.trace_decimation = 10;
  MemorySink sink;
  RunResult r;
  std::string error;
  CHECK(run_scenario(s, &sink, r, error));
  for (const char* name : {"t_s", "q1", "q2", "qd2", "qd_est1", "tau2", "r1", "th_contact2", "th_collision1", "detected",
                           "level", "isolated_body", "reaction_active", "contact_active", "contact_force_N"}) {
    CHECK_TEXT(column(sink, name) >= 0, name);
  }
  LONGS_EQUAL(sink.names.size(), sink.rows.front().size());
  // every 10th of 1501 cycles (151 rows) plus the rows where a flag changed (contact on,
  // detection on: each adds at most one row)
  CHECK(sink.rows.size() >= 151u);
  CHECK(sink.rows.size() <= 151u + 4u);
  DOUBLES_EQUAL(s.duration_s, sink.rows.back()[0], 1e-9);
}

// Per-event expectations: each kind of failure named; known_miss turns code failures into
// known misses, never physics failures, and fails once the miss is gone.
TEST(SilExpectations, PerEventKeysPhysicsFailuresAndKnownMisses) {
  Scenario s;
  EventExpect e0;
  e0.detected = true;
  e0.isolated_link = "isolable";
  e0.max_delay_over_min_ms = 5.0;
  EventExpect e1;
  e1.isolated_link = "link2";  // physics says link1: can never be right
  s.expect.events = {e0, e1};
  RunResult r;
  ContactEvent a;
  a.detected = true;
  a.delay_ms = 30.0;
  a.min_delay_ms = 20.0;
  a.isolated_link = "link1";
  a.isolable_link = "link2";
  a.true_link = "link2";
  ContactEvent b = a;
  b.isolable_link = "link1";
  b.isolated_link = "link2";
  r.events = {a, b};
  evaluate_expectations(s, r);
  CHECK_FALSE(r.passed);
  LONGS_EQUAL(3, r.failed_expectations.size());
  CHECK(contains(r.failed_expectations, "events[0].isolated_link: expected the isolable link link2, got link1"));
  CHECK(contains(r.failed_expectations, "events[0].max_delay_over_min_ms: expected <= 5 ms, got 10 ms"));
  CHECK(contains(r.failed_expectations,
                 "events[1].isolated_link: expected link2, which is not physically isolable here: the isolable link is link1"));
  // known_miss on event 0: its two code failures become known misses; event 1 still fails
  s.expect.events[0].known_miss = "seed result not reproduced";
  evaluate_expectations(s, r);
  LONGS_EQUAL(1, r.failed_expectations.size());
  LONGS_EQUAL(2, r.known_misses.size());
  CHECK(contains(r.known_misses, "known miss (seed result not reproduced): events[0].isolated_link"));
  // physics failures are not excused by known_miss
  s.expect.events[1].known_miss = "cannot excuse physics";
  evaluate_expectations(s, r);
  CHECK(contains(r.failed_expectations, "events[1].isolated_link: expected link2, which is not physically isolable"));
  // the miss is gone: the run fails and says so
  s.expect.events.pop_back();
  r.events.pop_back();
  r.events[0].isolated_link = "link2";
  r.events[0].delay_ms = 22.0;
  evaluate_expectations(s, r);
  CHECK_FALSE(r.passed);
  CHECK(contains(r.failed_expectations, "events[0].known_miss: every expectation of the event held"));
  s.expect.events[0].known_miss.clear();
  evaluate_expectations(s, r);
  CHECK(r.passed);
  // one event expected, two episodes: a count mismatch
  r.events.push_back(r.events[0]);
  evaluate_expectations(s, r);
  CHECK(contains(r.failed_expectations, "events: expected 1 contact events, got 2"));
}

TEST(SilLoader, PerEventExpectationKeysAreValidated) {
  const std::string head = R"({"name": "x", "robot": "planar2r", "duration_s": 1.0,
    "trajectory": {"type": "hold", "q": [0.3, 0.5]}, "controller": {"type": "pd_gravity", "kp": 100.0, "kd": 10.0},
    "detector": {"contact_Nm": 1.0, "collision_Nm": 2.0}, "expect": {"events": )";
  auto errors_of = [&](const std::string& events) {
    Scenario s;
    std::vector<std::string> errors;
    parse_scenario(head + events + "}}", "x.json", s, errors);
    return errors;
  };
  CHECK(errors_of(R"([{"detected": true, "isolated_link": "isolable", "max_delay_over_min_ms": 3}])").empty());
  CHECK(contains(errors_of(R"([{"isolated": "link2"}])"), "x.json: expect.events[0].isolated: unknown key"));
  CHECK(contains(errors_of(R"([{"isolated_link": "link7"}])"), "x.json: expect.events[0].isolated_link: 'link7' is not"));
  CHECK(contains(errors_of(R"([{"detected": false, "max_delay_ms": 3}])"),
                 "x.json: expect.events[0]: detected is false: isolation and delay keys cannot apply"));
  CHECK(contains(errors_of(R"([{"isolated_link": "isolable", "false_isolation": true}])"),
                 "x.json: expect.events[0].false_isolation: contradicts isolated_link"));
  CHECK(contains(errors_of(R"([{"known_miss": "why"}])"), "x.json: expect.events[0].known_miss: names no expectation"));
  CHECK(contains(errors_of(R"([{"detected": true, "known_miss": ""}])"), "x.json: expect.events[0].known_miss: give the reason"));
  CHECK(contains(errors_of(R"([3])"), "x.json: expect.events[0]: expected an object"));
  CHECK(contains(errors_of(R"([])"), "x.json: expect.events: expected at least one event object"));
}

TEST_GROUP(SilEvents){};

// The analytic minimum delay is the exactly discretised ideal residual on the true tau_K:
// for a step switched on at a sample, the first sample at or after the seed's
// t_d = -ln(1 - gamma/tau_K)/K_I (predicted_delay_s, from the generated Jacobian here), plus
// debounce_on - 1 samples. No estimator can beat it with ideal sensors and an exact model.
TEST(SilEvents, MinimumDelayIsTheSampledIdealStepResponsePlusDebounce) {
  for (int debounce : {1, 3}) {
    Scenario s;
    std::vector<std::string> errors;
    CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
    s.detector.debounce_on_samples = debounce;
    RunResult r;
    std::string error;
    CHECK_TEXT(run_scenario(s, nullptr, r, error), error.c_str());
    const double T = s.control_dt_s;
    const double t_d = predicted_delay_s(s, 0.0);
    const double expected_ms = 1e3 * T * (std::ceil(t_d / T) + (debounce - 1));
    LONGS_EQUAL(1, r.events.size());
    DOUBLES_EQUAL(expected_ms, r.events[0].min_delay_ms, 1e-6);
    DOUBLES_EQUAL(r.events[0].min_delay_ms, r.min_delay_ms, 0.0);
    CHECK(r.events[0].detected);
    CHECK_TEXT(r.events[0].delay_ms >= r.events[0].min_delay_ms - 1e-9,
               ("delay " + std::to_string(r.events[0].delay_ms) + " < minimum " + std::to_string(expected_ms)).c_str());
    STRCMP_EQUAL("link2", r.events[0].isolable_link.c_str());
  }
}

// A force along link 2 through the elbow axis: tau_K,2 = 0 (checked here from the generated
// Jacobian), so physics can only name link 1. The runner must say isolable = link1 and judge
// the isolation against it, while still reporting the comparison with the true link.
TEST(SilEvents, IsolableLinkFollowsTheTrueTorqueNotTheTouchedLink) {
  using Robot = momenta::robots::planar2r;
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_WRONG_DIR) + "/force_through_elbow_expects_link2.json", s, errors));
  Robot::Vector<double> q;
  q << s.trajectory.q0[0], s.trajectory.q0[1];
  Robot::Jacobian<double> J;
  Robot::point_jacobian(s.contacts[0].body, Eigen::Vector3d(s.contacts[0].point_in_link.data()), q, J);
  const Robot::Vector<double> tau_K =
      J.topRows<3>().transpose() * (s.contacts[0].profile.peak_N * Eigen::Vector3d(s.contacts[0].direction.data()));
  CHECK(std::fabs(tau_K(1)) < 1e-12);
  CHECK(std::fabs(tau_K(0)) > 2.0 * s.detector.contact_Nm[0]);
  RunResult r;
  std::string error;
  CHECK_TEXT(run_scenario(s, nullptr, r, error), error.c_str());
  LONGS_EQUAL(1, r.events.size());
  const ContactEvent& e = r.events[0];
  STRCMP_EQUAL("link2", e.true_link.c_str());
  STRCMP_EQUAL("link1", e.isolable_link.c_str());
  STRCMP_EQUAL("link1", e.isolated_link.c_str());
  CHECK_FALSE(e.false_isolation);
  CHECK(e.false_isolation_vs_true_link);
  CHECK_FALSE(e.false_isolation_vs_isolable_link);
  LONGS_EQUAL(0, r.false_isolations);
  LONGS_EQUAL(1, r.false_isolations_vs_true_link);
  CHECK_FALSE(r.passed);  // the file expects link2
  CHECK(contains(r.failed_expectations, "events[0].isolated_link: expected link2, which is not physically isolable"));
}

// Top-level delay = the first event's own; an undetected first event is not borrowed from a
// later one (the old figure subtracted the first contact time from the first detection).
TEST(SilEvents, DelaysArePerEventAndTheFirstEventsOwnAtTopLevel) {
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  // a 0.5 N, 0.1 s push first (|tau_K| <= 0.65 Nm < 1 Nm: undetectable), episode over by
  // 0.3 + 5/K_I + 0.1 = 0.6 s; then the file's 10 N step moved to 0.8 s
  ContactSpec light = s.contacts[0];
  light.profile.shape = ProfileShape::kPulse;
  light.profile.t0_s = 0.2;
  light.profile.peak_N = 0.5;
  light.profile.duration_s = 0.1;
  s.contacts[0].profile.t0_s = 0.8;
  s.contacts.insert(s.contacts.begin(), light);
  RunResult r;
  std::string error;
  CHECK_TEXT(run_scenario(s, nullptr, r, error), error.c_str());
  LONGS_EQUAL(2, r.events.size());
  CHECK_FALSE(r.events[0].detected);
  DOUBLES_EQUAL(-1.0, r.events[0].min_delay_ms, 0.0);  // the ideal residual never gets there
  STRCMP_EQUAL("none", r.events[0].isolable_link.c_str());
  CHECK(r.events[1].detected);
  DOUBLES_EQUAL(1e3 * (r.events[1].t_detect_s - r.events[1].t_contact_s), r.events[1].delay_ms, 1e-9);
  CHECK(r.events[1].delay_ms < 100.0);
  DOUBLES_EQUAL(-1.0, r.delay_ms, 0.0);  // the first event was not detected
  DOUBLES_EQUAL(-1.0, r.t_detect_s, 0.0);
  DOUBLES_EQUAL(r.events[1].delay_ms, r.worst_delay_ms, 0.0);
  DOUBLES_EQUAL(r.events[1].delay_ms, r.median_delay_ms, 0.0);
  CHECK(r.worst_delay_over_min_ms.has_value());
  DOUBLES_EQUAL(r.events[1].delay_ms - r.events[1].min_delay_ms, *r.worst_delay_over_min_ms, 1e-12);
}

TEST_GROUP(SilOutputs){};

TEST(SilOutputs, AbandonedStageLeavesNothingCommittedStageHasEveryFile) {
  const fs::path dir = fs::temp_directory_path() / ("momenta-sil-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  s.output.plots = false;
  {
    OutputStage stage;
    std::string error;
    CHECK(stage.open(dir.string(), error));
    stage.trace()->columns({"t_s"});
    stage.trace()->row({0.0});
    stage.abandon();
  }
  CHECK(fs::is_empty(dir));  // the directory exists (created by open) but holds nothing
  {
    OutputStage stage;
    std::string error, warning;
    CHECK(stage.open(dir.string(), error));
    RunResult r;
    CHECK(run_scenario(s, stage.trace(), r, error));
    CHECK(stage.commit(s, r, warning, error));
  }
  CHECK(fs::file_size(dir / "trace.csv") > 1000u);
  const std::string summary = read((dir / "summary.json").string());
  for (const char* key : {"\"detected\": true", "\"t_contact_s\"", "\"t_detect_s\"", "\"delay_ms\"",
                          "\"isolated_link\": \"link2\"", "\"true_link\": \"link2\"", "\"peak_contact_force_N\"",
                          "\"reaction\": \"none\"", "\"false_positives\": 0", "\"passed\": true", "\"min_delay_ms\"",
                          "\"isolable_link\": \"link2\"", "\"worst_delay_ms\"", "\"median_delay_ms\"",
                          "\"isolated_link_at_detection\"", "\"false_isolation_vs_true_link\": false",
                          "\"false_isolation_vs_isolable_link\": false", "\"t_min_detect_s\"", "\"known_misses\""}) {
    CHECK_TEXT(summary.find(key) != std::string::npos, key);
  }
  int staging = 0;
  for (const auto& e : fs::directory_iterator(dir)) staging += e.path().filename().string().rfind(".staging", 0) == 0;
  LONGS_EQUAL(0, staging);
  // An output path that cannot be a directory is an error, not a crash.
  OutputStage bad;
  std::string error;
  CHECK_FALSE(bad.open((dir / "trace.csv" / "sub").string(), error));
  CHECK(error.find("cannot create the output directory") != std::string::npos);
  fs::remove_all(dir);
}

// member_lists.h: the writers of summary.json, suite_summary.json, quality.json and the
// thresholds file list members once and take each key from the member's name. Expected
// text written out by hand from the header's definitions: the key is the member's name, in
// the order listed, after what the object already holds; OR_NULL writes null for a negative
// (not reached) figure and the figure itself at 0 and above; VISIT hands each member to f
// (writable through a non-const object); COPY copies exactly the members listed.
namespace {
struct MemberListsProbe {
  std::string link = "link2";
  double t_s = -1.0, delay_ms = 0.0, force_N = 12.5;
  int count = 3;
  bool flag = true;
};
}  // namespace

TEST(SilOutputs, MemberListsWriteEachMemberUnderItsOwnNameInOrder) {
  const MemberListsProbe p;
  nlohmann::ordered_json j;
  j["first"] = 0;
  MOMENTA_JSON_MEMBERS(j, p, link, force_N, count);
  MOMENTA_JSON_MEMBERS_OR_NULL(j, p, t_s, delay_ms);
  MOMENTA_JSON_MEMBERS(j, p, flag);
  STRCMP_EQUAL(R"({"first":0,"link":"link2","force_N":12.5,"count":3,"t_s":null,"delay_ms":0.0,"flag":true})",
               j.dump().c_str());

  MemberListsProbe q;
  int calls = 0;
  MOMENTA_VISIT_MEMBERS([&calls](const char* key, auto& v) {
    ++calls;
    if (std::string(key) == "count") v = 7;
  }, q, count, force_N);
  LONGS_EQUAL(2, calls);
  LONGS_EQUAL(7, q.count);

  MemberListsProbe to;
  to.link = "none";
  to.count = 0;
  MemberListsProbe from;
  from.link = "link7";
  from.count = 5;
  from.force_N = 99.0;
  MOMENTA_COPY_MEMBERS(to, from, link, count);
  STRCMP_EQUAL("link7", to.link.c_str());
  LONGS_EQUAL(5, to.count);
  DOUBLES_EQUAL(12.5, to.force_N, 0.0);  // not listed: unchanged
}

// Scenario text reaches gnuplot only as a single-quoted literal (issue 13): a quote is
// doubled, a newline (which would end the command) and every other control or invalid
// byte is replaced, printable ASCII and valid UTF-8 stay as they are.
TEST(SilOutputs, GnuplotStringLiteralKeepsTextAsData) {
  STRCMP_EQUAL("'plain title'", gnuplot_string_literal("plain title").c_str());
  STRCMP_EQUAL("'it''s'", gnuplot_string_literal("it's").c_str());
  STRCMP_EQUAL("''''''", gnuplot_string_literal("''").c_str());  // two quotes -> four, inside the pair
  STRCMP_EQUAL("'demo system \"id > FILE\" #'", gnuplot_string_literal("demo\nsystem \"id > FILE\"\n#").c_str());
  STRCMP_EQUAL("'a b c d e'", gnuplot_string_literal("a\tb\rc\vd\fe").c_str());
  STRCMP_EQUAL("'?x?y?'", gnuplot_string_literal(std::string("\x01x\x7fy", 4) + std::string(1, '\0')).c_str());
  // `backquotes` and @macros are not substituted inside single quotes: kept as text
  STRCMP_EQUAL("'`id` @t'", gnuplot_string_literal("`id` @t").c_str());
  // UTF-8: kept when valid and printable; C1 controls, overlongs, stray or truncated bytes -> '?'
  STRCMP_EQUAL("'\xc3\xa4 \xe2\x82\xac \xf0\x9f\x98\x80'", gnuplot_string_literal("\xc3\xa4 \xe2\x82\xac \xf0\x9f\x98\x80").c_str());
  STRCMP_EQUAL("'?" "?'", gnuplot_string_literal("\xc2\x85").c_str());          // U+0085 NEL (a newline to some)
  STRCMP_EQUAL("'?" "?'", gnuplot_string_literal("\xc0\x8a").c_str());          // overlong '\n'
  STRCMP_EQUAL("'?a?'", gnuplot_string_literal("\x80" "a" "\xe2").c_str());  // stray continuation, truncated lead
  STRCMP_EQUAL("'?" "?" "?'", gnuplot_string_literal("\xed\xa0\x80").c_str());    // UTF-16 surrogate
}

// The reproducer of issue 13: a scenario name that was a gnuplot command injection. The
// plots are drawn (gnuplot runs the script) and the `system` line must stay inside the title.
TEST(SilOutputs, HostileScenarioNameRunsNothingAndStaysReadable) {
  const fs::path dir = fs::temp_directory_path() / ("momenta-sil-inject-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path marker = dir / "FILE";
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  s.name = "demo\nsystem \"id > " + marker.string() + "\"\n#";
  s.output.plots = true;
  s.output.plot_format = PlotFormat::kSvg;
  s.duration_s = 0.6;  // the contact starts at 0.5 s: enough for a plot, cheap
  s.expect = ExpectSpec{};
  const fs::path out = dir / "run";
  {
    OutputStage stage;
    std::string error, warning;
    CHECK(stage.open(out.string(), error));
    RunResult r;
    CHECK_TEXT(run_scenario(s, stage.trace(), r, error), error.c_str());
    CHECK_TEXT(stage.commit(s, r, warning, error), error.c_str());
    CHECK_TEXT(warning.empty(), warning.c_str());  // gnuplot accepted the script
  }
  CHECK_FALSE(fs::exists(marker));
  CHECK(fs::file_size(out / "plots" / "residuals.svg") > 100u);
  const std::string script = read((out / "plots.gp").string());
  CHECK(script.find("title_base = 'demo system \"id > " + marker.string() + "\" #'\n") != std::string::npos);
  // the title text is in the drawn plot (svg escapes the quotes)
  CHECK(read((out / "plots" / "residuals.svg").string()).find("demo system") != std::string::npos);
  fs::remove_all(dir);
}

// issue 13: a diverged plant was reported as a normal PASSED run. With the contact point
// at 1e300 m (the loader now refuses it; set here directly) the contact torque is ~1e301 Nm
// and the state overflows: the run must fail with the named reason, whatever "expect" says.
TEST(SilRun, DivergedPlantFailsTheRunWithTheReason) {
  Scenario s;
  std::vector<std::string> errors;
  CHECK(load_scenario(std::string(MOMENTA_SIL_GOOD_DIR) + "/planar2r_step_force.json", s, errors));
  s.duration_s = 0.6;
  s.expect = ExpectSpec{};  // no expectation at all: only the divergence can fail it
  RunResult ok;
  std::string error;
  CHECK_TEXT(run_scenario(s, nullptr, ok, error), error.c_str());
  CHECK(ok.passed);
  STRCMP_EQUAL("", ok.failure_reason.c_str());
  s.contacts[0].point_in_link = {{1e300, 0.0, 0.0}};
  RunResult bad;
  CHECK_TEXT(run_scenario(s, nullptr, bad, error), error.c_str());
  CHECK_FALSE(bad.passed);
  STRCMP_CONTAINS("plant diverged", bad.failure_reason.c_str());
  const std::string summary = summary_json(s, bad, "", false);
  STRCMP_CONTAINS("\"passed\": false", summary.c_str());
  STRCMP_CONTAINS("\"failure_reason\": \"plant diverged", summary.c_str());
  std::feclearexcept(FE_ALL_EXCEPT);  // the overflow is the point of this test (IEEE754 plugin)
}
