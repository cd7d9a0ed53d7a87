// The JSON writer and reader against hand-written documents and each other.
#include "gnssray/core/error.hpp"
#include "gnssray/core/json.hpp"
#include "gnssray/core/json_value.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace gnssray;

TEST(Json, EscapesAndNulls) {
  JsonWriter w(0);
  w.beginObject().key("a\"b").value("x\ny\x01").key("n").value(std::nan(""), 2).key("v").beginArray();
  w.value(1.5, 3).value(-2).value(true).endArray().key("e").beginObject().endObject().endObject();
  EXPECT_EQ(w.str(), "{\"a\\\"b\":\"x\\ny\\u0001\",\"n\":null,\"v\":[1.500,-2,true],\"e\":{}}\n");
}

TEST(JsonRead, ParsesAndRoundTripsWriter) {
  JsonWriter w;
  w.beginObject().key("name").value("caf\xc3\xa9 \"q\"").key("xs").beginArray().value(1.25, 2).value(-3).null();
  w.endArray().key("ok").value(false).endObject();
  const auto v = parseJson(w.str(), "mem");
  ASSERT_TRUE(v.isObject());
  EXPECT_EQ(v.find("name")->asString(), "caf\xc3\xa9 \"q\"");
  const auto& xs = v.find("xs")->asArray();
  ASSERT_EQ(xs.size(), 3U);
  EXPECT_DOUBLE_EQ(xs[0].asNumber(), 1.25);
  EXPECT_DOUBLE_EQ(xs[1].asNumber(), -3.0);
  EXPECT_TRUE(xs[2].isNull());
  EXPECT_FALSE(v.find("ok")->asBool());
  EXPECT_EQ(v.find("missing"), nullptr);
  EXPECT_EQ(parseJson(R"("\u00e9\ud83d\ude00")", "mem").asString(), "\xc3\xa9\xf0\x9f\x98\x80");
}

TEST(JsonRead, ErrorsNameTheLine) {
  try {
    parseJson("{\n \"a\": 1,\n \"b\": tru }", "plan.geojson");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "plan.geojson");
    EXPECT_EQ(e.line(), 3U);
  }
  for (const char* bad : {"", "{", "[1,]", "{\"a\" 1}", "\"abc", "01x", "[1] 2", "{\"a\":1,}"}) {
    EXPECT_THROW(parseJson(bad, "mem"), InputError) << bad;
  }
  EXPECT_THROW(parseJson(std::string(2000, '['), "mem"), InputError);
}
