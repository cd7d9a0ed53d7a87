#pragma once
// Which map layer each lidar point class feeds. The default follows the ASPRS LAS 1.4
// classes: buildings 6; foliage 3, 4, 5 (low, medium, high vegetation); ground 2 (terrain
// model only); everything else (0 never classified, 1 unclassified, 7 and 18 noise, 9 water,
// 17 bridge deck, ...) is ignored.

#include "gnssray/voxel/voxel_layer.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace gnssray {

/// Where the points of one class go.
enum class ClassTarget : std::uint8_t {
  Ignore = 0,
  Building = 1, ///< the building layer (blocks signals)
  Foliage = 2,  ///< the foliage layer (attenuates signals)
  Ground = 3,   ///< the terrain model only; never a voxel
};

std::string_view classTargetName(ClassTarget target); ///< "ignore", "building", "foliage", "ground"
/// The layer role of a Building or Foliage target (ProcessingError for Ignore and Ground).
Layer layerOfTarget(ClassTarget target);

/// A table from the 256 point classes to their targets.
class ClassMap {
public:
  /// Every class ignored.
  ClassMap() { m_target.fill(ClassTarget::Ignore); }

  /// building = 6; foliage = 3-5; ground = 2; the rest ignored.
  static ClassMap asprsDefault();

  /// Parses "building=6,17 foliage=3-5 ground=2": whitespace-separated groups NAME=LIST where
  /// NAME is building, foliage, ground or ignore and LIST is comma-separated classes (0-255) or
  /// ranges A-B. The text replaces the whole table: classes it does not name are ignored, so
  /// "building=6" alone gives no foliage and no terrain. A group may be given empty
  /// ("foliage="). Throws ConfigurationError naming the offending group on unknown names, bad numbers,
  /// reversed ranges or a class given to two targets.
  static ClassMap parse(std::string_view text);

  ClassTarget target(std::uint8_t pointClass) const { return m_target[pointClass]; }
  void set(std::uint8_t pointClass, ClassTarget target) { m_target[pointClass] = target; }

  /// Canonical text that parse() reads back to the same table, e.g.
  /// "building=6 foliage=3-5 ground=2" (ranges collapsed, targets in that order).
  std::string toString() const;

  bool operator==(const ClassMap&) const = default;

private:
  std::array<ClassTarget, 256> m_target{};
};

} // namespace gnssray
