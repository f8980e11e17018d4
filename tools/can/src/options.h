// momenta tools/can — small command-line helpers shared by momenta-controller and
// momenta-sil-drives (host tools: the standard library is fine here).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace momenta {
namespace tools {

// Parses a finite double; on failure prints "<program>: <option> needs ..." and returns false.
inline bool parse_double(const char* program, const char* option, const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (text[0] == '\0' || end == nullptr || *end != '\0' || errno != 0 || !std::isfinite(v)) {
    std::fprintf(stderr, "%s: %s needs a finite number, got '%s'\n", program, option, text);
    return false;
  }
  out = v;
  return true;
}

inline bool parse_positive(const char* program, const char* option, const char* text, double& out) {
  if (!parse_double(program, option, text, out)) return false;
  if (!(out > 0.0)) {
    std::fprintf(stderr, "%s: %s must be > 0, got '%s'\n", program, option, text);
    return false;
  }
  return true;
}

// "x,y,z" -> three finite numbers.
inline bool parse_vector3(const char* program, const char* option, const char* text, double out[3]) {
  std::string s(text);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == ',') {
      parts.push_back(s.substr(start, i - start));
      start = i + 1;
    }
  }
  if (parts.size() != 3) {
    std::fprintf(stderr, "%s: %s needs x,y,z (three numbers), got '%s'\n", program, option, text);
    return false;
  }
  for (int i = 0; i < 3; ++i) {
    if (!parse_double(program, option, parts[static_cast<std::size_t>(i)].c_str(), out[i])) return false;
  }
  return true;
}

}  // namespace tools
}  // namespace momenta
