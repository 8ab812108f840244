// Validated JSON access: bounded nesting, short excerpts of bad values, integers never cut.
#include "vmocap/core/json_fields.h"

#include <gtest/gtest.h>

#include <string>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {
using nlohmann::json;

std::string ParseError(const std::string& text) {
  try {
    ParseJson(text, "f.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string IntegerError(const std::string& text, std::int64_t min, std::int64_t max) {
  try {
    Integer(json::parse(text), min, max, "f.json", "frame");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonFieldsTest, NestingIsBoundedBeforeParsing) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string message = ParseError(deep);
  EXPECT_EQ(message,
            "f.json: byte 65: nested deeper than 64 arrays and objects (the limit; "
            "docs/FORMATS.md)");
  // 64 levels parse; brackets inside strings do not count.
  EXPECT_EQ(ParseError(std::string(64, '[') + std::string(64, ']')), "");
  EXPECT_EQ(ParseError("[\"" + std::string(1000, '[') + "\\\"\"]"), "");
  EXPECT_NE(ParseError("{\"a\": [1e400]}").find("beyond the range of a double"), std::string::npos);
}

TEST(JsonFieldsTest, ExcerptsAreShortWhateverTheValue) {
  json deep = json::array();
  for (int i = 0; i < 1000; ++i) deep = json::array({deep});
  EXPECT_LE(Excerpt(deep).size(), kMaxExcerptChars + 3);
  EXPECT_EQ(Excerpt(json(std::string(100000, 'x'))), "\"" + std::string(47, 'x') + "...");
  EXPECT_EQ(Excerpt(json::parse("[1, 2]")), "[1,2]");
  EXPECT_EQ(ShortText(std::string(60, 'a')), std::string(48, 'a') + "...");
  // A cut never splits a UTF-8 sequence.
  const std::string accents = std::string(47, 'a') + "\xC3\xA9\xC3\xA9";
  EXPECT_EQ(ShortText(accents), std::string(47, 'a') + "...");
}

TEST(JsonFieldsTest, IntegersAreCheckedBeforeAnyConversion) {
  EXPECT_EQ(IntegerError("20", 0, 2147483647), "");
  for (const char* text :
       {"4294967316", "2147483648", "18446744073709551616", "-1", "1.5", "\"3\""}) {
    EXPECT_NE(IntegerError(text, 0, 2147483647).find("frame: expected an integer in 0..2147483647"),
              std::string::npos)
        << text;
  }
  EXPECT_EQ(Integer(json::parse("-5"), -10, 10, "f.json", "x"), -5);
}

}  // namespace
}  // namespace vmocap
