// codegen back end: a validated chain + robot config -> the text of momenta/robots/<ID>.h.
#pragma once

#include <string>

#include "chain.h"
#include "robot_config.h"

namespace momenta::codegen {

struct HeaderOptions {
  std::string id;            // C++ identifier of the robot (struct name, file name)
  std::string urdf_name;     // file name only (no directory: output must not depend on paths)
  std::string urdf_hash;     // e.g. "fnv1a64:0123456789abcdef" of the URDF bytes
  std::string config_hash;   // same for the config file, or "" when none
  std::string command;       // how to regenerate (relative paths only)
};

// Deterministic: the same inputs give byte-identical text.
std::string generate_robot_header(const Chain& chain, const RobotConfig& config,
                                  const HeaderOptions& options);

// Shortest C++ floating literal that reads back as exactly `v` (also the CAN codec's).
std::string double_literal(double v);

// 64-bit FNV-1a of a byte string, printed as "fnv1a64:%016x".
std::string fnv1a64_hex(const std::string& bytes);

}  // namespace momenta::codegen
