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

// What the fixed-point proof found for cycle_terms and for cycle_terms followed by
// forward_dynamics_from_terms (the header's FixedPointBounds).
struct FixedPointSummary {
  bool cycle_terms_bounded = false;
  int cycle_terms_unbounded_nodes = 0;
  double cycle_terms_max_abs = 0.0;  // over the bounded nodes
  bool with_solve_bounded = false;
  int with_solve_unbounded_nodes = 0;
  double with_solve_max_abs = 0.0;   // over the bounded nodes
  double lambda_lower_bound = 0.0;   // [kg m^2], 0: none
};

// Deterministic: the same inputs give byte-identical text. fixed_point (optional): the proof's
// summary, for --fixed-point (main.cpp).
std::string generate_robot_header(const Chain& chain, const RobotConfig& config,
                                  const HeaderOptions& options, FixedPointSummary* fixed_point = nullptr);

// Shortest C++ floating literal that reads back as exactly `v` (also the CAN codec's).
std::string double_literal(double v);

// 64-bit FNV-1a of a byte string, printed as "fnv1a64:%016x".
std::string fnv1a64_hex(const std::string& bytes);

}  // namespace momenta::codegen
