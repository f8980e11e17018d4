// momenta-sil SCENARIO --out DIR [--quiet]
// momenta-sil --suite DIR --out OUT [--robot NAME]   (every DIR/*.json; suite.h)
// momenta-sil calibrate SCENARIO... --out FILE [...]   (thresholds; calibrate.h)
// momenta-sil quality [--runs N] [--shard i/n] [--out DIR] [--merge ...]   (quality.h)
//
// Runs one scenario file (tests/sil/SCENARIO_FORMAT.md) and writes DIR/summary.json,
// DIR/trace.csv, DIR/plots/. Exit status:
//   0  ran, every expectation of the file's "expect" block met
//   1  ran, some expectation failed (listed on stderr and in summary.json)
//   2  bad command line or bad scenario file ("FILE: key.path: reason"), nothing written
//   3  the run or the outputs failed (a component rejected its setup, disk error)
#include <momenta/sim/runner/calibrate.h>
#include <momenta/sim/runner/outputs.h>
#include <momenta/sim/runner/quality.h>
#include <momenta/sim/runner/robot_variant.h>
#include <momenta/sim/runner/run.h>
#include <momenta/sim/runner/scenario.h>
#include <momenta/sim/runner/suite.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "momenta-sil: %s\nusage: momenta-sil SCENARIO.json --out DIR [--quiet]\n"
               "       momenta-sil --suite DIR --out OUT [--robot NAME]\n"
               "  --suite: runs every DIR/*.json (one progress line each), prints the table, writes\n"
               "  OUT/<scenario>/... and OUT/suite_summary.{json,md}; exit 0 all passed, 1 some failed\n"
               "  runs a scenario (format: tests/sil/SCENARIO_FORMAT.md), writes DIR/summary.json,\n"
               "  DIR/trace.csv and DIR/plots/; exit 0 passed, 1 expectation failed, 2 bad input, 3 run error\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace momenta::sil_runner;
  // A scenario whose robot is a URDF runs in the runner variant built for it (robot_variant.h).
  if (const int status = run_in_robot_variant(argc, argv); status >= 0) return status;
  // sub-commands: calibrate (calibrate.h), quality (quality.h)
  if (argc >= 2 && std::strcmp(argv[1], "calibrate") == 0) return calibrate_main(argc - 1, argv + 1);
  if (argc >= 2 && std::strcmp(argv[1], "quality") == 0) return quality_main(argc - 1, argv + 1);
  std::string file, out_dir, suite_dir, robot;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out") {
      if (i + 1 >= argc) return usage("--out needs a directory");
      out_dir = argv[++i];
    } else if (a == "--suite") {
      if (i + 1 >= argc) return usage("--suite needs a scenario folder");
      suite_dir = argv[++i];
    } else if (a == "--robot") {
      if (i + 1 >= argc) return usage("--robot needs a robot name");
      robot = argv[++i];
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "-h" || a == "--help") {
      usage("help");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      return usage(("unknown option " + a).c_str());
    } else if (file.empty()) {
      file = a;
    } else {
      return usage(("more than one scenario file given: " + file + ", " + a).c_str());
    }
  }
  if (!suite_dir.empty()) {
    if (!file.empty()) return usage("give either a scenario file or --suite DIR, not both");
    if (out_dir.empty()) return usage("--out OUT is required");
    if (!robot.empty() && find_robot(robot) == nullptr) return usage(("unknown robot " + robot).c_str());
    std::vector<SuiteRow> rows;
    std::string error;
    SuiteOptions options{suite_dir, out_dir, robot};
    if (!run_suite(options, stdout, rows, error)) {
      std::fprintf(stderr, "momenta-sil: %s\n", error.c_str());
      return 2;
    }
    std::printf("\n%s", suite_table(rows).c_str());
    std::printf("report: %s/suite_summary.md, %s/suite_summary.json; per scenario: %s/<scenario>/summary.json, "
                "trace.csv, plots/\n", out_dir.c_str(), out_dir.c_str(), out_dir.c_str());
    for (const SuiteRow& r : rows) {
      if (!r.passed()) return 1;
    }
    return 0;
  }
  if (!robot.empty()) return usage("--robot applies to --suite only");
  if (file.empty()) return usage("no scenario file given");
  if (out_dir.empty()) return usage("--out DIR is required");

  Scenario scenario;
  std::vector<std::string> errors;
  if (!load_scenario(file, scenario, errors)) {
    for (const std::string& e : errors) std::fprintf(stderr, "%s\n", e.c_str());
    std::fprintf(stderr, "momenta-sil: %zu problem(s) in %s; nothing was run or written\n", errors.size(), file.c_str());
    return 2;
  }

  OutputStage stage;
  std::string error;
  if (!stage.open(out_dir, error)) {
    std::fprintf(stderr, "momenta-sil: %s\n", error.c_str());
    return 3;
  }
  RunResult result;
  if (!run_scenario(scenario, stage.trace(), result, error)) {
    stage.abandon();
    std::fprintf(stderr, "%s: %s\n", file.c_str(), error.c_str());
    return 3;
  }
  std::string warning;
  if (!stage.commit(scenario, result, warning, error)) {
    std::fprintf(stderr, "momenta-sil: %s\n", error.c_str());
    return 3;
  }
  if (!warning.empty()) std::fprintf(stderr, "momenta-sil: warning: %s\n", warning.c_str());
  if (!quiet) {
    std::printf("%s (%s): detected %s, delay %.1f ms, isolated %s (true %s), peak force %.1f N, reaction %s, "
                "false positives %d, false isolations %d, events %d/%zu detected; %lld cycles in %.1f s\n",
                scenario.name.c_str(), scenario.robot.c_str(), result.detected ? "yes" : "no", result.delay_ms,
                result.isolated_link.c_str(), result.true_link.c_str(), result.peak_contact_force_N,
                result.reaction.c_str(), result.false_positives, result.false_isolations, result.detected_events,
                result.events.size(), result.cycles, result.wall_time_s);
    auto ms = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%.1f", v);
      return v >= 0.0 ? std::string(b) : std::string("-");
    };
    for (std::size_t i = 0; i < result.events.size(); ++i) {
      const ContactEvent& e = result.events[i];
      std::printf("  event %zu: contact %.3f s, %s, delay %s ms (minimum %s ms), isolated %s (isolable %s, true %s)%s, "
                  "peak %.1f N\n",
                  i + 1, e.t_contact_s, e.detected ? "detected" : "NOT detected", ms(e.delay_ms).c_str(),
                  ms(e.min_delay_ms).c_str(), e.isolated_link.c_str(), e.isolable_link.c_str(), e.true_link.c_str(),
                  e.false_isolation ? " FALSE ISOLATION" : "", e.peak_force_N);
    }
    std::printf("outputs: %s/summary.json, %s/trace.csv, %s/plots/\n", out_dir.c_str(), out_dir.c_str(), out_dir.c_str());
  }
  if (!result.failure_reason.empty()) std::fprintf(stderr, "%s: run failed: %s\n", file.c_str(), result.failure_reason.c_str());
  for (const std::string& k : result.known_misses) std::fprintf(stderr, "%s: %s\n", file.c_str(), k.c_str());
  for (const std::string& f : result.failed_expectations) std::fprintf(stderr, "%s: expectation failed: %s\n", file.c_str(), f.c_str());
  std::printf("%s\n", result.passed ? "PASSED" : "FAILED");
  return result.passed ? 0 : 1;
}
