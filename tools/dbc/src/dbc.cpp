// Momenta host tool — DBC reader and candump line parser (see include/momenta/dbc/dbc.h).
#include "momenta/dbc/dbc.h"

#include <bitset>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <sys/stat.h>

namespace momenta {
namespace dbc {
namespace {

[[noreturn]] void fail_at(const std::string& source, int line, const std::string& why) {
  throw DbcError(source + ":" + std::to_string(line) + ": " + why);
}

// Cursor over one statement's text. Every read either succeeds or throws with a reason.
class Scanner {
 public:
  Scanner(const std::string& text, const std::string& source, int line)
      : text_(text), source_(source), line_(line) {}

  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  char peek() {
    skip_space();
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }
  void expect(char c, const char* what) {
    skip_space();
    if (pos_ >= text_.size() || text_[pos_] != c) {
      error(std::string("expected '") + c + "' " + what + near());
    }
    ++pos_;
  }
  bool accept(char c) {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  std::string identifier(const char* what) {
    skip_space();
    const std::size_t b = pos_;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')) ++pos_;
    if (b == pos_) error(std::string("expected ") + what + near());
    return text_.substr(b, pos_ - b);
  }
  std::uint64_t unsigned_integer(const char* what) {
    skip_space();
    const std::size_t b = pos_;
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    if (b == pos_) error(std::string("expected ") + what + " (an unsigned integer)" + near());
    const std::string digits = text_.substr(b, pos_ - b);
    errno = 0;
    const unsigned long long v = std::strtoull(digits.c_str(), nullptr, 10);
    if (errno == ERANGE) error(std::string(what) + " '" + digits + "' is too large");
    return v;
  }
  // INT64_MIN .. INT64_MAX. The magnitude is range-checked before the sign is applied:
  // negating 2^63 as an int64 was undefined behaviour (issue 13).
  std::int64_t signed_integer(const char* what) {
    skip_space();
    bool negative = false;
    if (pos_ < text_.size() && (text_[pos_] == '-' || text_[pos_] == '+')) negative = text_[pos_++] == '-';
    const std::uint64_t v = unsigned_integer(what);
    constexpr std::uint64_t kMaxMagnitude = std::uint64_t{1} << 63;  // |INT64_MIN|
    if (v > (negative ? kMaxMagnitude : kMaxMagnitude - 1)) {
      error(std::string(what) + " '" + (negative ? "-" : "") + std::to_string(v) + "' outside the 64-bit signed range");
    }
    if (!negative) return static_cast<std::int64_t>(v);
    return v == kMaxMagnitude ? INT64_MIN : -static_cast<std::int64_t>(v);
  }
  // An unsigned field with an inclusive upper bound, checked before any narrowing cast
  // (a start bit 4294967296 used to wrap to 0 through static_cast<int>; issue 13).
  int bounded_integer(const char* what, std::uint64_t max) {
    const std::uint64_t v = unsigned_integer(what);
    if (v > max) error(std::string(what) + " " + std::to_string(v) + " above " + std::to_string(max));
    return static_cast<int>(v);
  }
  double number(const char* what) {
    skip_space();
    const char* begin = text_.c_str() + pos_;
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (end == begin) error(std::string("expected ") + what + " (a number)" + near());
    if (!std::isfinite(v)) error(std::string(what) + " is not finite");
    pos_ += static_cast<std::size_t>(end - begin);
    return v;
  }
  std::string quoted(const char* what) {
    skip_space();
    if (pos_ >= text_.size() || text_[pos_] != '"') error(std::string("expected ") + what + " (a quoted string)" + near());
    const std::size_t close = text_.find('"', pos_ + 1);
    if (close == std::string::npos) error(std::string("unterminated string in ") + what);
    std::string s = text_.substr(pos_ + 1, close - pos_ - 1);
    pos_ = close + 1;
    return s;
  }
  char raw_char(const char* what) {
    if (pos_ >= text_.size()) error(std::string("expected ") + what);
    return text_[pos_++];
  }
  std::string rest() {
    skip_space();
    std::string r = text_.substr(pos_);
    pos_ = text_.size();
    return r;
  }
  [[noreturn]] void error(const std::string& why) const { fail_at(source_, line_, why); }

 private:
  std::string near() const {
    if (pos_ >= text_.size()) return " at the end of the statement";
    return " near '" + text_.substr(pos_, 12) + "'";
  }
  const std::string& text_;
  const std::string& source_;
  int line_;
  std::size_t pos_ = 0;
};

bool starts_with_keyword(const std::string& text, const char* keyword) {
  const std::size_t n = std::strlen(keyword);
  if (text.compare(0, n, keyword) != 0) return false;
  return text.size() == n || std::isspace(static_cast<unsigned char>(text[n])) || text[n] == ':';
}

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// Statements that run until a ';' outside quotes (and may span lines).
const char* const kSemicolonStatements[] = {"CM_", "BA_DEF_DEF_REL_", "BA_DEF_DEF_", "BA_DEF_REL_", "BA_DEF_",
                                            "BA_REL_", "BA_", "VAL_TABLE_", "VAL_", "SIG_VALTYPE_",
                                            "SIG_GROUP_", "BO_TX_BU_", "EV_", "ENVVAR_DATA_", "SGTYPE_",
                                            "SIG_TYPE_REF_", "CAT_DEF_", "CAT_", "FILTER", "SG_MUL_VAL_"};
const char* const kSkippedLineStatements[] = {"VERSION", "BS_", "BU_", "NS_"};

// Whether a statement's text so far has a ';' outside quotes. Incremental: each line of a
// multi-line statement is scanned once, carrying the quote state (a 40,000-line CM_ took
// 8 s when the whole statement was rescanned after every line; issue 13).
class StatementEnd {
 public:
  bool feed(const std::string& text) {
    for (char c : text) {
      if (c == '"') in_string_ = !in_string_;
      if (c == ';' && !in_string_) complete_ = true;
    }
    return complete_;
  }

