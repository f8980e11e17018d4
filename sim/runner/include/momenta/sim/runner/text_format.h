// momenta-sil — the number formats of messages and summaries, defined once.
#pragma once

#include <cstdio>
#include <string>

namespace momenta::sil_runner::text {

// A number in an expectation or error message: 6 significant digits (%.6g).
inline std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace momenta::sil_runner::text
