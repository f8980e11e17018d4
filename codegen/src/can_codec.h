// codegen: momenta.dbc -> the text of momenta/protocol/generated_codec.h (the CAN codec).
//
// Layouts (start bit, length, sign, factor, offset, [min|max], frame length, CAN FD, id) come
// from the DBC as read by tools/dbc's reader; how they become C++ comes from the DBC's own
// string attributes (protocol/README.md "Generated codec"):
//   BA_ "MomentaStruct" BO_ id "Name"   messages sharing a name are one struct (a family:
//                                       same signals, consecutive ids), e.g. JointState0..7
//   BA_ "MomentaIndex"  BO_ id "int joint" / "bool high"   the family member's index field
//   BA_ "MomentaType"   SG_ id sig "T"  the field's C++ type: an enum of the catalogue, bool,
//                                       int, FaultWord (else: scalar S or an unsigned integer)
//   BA_ "MomentaField"  SG_ id sig "f"  the field's name (default: the signal's; J<k>_x and
//                                       renamed r0..r3 become arrays)
//   BA_ "GenSigStartValue" SG_ id sig n the field's default, in raw counts
#pragma once

#include <string>

#include <momenta/dbc/dbc.h>

namespace momenta::codegen {

struct CodecOptions {
  std::string dbc_name;  // file name only (output must not depend on paths)
  std::string dbc_hash;  // "fnv1a64:..." of the DBC bytes
  std::string command;   // how to regenerate
  std::uint32_t base_id = 0x100;  // the DBC's ids are base_id + offset (IdMap default, node 0)
};

// Deterministic: the same DBC gives byte-identical text. Throws std::runtime_error naming the
// message/signal and why when the DBC cannot be expressed (unknown type, broken family, ...).
std::string generate_can_codec(const dbc::Database& db, const CodecOptions& options);

}  // namespace momenta::codegen
