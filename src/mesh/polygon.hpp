#pragma once
// Private helpers of the mesh readers.
#include "gnssray/mesh/mesh.hpp"

#include <string>
#include <vector>

namespace gnssray {

/// Newell normal of a ring (m^2): its length is twice the ring's area, its direction follows the
/// ring's counter-clockwise orientation.
Eigen::Vector3d newellNormal(const std::vector<Eigen::Vector3d>& ring);

/// Collects faces in file coordinates, then transforms and triangulates them into a CityMesh.
class MeshBuilder {
public:
  explicit MeshBuilder(const MeshOptions& options) : m_options(options) {}
  /// Vertices in the file's CRS (after any CityJSON transform).
  std::vector<Eigen::Vector3d> fileVertices;
  /// Adds a polygon: rings of indices into fileVertices (first ring outer, others holes).
  void addPolygon(const std::vector<std::vector<std::uint32_t>>& rings, std::uint32_t object, SurfaceKind kind);
  /// Checks a Solid shell (faces as rings of vertex indices) for open edges.
  void checkShell(const std::vector<std::vector<std::uint32_t>>& outerRings);
  /// Transforms through the CRS and triangulates; `crsDef` is the file's CRS ("" when none).
  void finish(CityMesh& mesh, const std::string& crsDef, const std::string& crsSource);

private:
  struct Polygon {
    std::vector<std::vector<std::uint32_t>> rings;
    std::uint32_t object;
    SurfaceKind kind;
  };
  MeshOptions m_options;
  std::vector<Polygon> m_polygons;
  std::uint64_t m_openShells = 0;
};

void readCityJson(const std::filesystem::path& path, const MeshOptions& options, CityMesh& mesh, MeshBuilder& builder,
                  std::string& crsDef);
/// The same from CityJSON text in memory; `file` names it in errors.
void readCityJsonText(const std::string& text, const std::string& file, const MeshOptions& options, CityMesh& mesh,
                      MeshBuilder& builder, std::string& crsDef);
void readObj(const std::filesystem::path& path, CityMesh& mesh, MeshBuilder& builder);

} // namespace gnssray
