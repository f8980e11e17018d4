// codegen: momenta.dbc -> generated CAN codec header (can_codec.h says what is read from where).
#include "can_codec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "emit_header.h"
#include "text_safety.h"

namespace momenta::codegen {
namespace {

using dbc::Database;
using dbc::Message;
using dbc::Signal;

[[noreturn]] void fail(const std::string& where, const std::string& why) {
  throw std::runtime_error(where + ": " + why);
}

bool is_identifier(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  if (!(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return s.find("__") == std::string::npos;
}

std::string attribute(const std::map<std::string, std::string>& a, const std::string& key) {
  const auto it = a.find(key);
  return it == a.end() ? std::string() : it->second;
}

std::string number(double v) { return double_literal(v); }

std::string hex(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%02Xu", v);
  return buf;
}

// "position_reference" -> "kPositionReference" (the catalogue's enumerator spelling).
std::string enumerator(const std::string& value_name) {
  std::string out = "k";
  bool upper = true;
  for (char c : value_name) {
    if (c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    upper = false;
  }
  return out;
}

enum class Kind { kScalar, kUnsigned, kInt, kBool, kEnum, kFaultWord };

struct Slot {
  const Signal* signal = nullptr;
  std::int64_t raw_min = 0, raw_max = 0;
  int index = 0;  // array element (0 for a plain field)
};

struct Field {
  std::string name;
  Kind kind = Kind::kScalar;
  std::string type;       // C++ type of one element ("S" for the scalar)
  std::int64_t offset = 0;  // integer fields: value = raw + offset
  bool array = false;
  bool per_joint = false;   // J<k>_ array gated by joint_count
  std::vector<Slot> slots;  // DBC order = index order
  std::string default_text;
};

struct Struct {
  std::string name;
  std::vector<const Message*> members;  // id order
  std::string index_type, index_name;   // family index ("" for a single message)
  std::vector<Field> fields;            // struct order (sequence last)
  std::vector<std::pair<const Signal*, std::size_t>> wire;  // DBC signal order -> field
  bool has_joint_count = false;
  std::uint32_t offset = 0;
};

std::string where(const Message& m) { return "message " + m.name + " (id " + std::to_string(m.id) + ")"; }
std::string where(const Message& m, const Signal& s) { return where(m) + " signal " + s.name; }

void raw_range(const Message& m, const Signal& s, std::int64_t& lo, std::int64_t& hi) {
  if (s.length < 1 || s.length > 63) fail(where(m, s), "length must be 1..63 bits");
  const std::int64_t type_lo = s.is_signed ? -(std::int64_t{1} << (s.length - 1)) : 0;
  const std::int64_t type_hi = s.is_signed ? (std::int64_t{1} << (s.length - 1)) - 1 : (std::int64_t{1} << s.length) - 1;
  if (!s.has_range()) {
    lo = type_lo;
    hi = type_hi;
    return;
  }
  const double a = std::round((s.minimum - s.offset) / s.factor);
  const double b = std::round((s.maximum - s.offset) / s.factor);
  lo = static_cast<std::int64_t>(a);
  hi = static_cast<std::int64_t>(b);
  for (double phys : {s.minimum, s.maximum}) {
    const double raw = (phys - s.offset) / s.factor;
    if (std::fabs(raw - std::round(raw)) > 1e-6) fail(where(m, s), "[min|max] is not a whole number of counts");
  }
  if (lo > hi || lo < type_lo || hi > type_hi) fail(where(m, s), "[min|max] does not fit the field's bits");
}

std::string unsigned_type(int bits) {
  if (bits <= 8) return "std::uint8_t";
  if (bits <= 16) return "std::uint16_t";
  if (bits <= 32) return "std::uint32_t";
  return "std::uint64_t";
}

// Field name and array index of one signal: J<k>_name, or MomentaField with trailing digits.
void field_of(const Message& m, const Signal& s, std::string& name, int& index, bool& per_joint) {
  const std::string renamed = attribute(s.attributes, "MomentaField");
  index = -1;
  per_joint = false;
  name = s.name;
  if (s.name.size() > 3 && s.name[0] == 'J' && std::isdigit(static_cast<unsigned char>(s.name[1])) && s.name[2] == '_') {
    index = s.name[1] - '0';
    name = s.name.substr(3);
    per_joint = true;
  } else if (!renamed.empty()) {
    std::size_t d = s.name.size();
    while (d > 0 && std::isdigit(static_cast<unsigned char>(s.name[d - 1]))) --d;
    if (d < s.name.size() && s.name.size() - d <= 2) index = std::atoi(s.name.c_str() + d);
  }
  if (!renamed.empty()) name = renamed;
  if (!is_identifier(name)) fail(where(m, s), "field name " + display_name(name) + " is not a C++ identifier");
}

bool same_layout(const Signal& a, const Signal& b) {
  return a.name == b.name && a.start_bit == b.start_bit && a.length == b.length && a.little_endian == b.little_endian &&
         a.is_signed == b.is_signed && a.factor == b.factor && a.offset == b.offset && a.minimum == b.minimum &&
         a.maximum == b.maximum && a.unit == b.unit && a.attributes == b.attributes;
}

Struct build_struct(const std::string& name, std::vector<const Message*> members, std::uint32_t base_id) {
  Struct st;
  st.name = name;
  st.members = members;
  const Message& m0 = *members.front();
  if (m0.extended) fail(where(m0), "extended ids are set by the IdMap, not the DBC");
  if (m0.id < base_id || m0.id - base_id >= 0x20u) fail(where(m0), "id outside the node's block base..base+0x1F");
  st.offset = m0.id - base_id;
  if (members.size() > 1) {
    const std::string idx = attribute(m0.attributes, "MomentaIndex");
    const std::size_t sp = idx.find(' ');
    if (sp == std::string::npos) fail(where(m0), "a family needs MomentaIndex \"int NAME\" or \"bool NAME\"");
    st.index_type = idx.substr(0, sp);
    st.index_name = idx.substr(sp + 1);
    if ((st.index_type != "int" && st.index_type != "bool") || !is_identifier(st.index_name)) {
      fail(where(m0), "MomentaIndex must be \"int NAME\" or \"bool NAME\"");
    }
    if (st.index_type == "bool" && members.size() != 2) fail(where(m0), "a bool index names a family of two");
    for (std::size_t i = 1; i < members.size(); ++i) {
      const Message& mi = *members[i];
      if (mi.id != m0.id + i) fail(where(mi), "family members need consecutive ids");
      if (mi.size != m0.size || mi.fd != m0.fd || mi.signals.size() != m0.signals.size()) {
        fail(where(mi), "family members need the same length, format and signals as " + m0.name);
      }
      for (std::size_t k = 0; k < m0.signals.size(); ++k) {
        if (!same_layout(m0.signals[k], mi.signals[k])) {
          fail(where(mi, mi.signals[k]), "differs from the same signal of " + m0.name);
        }
      }
    }
  }
  if (m0.size < 1 || m0.size > 64) fail(where(m0), "length must be 1..64 bytes");

  std::map<std::string, std::size_t> by_name;
  for (const Signal& s : m0.signals) {
    if (s.is_multiplexor || s.mux_value || !s.little_endian || s.value_type != dbc::ValueType::kInteger) {
      fail(where(m0, s), "only little-endian integer signals without multiplexing are generated");
    }
    std::string fname;
    int index = -1;
    bool per_joint = false;
    field_of(m0, s, fname, index, per_joint);
    Slot slot;
    slot.signal = &s;
    slot.index = index < 0 ? 0 : index;
    raw_range(m0, s, slot.raw_min, slot.raw_max);
    auto it = by_name.find(fname);
    if (it == by_name.end()) {
      Field f;
      f.name = fname;
      f.array = index >= 0;
      f.per_joint = per_joint;
      const std::string type = attribute(s.attributes, "MomentaType");
      const bool integer = s.factor == 1.0 && s.offset == std::round(s.offset);
      if (!integer) {
        if (!type.empty()) fail(where(m0, s), "a scaled signal is always the scalar S; drop MomentaType");
        f.kind = Kind::kScalar;
        f.type = "S";
        // signal.h rounds a float codec's counts through int32.
        if (s.length > 32) fail(where(m0, s), "a scaled signal holds at most 32 bits");
      } else if (type.empty()) {
        f.kind = Kind::kUnsigned;
        if (s.is_signed || s.offset != 0.0) fail(where(m0, s), "a signed or offset integer needs MomentaType \"int\"");
        f.type = unsigned_type(s.length);
      } else if (type == "int") {
        f.kind = Kind::kInt;
        f.type = "int";
        if (s.length > 31) fail(where(m0, s), "an int field holds at most 31 bits");
      } else if (type == "bool") {
        f.kind = Kind::kBool;
        f.type = "bool";
        if (s.length != 1) fail(where(m0, s), "a bool field is one bit");
      } else if (type == "FaultWord") {
        f.kind = Kind::kFaultWord;
        f.type = "FaultWord";
        if (s.length != 32 || s.is_signed) fail(where(m0, s), "the fault word is 32 unsigned bits");
      } else {
        if (!is_identifier(type)) fail(where(m0, s), "MomentaType " + display_name(type) + " is not a C++ identifier");
        f.kind = Kind::kEnum;
        f.type = type;
      }
      f.offset = integer ? static_cast<std::int64_t>(s.offset) : 0;
      if (s.name == "joint_count") st.has_joint_count = true;
      by_name[fname] = st.fields.size();
      st.fields.push_back(f);
      it = by_name.find(fname);
    } else if (!st.fields[it->second].array || index < 0) {
      fail(where(m0, s), "two signals map to the field '" + fname + "'");
    }
    Field& f = st.fields[it->second];
    f.slots.push_back(slot);
    st.wire.emplace_back(&s, it->second);
  }
  for (Field& f : st.fields) {
    for (std::size_t i = 0; i < f.slots.size(); ++i) {
      if (f.slots[i].index != static_cast<int>(i)) fail(where(m0, *f.slots[i].signal), "array slots must be 0, 1, 2, ... in order");
      const Signal& a = *f.slots[0].signal;
      const Signal& b = *f.slots[i].signal;
      if (a.length != b.length || a.is_signed != b.is_signed || a.factor != b.factor || a.offset != b.offset ||
          f.slots[i].raw_min != f.slots[0].raw_min || f.slots[i].raw_max != f.slots[0].raw_max ||
          attribute(a.attributes, "MomentaType") != attribute(b.attributes, "MomentaType")) {
        fail(where(m0, b), "array slots must share length, sign, scale, range and type");
      }
    }
    if (f.per_joint && !st.has_joint_count) fail(where(m0), "J<k>_ arrays need a joint_count signal");
    const Signal& s = *f.slots[0].signal;
    const std::string start = attribute(s.attributes, "GenSigStartValue");
    const std::int64_t raw0 = start.empty() ? 0 : std::strtoll(start.c_str(), nullptr, 10);
    if (f.array) {
      f.default_text = "{}";
    } else if (f.kind == Kind::kScalar) {
      f.default_text = "static_cast<S>(" + number(static_cast<double>(raw0) * s.factor + s.offset) + ")";
    } else if (f.kind == Kind::kBool) {
      f.default_text = raw0 != 0 ? "true" : "false";
    } else if (f.kind == Kind::kEnum || f.kind == Kind::kFaultWord) {
      if (raw0 != 0) fail(where(m0, s), "an enum or fault word field starts at raw 0");
      f.default_text = "{}";
    } else {
      f.default_text = std::to_string(raw0 + f.offset);
    }
  }
  // Struct order: the DBC's, the sequence counter last (the catalogue's habit).
  std::stable_sort(st.fields.begin(), st.fields.end(), [](const Field& a, const Field& b) {
    return (a.name != "sequence") && (b.name == "sequence");
  });
  for (auto& w : st.wire) {
    for (std::size_t i = 0; i < st.fields.size(); ++i) {
      for (const Slot& sl : st.fields[i].slots) {
        if (sl.signal == w.first) w.second = i;
      }
    }
  }
  return st;
}

std::string spec_text(const Slot& sl) {
  const Signal& s = *sl.signal;
  std::ostringstream os;
  os << "SignalSpec{" << cpp_string_literal(s.name) << ", " << s.start_bit << ", " << s.length << ", "
     << (s.is_signed ? "true" : "false") << ", " << number(s.factor) << ", " << number(s.offset) << ", "
     << sl.raw_min << ", " << sl.raw_max << ", " << cpp_string_literal(s.unit)
     << "}";
  return os.str();
}

const Slot& slot_of(const Field& f, const Signal* s) {
  for (const Slot& sl : f.slots) {
    if (sl.signal == s) return sl;
  }
  throw std::logic_error("slot not found");
}

// Array element index: the slot's number, or the loop variable of a per-joint loop.
std::string index_of(const Slot& sl, const std::string& loop) { return loop.empty() ? std::to_string(sl.index) : loop; }

std::string spec_ref(const Struct& st, const Field& f, const Slot& sl, const std::string& loop) {
  std::string r = "layout::" + st.name + "::" + f.name;
  if (f.array) r += "[" + index_of(sl, loop) + "]";
  return r;
}

std::string element(const Field& f, const Slot& sl, const std::string& loop) {
  std::string e = "m." + f.name;
  if (f.array) e += "[" + index_of(sl, loop) + "]";
  return e;
}

// What the statement of one signal slot refers to: the DBC signal (factor, offset), its
// SignalSpec expression and the struct element (write_call encodes it, read_call decodes it).
struct Operand {
  const Signal& signal;
  std::string spec, element;
};
Operand operand(const Struct& st, const Field& f, const Slot& sl, const std::string& loop) {
  return {*sl.signal, spec_ref(st, f, sl, loop), element(f, sl, loop)};
}

std::string write_call(const Struct& st, const Field& f, const Slot& sl, const std::string& loop) {
  const auto [s, spec, v] = operand(st, f, sl, loop);
  switch (f.kind) {
    case Kind::kScalar:
      return "w.physical(" + spec + ", static_cast<S>(" + number(s.factor) + "), static_cast<S>(" + number(s.offset) +
             "), " + v + ");";
    case Kind::kUnsigned:
      if (f.type == "std::uint64_t") return "w.raw(" + spec + ", detail::clamp_u64(" + v + ", " + spec + "));";
      return "w.raw(" + spec + ", static_cast<std::int64_t>(" + v + "));";
    case Kind::kInt:
      return "w.raw(" + spec + ", static_cast<std::int64_t>(" + v + ")" +
             (f.offset == 0 ? std::string() : (f.offset < 0 ? " + " : " - ") + std::to_string(std::llabs(f.offset))) +
             ");";
    case Kind::kBool: return "w.raw(" + spec + ", " + v + " ? 1 : 0);";
    case Kind::kEnum: return "w.raw(" + spec + ", static_cast<std::int64_t>(" + v + "));";
    case Kind::kFaultWord: return "w.raw(" + spec + ", static_cast<std::int64_t>(" + v + ".raw));";
  }
  return "";
}

std::string read_call(const Struct& st, const Field& f, const Slot& sl, const std::string& loop) {
  const auto [s, spec, v] = operand(st, f, sl, loop);
  switch (f.kind) {
    case Kind::kScalar:
      return v + " = rd.physical(" + spec + ", static_cast<S>(" + number(s.factor) + "), static_cast<S>(" +
             number(s.offset) + "));";
    case Kind::kUnsigned: return v + " = static_cast<" + f.type + ">(rd.raw(" + spec + "));";
    case Kind::kInt:
      return v + " = static_cast<int>(rd.raw(" + spec + ")" +
             (f.offset == 0 ? std::string() : (f.offset < 0 ? " - " : " + ") + std::to_string(std::llabs(f.offset))) +
             ");";
    case Kind::kBool: return v + " = rd.raw(" + spec + ") != 0;";
    case Kind::kEnum: return v + " = static_cast<" + f.type + ">(rd.raw(" + spec + "));";
    case Kind::kFaultWord: return v + " = FaultWord{static_cast<std::uint32_t>(rd.raw(" + spec + "))};";
  }
  return "";
}

std::string member_name_expr(const Struct& st) {
  if (st.index_type == "bool") {
    return "m." + st.index_name + " ? " + cpp_string_literal(st.members[1]->name) + " : " +
           cpp_string_literal(st.members[0]->name);
  }
  return cpp_string_literal(st.name);
}

// The wire order as statements: a run of per-joint slots (J0_a, J0_b, J1_a, J1_b, ...: the
// same fields in every slot, slots 0..n-1 in order) becomes one loop up to joint_count, which
// keeps the frame's order and the code small; anything else is one statement per signal.
template <class Call>
void emit_wire(std::ostringstream& os, const Struct& st, Call call) {
  std::size_t i = 0;
  while (i < st.wire.size()) {
    const Field& f0 = st.fields[st.wire[i].second];
    if (!f0.per_joint) {
      os << "  " << call(st, f0, slot_of(f0, st.wire[i].first), std::string()) << "\n";
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < st.wire.size() && st.fields[st.wire[end].second].per_joint) ++end;
    std::vector<std::size_t> per_slot;  // field indices of slot 0, in wire order
    for (std::size_t k = i; k < end && slot_of(st.fields[st.wire[k].second], st.wire[k].first).index == 0; ++k) {
      per_slot.push_back(st.wire[k].second);
    }
    const std::size_t n = per_slot.empty() ? 0 : (end - i) / per_slot.size();
    bool regular = !per_slot.empty() && n * per_slot.size() == end - i;
    for (std::size_t k = i; regular && k < end; ++k) {
      const std::size_t rel = k - i;
      const Field& f = st.fields[st.wire[k].second];
      regular = st.wire[k].second == per_slot[rel % per_slot.size()] && f.slots.size() == n &&
                slot_of(f, st.wire[k].first).index == static_cast<int>(rel / per_slot.size());
    }
    if (!regular) {
      for (std::size_t k = i; k < end; ++k) {
        const Field& f = st.fields[st.wire[k].second];
        const Slot& sl = slot_of(f, st.wire[k].first);
        os << "  if (m.joint_count > " << sl.index << ") " << call(st, f, sl, std::string()) << "\n";
      }
    } else {
      os << "  for (std::size_t k = 0; k < static_cast<std::size_t>(m.joint_count) && k < " << n << "u; ++k) {\n";
      for (std::size_t fi : per_slot) {
        const Field& f = st.fields[fi];
        os << "    " << call(st, f, f.slots[0], std::string("k")) << "\n";
      }
      os << "  }\n";
    }
    i = end;
  }
}

void emit_struct(std::ostringstream& os, const Struct& st) {
  const Message& m0 = *st.members.front();
  const std::string T = st.name + "T";
  // ---- layout
  os << "namespace layout {\nnamespace " << st.name << " {\n";
  os << "constexpr std::uint32_t kOffset = " << hex(st.offset) << ";  // id = IdMap::id(kOffset";
  os << (st.members.size() > 1 ? " + " + st.index_name + ")" : ")") << "\n";
  os << "constexpr std::uint32_t kMembers = " << st.members.size() << "u;\n";
  os << "constexpr std::uint8_t kLength = " << m0.size << ";\n";
  os << "constexpr bool kFd = " << (m0.fd ? "true" : "false") << ";\n";
  for (const Field& f : st.fields) {
    if (f.array) {
      os << "constexpr SignalSpec " << f.name << "[" << f.slots.size() << "] = {\n";
      for (const Slot& sl : f.slots) os << "    " << spec_text(sl) << ",\n";
      os << "};\n";
    } else {
      os << "constexpr SignalSpec " << f.name << " = " << spec_text(f.slots[0]) << ";\n";
    }
  }
  os << "}  // namespace " << st.name << "\n}  // namespace layout\n\n";

  // ---- struct
  for (const Message* m : st.members) {
    if (!m->comment.empty()) os << "// " << m->name << ": " << cpp_comment_text(m->comment) << "\n";
  }
  os << "template <class S = double>\nstruct " << T << " {\n";
  if (!st.index_type.empty()) {
    os << "  " << st.index_type << " " << st.index_name << " = " << (st.index_type == "bool" ? "false" : "0")
       << ";  // family member (in the id, not the payload):";
    for (std::size_t i = 0; i < st.members.size(); ++i) os << " " << i << " " << st.members[i]->name;
    os << "\n";
  }
  for (const Field& f : st.fields) {
    const Signal& s = *f.slots[0].signal;
    std::string type = f.type;
    if (f.array) type = "std::array<" + f.type + ", " + std::to_string(f.slots.size()) + ">";
    os << "  " << type << " " << f.name << " = " << f.default_text << ";";
    std::string note = s.comment;
    if (!s.unit.empty()) note = "[" + s.unit + "] " + note;
    if (!note.empty()) os << "  // " << cpp_comment_text(note);
    os << "\n";
  }
  os << "};\nusing " << st.name << " = " << T << "<double>;\n\n";

  // ---- encode
  os << "template <class S>\nEncodeResult encode(const " << T
     << "<S>& m, CanFrame& frame, const IdMap& ids = IdMap{}) {\n";
  os << "  const char* name = " << member_name_expr(st) << ";\n";
  std::string member_offset = "layout::" + st.name + "::kOffset";
  if (st.index_type == "int") {
    os << "  if (m." << st.index_name << " < 0 || m." << st.index_name << " >= " << st.members.size()
       << ") return detail::fail(CodecStatus::kBadIndex, name, nullptr, "
       << cpp_string_literal(st.index_name + " outside 0.." + std::to_string(st.members.size() - 1)) << ");\n";
    member_offset += " + static_cast<std::uint32_t>(m." + st.index_name + ")";
  } else if (st.index_type == "bool") {
    member_offset += " + (m." + st.index_name + " ? 1u : 0u)";
  }
  os << "  CodecResult r = check_rules(m, name);\n  if (!r.ok()) return r;\n";
  if (st.has_joint_count) os << "  r = detail::check_joint_count(m.joint_count, name);\n  if (!r.ok()) return r;\n";
  os << "  CanFrame f;\n  r = detail::begin_frame(f, ids, " << member_offset << ", layout::" << st.name
     << "::kLength, layout::" << st.name << "::kFd, name);\n  if (!r.ok()) return r;\n";
  os << "  detail::FrameWriter w{f.data, name};\n";
  emit_wire(os, st, write_call);
  os << "  if (w.result.ok()) frame = f;\n  return w.result;\n}\n\n";

  // ---- decode
  os << "template <class S>\nDecodeResult decode(const CanFrame& f, " << T
     << "<S>& out, const IdMap& ids = IdMap{}) {\n";
  os << "  if (!ids.valid()) return detail::fail(CodecStatus::kBadIdMap, " << cpp_string_literal(st.name)
     << ", nullptr, \"IdMap puts ids outside the id space\");\n";
  os << "  " << T << "<S> m;\n";
  std::string check_offset = "layout::" + st.name + "::kOffset";
  if (!st.index_type.empty()) {
    os << "  const int member = detail::family_member(f, ids, layout::" << st.name << "::kOffset, layout::" << st.name
       << "::kMembers);\n";
    if (st.index_type == "int") {
      os << "  m." << st.index_name << " = member;\n";
    } else {
      os << "  m." << st.index_name << " = member == 1;\n";
    }
    check_offset += " + static_cast<std::uint32_t>(member < 0 ? 0 : member)";
  }
  os << "  const char* name = " << member_name_expr(st) << ";\n";
  os << "  CodecResult r = detail::check_frame(f, ids, " << check_offset << ", layout::" << st.name
     << "::kLength, layout::" << st.name << "::kFd, name);\n  if (!r.ok()) return r;\n";
  os << "  detail::FrameReader rd{f.data, name};\n";
  emit_wire(os, st, read_call);
  os << "  if (!rd.result.ok()) return rd.result;\n  return detail::finish_decode(f, m, out, ids, name);\n}\n\n";
}

}  // namespace

std::string generate_can_codec(const Database& db, const CodecOptions& options) {
  // Group messages into structs, in id order (the DBC's order is not relied on).
  std::vector<const Message*> by_id;
  for (const Message& m : db.messages) by_id.push_back(&m);
  std::stable_sort(by_id.begin(), by_id.end(), [](const Message* a, const Message* b) { return a->id < b->id; });
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Message*>> groups;
  for (const Message* m : by_id) {
    std::string name = attribute(m->attributes, "MomentaStruct");
    if (name.empty()) name = m->name;
    if (!is_identifier(name)) fail(where(*m), "struct name " + display_name(name) + " is not a C++ identifier");
    if (groups.find(name) == groups.end()) order.push_back(name);
    groups[name].push_back(m);
  }
  std::vector<Struct> structs;
  for (const std::string& name : order) structs.push_back(build_struct(name, groups[name], options.base_id));

  std::ostringstream os;
  os << "// Momenta generated CAN codec: every message of " << cpp_comment_text(options.dbc_name) << "\n"
     << "//\n"
     << "// Do NOT edit by hand. Generated by momenta-can-codegen " << MOMENTA_VERSION << " from\n"
     << "//   DBC  " << cpp_comment_text(options.dbc_name) << " (" << options.dbc_hash << ")\n"
     << "// Regenerate: " << cpp_comment_text(options.command) << "\n"
     << "//\n"
     << "// Per message (or family of same-shaped messages): layout::<Name> (id offset, length, format,\n"
     << "// one SignalSpec per DBC signal), struct <Name>T<S> (SI fields in the scalar S: double on the\n"
     << "// host, float on a single-precision MCU, so no double reaches it; integers and codes exact),\n"
     << "// using <Name> = <Name>T<double>, and encode()/decode(). Both are all-or-nothing and\n"
     << "// range-check every field against the DBC's [min|max]; decode also refuses a wrong id,\n"
     << "// format or length and any reserved bit set (codec_support.h). Consistency rules that are\n"
     << "// not layout (CollisionEvent: detected == level != none) are codec_rules.h's check_rules().\n"
     << "#pragma once\n\n"
     << "#include <momenta/protocol/codec_support.h>\n"
     << "#include <momenta/protocol/codes.h>\n"
     << "#include <momenta/protocol/ids.h>\n"
     << "#include <momenta/faults.h>\n\n"
     << "#include <array>\n#include <cstdint>\n\n"
     << "namespace momenta {\nnamespace can {\n\n";

  // The hand-written ids and codes must say what the DBC says.
  os << "// ids.h and codes.h against " << cpp_comment_text(options.dbc_name) << "\n";
  for (const Struct& st : structs) {
    for (std::size_t i = 0; i < st.members.size(); ++i) {
      const Message* m = st.members[i];
      os << "static_assert(offset::k" << st.members[0]->name << (i == 0 ? std::string() : " + " + std::to_string(i) + "u")
         << " == " << hex(m->id - options.base_id) << ", "
         << cpp_string_literal("ids.h: offset of " + m->name + " differs from the DBC") << ");\n";
    }
  }
  std::set<std::string> enums_done;
  for (const Struct& st : structs) {
    for (const Field& f : st.fields) {
      if (f.kind != Kind::kEnum || enums_done.count(f.type) != 0) continue;
      const Signal& s = *f.slots[0].signal;
      if (s.value_names.empty()) continue;
      enums_done.insert(f.type);
      for (const auto& [value, text] : s.value_names) {
        const std::string e = enumerator(text);
        if (!is_identifier(e)) fail(where(*st.members[0], s), "value name " + display_name(text) + " is not an identifier");
        os << "static_assert(static_cast<int>(" << f.type << "::" << e << ") == " << value << ", "
           << cpp_string_literal("codes.h: " + f.type + "::" + e + " differs from the DBC's VAL_") << ");\n";
      }
    }
  }
  os << "\n";
  for (const Struct& st : structs) emit_struct(os, st);
  os << "}  // namespace can\n}  // namespace momenta\n";
  return os.str();
}

}  // namespace momenta::codegen
