#pragma once
// Options shared by `gnssray validate` and `gnssray calibrate`: the observations, the receiver
// position when the file gives none, the receiver mask, the C/N0 threshold and its preset, the
// signal, and the optional map with its signal model.
#include "command.hpp"

#include "gnssray/obs/observations.hpp"
#include "gnssray/raycast/raycaster.hpp"
#include "gnssray/reception/signal_model.hpp"
#include "gnssray/validation/validation.hpp"
#include "gnssray/voxel/voxel_map.hpp"

#include <memory>

namespace gnssray::app {

/// --rinex F, --nmea F, --lla, --preset, --mask, --threshold, --signal, --systems, --map, --model.
std::vector<OptionSpec> observationOptions();

/// The observations of --rinex or --nmea (exactly one); UsageError otherwise.
ObservationSet observationsOption(const Args& args);

/// The first epoch of `obs` (GPST), or nullopt when it has none: the instant the orbits are asked
/// for first (an almanac's week rollover is resolved from it).
std::optional<GpsTime> firstEpoch(const ObservationSet& obs);

/// Mask, threshold (the preset's, overridden by --mask/--threshold), signal, systems and the
/// receiver of --lla.
ValidationOptions validationOptions(const Args& args);

/// The map of --map, with its raycaster (which points into the map's layers).
struct MapJob {
  VoxelMap map;
  std::unique_ptr<VoxelRaycaster> caster;
};
/// nullptr without --map.
std::unique_ptr<MapJob> mapOption(const Args& args);

} // namespace gnssray::app
