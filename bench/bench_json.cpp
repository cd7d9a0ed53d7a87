// JSON parse speed on the CityJSON city models of ../shared/data/mesh: each file parsed to a
// DOM and walked (every vertex coordinate summed) with nlohmann-json, with gnssray's parseJson()
// (nlohmann with the callback that limits the nesting depth) and with simdjson's DOM.
// Reports bytes_per_second per file and parser; the three walks must agree on the vertex count
// and coordinate sum, or the benchmark aborts.
#include "core/json.hpp"

#include <benchmark/benchmark.h>
#include <nlohmann/json.hpp>
#include <simdjson.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

fs::path meshDir() {
  const char* env = std::getenv("GNSSRAY_SHARED_DATA");
  return (env ? fs::path(env) : fs::path(GNSSRAY_SOURCE_DIR) / ".." / "shared" / "data") / "mesh";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What a walk finds: the "vertices" array of [x, y, z] (integers scaled by "transform" since
// CityJSON 1.0, plain numbers before); both parsers round correctly, so the sums agree exactly.
struct Walk {
  std::uint64_t vertices = 0;
  double sum = 0.0;
  bool operator==(const Walk&) const = default;
};

template <class J>
Walk walkNlohmann(const J& doc) {
  Walk w;
  for (const auto& v : doc.at("vertices")) {
    ++w.vertices;
    for (const auto& c : v) {
      w.sum += c.template get<double>();
    }
  }
  return w;
}

Walk walkSimdjson(simdjson::dom::element doc) {
  Walk w;
  for (simdjson::dom::array v : doc["vertices"].get_array()) {
    ++w.vertices;
    for (double c : v) {
      w.sum += c;
    }
  }
  return w;
}

struct Input {
  std::string name, text;
  simdjson::padded_string padded;
  Walk truth;
};

void nlohmannParse(benchmark::State& state, const Input* in) {
  for (auto _ : state) {
    const auto doc = nlohmann::json::parse(in->text);
    benchmark::DoNotOptimize(walkNlohmann(doc));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->text.size()));
}

void gnssrayParse(benchmark::State& state, const Input* in) {
  for (auto _ : state) {
    const auto doc = gnssray::parseJson(in->text, in->name);
    benchmark::DoNotOptimize(walkNlohmann(doc));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->text.size()));
}

void simdjsonParse(benchmark::State& state, const Input* in) {
  simdjson::dom::parser parser; // reused, as a reader of many files would
  for (auto _ : state) {
    benchmark::DoNotOptimize(walkSimdjson(parser.parse(in->padded)));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in->text.size()));
}

} // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  if (fs::is_directory(meshDir())) {
    for (const auto& e : fs::directory_iterator(meshDir())) {
      if (e.path().extension() == ".json") {
        files.push_back(e.path());
      }
    }
  }
  if (files.empty()) {
    std::cerr << "bench_json: no CityJSON files in " << meshDir() << "; nothing to measure\n";
  }
  std::sort(files.begin(), files.end());
  std::vector<Input> inputs(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    Input& in = inputs[i];
    in.name = files[i].filename().string();
    in.text = slurp(files[i]);
    in.padded = simdjson::padded_string(in.text);
    simdjson::dom::parser parser;
    in.truth = walkNlohmann(nlohmann::json::parse(in.text));
    if (!(walkSimdjson(parser.parse(in.padded)) == in.truth) ||
        !(walkNlohmann(gnssray::parseJson(in.text, in.name)) == in.truth)) {
      std::cerr << "bench_json: " << in.name << ": the parsers disagree on the vertices\n";
      return 1;
    }
    std::cerr << in.name << ": " << in.text.size() << " bytes, " << in.truth.vertices << " vertices\n";
    benchmark::RegisterBenchmark(("nlohmann/" + in.name).c_str(), nlohmannParse, &in);
    benchmark::RegisterBenchmark(("gnssray_parseJson/" + in.name).c_str(), gnssrayParse, &in);
    benchmark::RegisterBenchmark(("simdjson_dom/" + in.name).c_str(), simdjsonParse, &in);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
