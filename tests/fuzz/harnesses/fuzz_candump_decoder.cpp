// candump log decoder (tools/dbc/src/decode_main.cpp, the whole CLI path, compiled with
// main renamed) with the Momenta catalogue DBC: any log decodes with exit status 0 or 1
// (bad lines reported), never a crash or an escaping exception. The parse_candump_line
// contract is checked directly as well: a frame or DbcError, nothing else.
#include "fuzz_support.h"

#include <momenta/dbc/dbc.h>

#include <iostream>
#include <sstream>
#include <string>

int momenta_dbc_decode_main(int argc, char** argv);

namespace {
std::ostringstream sink;  // the decoder's stdout/stderr: not needed, kept off the terminal
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::cout.rdbuf(sink.rdbuf());
  std::cerr.rdbuf(sink.rdbuf());
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::TempFile file(".log");
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    try {
      const momenta::dbc::LogFrame f = momenta::dbc::parse_candump_line(line);
      if (f.data.size() > 64) fuzz::fail("parse_candump_line returned more than 64 bytes");
    } catch (const momenta::dbc::DbcError&) {
    }
  }
  std::string prog = "momenta-dbc-decode", opt = "--dbc", dbc = MOMENTA_ROOT "/protocol/momenta.dbc";
  std::string log = file.write(data, size);
  char* argv[] = {prog.data(), opt.data(), dbc.data(), log.data(), nullptr};
  const int rc = momenta_dbc_decode_main(4, argv);
  if (rc != 0 && rc != 1) fuzz::fail("momenta-dbc-decode: exit status other than 0/1 on a good DBC");
  sink.str("");
  return 0;
}
