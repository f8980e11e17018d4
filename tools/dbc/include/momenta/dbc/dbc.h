// Momenta host tool — a small, generic DBC reader and candump log parser.
//
// Reads the parts of a Vector DBC file that say how to turn frames into values: BO_
// (messages), SG_ (signals: little/big endian, signed/unsigned, factor/offset, [min|max],
// unit, multiplexing M/mN), SIG_VALTYPE_ (IEEE float/double signals), VAL_ (value names),
// CM_ (comments), BA_ "VFrameFormat" (CAN FD messages). Other statements (VERSION, NS_, BS_,
// BU_, BA_DEF_, BA_DEF_DEF_, VAL_TABLE_, ...) are recognised and skipped. Any line it cannot
// read is an error "file:line: reason" (DbcError), never skipped silently.
//
// Host code: std::string/std::vector and exceptions are fine here (not product code).
// Independent of protocol's C++ codec on purpose: tests compare the two.
#pragma once

#include <cstdint>
#include <istream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace momenta {
namespace dbc {

struct DbcError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A frame holds at most 64 bytes (CAN FD): every start bit, length and size read from a
// DBC is range-checked against these before it is narrowed to an int.
constexpr int kMaxFrameBytes = 64;
constexpr int kMaxFrameBits = 8 * kMaxFrameBytes;

enum class ValueType { kInteger, kFloat32, kFloat64 };

struct Signal {
  std::string name;
  int start_bit = 0;          // DBC start bit: LSB (little endian) or MSB (big endian, sawtooth)
  int length = 0;             // 1..64
  bool little_endian = true;  // @1 Intel, @0 Motorola
  bool is_signed = false;     // '-'
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;       // min == max == 0: no range given (DBC convention)
  std::string unit;
  std::vector<std::string> receivers;
  bool is_multiplexor = false;          // "M"
  std::optional<std::int64_t> mux_value;  // "mN": present only when the multiplexor == N
  ValueType value_type = ValueType::kInteger;
  std::map<std::int64_t, std::string> value_names;  // VAL_
  std::string comment;                              // CM_ SG_
  std::map<std::string, std::string> attributes;    // BA_ "name" SG_ id signal value (strings, integers as text)

  bool has_range() const { return !(minimum == 0.0 && maximum == 0.0); }
  // Frame bit positions occupied, in order from the raw value's LSB to its MSB; empty when
  // start_bit is outside 0..kMaxFrameBits-1 or length outside 1..64 (fits() is then false).
  std::vector<int> bit_positions() const;
};

struct Message {
  std::uint32_t id = 0;  // without the DBC's extended flag (bit 31)
  bool extended = false;
  std::string name;
  int size = 0;          // bytes (DLC of the DBC, up to 64 for CAN FD)
  std::string transmitter;
  bool fd = false;       // BA_ "VFrameFormat" ... *_FD, or size > 8
  std::vector<Signal> signals;
  std::string comment;
  std::map<std::string, std::string> attributes;  // BA_ "name" BO_ id value (strings, integers as text)
  int source_line = 0;

  const Signal* signal(const std::string& signal_name) const;
};

struct Database {
  std::vector<Message> messages;
  std::string source;
  const Message* find(std::uint32_t id, bool extended) const;
  const Message* find(const std::string& name) const;
};

// Parses DBC text; `source` names it in errors ("file:line: reason").
Database parse_dbc(std::istream& in, const std::string& source);
Database load_dbc(const std::string& path);

// Raw field value (bits assembled LSB first; not sign-extended).
std::uint64_t extract_raw(const Signal& s, const std::uint8_t* data, int length);
// Physical value: sign extension, float types, raw·factor + offset. `data` must hold the
// signal's bits (check fits()).
double decode_signal(const Signal& s, const std::uint8_t* data, int length);
// Writes a physical value (rounded to the nearest count; throws DbcError when the count
// does not fit the field). Used by tests to build frames the "DBC way".
void encode_signal(const Signal& s, double physical, std::uint8_t* data, int length);
bool fits(const Signal& s, int length_bytes);
// True when the signal is present in this frame (not multiplexed, or the multiplexor matches).
bool signal_present(const Message& m, const Signal& s, const std::uint8_t* data, int length);

// One line of `candump -L` (also `candump -l` files):
//   (1700000000.123456) vcan0 123#DEADBEEF         classic (3 hex digits: standard id)
//   (1700000000.123456) vcan0 12345678#00          extended (8 hex digits)
//   (1700000000.123456) vcan0 123##1DEADBEEF       CAN FD, first nibble = FD flags (1 = BRS)
//   (1700000000.123456) vcan0 123#R  / 123#R5      remote request
//   (1700000000.123456) vcan0 20000080#0000...     error frame (CAN_ERR_FLAG in the id)
struct LogFrame {
  double t_s = 0.0;
  std::string t_text;  // the timestamp as written
  std::string interface;
  std::uint32_t id = 0;  // without flags
  bool extended = false;
  bool fd = false;
  bool bit_rate_switch = false;
  bool error_state_indicator = false;
  bool remote = false;
  bool error = false;
  std::vector<std::uint8_t> data;
};
// Throws DbcError("reason") (without file:line: the caller adds them) on a malformed line.
LogFrame parse_candump_line(const std::string& line);

}  // namespace dbc
}  // namespace momenta
