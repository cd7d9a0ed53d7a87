// Bad GeoJSON plans: every error names the file and says what was expected; a syntax error names
// the line of the offending text (counted by hand in the documents below), an error about the
// content names the feature and the JSON Pointer of the offending value (written by hand).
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

// Loads `file`, expecting an InputError at `line` (0: no line) whose message contains `what`.
void expectError(const std::string& file, std::uint64_t line, const std::string& what) {
  try {
    loadPlan(file);
    ADD_FAILURE() << file << ": no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    EXPECT_EQ(e.line(), line) << e.what();
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(file + (line > 0 ? ":" + std::to_string(line) : "") + ": ", 0), 0U) << msg;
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
  // Coordinates is a string, not a position (line 5).
  expectError(writePlan("string_coords.geojson", std::string(kHead) +
                                                     "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\",\n" +
                                                     "     \"coordinates\": \"8.5,47.3\"}}\n ]}\n"),
              0, "feature 2 (/features/1/geometry/coordinates): expected a position [lon, lat] or [lon, lat, alt]");
  // The second vertex of a LineString has a string latitude (line 6).
  expectError(writePlan("vertex.geojson", std::string(kHead) +
                                              "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\",\n"
                                              "    \"coordinates\": [[8.5, 47.3],\n"
                                              "                    [8.6, \"47.4\"]]}}\n ]}\n"),
              0, "feature 2 vertex 2 (/features/1/geometry/coordinates/1): expected a position");
  // "features" is an object (line 3).
  expectError(writePlan("features_object.geojson", "{\"type\": \"FeatureCollection\",\n\n \"features\": {}}\n"), 0,
              "/features: FeatureCollection without a \"features\" array");
  // A Polygon is not a plan (line 4).
  expectError(writePlan("polygon.geojson", std::string(kHead) + "  {\"type\": \"Feature\", \"geometry\": {\"type\": " +
                                               "\"Polygon\", \"coordinates\": []}}\n ]}\n"),
              0,
              "feature 2 (/features/1/geometry/type): geometry type Polygon is not supported; expected Point, "
              "MultiPoint or LineString");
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

TEST(PlanGeoJsonErrors, LatitudeOutOfRangeNamesTheVertex) {
  // [lon, lat] given as [lat, lon] would pass; a latitude of 95 cannot.
  expectError(
      writePlan("latitude.geojson", std::string(kHead) +
                                        "  {\"type\": \"Feature\", \"geometry\": {\"type\": \"MultiPoint\",\n"
                                        "    \"coordinates\": [[8.5, 47.3], [8.6, 95.0]]}}\n ]}\n"),
      0,
      "feature 2 vertex 2 (/features/1/geometry/coordinates/1): latitude 95.000000 / longitude 8.600000 out of range");
}
