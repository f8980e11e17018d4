// momenta-controller --thresholds FILE: a calibrated thresholds file (`./momenta calibrate`,
// format momenta-thresholds/1) into the controller node's configuration. Host code: the file
// is read by the SIL's reader (sim/runner thresholds_file.h, the same one scenarios use through
// detector.thresholds_file); the node takes the values through its Config, as the SIL runner
// does: the file's γ for both motion phases (cruising and accelerating: the calibration's
// bound covers the whole motion), isolation significance = isolation_fraction · γ_contact
// (derived by the node at configure()).
#pragma once

#include <momenta/sim/runner/thresholds_file.h>

#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

namespace momenta::tools {

// Config: ControllerNode<Robot, S>::Config. false + why (the file's path and reason);
// `config` is untouched on failure.
template <class Robot, class Config>
bool load_node_thresholds(const std::string& path, Config& config, std::string& why) {
  std::vector<double> contact, collision;
  if (!sil_runner::read_thresholds_file(path, Robot::kName, Robot::kDof, contact, collision, why)) return false;
  using S = typename std::decay<decltype(config.detector.cruising.contact(0))>::type;
  for (int j = 0; j < Robot::kDof; ++j) {
    const auto k = static_cast<std::size_t>(j);
    config.detector.cruising.contact(j) = static_cast<S>(contact[k]);
    config.detector.cruising.collision(j) = static_cast<S>(collision[k]);
  }
  config.detector.accelerating.contact = config.detector.cruising.contact;
  config.detector.accelerating.collision = config.detector.cruising.collision;
  return true;
}

}  // namespace momenta::tools
