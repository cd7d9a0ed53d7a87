// computeAvailability: per grid point (in parallel) and epoch, every satellite above the mask is
// classified once by the reflection finder (direct blocked? reflected?), and each system set's
// DOP is computed from its satellites without and with the integrity exclusion.
#include "gnssray/availability/availability.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/nav/dop.hpp"
#include "gnssray/nav/sky.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

namespace gnssray {

namespace {

struct EpochSat {
  char system;
  Eigen::Vector3d apparentEcef;
};

void validate(const AvailabilityGrid& grid, const AvailabilityOptions& o) {
  if (grid.rows < 1 || grid.cols < 1 || grid.rows > 10000 || grid.cols > 10000) {
    throw ConfigurationError("availability grid: rows and columns must be 1 to 10000");
  }
  if (!(grid.northDeg >= grid.southDeg) || !(grid.eastDeg >= grid.westDeg)) {
    throw ConfigurationError("availability grid: expected south <= north and west <= east");
  }
  if (o.systemSets.empty()) throw ConfigurationError("availability: no system set");
  for (const auto& s : o.systemSets) {
    if (s.empty()) throw ConfigurationError("availability: an empty system set");
    validateSystems(s);
  }
  if (!(o.stepS > 0.0) || !(o.durationS >= 0.0)) throw ConfigurationError("availability: step must be > 0 s");
  if (!(o.hdopMax > 0.0)) throw ConfigurationError("availability: --hdop-max must be > 0");
}

} // namespace

AvailabilityResult computeAvailability(const Ephemeris& eph, const MeshScene& scene, const ReflectionFinder& finder,
                                       const AvailabilityGrid& grid, const AvailabilityOptions& options,
                                       const ProgressFn& progress) {
  validate(grid, options);
  const CityMesh& mesh = scene.mesh();
  AvailabilityResult result;
  result.grid = grid;
  result.epochs = std::max(1, static_cast<int>(std::ceil(options.durationS / options.stepS - 1e-9)));
  std::string letters;
  for (const auto& s : options.systemSets) {
    for (char c : s) {
      if (letters.find(c) == std::string::npos) letters.push_back(c);
    }
  }
  // Satellites per epoch, seen from the grid centre with a 1 deg margin below the mask.
  const Geodetic centre{0.5 * (grid.southDeg + grid.northDeg), 0.5 * (grid.westDeg + grid.eastDeg),
                        mesh.frame.originGeodetic().heightM};
  const Eigen::Vector3d centreEcef = geodeticToEcef(centre);
  SkyOptions sky;
  sky.systems = letters;
  sky.elevationMaskDeg = options.maskDeg - 1.0;
  std::vector<std::vector<EpochSat>> epochs(static_cast<std::size_t>(result.epochs));
  for (int e = 0; e < result.epochs; ++e) {
    for (const auto& v : visibleSatellites(eph, centreEcef, options.start + e * options.stepS, sky)) {
      epochs[static_cast<std::size_t>(e)].push_back({v.sat.system, v.apparentEcef});
    }
  }
  float lowest = std::numeric_limits<float>::infinity();
  float highest = -lowest;
  for (const auto& v : mesh.vertices) {
    lowest = std::min(lowest, v.z());
    highest = std::max(highest, v.z());
  }
  const std::size_t sets = options.systemSets.size();
  const std::size_t points = static_cast<std::size_t>(grid.rows) * static_cast<std::size_t>(grid.cols);
  std::vector<std::vector<float>> plain(sets, std::vector<float>(points));
  std::vector<std::vector<float>> integrity(sets, std::vector<float>(points));
  const auto evaluate = [&](std::size_t p) {
    const int row = static_cast<int>(p / static_cast<std::size_t>(grid.cols));
    const int col = static_cast<int>(p % static_cast<std::size_t>(grid.cols));
    Eigen::Vector3d local = mesh.toLocal(geodeticToEcef({grid.lat(row), grid.lon(col), centre.heightM}));
    local.z() = highest + 10.0;
    // The ground: an obstacle's GroundSurface or a terrain object (LandUse, Road, ...); an
    // obstacle's roof or wall first means the point is inside (under) a building.
    const auto down = scene.firstSurfaceHit(local, -Eigen::Vector3d::UnitZ());
    const bool ground = down && (mesh.facets[down->facet].kind == SurfaceKind::Ground ||
                                 mesh.facets[down->facet].role == ObjectRole::Terrain);
    if (down && !ground) {
      for (std::size_t s = 0; s < sets; ++s)
        plain[s][p] = integrity[s][p] = std::numeric_limits<float>::quiet_NaN();
      return;
    }
    local.z() = (down ? local.z() - down->distanceM : lowest) + grid.heightAboveGroundM;
    if (!down && options.terrain) {
      const auto dem = options.terrain->heightAt(grid.lat(row), grid.lon(col));
      if (!dem) {
        throw InputError("", 0,
                         "grid point latitude " + formatFixed(grid.lat(row), 7) + ", longitude " +
                             formatFixed(grid.lon(col), 7) +
                             " has no mesh surface below it and lies outside the DEM (--dem); give a --bbox inside "
                             "the DEM");
      }
      local = mesh.toLocal(geodeticToEcef({grid.lat(row), grid.lon(col), dem->heightM + grid.heightAboveGroundM}));
    }
    const Eigen::Vector3d rxEcef = mesh.toEcef(local);
    const EnuFrame rxFrame(ecefToGeodetic(rxEcef));
    // A finder over facets of its own (wall planes fitted to a voxel map) works in their frame.
    const CityMesh& facets = finder.facetMesh();
    const bool own = &facets == &mesh;
    const auto candidates = finder.candidates(own ? local : facets.toLocal(rxEcef));
    std::vector<int> countPlain(sets, 0);
    std::vector<int> countIntegrity(sets, 0);
    std::vector<LineOfSight> los;
    std::vector<std::uint8_t> reflected;
    std::vector<LineOfSight> pick;
    for (const auto& epoch : epochs) {
      los.clear();
      reflected.clear();
      for (const auto& sat : epoch) {
        const LookAngles look = lookAngles(rxFrame, sat.apparentEcef);
        if (look.elevationDeg < options.maskDeg) continue;
        const Eigen::Vector3d dir = facets.frame.directionToEnu(sat.apparentEcef - rxEcef).normalized();
        const PathResult r = finder.classify(candidates, dir, ReflectionFinder::Search::Exclusion);
        if (r.directBlocked) continue;
        los.push_back({sat.system, look.azimuthDeg, look.elevationDeg});
        reflected.push_back(r.reflected ? 1 : 0);
      }
      for (std::size_t s = 0; s < sets; ++s) {
        const std::string& set = options.systemSets[s];
        for (int mode = 0; mode < 2; ++mode) {
          pick.clear();
          for (std::size_t k = 0; k < los.size(); ++k) {
            if (set.find(los[k].system) == std::string::npos || (mode == 1 && reflected[k])) continue;
            pick.push_back(los[k]);
          }
          if (static_cast<int>(pick.size()) < options.minUsable) continue;
          const Dop dop = computeDop(pick);
          if (dop.available && dop.hdop < options.hdopMax) ++(mode == 0 ? countPlain : countIntegrity)[s];
        }
      }
    }
    for (std::size_t s = 0; s < sets; ++s) {
      plain[s][p] = static_cast<float>(countPlain[s]) / static_cast<float>(result.epochs);
      integrity[s][p] = static_cast<float>(countIntegrity[s]) / static_cast<float>(result.epochs);
    }
  };
  tbb::task_arena arena(options.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(options.threads));
  std::atomic<std::uint64_t> done{0};
  std::mutex reporting; // the callback is called by one thread at a time; the others go on
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t p = r.begin(); p != r.end(); ++p) {
        evaluate(p);
        const std::uint64_t n = ++done;
        if (progress && reporting.try_lock()) {
          progress(n, points);
          reporting.unlock();
        }
      }
    });
  });
  for (std::size_t s = 0; s < sets; ++s) {
    result.bands.push_back({options.systemSets[s], plain[s]});
    result.bands.push_back({options.systemSets[s] + "_integrity", integrity[s]});
  }
  if (sets == 2) {
    for (int mode = 0; mode < 2; ++mode) {
      const auto& a = mode == 0 ? plain : integrity;
      AvailabilityBand diff{options.systemSets[1] + "_minus_" + options.systemSets[0] + (mode == 1 ? "_integrity" : ""),
                            std::vector<float>(points)};
      for (std::size_t p = 0; p < points; ++p)
        diff.values[p] = a[1][p] - a[0][p];
      result.bands.push_back(std::move(diff));
    }
  }
  return result;
}

std::string availabilityCsv(const AvailabilityResult& result) {
  std::string out = "row,col,lat_deg,lon_deg";
  for (const auto& b : result.bands)
    out += "," + b.name;
  out += "\n";
  const auto& g = result.grid;
  for (int row = 0; row < g.rows; ++row) {
    for (int col = 0; col < g.cols; ++col) {
      const std::size_t p =
          static_cast<std::size_t>(row) * static_cast<std::size_t>(g.cols) + static_cast<std::size_t>(col);
      out += std::to_string(row) + "," + std::to_string(col) + "," + formatFixed(g.lat(row), 7) + "," +
             formatFixed(g.lon(col), 7);
      for (const auto& b : result.bands)
        out += "," + (std::isnan(b.values[p]) ? std::string() : formatFixed(b.values[p], 6));
      out += "\n";
    }
  }
  return out;
}

} // namespace gnssray
