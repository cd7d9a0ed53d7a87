// gnssray's JSON over nlohmann-json: rounded numbers against their decimal text, nlohmann's two
// layouts against hand-written documents, and parse errors naming the source, line and column.
#include "core/json.hpp"
#include "gnssray/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

using namespace gnssray;

namespace {

Json sample() {
  return {{"a\"b", "x\ny\x01"},
          {"n", jsonRounded(std::nan(""), 2)},
          {"v", Json::array({jsonRounded(1.5, 3), -2, true, jsonRounded(-0.0001, 2)})},
          {"e", Json::object()},
          {"o", {{"k", Json::array({1, Json::array({2})})}, {"s", "t"}}}};
}

// The error a parse of `text` throws (fails the test when none).
InputError parseError(const std::string& text, const std::string& name = "plan.geojson") {
  try {
    parseJson(text, name);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for: " << text.substr(0, 80);
  return InputError("", 0, "");
}

} // namespace

TEST(JsonRounded, IsTheDoubleOfTheRoundedDecimalText) {
  // Truth: strtod of the decimal text written by hand, so the written number has at most that
  // many decimals. 0.1 + 0.2 is 0.30000000000000004 as a double; at 3 decimals it is 0.3.
  EXPECT_EQ(jsonRounded(0.1 + 0.2, 3).get<double>(), std::strtod("0.300", nullptr));
  EXPECT_EQ(jsonRounded(0.1 + 0.2, 3).dump(), "0.3");
  EXPECT_EQ(jsonRounded(1.23456789, 4).get<double>(), std::strtod("1.2346", nullptr));
  EXPECT_EQ(jsonRounded(-76.00020004, 8).dump(), "-76.00020004");
  EXPECT_EQ(jsonRounded(2.0, 3).dump(), "2.0"); // still a floating-point number
  // Never -0: a small negative value rounds to +0, whose sign bit is clear.
  EXPECT_FALSE(std::signbit(jsonRounded(-0.0001, 2).get<double>()));
  EXPECT_FALSE(std::signbit(jsonRounded(-0.0, 3).get<double>()));
  // JSON has no NaN or infinity.
  EXPECT_TRUE(jsonRounded(std::nan(""), 2).is_null());
  EXPECT_TRUE(jsonRounded(-std::numeric_limits<double>::infinity(), 2).is_null());
  // Beyond the 64 bytes of formatFixed's text the value is kept as it is (it has no fraction).
  EXPECT_EQ(jsonRounded(1e300, 3).get<double>(), 1e300);
}

TEST(JsonWrite, CompactKeepsOrderAndShortestNumbers) {
  // Members in insertion order; 1.5 at 3 decimals is "1.5"; NaN is null; -0.0001 at 2 is "0.0".
  EXPECT_EQ(jsonText(sample()), "{\"a\\\"b\":\"x\\ny\\u0001\",\"n\":null,\"v\":[1.5,-2,true,0.0],\"e\":{},"
                                "\"o\":{\"k\":[1,[2]],\"s\":\"t\"}}\n");
}

TEST(JsonWrite, IndentedExpandsEveryContainer) {
  EXPECT_EQ(jsonText(sample(), 2), R"({
  "a\"b": "x\ny\u0001",
  "n": null,
  "v": [
    1.5,
    -2,
    true,
    0.0
  ],
  "e": {},
  "o": {
    "k": [
      1,
      [
        2
      ]
    ],
    "s": "t"
  }
}
)");
}

TEST(JsonWrite, InvalidUtf8BecomesReplacementCharacter) { EXPECT_EQ(jsonText(Json("a\xff")), "\"a\xef\xbf\xbd\"\n"); }