 private:
  bool in_string_ = false;
  bool complete_ = false;
};

// One line from the stream without its LF / CR LF end. A CR anywhere else means CR-only
// (classic Mac) line ends or a stray control byte: the whole file used to be read as one
// VERSION line, skipped, so the DBC "parsed" with no messages (issue 13).
bool next_line(std::istream& in, std::string& line, const std::string& source, int line_no) {
  if (!std::getline(in, line)) return false;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.find('\r') != std::string::npos) {
    fail_at(source, line_no, "carriage return inside the line (CR-only line ends?); use LF or CR LF line ends");
  }
  return true;
}

// Lookups the parser needs per statement, kept out of Database so that every lookup is
// O(log n): linear scans made a DBC with many messages / signals quadratic.
struct ParseIndex {
  std::map<std::uint64_t, std::size_t> message_by_dbc_id;
  std::set<std::string> message_names;
  std::vector<std::map<std::string, std::size_t>> signal_by_name;  // per message
  // Bits in use in the current message: by plain signals (and the multiplexor), by each
  // multiplexed value, and by any multiplexed value.
  std::bitset<kMaxFrameBits> plain_bits, any_mux_bits;
  std::map<std::int64_t, std::bitset<kMaxFrameBits>> mux_bits;
};

Message* message_by_dbc_id(Database& db, const ParseIndex& index, std::uint64_t dbc_id) {
  const auto it = index.message_by_dbc_id.find(dbc_id);
  return it == index.message_by_dbc_id.end() ? nullptr : &db.messages[it->second];
}

Signal* signal_by_name(Database& db, const ParseIndex& index, const Message& m, const std::string& name) {
  const auto mi = static_cast<std::size_t>(&m - db.messages.data());
  const auto& names = index.signal_by_name[mi];
  const auto it = names.find(name);
  return it == names.end() ? nullptr : &db.messages[mi].signals[it->second];
}

void parse_signal(Scanner& sc, Database& db, ParseIndex& index, Message& m) {
  Signal s;
  s.name = sc.identifier("signal name");
  if (sc.peek() != ':') {
    const std::string mux = sc.identifier("multiplexer indicator (M or m<value>)");
    if (mux == "M") {
      s.is_multiplexor = true;
    } else if (mux.size() > 1 && mux[0] == 'm' &&
               mux.find_first_not_of("0123456789", 1) == std::string::npos) {
      try {
        s.mux_value = std::stoll(mux.substr(1));
      } catch (const std::out_of_range&) {  // was an uncaught exception (abort)
        sc.error("signal " + s.name + ": multiplexer value '" + mux.substr(1) + "' out of range (at most " +
                 std::to_string(INT64_MAX) + ")");
      }
    } else {
      sc.error("signal " + s.name + ": multiplexer indicator '" + mux +
               "' not supported (M, m<value>; extended multiplexing is not)");
    }
  }
  sc.expect(':', "after the signal name");
  s.start_bit = sc.bounded_integer("start bit", kMaxFrameBits - 1);
  sc.expect('|', "between start bit and length");
  s.length = sc.bounded_integer("signal length", 64);
  sc.expect('@', "before the byte order");
  const char order = sc.raw_char("byte order 0 or 1");
  if (order != '0' && order != '1') sc.error("signal " + s.name + ": byte order must be 0 (big endian) or 1 (little endian)");
  s.little_endian = order == '1';
  const char sign = sc.raw_char("sign + or -");
  if (sign != '+' && sign != '-') sc.error("signal " + s.name + ": value type must be + (unsigned) or - (signed)");
  s.is_signed = sign == '-';
  sc.expect('(', "before factor,offset");
  s.factor = sc.number("factor");
  sc.expect(',', "between factor and offset");
  s.offset = sc.number("offset");
  sc.expect(')', "after factor,offset");
  sc.expect('[', "before [min|max]");
  s.minimum = sc.number("minimum");
  sc.expect('|', "between minimum and maximum");
  s.maximum = sc.number("maximum");
  sc.expect(']', "after [min|max]");
  s.unit = sc.quoted("unit");
  std::string receivers = sc.rest();
  std::stringstream rs(receivers);
  std::string r;
  while (std::getline(rs, r, ',')) {
    r = trim(r);
    if (!r.empty()) s.receivers.push_back(r);
  }
  if (s.length < 1 || s.length > 64) sc.error("signal " + s.name + ": length " + std::to_string(s.length) + " outside 1..64");
  if (s.factor == 0.0) sc.error("signal " + s.name + ": factor 0");
  if (s.minimum > s.maximum) sc.error("signal " + s.name + ": minimum above maximum");
  if (!fits(s, m.size)) {
    sc.error("signal " + s.name + ": bits outside the " + std::to_string(m.size) + "-byte message " + m.name);
  }
  auto& names = index.signal_by_name[static_cast<std::size_t>(&m - db.messages.data())];
  if (names.count(s.name) != 0) sc.error("signal " + s.name + " defined twice in message " + m.name);
  // Overlap check: two signals may share bits only when multiplexed against each other.
  // Against the bit sets (one pass per signal); the list is searched only to name the
  // signal in the error.
  std::bitset<kMaxFrameBits> bits;
  for (int b : s.bit_positions()) bits.set(static_cast<std::size_t>(b));
  const std::bitset<kMaxFrameBits> taken =
      index.plain_bits | (s.mux_value ? index.mux_bits[*s.mux_value] : index.any_mux_bits);
  if ((bits & taken).any()) {
    for (const Signal& o : m.signals) {
      if (s.mux_value && o.mux_value && *s.mux_value != *o.mux_value) continue;
      for (int b : o.bit_positions()) {
        if (bits.test(static_cast<std::size_t>(b))) {
          sc.error("signal " + s.name + " overlaps signal " + o.name + " at bit " + std::to_string(b));
        }
      }
    }
  }
  if (s.mux_value) {
    index.mux_bits[*s.mux_value] |= bits;
    index.any_mux_bits |= bits;
  } else {
    index.plain_bits |= bits;
  }
  names.emplace(s.name, m.signals.size());
  m.signals.push_back(s);
}

void parse_comment(Scanner& sc, Database& db, const ParseIndex& index) {
  if (sc.peek() == '"') {  // network comment
    sc.quoted("comment");
    return;
  }
  const std::string kind = sc.identifier("comment object (BU_, BO_, SG_, EV_ or a string)");
  if (kind == "BU_" || kind == "EV_") {
    sc.identifier("name");
    sc.quoted("comment");
    return;
  }
  if (kind != "BO_" && kind != "SG_") sc.error("unknown comment object '" + kind + "'");
  const std::uint64_t id = sc.unsigned_integer("message id");
  Message* m = message_by_dbc_id(db, index, id);
  if (m == nullptr) sc.error("comment for unknown message id " + std::to_string(id));
  if (kind == "BO_") {
    m->comment = sc.quoted("comment");
    return;
  }
  const std::string name = sc.identifier("signal name");
  std::string text = sc.quoted("comment");
  Signal* s = signal_by_name(db, index, *m, name);
  if (s == nullptr) sc.error("comment for unknown signal " + name + " in message " + m->name);
  s->comment = text;
}

void parse_value_names(Scanner& sc, Database& db, const ParseIndex& index) {
  const std::uint64_t id = sc.unsigned_integer("message id");
  Message* m = message_by_dbc_id(db, index, id);
  if (m == nullptr) sc.error("value names for unknown message id " + std::to_string(id));
  const std::string name = sc.identifier("signal name");
  Signal* target = signal_by_name(db, index, *m, name);
  if (target == nullptr) sc.error("value names for unknown signal " + name + " in message " + m->name);
  while (!sc.at_end()) {
    const std::int64_t v = sc.signed_integer("value");
    target->value_names[v] = sc.quoted("value name");
  }
}

void parse_attribute(Scanner& sc, Database& db, const ParseIndex& index, const std::vector<std::string>& frame_formats) {
  const std::string attr = sc.quoted("attribute name");
  if (sc.peek() == '"' || sc.peek() == '-' || std::isdigit(static_cast<unsigned char>(sc.peek()))) return;  // network
  const std::string object = sc.identifier("attribute object");
  if (attr != "VFrameFormat") {
    // String and integer attributes of a message or a signal are kept (the codec generator reads its
    // Momenta* hints from them); any other value type or object is skipped, as before.
    if (object != "BO_" && object != "SG_") return;
    if (!std::isdigit(static_cast<unsigned char>(sc.peek()))) return;
    Message* m = message_by_dbc_id(db, index, sc.unsigned_integer("message id"));
    std::string signal_name;
    if (object == "SG_") signal_name = sc.identifier("signal name");
    if (m == nullptr) return;
    std::string value;
    if (sc.peek() == '"') {
      value = sc.quoted("attribute value");
    } else if (sc.peek() == '-' || std::isdigit(static_cast<unsigned char>(sc.peek()))) {
      value = std::to_string(sc.signed_integer("attribute value"));  // INT / HEX attributes
    } else {
      return;
    }
    if (object == "BO_") {
      m->attributes[attr] = value;
      return;
    }
    for (Signal& s : m->signals) {
      if (s.name == signal_name) s.attributes[attr] = value;
    }
    return;
  }
  if (object != "BO_") return;
  const std::uint64_t id = sc.unsigned_integer("message id");
  Message* m = message_by_dbc_id(db, index, id);
  if (m == nullptr) sc.error("attribute for unknown message id " + std::to_string(id));
  std::string format;
  if (sc.peek() == '"') {
    format = sc.quoted("frame format");
  } else {
    const std::uint64_t index = sc.unsigned_integer("frame format index");
    if (index < frame_formats.size()) {
      format = frame_formats[index];
    } else if (index == 14 || index == 15) {  // Vector's StandardCAN_FD / ExtendedCAN_FD
      format = index == 14 ? "StandardCAN_FD" : "ExtendedCAN_FD";
    } else {
      sc.error("VFrameFormat index " + std::to_string(index) + " not defined");
    }
  }
  m->fd = format.size() >= 3 && format.compare(format.size() - 3, 3, "_FD") == 0;
}

std::vector<std::string> parse_frame_format_enum(Scanner& sc) {
  std::vector<std::string> names;
  if (sc.peek() != '"') sc.identifier("attribute object");
  if (sc.quoted("attribute name") != "VFrameFormat") return names;
  if (sc.identifier("attribute type") != "ENUM") sc.error("VFrameFormat must be an ENUM");
  while (sc.peek() == '"') {
    names.push_back(sc.quoted("enum value"));
    if (!sc.accept(',')) break;
  }
  return names;
}

void parse_value_type(Scanner& sc, Database& db, const ParseIndex& index) {
  const std::uint64_t id = sc.unsigned_integer("message id");
  Message* m = message_by_dbc_id(db, index, id);
  if (m == nullptr) sc.error("SIG_VALTYPE_ for unknown message id " + std::to_string(id));
  const std::string name = sc.identifier("signal name");
  sc.accept(':');
  const std::uint64_t t = sc.unsigned_integer("value type 0, 1 or 2");
  if (Signal* found = signal_by_name(db, index, *m, name)) {
    Signal& s = *found;
    if (t == 1 && s.length != 32) sc.error("float signal " + name + " must be 32 bits");
    if (t == 2 && s.length != 64) sc.error("double signal " + name + " must be 64 bits");
    if (t > 2) sc.error("SIG_VALTYPE_ " + std::to_string(t) + " is not 0, 1 or 2");
    s.value_type = t == 1 ? ValueType::kFloat32 : t == 2 ? ValueType::kFloat64 : ValueType::kInteger;
    return;
  }
  sc.error("SIG_VALTYPE_ for unknown signal " + name);
}

}  // namespace

std::vector<int> Signal::bit_positions() const {
  std::vector<int> bits;
  // Outside these ranges `start_bit + i` / `pos + 15` could overflow an int: no bits, and
  // fits() is false (a DBC read by parse_dbc never gets here).
  if (start_bit < 0 || start_bit >= kMaxFrameBits || length < 1 || length > 64) return bits;
  bits.reserve(static_cast<std::size_t>(length));
  if (little_endian) {
    for (int i = 0; i < length; ++i) bits.push_back(start_bit + i);
    return bits;
  }
  // Motorola: the start bit is the MSB; walk towards the LSB in the "sawtooth" numbering
  // (bit 7 of byte 0 is followed by bit 0 of byte 0, then bit 15 = bit 7 of byte 1, ...).
  std::vector<int> msb_first;
  int pos = start_bit;
  for (int i = 0; i < length; ++i) {
    msb_first.push_back(pos);
    pos = (pos % 8 == 0) ? pos + 15 : pos - 1;
  }
  bits.assign(msb_first.rbegin(), msb_first.rend());
  return bits;
}

const Signal* Message::signal(const std::string& signal_name) const {
  for (const Signal& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

const Message* Database::find(std::uint32_t id, bool extended) const {
  for (const Message& m : messages) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

const Message* Database::find(const std::string& name) const {
  for (const Message& m : messages) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

bool fits(const Signal& s, int length_bytes) {
  if (length_bytes < 0 || length_bytes > kMaxFrameBytes) return false;  // 8 * length_bytes stays an int
  if (s.start_bit < 0 || s.start_bit >= 8 * length_bytes || s.length < 1 || s.length > 64) return false;
  for (int b : s.bit_positions()) {
    if (b < 0 || b >= 8 * length_bytes) return false;
  }
  return true;
}

Database parse_dbc(std::istream& in, const std::string& source) {
  Database db;
  db.source = source;
  std::vector<std::string> frame_formats;
  std::string line;
  int line_no = 0;
  bool in_ns_block = false;
  Message* current = nullptr;
  ParseIndex index;
  while (next_line(in, line, source, line_no + 1)) {
    ++line_no;
    const std::string text = trim(line);
    if (text.empty() || text.compare(0, 2, "//") == 0) {
      in_ns_block = false;
      continue;
    }
    const bool indented = std::isspace(static_cast<unsigned char>(line[0])) != 0;
    if (in_ns_block && indented && text.find_first_of(" \t:;\"") == std::string::npos) continue;
    in_ns_block = false;

    if (starts_with_keyword(text, "SG_")) {
      if (current == nullptr) fail_at(source, line_no, "SG_ outside a BO_ message");
      Scanner sc(text, source, line_no);
      sc.identifier("SG_");
      parse_signal(sc, db, index, *current);
      continue;
    }
    if (starts_with_keyword(text, "BO_")) {
      Scanner sc(text, source, line_no);
      sc.identifier("BO_");
      const std::uint64_t dbc_id = sc.unsigned_integer("message id");
      Message m;
      m.extended = (dbc_id & 0x80000000u) != 0;
      m.id = static_cast<std::uint32_t>(dbc_id & 0x1FFFFFFFu);
      if (dbc_id > 0xFFFFFFFFu || (!m.extended && m.id > 0x7FFu) || (dbc_id & 0x60000000u) != 0) {
        sc.error("message id " + std::to_string(dbc_id) + " is not an 11-bit id or a 29-bit id with bit 31 set");
      }
      m.name = sc.identifier("message name");
      sc.expect(':', "after the message name");
      const std::uint64_t size = sc.unsigned_integer("message size");
      if (size > kMaxFrameBytes) sc.error("message " + m.name + ": size " + std::to_string(size) + " above 64 bytes");
      m.size = static_cast<int>(size);
      m.fd = m.size > 8;
      m.transmitter = sc.at_end() ? std::string() : sc.identifier("transmitter");
      if (!sc.at_end()) sc.error("unexpected text after the transmitter: '" + sc.rest() + "'");
      m.source_line = line_no;
      if (message_by_dbc_id(db, index, dbc_id) != nullptr) sc.error("message id " + std::to_string(dbc_id) + " defined twice");
      if (!index.message_names.insert(m.name).second) sc.error("message name " + m.name + " defined twice");
      index.message_by_dbc_id.emplace(dbc_id, db.messages.size());
      index.signal_by_name.emplace_back();
      index.plain_bits.reset();
      index.any_mux_bits.reset();
      index.mux_bits.clear();
      db.messages.push_back(m);
      current = &db.messages.back();
      continue;
    }
    current = nullptr;

    bool skipped = false;
    for (const char* k : kSkippedLineStatements) {
      if (starts_with_keyword(text, k)) {
        skipped = true;
        if (std::strcmp(k, "NS_") == 0) in_ns_block = true;
      }
    }
    if (skipped) continue;

    const char* statement = nullptr;
    for (const char* k : kSemicolonStatements) {
      if (starts_with_keyword(text, k)) {
        statement = k;
        break;
      }
    }
    if (statement == nullptr) {
      fail_at(source, line_no, "unknown statement '" + text.substr(0, text.find_first_of(" \t")) + "'");
    }
    const int first_line = line_no;
    std::string full = text;
    StatementEnd end;
    bool closed = end.feed(text);
    while (!closed) {
      if (!next_line(in, line, source, line_no + 1)) {
        fail_at(source, first_line, std::string(statement) + " statement without a closing ';'");
      }
      ++line_no;
      full += "\n";
      full += line;
      closed = end.feed(line);
    }
    full = full.substr(0, full.rfind(';'));
    Scanner sc(full, source, first_line);
    sc.identifier(statement);
    const std::string kind = statement;
    if (kind == "CM_") {
      parse_comment(sc, db, index);
    } else if (kind == "VAL_") {
      parse_value_names(sc, db, index);
    } else if (kind == "BA_DEF_") {
      const std::vector<std::string> f = parse_frame_format_enum(sc);
      if (!f.empty()) frame_formats = f;
      continue;
    } else if (kind == "BA_") {
      parse_attribute(sc, db, index, frame_formats);
      continue;
    } else if (kind == "SIG_VALTYPE_") {
      parse_value_type(sc, db, index);
    } else if (kind == "SG_MUL_VAL_") {
      sc.error("extended multiplexing (SG_MUL_VAL_) is not supported");
    } else {
      continue;  // attribute definitions, value tables, groups: not needed to decode
    }
    if (!sc.at_end()) sc.error("unexpected text at the end of " + kind + ": '" + sc.rest() + "'");
  }
  if (in.bad()) fail_at(source, line_no + 1, "read error");
  for (const Message& m : db.messages) {
    int multiplexors = 0;
    for (const Signal& s : m.signals) multiplexors += s.is_multiplexor ? 1 : 0;
    for (const Signal& s : m.signals) {
      if (s.mux_value && multiplexors != 1) {
        fail_at(source, m.source_line, "message " + m.name + ": multiplexed signal " + s.name + " needs exactly one M signal");
      }
    }
  }
  return db;
}

Database load_dbc(const std::string& path) {
  // An ifstream opens a directory and then reads nothing: it parsed as an empty DBC.
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw DbcError(path + ": is a directory, not a DBC file");
  std::ifstream in(path);
  if (!in) throw DbcError(path + ": cannot open the DBC file");
  return parse_dbc(in, path);
}

std::uint64_t extract_raw(const Signal& s, const std::uint8_t* data, int length) {
  if (!fits(s, length)) throw DbcError("signal " + s.name + " does not fit a " + std::to_string(length) + "-byte frame");
  std::uint64_t raw = 0;
  int i = 0;
  for (int b : s.bit_positions()) {
    if ((data[b / 8] >> (b % 8)) & 1u) raw |= std::uint64_t{1} << i;
    ++i;
  }
  return raw;
}

double decode_signal(const Signal& s, const std::uint8_t* data, int length) {
  const std::uint64_t raw = extract_raw(s, data, length);
  if (s.value_type == ValueType::kFloat32) {
    const auto bits32 = static_cast<std::uint32_t>(raw);
    float f;
    std::memcpy(&f, &bits32, sizeof f);
    return static_cast<double>(f) * s.factor + s.offset;
  }
  if (s.value_type == ValueType::kFloat64) {
    double d;
    std::memcpy(&d, &raw, sizeof d);
    return d * s.factor + s.offset;
  }
  if (s.is_signed && s.length < 64 && ((raw >> (s.length - 1)) & 1u)) {
    const auto value = static_cast<std::int64_t>(raw) - static_cast<std::int64_t>(std::uint64_t{1} << s.length);
    return static_cast<double>(value) * s.factor + s.offset;
  }
  if (s.is_signed) return static_cast<double>(static_cast<std::int64_t>(raw)) * s.factor + s.offset;
  return static_cast<double>(raw) * s.factor + s.offset;
}

void encode_signal(const Signal& s, double physical, std::uint8_t* data, int length) {
  if (!fits(s, length)) throw DbcError("signal " + s.name + " does not fit a " + std::to_string(length) + "-byte frame");
  std::uint64_t raw = 0;
  if (s.value_type == ValueType::kFloat32) {
    const float f = static_cast<float>((physical - s.offset) / s.factor);
    std::uint32_t b;
    std::memcpy(&b, &f, sizeof b);
    raw = b;
  } else if (s.value_type == ValueType::kFloat64) {
    const double d = (physical - s.offset) / s.factor;
    std::memcpy(&raw, &d, sizeof raw);
  } else {
    const long double counts = std::round(static_cast<long double>(physical - s.offset) / s.factor);
    const long double lo = s.is_signed ? -std::ldexp(1.0L, s.length - 1) : 0.0L;
    const long double hi = s.is_signed ? std::ldexp(1.0L, s.length - 1) - 1 : std::ldexp(1.0L, s.length) - 1;
    if (!(counts >= lo && counts <= hi)) {
      throw DbcError("value " + std::to_string(physical) + " does not fit signal " + s.name);
    }
    raw = counts < 0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(counts))
                     : static_cast<std::uint64_t>(counts);
  }
  int i = 0;
  for (int b : s.bit_positions()) {
    const auto mask = static_cast<std::uint8_t>(1u << (b % 8));
    if ((raw >> i) & 1u) {
      data[b / 8] = static_cast<std::uint8_t>(data[b / 8] | mask);
    } else {
      data[b / 8] = static_cast<std::uint8_t>(data[b / 8] & ~mask);
    }
    ++i;
  }
}

bool signal_present(const Message& m, const Signal& s, const std::uint8_t* data, int length) {
  if (!s.mux_value) return true;
  for (const Signal& o : m.signals) {
    if (o.is_multiplexor) return static_cast<std::int64_t>(extract_raw(o, data, length)) == *s.mux_value;
  }
  return false;
}

namespace {
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::vector<std::uint8_t> hex_bytes(const std::string& hex, const char* what) {
  if (hex.size() % 2 != 0) throw DbcError(std::string(what) + " has an odd number of hex digits");
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int hi = hex_value(hex[i]);
    const int lo = hex_value(hex[i + 1]);
    if (hi < 0 || lo < 0) throw DbcError(std::string(what) + " has a non-hex character in '" + hex + "'");
    out.push_back(static_cast<std::uint8_t>(hi * 16 + lo));
  }
  return out;
}

bool valid_fd_length(std::size_t n) {
  return n <= 8 || n == 12 || n == 16 || n == 20 || n == 24 || n == 32 || n == 48 || n == 64;
}
}  // namespace

LogFrame parse_candump_line(const std::string& raw_line) {
  const std::string line = trim(raw_line);
  LogFrame f;
  if (line.empty() || line[0] != '(') throw DbcError("expected '(timestamp)' at the start of the line");
  const std::size_t close = line.find(')');
  if (close == std::string::npos) throw DbcError("timestamp without ')'");
  f.t_text = line.substr(1, close - 1);
  char* end = nullptr;
  f.t_s = std::strtod(f.t_text.c_str(), &end);
  if (f.t_text.empty() || end != f.t_text.c_str() + f.t_text.size() || !std::isfinite(f.t_s)) {
    throw DbcError("timestamp '" + f.t_text + "' is not a number");
  }
  std::istringstream rest(line.substr(close + 1));
  std::string frame, extra;
  if (!(rest >> f.interface >> frame)) throw DbcError("expected '<interface> <id>#<data>' after the timestamp");
  if (rest >> extra) {
    // candump -l may append the direction (T/R) for -x logs; anything else is an error.
    if (!(extra == "T" || extra == "R") || (rest >> extra)) throw DbcError("unexpected text after the frame: '" + extra + "'");
  }
  const std::size_t hash = frame.find('#');
  if (hash == std::string::npos) throw DbcError("frame '" + frame + "' has no '#'");
  const std::string id_text = frame.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8) {
    throw DbcError("identifier '" + id_text + "' must have 3 (standard) or 8 (extended) hex digits");
  }
  std::uint32_t id = 0;
  for (char c : id_text) {
    const int v = hex_value(c);
    if (v < 0) throw DbcError("identifier '" + id_text + "' is not hex");
    id = id * 16u + static_cast<std::uint32_t>(v);
  }
  if (id_text.size() == 8) {
    f.error = (id & 0x20000000u) != 0;  // CAN_ERR_FLAG
    f.extended = !f.error;
    if ((id & 0xC0000000u) != 0) throw DbcError("identifier '" + id_text + "' has EFF/RTR flag bits set");
    id &= 0x1FFFFFFFu;
  } else if (id > 0x7FFu) {
    throw DbcError("standard identifier '" + id_text + "' above 7FF");
  }
  f.id = id;
  std::string payload = frame.substr(hash + 1);
  if (!payload.empty() && payload[0] == '#') {  // CAN FD: flags nibble then data
    if (payload.size() < 2) throw DbcError("CAN FD frame without its flags digit");
    const int flags = hex_value(payload[1]);
    if (flags < 0) throw DbcError("CAN FD flags digit '" + payload.substr(1, 1) + "' is not hex");
    f.fd = true;
    f.bit_rate_switch = (flags & 0x1) != 0;
    f.error_state_indicator = (flags & 0x2) != 0;
    f.data = hex_bytes(payload.substr(2), "CAN FD data");
    if (!valid_fd_length(f.data.size())) {
      throw DbcError("CAN FD data length " + std::to_string(f.data.size()) + " is not a valid FD length");
    }
    return f;
  }
  if (!payload.empty() && (payload[0] == 'R' || payload[0] == 'r')) {
    f.remote = true;
    return f;
  }
  const std::size_t underscore = payload.find('_');  // len8_dlc suffix: data is still 8 bytes
  if (underscore != std::string::npos) payload = payload.substr(0, underscore);
  f.data = hex_bytes(payload, "data");
  if (f.data.size() > 8) throw DbcError("classic CAN data length " + std::to_string(f.data.size()) + " above 8 (use ## for FD)");
  return f;
}

}  // namespace dbc
}  // namespace momenta
