// URDF front end (codegen/src/urdf_chain.cpp, load_chain). Input: a first line
// "ROOT TIP", then the URDF text. Any input must give true, or false with a located
// error (InputError::reason non-empty); never a crash, sanitizer report or exception.
#include "fuzz_support.h"

#include <chain.h>

#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static fuzz::TempFile file(".urdf");
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t eol = text.find('\n');
  if (eol == std::string::npos) return -1;  // not in the input format: not added to the corpus
  const std::string head = text.substr(0, eol);
  const std::size_t space = head.find(' ');
  if (space == std::string::npos) return -1;
  momenta::codegen::ChainRequest request;
  request.root_link = head.substr(0, space);
  request.tip_link = head.substr(space + 1);
  const std::string body = text.substr(eol + 1);
  request.urdf_path = file.write(reinterpret_cast<const std::uint8_t*>(body.data()), body.size());
  momenta::codegen::Chain chain;
  momenta::codegen::InputError err;
  if (!momenta::codegen::load_chain(request, chain, err)) {
    if (err.reason.empty()) fuzz::fail("load_chain returned false without a reason");
  } else if (chain.joints.empty() && chain.root_link != chain.tip_link) {
    fuzz::fail("load_chain accepted a chain with no joints between distinct links");
  }
  return 0;
}
