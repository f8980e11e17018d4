// DBC reader (tools/dbc/src/dbc.cpp, parse_dbc). Any text: a Database, or DbcError with
// "source:line: reason"; no other exception, no crash. On success every signal that fits
// an 8/64-byte frame decodes from a zero and a 0xFF frame without a sanitizer report.
#include "fuzz_support.h"

#include <momenta/dbc/dbc.h>

#include <sstream>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  momenta::dbc::Database db;
  try {
    db = momenta::dbc::parse_dbc(in, "fuzz.dbc");
  } catch (const momenta::dbc::DbcError& e) {
    if (std::string(e.what()).empty()) fuzz::fail("DbcError without a message");
    return 0;
  }
  std::uint8_t zeros[64] = {};
  std::uint8_t ones[64];
  for (auto& b : ones) b = 0xFF;
  for (const auto& m : db.messages) {
    for (const auto& s : m.signals) {
      for (int len : {8, 64}) {
        if (!momenta::dbc::fits(s, len)) continue;
        (void)momenta::dbc::decode_signal(s, zeros, len);
        (void)momenta::dbc::decode_signal(s, ones, len);
        (void)momenta::dbc::signal_present(m, s, ones, len);
      }
    }
  }
  return 0;
}
