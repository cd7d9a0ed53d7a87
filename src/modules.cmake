# The module graph: the one place that says which module may include which. Each module is
# src/<module>/*.cpp with its public headers in include/gnssray/<module>/ and its tests in
# tests/<module>/. A module sees only its own headers and those of the modules it names here
# (and theirs, transitively); including anything else fails the build (docs/architecture.md).
# Declaration order is bottom-up: a module may name only modules declared above it.
gnssray_module(core      PUBLIC eigen LINK zlib COMPILE nlohmann_json)
gnssray_module(time      MODULES core)
gnssray_module(raster    MODULES core COMPILE gdal)
gnssray_module(geodesy   MODULES core LINK geographiclib)
gnssray_module(orbits    MODULES time geodesy COMPILE nlohmann_json sgp4)
gnssray_module(nav       MODULES orbits COMPILE nlohmann_json)
gnssray_module(obs       MODULES orbits)
gnssray_module(lidar     MODULES geodesy LINK pcl proj laz tbb)
gnssray_module(voxel     MODULES lidar LINK octomap tbb zlib COMPILE nlohmann_json)
gnssray_module(raycast   MODULES voxel LINK tbb)
gnssray_module(scene     MODULES voxel)
gnssray_module(elevation MODULES voxel raster LINK tbb)
gnssray_module(mesh      MODULES elevation LINK embree simdjson tbb COMPILE nlohmann_json)
gnssray_module(features  MODULES lidar LINK tbb proj COMPILE nanoflann)
gnssray_module(survey    MODULES voxel features)
gnssray_module(reception MODULES raycast nav mesh features LINK tbb cairo COMPILE nlohmann_json)
gnssray_module(forecast  MODULES reception raster LINK geographiclib tbb png COMPILE nlohmann_json)
gnssray_module(validation MODULES obs reception COMPILE nlohmann_json)
gnssray_module(availability MODULES nav mesh raster LINK cairo tbb)
gnssray_module(visibility MODULES availability reception LINK geographiclib tbb)
