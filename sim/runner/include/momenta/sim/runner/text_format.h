// momenta-sil — the number formats of messages, summaries and report tables, defined once
// (every runner source used to carry its own copy of these).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdio>
#include <string>

namespace momenta::sil_runner::text {

// A number in an expectation or error message: 6 significant digits (%.6g), or the printf
// format the caller names (one double conversion, e.g. "%.4g" in the report tables).
inline std::string fmt(double v, const char* format = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A figure in summary.json, suite.json or quality.json that may be missing: the results keep
// "not reached / not measured" as a negative value (-1), the files show null.
template <class T>
nlohmann::ordered_json or_null(T v) {
  return v >= T(0) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

}  // namespace momenta::sil_runner::text