TEST(JsonRead, ParsesAndRoundTripsWriter) {
  const Json w = {
      {"name", "caf\xc3\xa9 \"q\""}, {"xs", Json::array({jsonRounded(1.25, 2), -3, nullptr})}, {"ok", false}};
  const Json v = parseJson(jsonText(w, 2), "mem");
  ASSERT_TRUE(v.is_object());
  EXPECT_EQ(v.at("name"), "caf\xc3\xa9 \"q\"");
  ASSERT_EQ(v.at("xs").size(), 3U);
  EXPECT_DOUBLE_EQ(v.at("xs")[0].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(v.at("xs")[1].get<double>(), -3.0);
  EXPECT_TRUE(v.at("xs")[2].is_null());
  EXPECT_FALSE(v.at("ok").get<bool>());
  EXPECT_EQ(parseJson(R"("\u00e9\ud83d\ude00")", "mem").get<std::string>(), "\xc3\xa9\xf0\x9f\x98\x80");
}

TEST(JsonRead, ErrorsNameFileLineColumnAndExpectation) {
  const InputError e = parseError("{\n \"a\": 1,\n \"b\": tru }");
  EXPECT_EQ(e.file(), "plan.geojson");
  EXPECT_EQ(e.line(), 3U); // "tru " is on the third line
  EXPECT_NE(std::string(e.what()).find("plan.geojson:3: invalid JSON at column"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();

  // Truncated: the end of input is reported on the last line, with what was expected.
  const InputError t = parseError("{\"type\": \"Feature\",\n \"geometry\": {\"type\": \"Point\",\n");
  EXPECT_EQ(t.line(), 3U) << t.what();
  EXPECT_NE(std::string(t.what()).find("unexpected end of input"), std::string::npos) << t.what();

  for (const char* bad : {"", "{", "[1,]", "{\"a\" 1}", "\"abc", "01x", "[1] 2", "{\"a\":1,}"}) {
    EXPECT_EQ(parseError(bad, "mem").line(), 1U) << bad;
  }
}

// A number beyond double's range is an InputError naming the line, not nlohmann's out_of_range
// escaping the reader (found by fuzz_plan_geojson: "2e308" in a coordinate ended in terminate).
TEST(JsonRead, NumberOutOfRangeIsAnInputError) {
  const InputError e = parseError("{\"type\": \"Point\",\n \"coordinates\": [2e308, 1]}");
  EXPECT_EQ(e.line(), 2U) << e.what();
  EXPECT_NE(std::string(e.what()).find("a number out of range"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("2e308"), std::string::npos) << e.what();
  // The column is that of the number itself, not of the same text inside a string or inside a
  // number that is in range (1.2e308 < 1.8e308): line 2 is ` "c": [1.2e308, 2e308]}`.
  const InputError d = parseError("{\"s\": \"2e308\",\n \"c\": [1.2e308, 2e308]}");
  EXPECT_EQ(d.line(), 2U) << d.what();
  EXPECT_NE(std::string(d.what()).find("column 17: a number out of range"), std::string::npos) << d.what();
}

TEST(JsonRead, ColumnCountsFromOneOnTheFailingLine) {
  // Line 2 is "  [1, 2 3]": the unexpected "3" is its 9th byte.
  const InputError e = parseError("{\"a\":\n  [1, 2 3]}");
  EXPECT_EQ(e.line(), 2U);
  EXPECT_NE(std::string(e.what()).find("column 9:"), std::string::npos) << e.what();
}

TEST(JsonRead, NestingDepthIsLimited) {
  const std::string ok = std::string(kMaxJsonDepth, '[') + std::string(kMaxJsonDepth, ']');
  EXPECT_NO_THROW(parseJson(ok, "mem"));
  // Far too deep, on line 2: the first refused bracket is number kMaxJsonDepth + 1 of that line.
  const std::string deep = "\n" + std::string(100000, '[');
  const InputError e = parseError(deep, "deep.json");
  EXPECT_EQ(e.line(), 2U);
  EXPECT_NE(std::string(e.what()).find("column " + std::to_string(kMaxJsonDepth + 1) + ": nesting deeper than"),
            std::string::npos)
      << e.what();
}

TEST(JsonRead, NestingErrorIgnoresBracketsInStrings) {
  // Brackets and escaped quotes inside strings do not count. Line 1 opens the root array; line 2
  // holds a 10-byte string and its comma, then arrays 2, 3, ... of the nesting, so the refused
  // one (number 513) is its bracket 512, byte 10 + 512 of that line.
  const std::string deep = "[\"[[{\\\"\",\n\"\\\"[[[\\\\\"," + std::string(600, '[');
  const InputError e = parseError(deep, "deep.json");
  EXPECT_EQ(e.line(), 2U) << e.what();
  EXPECT_NE(std::string(e.what()).find("column " + std::to_string(10 + kMaxJsonDepth) + ": nesting deeper than"),
            std::string::npos)
      << e.what();
}
