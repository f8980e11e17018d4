// Robot config reader (codegen/src/robot_config.cpp, load_robot_config) over the shipped
// Panda chain. Any input: true, or false with a reason; never a crash or exception.
#include "fuzz_support.h"

#include <chain.h>
#include <robot_config.h>

#include <cmath>

#ifndef MOMENTA_ROOT
#error "MOMENTA_ROOT must name the repository root"
#endif

namespace {
const momenta::codegen::Chain& panda() {
  static const momenta::codegen::Chain chain = [] {
    momenta::codegen::ChainRequest r;
    r.urdf_path = MOMENTA_ROOT "/robots/panda/panda.urdf";
    r.root_link = "panda_link0";
    r.tip_link = "panda_link8";
    momenta::codegen::Chain c;
    momenta::codegen::InputError err;
    if (!momenta::codegen::load_chain(r, c, err)) fuzz::fail("the shipped Panda URDF did not load");
    return c;
  }();
  return chain;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::TempFile file(".json");
  const momenta::codegen::Chain& chain = panda();
  momenta::codegen::RobotConfig config;
  momenta::codegen::default_robot_config(chain, config);
  momenta::codegen::InputError err;
  if (!momenta::codegen::load_robot_config(file.write(data, size), chain, config, err)) {
    if (err.reason.empty()) fuzz::fail("load_robot_config returned false without a reason");
    return 0;
  }
  if (config.joints.size() != chain.joints.size()) fuzz::fail("accepted config lost joints");
  for (double g : config.gravity)
    if (!std::isfinite(g)) fuzz::fail("accepted config has a non-finite gravity");
  return 0;
}
