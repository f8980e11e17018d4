// Strict JSON input for the host tools (robot config, SIL scenarios, model eval lines).
//
// nlohmann::json alone keeps the last of duplicate keys silently, stops reading at a NUL
// byte only in some entry points, and reports a number that overflows a double (1e999) as
// out_of_range without a position. parse_strict() (no floating-point flags left raised)
// turns each of these into an error with
// line and column, and never throws:
//   - a NUL byte anywhere in the text;
//   - malformed JSON (nlohmann's parse_error, with its line and column);
//   - a number outside the double range (out_of_range 406), with its position;
//   - a key given twice in one object, with the position of the second one.
// Header-only so that every host tool (codegen, sim/runner, tools/model_eval.sh's
// generated program) can use it. Tests: tests/codegen/test_strict_json.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <cfenv>
#include <cstddef>
#include <iterator>
#include <string>
#include <vector>

namespace momenta::strict_json {

struct Failure {
  int line = 0;    // 1-based
  int column = 0;  // 1-based, in bytes
  std::string reason;
  std::string key_path;  // duplicate keys: the dotted path of the key given twice ("joints.j1.viscous")
  std::string text() const { return "line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + reason; }
};

namespace detail {

// A const char* iterator that remembers the furthest character the lexer has read, so
// the SAX handler knows where in the text the current event is.
struct TrackingIterator {
  using iterator_category = std::forward_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* p = nullptr;
  const char** last = nullptr;
  reference operator*() const {
    *last = p;
    return *p;
  }
  TrackingIterator& operator++() {
    ++p;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++p;
    return old;
  }
  bool operator==(const TrackingIterator& o) const { return p == o.p; }
  bool operator!=(const TrackingIterator& o) const { return p != o.p; }
};

inline void locate(const std::string& text, std::size_t offset, Failure& f) {
  if (offset > text.size()) offset = text.size();
  f.line = 1;
  f.column = 1;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++f.line;
      f.column = 1;
    } else {
      ++f.column;
    }
  }
}

template <class Json>
class Builder : public nlohmann::json_sax<Json> {
 public:
  using number_integer_t = typename Json::number_integer_t;
  using number_unsigned_t = typename Json::number_unsigned_t;
  using number_float_t = typename Json::number_float_t;
  using string_t = typename Json::string_t;
  using binary_t = typename Json::binary_t;

  Builder(Json& root, const std::string& text, const char* const* last) : root_(root), text_(text), last_(last) {}

  bool null() override { return put(Json(nullptr)); }
  bool boolean(bool v) override { return put(Json(v)); }
  bool number_integer(number_integer_t v) override { return put(Json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return put(Json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return put(Json(v)); }
  bool string(string_t& v) override { return put(Json(v)); }
  bool binary(binary_t& v) override { return put(Json::binary(v)); }
  bool start_object(std::size_t) override { return open(Json::object()); }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Json& object = *stack_.back();
    if (object.contains(k)) {
      // the lexer has just read the key's closing quote: report at the key's first quote
      const std::size_t end = static_cast<std::size_t>(*last_ - text_.data());
      const std::size_t start = text_.rfind('"', end == 0 ? 0 : end - 1);
      locate(text_, start == std::string::npos ? end : start, failure);
      failure.key_path = path() + (path().empty() ? "" : ".") + k;
      failure.reason = "duplicate key \"" + k + "\" (" + failure.key_path + ")";
      return false;
    }
    keys_.back() = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) override {
    // position: bytes read so far (1-based at the offending character)
    locate(text_, position == 0 ? 0 : position - 1, failure);
    std::string reason = ex.what();
    const std::size_t tag_end = reason.find("] ");  // drop "[json.exception.parse_error.101] "
    if (tag_end != std::string::npos) reason = reason.substr(tag_end + 2);
    if (ex.id == 406) reason = "number out of range (" + reason + ")";
    failure.reason = reason;
    return false;
  }

  Failure failure;

 private:
  bool put(Json&& v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return true;
    }
    Json& parent = *stack_.back();
    if (parent.is_object()) {
      parent[keys_.back()] = std::move(v);
    } else {
      parent.push_back(std::move(v));
    }
    return true;
  }
  bool open(Json&& v) {
    Json* where = nullptr;
    if (stack_.empty()) {
      root_ = std::move(v);
      where = &root_;
    } else if (stack_.back()->is_object()) {
      Json& parent = *stack_.back();
      parent[keys_.back()] = std::move(v);
      where = &parent[keys_.back()];
    } else {
      stack_.back()->push_back(std::move(v));
      where = &stack_.back()->back();
    }
    stack_.push_back(where);
    keys_.emplace_back();
    return true;
  }
  bool close() {
    stack_.pop_back();
    keys_.pop_back();
    return true;
  }
  std::string path() const {
    std::string p;
    for (std::size_t i = 0; i + 1 < stack_.size(); ++i) {
      if (stack_[i]->is_object()) p += (p.empty() ? "" : ".") + keys_[i];
    }
    return p;
  }

  Json& root_;
  const std::string& text_;
  const char* const* last_;
  std::vector<Json*> stack_;
  std::vector<string_t> keys_;
};

}  // namespace detail

// Parses `text` into `out`; false + `failure` (line, column, reason) on any of the
// problems listed above. ignore_comments: // and /* */ comments allowed.
template <class Json = nlohmann::json>
bool parse_strict(const std::string& text, Json& out, Failure& failure, bool ignore_comments) {
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    detail::locate(text, nul, failure);
    failure.reason = "NUL byte in the text";
    return false;
  }
  // strtod raises FE_OVERFLOW on 1e999: the parse must not leave floating-point flags behind
  std::fexcept_t saved_flags;
  std::fegetexceptflag(&saved_flags, FE_ALL_EXCEPT);
  struct RestoreFlags {
    const std::fexcept_t& flags;
    ~RestoreFlags() { std::fesetexceptflag(&flags, FE_ALL_EXCEPT); }
  } restore{saved_flags};
  const char* last = text.data();
  detail::Builder<Json> builder(out, text, &last);
  detail::TrackingIterator first{text.data(), &last};
  detail::TrackingIterator end{text.data() + text.size(), &last};
  bool ok = false;
  try {
    ok = Json::sax_parse(first, end, &builder, nlohmann::json::input_format_t::json, /*strict=*/true, ignore_comments);
  } catch (const nlohmann::json::exception& e) {  // not expected: the handler returns false instead
    failure = Failure{1, 1, e.what(), ""};
    return false;
  }
  if (!ok) {
    failure = builder.failure;
    if (failure.reason.empty()) failure.reason = "not valid JSON";
    return false;
  }
  return true;
}

}  // namespace momenta::strict_json
