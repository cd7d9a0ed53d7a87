// gnssray's JSON layer over nlohmann-json: the three layouts and fixed-decimal numbers against
// hand-written documents, and parse errors naming the source, line and column.
#include "core/json.hpp"
#include "gnssray/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace gnssray;

namespace {

Json sample() {
  return {{"a\"b", "x\ny\x01"},
          {"n", jsonFixed(std::nan(""), 2)},
          {"v", Json::array({jsonFixed(1.5, 3), -2, true, jsonFixed(-0.0001, 2)})},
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

TEST(JsonWrite, CompactKeepsOrderAndFixedDecimals) {
  // Members in insertion order; 1.5 with 3 decimals keeps its zeros; NaN is null; -0.00 is "0.00".
  EXPECT_EQ(dumpJson(sample(), JsonLayout::Compact),
            "{\"a\\\"b\":\"x\\ny\\u0001\",\"n\":null,\"v\":[1.500,-2,true,0.00],\"e\":{},"
            "\"o\":{\"k\":[1,[2]],\"s\":\"t\"}}\n");
}

TEST(JsonWrite, IndentedExpandsEveryContainer) {
  EXPECT_EQ(dumpJson(sample(), JsonLayout::Indented), R"({
  "a\"b": "x\ny\u0001",
  "n": null,
  "v": [
    1.500,
    -2,
    true,
    0.00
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

TEST(JsonWrite, ShallowExpandsTopAndDepthOneContainersOfContainers) {
  const Json doc = {{"list", Json::array({{{"a", 1}, {"c", {{"x", "y"}}}}, {{"a", 2}, {"c", Json::object()}}})},
                    {"scalars", Json::array({"p", "q"})},
                    {"empty", Json::array()},
                    {"t", 3}};
  EXPECT_EQ(dumpJson(doc, JsonLayout::Shallow), R"({
  "list": [
    {"a": 1, "c": {"x": "y"}},
    {"a": 2, "c": {}}
  ],
  "scalars": ["p", "q"],
  "empty": [],
  "t": 3
}
)");
}

TEST(JsonWrite, InvalidUtf8BecomesReplacementCharacter) {
  EXPECT_EQ(dumpJson(Json("a\xff"), JsonLayout::Compact), "\"a\xef\xbf\xbd\"\n");
}

TEST(JsonRead, ParsesAndRoundTripsWriter) {
  const Json w = {{"name", "caf\xc3\xa9 \"q\""}, {"xs", Json::array({jsonFixed(1.25, 2), -3, nullptr})}, {"ok", false}};
  const Json v = parseJson(dumpJson(w, JsonLayout::Indented), "mem");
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

TEST(JsonRead, LinesOfValuesByPointer) {
  JsonLines lines;
  parseJson("{\"a\": [\n1,\n{\"b/c\": \"x\"}],\n\"d\": {}\n}", "mem", &lines);
  const JsonLines truth = {{"", 1}, {"/a", 1}, {"/a/0", 2}, {"/a/1", 3}, {"/a/1/b~1c", 3}, {"/d", 4}};
  EXPECT_EQ(lines, truth);
}
