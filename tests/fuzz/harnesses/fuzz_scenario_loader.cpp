// SIL scenario loader (sim/runner/src/scenario_loader.cpp, parse_scenario: the text entry
// point load_scenario uses). Any input: true, or false with at least one error line.
#include "fuzz_support.h"

#include <momenta/sim/runner/scenario.h>

#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  momenta::sil_runner::Scenario scenario;
  std::vector<std::string> errors;
  const bool ok = momenta::sil_runner::parse_scenario(text, "fuzz.json", scenario, errors);
  if (!ok && errors.empty()) fuzz::fail("parse_scenario returned false without an error");
  return 0;
}
