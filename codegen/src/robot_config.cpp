// codegen front end, part 2: the robot config file (codegen/CONFIG_FORMAT.md).
//
// JSON with comments, read with nlohmann::json. Strict on purpose: a typo in a friction
// key would otherwise silently leave a default in a collision detector's model, so
// unknown keys, duplicate keys, wrong types, joints not on the chain and impossible
// values are all rejected with the key path (e.g. "joints.panda_joint1.viscous").
// Precedence per joint: built-in defaults (URDF effort as torque limit) < "defaults"
// < "joints.<name>"; stribeck follows coulomb unless given at either level.
#include "robot_config.h"

#include <momenta/strict_json.h>
#include <nlohmann/json.hpp>

#include "text_safety.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>
#include <utility>

namespace momenta::codegen {

namespace {

using nlohmann::json;

struct ConfigRejection {
  std::string key;
  int line;
  std::string reason;
};

[[noreturn]] void reject(std::string key, std::string reason, int line = 0) {
  throw ConfigRejection{std::move(key), line, std::move(reason)};
}

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

enum class Bound { kNonNegative, kPositive };

struct DriveField {
  const char* key;
  double JointDrive::*member;
  Bound bound;
};

// The per-joint keys of CONFIG_FORMAT.md and the sign each must have.
const DriveField kDriveFields[] = {
    {"viscous", &JointDrive::viscous_Nms, Bound::kNonNegative},
    {"coulomb", &JointDrive::coulomb_Nm, Bound::kNonNegative},
    {"stribeck", &JointDrive::stribeck_Nm, Bound::kNonNegative},
    {"stribeck_velocity", &JointDrive::stribeck_velocity, Bound::kPositive},
    {"smoothing_velocity", &JointDrive::smoothing_velocity, Bound::kPositive},
    {"motor_inertia", &JointDrive::motor_inertia, Bound::kNonNegative},
    {"stiffness", &JointDrive::stiffness, Bound::kNonNegative},
    {"damping", &JointDrive::damping, Bound::kNonNegative},
    {"gear_ratio", &JointDrive::gear_ratio, Bound::kPositive},
    {"torque_limit", &JointDrive::torque_limit_Nm, Bound::kPositive},
};

const char* json_type(const json& value) {
  return value.is_boolean()  ? "a boolean"
         : value.is_string() ? "a string"
         : value.is_array()  ? "an array"
         : value.is_object() ? "an object"
         : value.is_null()   ? "null"
                             : "a number";
}

double read_number(const json& value, const std::string& key) {
  if (!value.is_number()) reject(key, std::string("expected a number, got ") + json_type(value));
  const double number = value.get<double>();
  if (!std::isfinite(number)) reject(key, "number out of range");
  return number;
}

const json& expect_object(const json& value, const std::string& key) {
  if (!value.is_object()) reject(key, std::string("expected an object, got ") + json_type(value));
  return value;
}

// What one object ("defaults" or "joints.<name>") sets.
struct DriveOverrides {
  std::vector<std::pair<const DriveField*, double>> values;
  std::string stribeck_key;  // key path that set stribeck, empty if none
};

DriveOverrides read_drive(const json& object, const std::string& path) {
  DriveOverrides overrides;
  for (const auto& [key, value] : expect_object(object, path).items()) {
    const std::string key_path = path + "." + key;
    const DriveField* field = nullptr;
    for (const DriveField& candidate : kDriveFields) {
      if (key == candidate.key) field = &candidate;
    }
    if (field == nullptr) {
      std::string known;
      for (const DriveField& candidate : kDriveFields) {
        known += std::string(known.empty() ? "" : ", ") + candidate.key;
      }
      reject(key_path, "unknown key (expected one of: " + known + ")");
    }
    const double number = read_number(value, key_path);
    if (field->bound == Bound::kPositive && !(number > 0.0)) {
      reject(key_path, "must be > 0 (got " + format_number(number) + ")");
    }
    if (field->bound == Bound::kNonNegative && !(number >= 0.0)) {
      reject(key_path, "must be >= 0 (got " + format_number(number) + ")");
    }
    overrides.values.emplace_back(field, number);
    if (field->member == &JointDrive::stribeck_Nm) overrides.stribeck_key = key_path;
  }
  return overrides;
}

void apply(const DriveOverrides& overrides, JointDrive& drive, std::string& stribeck_key) {
  for (const auto& [field, number] : overrides.values) drive.*(field->member) = number;
  if (!overrides.stribeck_key.empty()) stribeck_key = overrides.stribeck_key;
}

std::array<double, 3> read_gravity(const json& value) {
  if (!value.is_array() || value.size() != 3) {
    reject("gravity", std::string("expected an array of 3 numbers, got ") +
                          (value.is_array() ? "an array of " + std::to_string(value.size())
                                            : std::string(json_type(value))));
  }
  std::array<double, 3> gravity{};
  for (std::size_t i = 0; i < 3; ++i) {
    gravity[i] = read_number(value[i], "gravity[" + std::to_string(i) + "]");
  }
  return gravity;
}

int chain_index(const Chain& chain, const std::string& name) {
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    if (chain.joints[i].name == name) return int(i);
  }
  return -1;
}

std::string chain_joint_list(const Chain& chain) {
  std::string names;
  for (const ChainJoint& joint : chain.joints) names += (names.empty() ? "" : ", ") + joint.name;
  return names;
}

// Duplicate keys, NUL bytes, overflowing numbers (1e999) and malformed JSON are rejected
// with their line by strict_json (nlohmann alone keeps the last duplicate silently and
// throws out_of_range, not parse_error, on an overflow).
json parse_config_text(const std::string& text) {
  json document;
  strict_json::Failure failure;
  if (!strict_json::parse_strict(text, document, failure, /*ignore_comments=*/true)) {
    if (!failure.key_path.empty()) reject(failure.key_path, "duplicate key", failure.line);
    const bool syntax = failure.reason.rfind("NUL", 0) != 0 && failure.reason.rfind("number out of range", 0) != 0;
    reject("JSON", (syntax ? "malformed JSON: " : "") + failure.reason + " (column " + std::to_string(failure.column) + ")",
           failure.line);
  }
  return document;
}

RobotConfig read_config(const json& document, const Chain& chain) {
  RobotConfig config;
  default_robot_config(chain, config);
  std::vector<std::string> stribeck_keys(chain.joints.size());
  std::vector<bool> has_joint_entry(chain.joints.size(), false);

  for (const auto& [key, value] : expect_object(document, "(top level)").items()) {
    if (key != "gravity" && key != "defaults" && key != "joints") {
      reject(key, "unknown key (expected gravity, defaults or joints)");
    }
  }
  if (document.contains("gravity")) config.gravity = read_gravity(document.at("gravity"));
  if (document.contains("defaults")) {
    const DriveOverrides defaults = read_drive(document.at("defaults"), "defaults");
    for (std::size_t i = 0; i < chain.joints.size(); ++i) {
      apply(defaults, config.joints[i], stribeck_keys[i]);
    }
  }
  if (document.contains("joints")) {
    for (const auto& [name, entry] : expect_object(document.at("joints"), "joints").items()) {
      std::string why;
      if (!valid_name(name, why)) reject("joints." + display_name(name), "joint name " + why);
      const int index = chain_index(chain, name);
      if (index < 0) {
        reject("joints." + name, "no joint '" + name + "' on the chain " + chain.root_link +
                                     " -> " + chain.tip_link +
                                     " (chain joints: " + chain_joint_list(chain) + ")");
      }
      apply(read_drive(entry, "joints." + name), config.joints[std::size_t(index)],
            stribeck_keys[std::size_t(index)]);
    }
  }
  // Stribeck is the static friction peak: it defaults to coulomb and may not be below it.
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    JointDrive& drive = config.joints[i];
    if (stribeck_keys[i].empty()) {
      drive.stribeck_Nm = drive.coulomb_Nm;
    } else if (drive.stribeck_Nm < drive.coulomb_Nm) {
      reject(stribeck_keys[i], "stribeck " + format_number(drive.stribeck_Nm) +
                                   " must be >= coulomb " + format_number(drive.coulomb_Nm) +
                                   " for joint '" + chain.joints[i].name + "'");
    }
  }
  return config;
}

}  // namespace

void default_robot_config(const Chain& chain, RobotConfig& config) {
  config = RobotConfig{};
  config.joints.resize(chain.joints.size());
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    JointDrive& drive = config.joints[i];
    drive.torque_limit_Nm = chain.joints[i].effort_limit;
    drive.stribeck_Nm = drive.coulomb_Nm;
  }
}

bool load_robot_config(const std::string& path, const Chain& chain, RobotConfig& config,
                       InputError& err) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    err = InputError{path, "config file", 0, "cannot open file"};
    return false;
  }
  const std::string text{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
  try {
    config = read_config(parse_config_text(text), chain);
    return true;
  } catch (const ConfigRejection& rejection) {
    err = InputError{path, rejection.key, rejection.line, rejection.reason};
    return false;
  } catch (const nlohmann::json::exception& e) {  // not expected after parse_strict; never an abort
    err = InputError{path, "config", 0, e.what()};
    return false;
  }
}

}  // namespace momenta::codegen
