// The Panda chain (robots/panda/panda.urdf, panda_link0 -> panda_link8) that several codegen
// tests build their graphs over, loaded through the front end. The including test target
// defines MOMENTA_PANDA_URDF (tests/codegen/CMakeLists.txt).
#pragma once

#include "chain.h"

// CppUTest last (its new macros break placement new in Eigen and the standard library).
#include <CppUTest/TestHarness.h>

namespace codegen_test {

inline momenta::codegen::Chain load_panda_chain() {
  momenta::codegen::ChainRequest req;
  req.urdf_path = MOMENTA_PANDA_URDF;
  req.root_link = "panda_link0";
  req.tip_link = "panda_link8";
  momenta::codegen::Chain chain;
  momenta::codegen::InputError err;
  CHECK_TRUE_TEXT(momenta::codegen::load_chain(req, chain, err), "the Panda URDF must load");
  return chain;
}

}  // namespace codegen_test
