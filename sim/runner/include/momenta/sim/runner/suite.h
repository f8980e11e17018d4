// momenta-sil — the scenario suite (`momenta-sil --suite DIR --out OUT`, `./momenta demo`)
// and the strategy names of the format.
//
// run_suite() loads every DIR/*.json (sorted by name), runs each one in-process with the
// same code as a single `momenta-sil FILE --out OUT/<stem>` (OutputStage: atomic
// summary.json, trace.csv, plots), prints one progress line per scenario as it finishes,
// then writes OUT/suite_summary.json and OUT/suite_summary.md (each written to a temporary
// file and renamed: never half-written) and returns the rows. The table printed by the demo
// is suite_table(rows): one code path with the ctests (each scenario's pass/fail is its own
// "expect" block, evaluate_expectations in run.cpp).
#pragma once

#include <momenta/sim/runner/run.h>

#include <cstdio>
#include <string>
#include <vector>

namespace momenta::sil_runner {

namespace suite {
// Strategy names of the format, in core's enum order (reaction/strategies.h to_string):
// none, stop_brake, stop_hold, reflex, zero_gravity, floating, reflex_torque, admittance,
// time_scaling, task_preserving, collaboration.
const std::vector<std::string>& strategy_names();
// The enum of a strategy name (also declared in suite_control.h); false when unknown.
bool strategy_from_name(const std::string& name, Strategy& out);
}  // namespace suite

struct SuiteOptions {
  std::string dir;          // scenario folder (every *.json)
  std::string out;          // output root: OUT/<stem>/..., OUT/suite_summary.{json,md}
  std::string robot;        // only scenarios of this robot ("" = all)
};

struct SuiteRow {
  std::string file, stem, name, robot;
  bool ideal = false;       // plant.ideal: the plant is the model (analytic check, no evidence)
  std::string expected;     // the expect block in words (expectation_text)
  bool ran = false;         // loaded and run to the end
  std::string error;        // load/run/output problem (then ran = false)
  RunResult result;
  std::string out_dir;
  bool passed() const { return ran && result.passed; }
};

// A short text of the scenario's expect block ("detect <= 60 ms, panda_link6, stop_hold").
std::string expectation_text(const Scenario& s);

// Runs the suite; progress lines go to `progress` (may be null). false + error when DIR has
// no scenario or OUT cannot be written; otherwise true (rows say what passed).
bool run_suite(const SuiteOptions& options, std::FILE* progress, std::vector<SuiteRow>& rows, std::string& error);

// The table: scenario, robot, expected, detected, delay ms, min ms (analytic minimum),
// isolated / isolable / true link, peak force, reaction, pass (with known misses); below a
// scenario with several contact episodes one row per episode (SCENARIO_FORMAT.md "Outputs").
std::string suite_table(const std::vector<SuiteRow>& rows);

}  // namespace momenta::sil_runner
