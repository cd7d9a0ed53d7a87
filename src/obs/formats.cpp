// The list of observation formats: each one's name, extensions, signature and reader, in the
// order the signatures are tried. A new format is a reader and one entry here; readObservations
// and every command that takes observations then read it (docs/architecture.md, "Where to add").
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/obs/observations.hpp"
#include "obs/epoch_order.hpp"

#include <algorithm>
#include <cctype>

namespace gnssray {

namespace {

std::string_view firstLine(std::string_view head) { return head.substr(0, std::min(head.find('\n'), head.size())); }

/// Whether some line of `head` starts with one of `prefixes`.
bool anyLineStarts(std::string_view head, std::initializer_list<std::string_view> prefixes) {
  for (std::size_t pos = 0; pos < head.size();) {
    const auto end = std::min(head.find('\n', pos), head.size());
    const auto line = head.substr(pos, end - pos);
    for (const auto p : prefixes) {
      if (line.starts_with(p)) {
        return true;
      }
    }
    pos = end + 1;
  }
  return false;
}

/// Whether `head` holds an NMEA sentence "$TTSSS,...*hh" somewhere on a line.
bool hasSentence(std::string_view head) {
  for (std::size_t pos = head.find('$'); pos != std::string_view::npos; pos = head.find('$', pos + 1)) {
    const auto end = std::min(head.find('\n', pos), head.size());
    const auto star = head.find('*', pos);
    if (star != std::string_view::npos && star + 2 < end &&
        head.substr(pos + 1, 5).find(',') == std::string_view::npos && head.size() > pos + 6 && head[pos + 6] == ',') {
      return true;
    }
  }
  return false;
}

bool matchesExtension(const std::string& name, const std::string& pattern) {
  if (name.size() < pattern.size() + 1 || name[name.size() - pattern.size() - 1] != '.') {
    return false;
  }
  const std::string tail = name.substr(name.size() - pattern.size());
  for (std::size_t k = 0; k < pattern.size(); ++k) {
    if (pattern[k] != '?' && pattern[k] != static_cast<char>(std::tolower(static_cast<unsigned char>(tail[k])))) {
      return false;
    }
  }
  return true;
}

/// The file name without a compression suffix (.gz, .z), lower case.
std::string plainName(const std::filesystem::path& path) {
  std::string name = path.filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* suffix : {".gz", ".z"}) {
    if (name.ends_with(suffix)) {
      name.resize(name.size() - std::string_view(suffix).size());
    }
  }
  return name;
}

} // namespace

const std::vector<ObservationFormat>& observationFormats() {
  static const std::vector<ObservationFormat> formats = {
      {"RINEX",
       "RINEX observation files 2.10/2.11, 3.00-3.05, 4.00-4.02",
       {"rnx", "obs", "??o"},
       [](std::string_view head) { return firstLine(head).find("RINEX VERSION / TYPE") != std::string_view::npos; },
       parseRinexObservations,
       {}},
      {"Hatanaka RINEX",
       "Compact RINEX 1.0 / 3.0 (Hatanaka), decoded to RINEX",
       {"crx", "??d"},
       [](std::string_view head) { return firstLine(head).find("CRINEX VERS") != std::string_view::npos; },
       parseRinexObservations,
       {}},
      {"GnssLogger",
       "Android GnssLogger text logs (Raw, Status and Fix records)",
       {"txt"},
       [](std::string_view head) {
         return anyLineStarts(head, {"# Raw,", "# Status,", "Raw,", "Status,"});
       },
       parseGnssLogger,
       {}},
      {"NMEA",
       "NMEA 0183 logs (GSV, GGA, RMC, ZDA, GSA; sentences anywhere on a line)",
       {"nmea", "nma", "log", "ubx"},
       hasSentence,
       parseNmea,
       [](const std::vector<std::filesystem::path>& paths) { return readNmea(paths); }},
  };
  return formats;
}

const ObservationFormat& observationFormatOf(std::string_view head, const std::filesystem::path& path) {
  const auto& formats = observationFormats();
  for (const auto& f : formats) {
    if (f.recognises(head)) {
      return f;
    }
  }
  const std::string name = plainName(path);
  for (const auto& f : formats) {
    for (const auto& e : f.extensions) {
      if (matchesExtension(name, e)) {
        return f;
      }
    }
  }
  throw InputError(path.string(), 0,
                   "not an observation file of a known format: expected " +
                       join(formats, ", ", &ObservationFormat::name) +
                       " (a RINEX header line, a CRINEX line, GnssLogger records or NMEA sentences)");
}

ObservationSet parseObservations(std::string_view text, const std::string& source) {
  return observationFormatOf(text.substr(0, 65536), source).parse(text, source);
}

ObservationSet readObservations(const std::filesystem::path& path) {
  const std::string data = readDecompressedFile(path);
  const auto& format = observationFormatOf(std::string_view(data).substr(0, 65536), path);
  return format.parse(data, path.string());
}

ObservationSet readObservations(const std::vector<std::filesystem::path>& paths) {
  if (paths.empty()) {
    throw InputError("no observation file given");
  }
  if (paths.size() == 1) {
    return readObservations(paths.front());
  }
  std::vector<std::string> texts;
  const ObservationFormat* common = nullptr;
  for (const auto& p : paths) {
    texts.push_back(readDecompressedFile(p));
    const auto* f = &observationFormatOf(std::string_view(texts.back()).substr(0, 65536), p);
    common = texts.size() == 1 || f == common ? f : nullptr;
  }
  if (common && common->readSeveral) {
    return common->readSeveral(paths);
  }
  ObservationSet all;
  std::vector<EpochOrigin> origins;
  std::vector<std::string> sources;
  for (std::size_t k = 0; k < paths.size(); ++k) {
    ObservationSet one =
        observationFormatOf(std::string_view(texts[k]).substr(0, 65536), paths[k]).parse(texts[k], paths[k].string());
    sources.push_back(paths[k].string());
    all.source += (all.source.empty() ? "" : ", ") + one.source;
    if (all.format.find(one.format) == std::string::npos) {
      all.format += (all.format.empty() ? "" : ", ") + one.format;
    }
    all.marker = all.marker.empty() ? one.marker : all.marker;
    all.receiver = all.receiver.empty() ? one.receiver : all.receiver;
    all.positionEcef = all.positionEcef ? all.positionEcef : one.positionEcef;
    all.counts += one.counts;
    for (auto& e : one.epochs) {
      all.epochs.push_back(std::move(e));
      origins.push_back({k, 0, 0});
    }
  }
  putEpochsInTimeOrder(all, origins, sources, "observation");
  return all;
}

} // namespace gnssray
