// codegen: name grammar and the escapers of the generated header (text_safety.h).
#include "text_safety.h"

#include <cstdio>
#include <cstring>

namespace momenta::codegen {

namespace {

bool name_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == ':' || c == '/' || c == '+' || c == '-';
}

bool ident_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool ident_char(char c) { return ident_start(c) || (c >= '0' && c <= '9'); }

std::string hex_byte(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "\\x%02x", c);
  return buf;
}

std::string escaped_body(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\' || c == '?' || c == '\'') {
      out += '\\';
      out += ch;
    } else if (c >= 0x20 && c < 0x7F) {
      out += ch;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\%03o", c);
      out += buf;
    }
  }
  return out;
}

// C++20 keywords and alternative tokens ([lex.key], [lex.digraph]); C++17 code generated
// today may be compiled as C++20 tomorrow.
const char* const kKeywords[] = {
    "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break", "case", "catch",
    "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept", "const", "consteval", "constexpr",
    "constinit", "const_cast", "continue", "co_await", "co_return", "co_yield", "decltype", "default", "delete",
    "do", "double", "dynamic_cast", "else", "enum", "explicit", "export", "extern", "false", "float", "for",
    "friend", "goto", "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
    "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
    "requires", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast", "struct",
    "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef", "typeid", "typename",
    "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq",
    // standard macros a user's translation unit almost always has
    "NULL", "EOF", "errno", "assert", "offsetof"};

}  // namespace

bool valid_name(const std::string& name, std::string& why) {
  if (name.empty()) {
    why = "is empty";
    return false;
  }
  if (name.size() > kMaxNameLength) {
    why = "is " + std::to_string(name.size()) + " characters long (at most " + std::to_string(kMaxNameLength) + ")";
    return false;
  }
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (!name_char(name[i])) {
      const unsigned char c = static_cast<unsigned char>(name[i]);
      std::string shown = c >= 0x20 && c < 0x7F ? std::string(1, name[i]) : hex_byte(c);
      why = "contains '" + shown + "' (byte " + hex_byte(c).substr(1) + ") at position " + std::to_string(i + 1) +
            "; a name is 1.." + std::to_string(kMaxNameLength) + " characters of A-Z a-z 0-9 _ . : / + -";
      return false;
    }
  }
  return true;
}

bool valid_header_id(const std::string& id, std::string& why) {
  constexpr std::size_t kMaxId = 64;
  if (id.empty() || !ident_start(id[0])) {
    why = "must be a C++ identifier ([A-Za-z_][A-Za-z0-9_]*)";
    return false;
  }
  for (const char c : id) {
    if (!ident_char(c)) {
      why = "must be a C++ identifier ([A-Za-z_][A-Za-z0-9_]*)";
      return false;
    }
  }
  if (id.size() > kMaxId) {
    why = "is " + std::to_string(id.size()) + " characters long (at most " + std::to_string(kMaxId) + ")";
    return false;
  }
  for (const char* k : kKeywords) {
    if (id == k) {
      why = "is a C++ keyword or standard macro";
      return false;
    }
  }
  if (id.find("__") != std::string::npos || (id[0] == '_' && id.size() > 1 && id[1] >= 'A' && id[1] <= 'Z')) {
    why = "is reserved for the implementation (contains __ or starts with _ and an upper-case letter)";
    return false;
  }
  if (id.rfind("EIGEN_", 0) == 0 || id.rfind("MOMENTA_", 0) == 0) {
    why = "starts with a macro prefix (EIGEN_, MOMENTA_)";
    return false;
  }
  return true;
}

bool identifier_used_elsewhere(const std::string& header, const std::string& id) {
  int uses = 0;
  const std::size_t n = header.size();
  std::size_t i = 0;
  while (i < n) {
    const char c = header[i];
    if (c == '/' && i + 1 < n && header[i + 1] == '/') {
      while (i < n && header[i] != '\n') ++i;
    } else if (c == '/' && i + 1 < n && header[i + 1] == '*') {
      const std::size_t end = header.find("*/", i + 2);
      i = end == std::string::npos ? n : end + 2;
    } else if (c == '"' || c == '\'') {
      for (++i; i < n && header[i] != c; ++i) {
        if (header[i] == '\\') ++i;
      }
      ++i;
    } else if (ident_start(c)) {
      const std::size_t start = i;
      while (i < n && ident_char(header[i])) ++i;
      if (header.compare(start, i - start, id) == 0 && i - start == id.size()) ++uses;
    } else if (c >= '0' && c <= '9') {
      while (i < n && (ident_char(header[i]) || header[i] == '.')) ++i;  // 1e-3, 0x1p3: not identifiers
    } else {
      ++i;
    }
  }
  return uses != 1;
}

std::string cpp_string_literal(const std::string& text) { return "\"" + escaped_body(text) + "\""; }

std::string cpp_comment_text(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    out += (c >= 0x20 && c < 0x7F && c != '\\') ? std::string(1, ch) : hex_byte(c);
  }
  return out;
}

std::string display_name(const std::string& name) { return "'" + escaped_body(name) + "'"; }

}  // namespace momenta::codegen
