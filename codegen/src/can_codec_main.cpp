// momenta-can-codegen: momenta.dbc -> momenta/protocol/generated_codec.h (can_codec.h).
//
//   momenta-can-codegen --dbc FILE --out HEADER
//
// Exit 0 written, 2 bad input (unreadable or inexpressible DBC, bad arguments; nothing is
// written), 1 the output could not be written. The header is written to HEADER.tmp and renamed,
// so a failure never leaves half a header.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "can_codec.h"
#include "emit_header.h"

namespace {
int usage(const std::string& why) {
  std::cerr << "momenta-can-codegen: " << why << "\nusage: momenta-can-codegen --dbc FILE --out HEADER\n";
  return 2;
}
std::string base_name(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}
}  // namespace

int main(int argc, char** argv) {
  std::string dbc_path, out_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--dbc" || a == "--out") && i + 1 < argc) {
      (a == "--dbc" ? dbc_path : out_path) = argv[++i];
    } else {
      return usage("unknown or incomplete argument '" + a + "'");
    }
  }
  if (dbc_path.empty() || out_path.empty()) return usage("--dbc and --out are required");
  std::string text;
  try {
    std::ifstream in(dbc_path, std::ios::binary);
    if (!in) return usage(dbc_path + ": cannot open the DBC file");
    std::ostringstream bytes;
    bytes << in.rdbuf();
    std::istringstream parse(bytes.str());
    const momenta::dbc::Database db = momenta::dbc::parse_dbc(parse, dbc_path);
    momenta::codegen::CodecOptions o;
    o.dbc_name = base_name(dbc_path);
    o.dbc_hash = momenta::codegen::fnv1a64_hex(bytes.str());
    o.command = "protocol/regenerate.sh";
    text = momenta::codegen::generate_can_codec(db, o);
  } catch (const std::exception& e) {
    std::cerr << "momenta-can-codegen: " << e.what() << "\n";
    return 2;
  }
  const std::string tmp = out_path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      std::cerr << "momenta-can-codegen: " << out_path << ": cannot write\n";
      return 1;
    }
  }
  if (std::rename(tmp.c_str(), out_path.c_str()) != 0) {
    std::remove(tmp.c_str());
    std::cerr << "momenta-can-codegen: " << out_path << ": cannot write\n";
    return 1;
  }
  return 0;
}
