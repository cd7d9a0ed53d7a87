// The forecast's outputs, listed once: text documents written a block at a time (header, rows,
// footer), the page (one block), and the GeoTIFFs of a grid (output_raster.hpp).
#include "gnssray/forecast/writers.hpp"

#include "forecast/output_parts.hpp"
#include "forecast/output_raster.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"

#include <algorithm>
#include <optional>
#include <regex>

namespace gnssray {

namespace {

/// A text document: its head (from the first block), the rows of each block with a separator
/// between blocks (GeoJSON's comma), and its tail, into one temporary file.
struct DocumentParts {
  std::string file;
  std::function<std::pair<std::string, std::string>(const ForecastResult&)> envelope; ///< head, tail
  std::function<std::string(const ForecastResult&)> rows;
  std::string separator; ///< between the rows of consecutive blocks
};

class DocumentWriter final : public ForecastWriter {
public:
  DocumentWriter(DocumentParts parts, const std::filesystem::path& outDir)
      : m_parts(std::move(parts)), m_file(outDir / m_parts.file, true) {}
  void add(const ForecastResult& block) override {
    if (m_blocks++ == 0) {
      auto [head, tail] = m_parts.envelope(block);
      write(head);
      m_tail = std::move(tail);
    } else {
      write(m_parts.separator);
    }
    write(m_parts.rows(block));
  }
  void commit() override {
    write(m_tail);
    m_file.commit();
  }
  std::vector<std::string> files() const override { return {m_parts.file}; }
  std::uint64_t bytes() const override { return m_bytes; }

private:
  void write(const std::string& s) {
    m_file.stream().write(s.data(), static_cast<std::streamsize>(s.size()));
    if (!m_file.stream()) {
      throw Error(m_file.path().string() + ": write failed (disk full?)");
    }
    m_bytes += s.size();
  }
  DocumentParts m_parts;
  AtomicFile m_file;
  std::string m_tail;
  std::size_t m_blocks = 0;
  std::uint64_t m_bytes = 0;
};

/// The page holds the whole forecast: one block.
class PageWriter final : public ForecastWriter {
public:
  explicit PageWriter(const std::filesystem::path& outDir) : m_path(outDir / "forecast.html") {}
  void add(const ForecastResult& block) override {
    if (m_page) {
      throw ConfigurationError("forecast.html holds one whole forecast, not blocks of one");
    }
    m_page = forecastHtml(block);
  }
  void commit() override { writeFileAtomic(m_path, m_page.value_or("")); }
  std::vector<std::string> files() const override { return {"forecast.html"}; }
  std::uint64_t bytes() const override { return m_page ? m_page->size() : 0; }

private:
  std::filesystem::path m_path;
  std::optional<std::string> m_page;
};

class RasterWriter final : public ForecastWriter {
public:
  explicit RasterWriter(const ForecastOutputTarget& t) : m_sink(*t.plan, t.altitudesM, t.rasters, t.outDir) {}
  void add(const ForecastResult& block) override { m_sink.add(block); }
  void commit() override { m_sink.commit(); }
  std::vector<std::string> files() const override { return m_sink.names(); }

private:
  ForecastRasterSink m_sink;
};

ForecastOutputKind document(std::string name, std::string summary, DocumentParts parts) {
  const std::string file = parts.file;
  return {std::move(name),
          std::move(summary),
          true,
          [](const ForecastOutputTarget&) { return true; },
          [parts](const ForecastOutputTarget& t) -> std::unique_ptr<ForecastWriter> {
            return std::make_unique<DocumentWriter>(parts, t.outDir);
          },
          [file](const std::filesystem::path& p) { return p.filename() == file; }};
}

// The names forecastRasterNames gives (an altitude with at most 2 decimals).
bool ownsRaster(const std::filesystem::path& p) {
  static const std::regex rasterName(R"((summary|usable)_-?[0-9]+(\.[0-9]{1,2})?m\.tif)");
  return std::regex_match(p.filename().string(), rasterName) && isForecastRaster(p);
}

std::vector<ForecastOutputKind> makeKinds() {
  const auto noEnvelope = [](auto header) {
    return [header](const ForecastResult& r) { return std::pair<std::string, std::string>(header(r), ""); };
  };
  return {
      document("csv", "forecast.csv: one row per estimate",
               {"forecast.csv", noEnvelope(forecastCsvHeader), forecastCsvRows, ""}),
      document("summary", "summary.csv: one row per waypoint and altitude over the window",
               {"summary.csv", noEnvelope(summaryCsvHeader), summaryCsvRows, ""}),
      document("geojson", "forecast.geojson: a point per waypoint and altitude with its time series",
               {"forecast.geojson", forecastGeoJsonEnvelope, forecastGeoJsonFeatures, ","}),
      document("kml", "forecast.kml: a placemark per estimate",
               {"forecast.kml",
                [](const ForecastResult& r) {
                  return std::pair<std::string, std::string>(forecastKmlHeader(r), forecastKmlFooter());
                },
                forecastKmlFolders, ""}),
      {"html", "forecast.html: the self-contained page (maps, 3-D view, sky plots)", false,
       [](const ForecastOutputTarget&) { return true; },
       [](const ForecastOutputTarget& t) -> std::unique_ptr<ForecastWriter> {
         return std::make_unique<PageWriter>(t.outDir);
       },
       [](const std::filesystem::path& p) { return p.filename() == "forecast.html"; }},
      {"rasters", "summary_<ALT>m.tif (and usable_<ALT>m.tif): GeoTIFFs of a grid forecast", true,
       [](const ForecastOutputTarget& t) { return t.rasters.write && t.plan && t.plan->gridColumns > 0; },
       [](const ForecastOutputTarget& t) -> std::unique_ptr<ForecastWriter> {
         return std::make_unique<RasterWriter>(t);
       },
       ownsRaster},
  };
}

} // namespace

const std::vector<ForecastOutputKind>& forecastOutputKinds() {
  static const std::vector<ForecastOutputKind> kinds = makeKinds();
  return kinds;
}

const ForecastOutputKind& forecastOutputKind(const std::string& name) {
  const auto& kinds = forecastOutputKinds();
  const auto it = std::find_if(kinds.begin(), kinds.end(), [&](const ForecastOutputKind& k) { return k.name == name; });
  if (it == kinds.end()) {
    throw ConfigurationError("unknown forecast output '" + name +
                             "' (expected one of: " + join(kinds, ", ", &ForecastOutputKind::name) + ")");
  }
  return *it;
}

std::vector<std::string> removeStaleForecastOutputs(const std::filesystem::path& outDir,
                                                    const std::vector<std::string>& written) {
  namespace fs = std::filesystem;
  std::vector<std::string> stale;
  std::error_code ec;
  for (fs::directory_iterator it(outDir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::error_code typeError;
    if (std::find(written.begin(), written.end(), name) != written.end() || !it->is_regular_file(typeError)) {
      continue;
    }
    const auto& kinds = forecastOutputKinds();
    if (std::any_of(kinds.begin(), kinds.end(), [&](const ForecastOutputKind& k) { return k.owns(it->path()); })) {
      stale.push_back(name);
    }
  }
  if (ec) {
    throw Error(outDir.string() +
                ": cannot list the output folder for the files of an earlier forecast: " + ec.message());
  }
  std::sort(stale.begin(), stale.end());
  for (const auto& name : stale) {
    if (!fs::remove(outDir / name, ec) && ec) {
      throw Error((outDir / name).string() + ": a file of an earlier forecast cannot be removed: " + ec.message());
    }
  }
  return stale;
}

ForecastOutputReport
writeOutputs(const std::vector<const ForecastOutputKind*>& kinds, const ForecastOutputTarget& target,
             const std::function<void(const std::function<void(const ForecastResult&)>&)>& blocks) {
  requireOutputFolder(target.outDir);
  std::vector<std::unique_ptr<ForecastWriter>> writers;
  for (const ForecastOutputKind* k : kinds) {
    if (k->applies(target)) {
      writers.push_back(k->open(target));
    }
  }
  blocks([&](const ForecastResult& block) {
    for (auto& w : writers) {
      w->add(block);
    }
  });
  ForecastOutputReport report;
  for (auto& w : writers) {
    w->commit();
    const auto files = w->files();
    report.written.insert(report.written.end(), files.begin(), files.end());
    report.bytesWritten += w->bytes();
  }
  report.removedStale = removeStaleForecastOutputs(target.outDir, report.written);
  return report;
}

} // namespace gnssray
