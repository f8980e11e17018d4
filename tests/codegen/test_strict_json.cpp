// strict_json (codegen/include/momenta/strict_json.h): what plain nlohmann::json accepts
// silently or aborts on becomes an error with line and column; good text parses to the
// same document nlohmann itself builds.
#include <momenta/strict_json.h>

#include <string>

#include <CppUTest/TestHarness.h>

using momenta::strict_json::Failure;
using momenta::strict_json::parse_strict;

namespace {

Failure failure_of(const std::string& text, bool comments = true) {
  nlohmann::json j;
  Failure f;
  CHECK_FALSE_TEXT(parse_strict(text, j, f, comments), text.c_str());
  return f;
}

}  // namespace

TEST_GROUP(StrictJson){};

TEST(StrictJson, GoodTextGivesNlohmannsDocument) {
  const std::string text = "{\n  // comment\n  \"a\": [1, -2, 3.5, {\"b\": null, \"c\": [true, \"x\"]}],\n"
                           "  \"d\": {\"a\": 1, \"e\": {\"a\": 2}}, \"big\": 18446744073709551615, \"f\": [[], {}]\n}";
  nlohmann::json strict;
  Failure f;
  CHECK_TEXT(parse_strict(text, strict, f, true), f.text().c_str());
  CHECK(strict == nlohmann::json::parse(text, nullptr, true, true));
  nlohmann::ordered_json ordered;
  CHECK(parse_strict(text, ordered, f, true));
  STRCMP_EQUAL(nlohmann::ordered_json::parse(text, nullptr, true, true).dump().c_str(), ordered.dump().c_str());
  nlohmann::json scalar;
  CHECK(parse_strict("42", scalar, f, false));
  LONGS_EQUAL(42, scalar.get<int>());
}

TEST(StrictJson, DuplicateKeyWithItsPositionAndPath) {
  const Failure f = failure_of("{\n  \"duration_s\": 0.05,\n  \"x\": {\"k\": 1},\n  \"duration_s\": 7000\n}");
  LONGS_EQUAL(4, f.line);
  LONGS_EQUAL(3, f.column);
  STRCMP_EQUAL("duration_s", f.key_path.c_str());
  STRCMP_CONTAINS("duplicate key \"duration_s\"", f.reason.c_str());
  const Failure nested = failure_of("{\"a\": {\"b\": [{\"c\": 1, \"c\": 2}]}}");
  STRCMP_EQUAL("a.b.c", nested.key_path.c_str());
  LONGS_EQUAL(1, nested.line);
  LONGS_EQUAL(23, nested.column);
  // the same key in two different objects is fine
  nlohmann::json j;
  Failure ok;
  CHECK(parse_strict("[{\"a\": 1}, {\"a\": 2}]", j, ok, false));
}

TEST(StrictJson, NumberOverflowIsAnErrorWithItsPosition) {
  const Failure f = failure_of("{\n  \"unknown\": 1e999\n}");
  LONGS_EQUAL(2, f.line);
  STRCMP_CONTAINS("number out of range", f.reason.c_str());
  STRCMP_CONTAINS("1e999", f.reason.c_str());
  STRCMP_CONTAINS("number out of range", failure_of("[-1e400]").reason.c_str());
}

TEST(StrictJson, NulByteAnywhere) {
  const Failure f = failure_of(std::string("{\"a\": 1}\n\0{\"b\": 2}", 18));
  LONGS_EQUAL(2, f.line);
  LONGS_EQUAL(1, f.column);
  STRCMP_CONTAINS("NUL byte", f.reason.c_str());
  STRCMP_CONTAINS("NUL byte", failure_of(std::string("{\"a\": \"x\0y\"}", 12)).reason.c_str());
}

TEST(StrictJson, MalformedTextKeepsNlohmannsLineAndColumn) {
  const Failure f = failure_of("{\n  \"a\": 1,\n  \"b\": ]\n}");
  LONGS_EQUAL(3, f.line);
  STRCMP_CONTAINS("syntax error", f.reason.c_str());
  STRCMP_CONTAINS("syntax error", failure_of("{} // comment", false).reason.c_str());  // comments off
  STRCMP_CONTAINS("syntax error", failure_of("{\"a\": 1} trailing").reason.c_str());
  STRCMP_CONTAINS("syntax error", failure_of("").reason.c_str());
}
