#pragma once
// Private: the one list of the files loadMesh and extrudeFootprints read (ModelFileKind), how
// each is recognised, and the footprint readers behind the footprint kinds.
#include "gnssray/mesh/mesh.hpp"

#include "mesh/footprint_source.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace gnssray {

/// What the recognisers look at: the lower-case extension and the first bytes of the file.
struct FileProbe {
  std::filesystem::path path;
  std::string extension; ///< e.g. ".json"
  std::string head;      ///< up to kProbeBytes of the file's start
  char first = 0;        ///< its first character that is not white space (0 when none)
};
inline constexpr std::size_t kProbeBytes = 1 << 16;

/// One kind of file: what it is, how it is recognised, and (for footprints) how it is read.
struct ModelReader {
  ModelFileKind kind;
  const char* name;
  bool (*accepts)(const FileProbe& probe);
  /// The footprints of the file; nullptr for models (read into a MeshBuilder by loadMesh).
  FootprintFile (*footprints)(const std::filesystem::path& path, const FootprintOptions& options);
};

/// The readers in the order they are asked (the first that accepts a file reads it).
const std::vector<ModelReader>& modelReaders();

/// The footprints of a KML or vector file; InputError naming the file when it is a model or
/// nothing gnssray reads.
FootprintFile readFootprintFile(const std::filesystem::path& path, const FootprintOptions& options);

} // namespace gnssray
