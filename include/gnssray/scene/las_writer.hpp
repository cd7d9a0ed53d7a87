#pragma once
// A streaming LAS 1.2 writer (point formats 1 and 3) for synthetic scenes.
//
// A local ENU frame has no EPSG code, so a file in an `enu:LAT,LON,H` frame says so twice:
// - a VLR with user id "gnssray", record id 1, whose payload is the ASCII text
//   "enu:LAT,LON,H" (no terminator), and
// - the header's System Identifier, set to the same text when it fits in its 32 bytes (else
//   "gnssray enu frame: see VLR").
// Readers take the VLR as authoritative. The Synthetic bit of the classification byte is left
// clear, so readers that do not mask bits 5-7 still see the plain ASPRS class.

#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/lidar/point_cloud.hpp"
#include "gnssray/scene/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>

namespace gnssray {

struct LasWriterOptions {
  std::uint8_t pointFormat = 1; ///< 1 (GPS time) or 3 (GPS time and RGB)
  double scaleM = 0.001;        ///< coordinate resolution (m)
  Eigen::Vector3d offsetM = Eigen::Vector3d::Zero();
  std::optional<Geodetic> enuOrigin; ///< writes the gnssray ENU-frame VLR and system identifier
  std::string generatingSoftware = "gnssray";
};

/// Writes points as they come; the header (counts, bounds) is completed by finish(), which
/// renames the file into place. Destroyed without finish(), it leaves no file behind.
class LasWriter : public PointSink {
public:
  /// Throws ConfigurationError for an unsupported point format or scale.
  LasWriter(const std::filesystem::path& path, const LasWriterOptions& options);
  ~LasWriter() override;
  LasWriter(const LasWriter&) = delete;
  LasWriter& operator=(const LasWriter&) = delete;

  /// Appends points (ENU or whatever frame the options describe, metres). Throws
  /// ProcessingError when a coordinate does not fit the 32-bit scaled integers.
  void add(std::span<const ScenePoint> points) override;
  /// Writes the header and commits the file. Throws Error on write failure.
  void finish();
  std::uint64_t pointCount() const;

private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

} // namespace gnssray
