// The reader of calibrated thresholds files (thresholds_file.h).
#include <momenta/sim/runner/thresholds_file.h>

#include <momenta/strict_json.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace momenta::sil_runner {

bool read_thresholds_file(const std::string& path, const std::string& robot_name, int dof,
                          std::vector<double>& contact, std::vector<double>& collision, std::string& why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = path + ": cannot open the thresholds file (make one with ./momenta calibrate)";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  strict_json::Failure f;  // duplicate keys, NUL bytes, overflowing numbers are errors too
  if (!strict_json::parse_strict(text.str(), j, f, true)) {
    why = path + ": not valid JSON: " + f.text();
    return false;
  }
  if (!j.is_object() || !j.contains("robot") || !j["robot"].is_string()) {
    why = path + ": not a thresholds file (no \"robot\" string)";
    return false;
  }
  if (j["robot"].get<std::string>() != robot_name) {
    why = path + ": thresholds are for robot '" + j["robot"].get<std::string>() + "', not for '" + robot_name +
          "'";
    return false;
  }
  auto read = [&](const char* key, std::vector<double>& v) {
    v.clear();
    if (!j.contains(key) || !j[key].is_array()) {
      why = path + ": " + key + ": required array of " + std::to_string(dof) + " numbers missing";
      return false;
    }
    if (j[key].size() != static_cast<std::size_t>(dof)) {
      why = path + ": " + key + ": " + std::to_string(j[key].size()) + " values, robot " + robot_name + " has " +
            std::to_string(dof) + " joints";
      return false;
    }
    for (std::size_t i = 0; i < j[key].size(); ++i) {
      const auto& x = j[key][i];
      if (!x.is_number() || !std::isfinite(x.get<double>()) || !(x.get<double>() > 0.0)) {
        why = path + ": " + key + "[" + std::to_string(i) + "]: must be a finite number > 0";
        return false;
      }
      v.push_back(x.get<double>());
    }
    return true;
  };
  if (!read("contact_Nm", contact) || !read("collision_Nm", collision)) return false;
  for (std::size_t i = 0; i < contact.size(); ++i) {
    if (!(collision[i] > contact[i])) {
      why = path + ": collision_Nm[" + std::to_string(i) + "] must be above contact_Nm[" + std::to_string(i) + "]";
      return false;
    }
  }
  return true;
}

}  // namespace momenta::sil_runner
