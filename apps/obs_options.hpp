#pragma once
// Options shared by `gnssray validate` and `gnssray calibrate`: the observations, where the
// satellites are (orbits or the receiver's own directions), where the receiver is (its fixes, a
// trajectory, a route, a height above the ground), the receiver mask, the C/N0 threshold and its
// preset, the signal, and what predicts (a map, a city model, reflections) with its signal model.
#include "command.hpp"

#include "gnssray/mesh/mesh.hpp"
#include "gnssray/mesh/mesh_scene.hpp"
#include "gnssray/obs/observations.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/reception/tree_crossing.hpp"
#include "gnssray/reception/wall_planes.hpp"
#include "gnssray/validation/validation.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <memory>

namespace gnssray::app {

/// --orbits, --obs/--rinex/--nmea, --directions, --lla, --trajectory, --route, --snap-max, --agl,
/// --ground-height, --preset, --mask, --threshold, --signal, --systems, --map, --model, --quiet.
std::vector<OptionSpec> observationOptions();

/// The observations of --obs, --rinex or --nmea (exactly one of them; each may name several
/// files); UsageError otherwise.
ObservationSet observationsOption(const Args& args);

/// The first epoch of `obs` (GPST), or nullopt when it has none: the instant the orbits are asked
/// for first (an almanac's week rollover is resolved from it).
std::optional<GpsTime> firstEpoch(const ObservationSet& obs);

/// Mask, threshold (the preset's, overridden by --mask/--threshold), signal, systems, directions and
/// --lla: the options read before any file (a wrong value fails at once).
ValidationOptions validationBasics(const Args& args);
/// Mask, threshold (the preset's, overridden by --mask/--threshold), signal, systems, directions,
/// the receiver of --lla and the placement of --trajectory/--route/--agl. `map` (may be null) gives
/// the terrain --agl stands on when no --ground-height is given; `mesh` (may be null) the vertical
/// datum --ground-height is read in when it holds footprints (their bases stand on it).
ValidationOptions validationOptions(const Args& args, const VoxelMap* map = nullptr, const CityMesh* mesh = nullptr);

/// UsageError unless --orbits is given or --directions receiver (checked before any file is read).
void requireDirections(const Args& args);
/// The orbits of --orbits; nullptr with --directions receiver and no --orbits. UsageError when the
/// directions need orbits and none are given.
std::unique_ptr<Ephemeris> validationOrbits(const Args& args, const ObservationSet& obs);

/// The map of --map, with its raycaster (which points into the map's layers).
struct MapJob {
  VoxelMap map;
  std::unique_ptr<VoxelRaycaster> caster;
};
/// nullptr without --map.
std::unique_ptr<MapJob> mapOption(const Args& args);

/// --mesh, the mesh options, --reflections, --integrity and the wall-plane options.
std::vector<OptionSpec> predictionOptions();

/// What predicts besides the model: the map, the city model, the reflections; scene() points into it.
struct PredictionJob {
  std::unique_ptr<MapJob> map;
  std::optional<CityMesh> mesh;
  std::unique_ptr<MeshScene> meshScene;
  std::unique_ptr<ReflectionFinder> reflections;
  std::unique_ptr<WallPlaneReflections> wallPlanes;
  std::unique_ptr<TreeCrossings> trees; ///< set by prepare() for a model that needs trees
  bool integrity = false;
  /// Prepares `model` for the map (prepareModel) and, when it needs trees, the map's crossings.
  void prepare(SignalModel& model, const std::string& command, bool quiet);
  ValidationScene scene() const;
};
/// Reads --map, --mesh and sets up --reflections, --integrity, --wall-planes (UsageError when they
/// lack what they need).
std::unique_ptr<PredictionJob> predictionOption(const Args& args);

} // namespace gnssray::app
