// Bad GeoJSON plans: every error names the file and the line of the offending text (counted by
// hand in the documents below), and says what was expected.
#include "gnssray/core/error.hpp"
#include "gnssray/forecast/plan.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace gnssray;

namespace {

std::string writePlan(const std::string& name, const std::string& content) {
  const auto dir = std::filesystem::temp_directory_path() / "gnssray_plan_geojson_errors";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << content;
  return p.string();
}

// Loads `file`, expecting an InputError at `line` whose message contains `what`.
void expectError(const std::string& file, std::uint64_t line, const std::string& what) {
  try {
    loadPlan(file);
    ADD_FAILURE() << file << ": no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), line) << e.what();
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file + ":" + std::to_string(line) + ": ", 0), 0U) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

const char* kHead = "{\"type\": \"FeatureCollection\",\n"
                    " \"features\": [\n"
                    "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [8.5, 47.3]}},\n";

} // namespace

TEST(PlanGeoJsonErrors, TruncatedFile) {
  expectError(writePlan("truncated.geojson", std::string(kHead) + "  {\"type\": \"Feature\", \"geometry\":\n"), 5,
              "unexpected end of input; expected");
}

TEST(PlanGeoJsonErrors, WrongTypes) {
  // Line 5: coordinates is a string, not a position.
  expectError(writePlan("string_coords.geojson", std::string(kHead) +
                                                     "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\",\n" +
                                                     "     \"coordinates\": \"8.5,47.3\"}}\n ]}\n"),
              5, "feature 2: expected a position [lon, lat] or [lon, lat, alt]");
  // Line 6: the second vertex of a LineString has a string latitude.
  expectError(writePlan("vertex.geojson", std::string(kHead) +
                                              "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\",\n"
                                              "    \"coordinates\": [[8.5, 47.3],\n"
                                              "                    [8.6, \"47.4\"]]}}\n ]}\n"),
              6, "feature 2 vertex 2: expected a position");
  // Line 3: "features" is an object.
  expectError(writePlan("features_object.geojson", "{\"type\": \"FeatureCollection\",\n\n \"features\": {}}\n"), 3,
              "FeatureCollection without a \"features\" array");
  // Line 4: a Polygon is not a plan.
  expectError(writePlan("polygon.geojson", std::string(kHead) + "  {\"type\": \"Feature\", \"geometry\": {\"type\": " +
                                               "\"Polygon\", \"coordinates\": []}}\n ]}\n"),
              4, "geometry type Polygon is not supported; expected Point, MultiPoint or LineString");
}

TEST(PlanGeoJsonErrors, TooDeepNesting) {
  // Coordinates nested 600 arrays deep on line 4.
  const std::string prefix = "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": ";
  const std::string deep =
      std::string(kHead) + prefix + std::string(600, '[') + "1" + std::string(600, ']') + "}}\n ]}\n";
  const std::string file = writePlan("deep.geojson", deep);
  // Open containers before the coordinates: the root object, "features", the feature and its
  // geometry (4), so the refused bracket is number 512 - 4 + 1 = 509 of the run.
  expectError(file, 4, "column " + std::to_string(prefix.size() + 509) + ": nesting deeper than 512");
}
