#include "gnssray/voxel/build_map.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/core/version.hpp"

#include <tbb/concurrent_queue.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <set>

namespace gnssray {

namespace {

constexpr std::size_t kTerrainStaging = 1 << 18; // ground points staged per thread (16 bytes each)

struct Chunk {
  std::size_t source = 0;
  std::uint64_t firstRecord = 0; // 0-based record number of points[0] in its source
  std::size_t size = 0;
  std::vector<LidarPoint> points;
};

struct Extent {
  double minLat = std::numeric_limits<double>::infinity(), maxLat = -std::numeric_limits<double>::infinity();
  double minLon = std::numeric_limits<double>::infinity(), maxLon = -std::numeric_limits<double>::infinity();
  double minH = std::numeric_limits<double>::infinity(), maxH = -std::numeric_limits<double>::infinity();
  bool any = false;
  void add(const Geodetic& g) {
    minLat = std::min(minLat, g.latDeg);
    maxLat = std::max(maxLat, g.latDeg);
    minLon = std::min(minLon, g.lonDeg);
    maxLon = std::max(maxLon, g.lonDeg);
    minH = std::min(minH, g.heightM);
    maxH = std::max(maxH, g.heightM);
    any = true;
  }
  void add(const Extent& o) {
    if (o.any) {
      add(Geodetic{o.minLat, o.minLon, o.minH});
      add(Geodetic{o.maxLat, o.maxLon, o.maxH});
    }
  }
};

// Per-thread state: a transformation per source, the builders and the counters.
struct Worker {
  Worker(const EnuFrame& enu, const BuildOptions& opt, std::size_t sourceCount)
      : transforms(sourceCount), layers{VoxelLayerBuilder(opt.stagingKeys), VoxelLayerBuilder(opt.stagingKeys)},
        terrain(enu, opt.terrainCellM, kTerrainStaging) {}

  std::vector<PointTransform> transforms;
  std::vector<Eigen::Vector3d> ecef;
  std::array<VoxelLayerBuilder, kLayerRoleCount> layers; // one per role: the map's standard layers
  TerrainBuilder terrain;
  std::array<std::uint64_t, 256> perClass{};
  std::array<std::uint64_t, kLayerRoleCount> perLayer{};
  std::uint64_t ground = 0;
  std::uint64_t ignored = 0;
  Extent extent;
};

ClassTarget targetOf(const ClassMap& map, SourceRole role, std::uint8_t cls) {
  const ClassTarget t = map.target(cls);
  switch (role) {
  case SourceRole::Building: return t == ClassTarget::Ground ? t : ClassTarget::Building;
  case SourceRole::Foliage: return t == ClassTarget::Ground ? t : ClassTarget::Foliage;
  case SourceRole::Classified: break;
  }
  return t;
}

void process(Worker& w, const Chunk& c, const MapSource& src, const GridFrame& grid, const ClassMap& classMap) {
  auto& transform = w.transforms[c.source];
  if (!transform) {
    transform = src.makeTransform();
  }
  w.ecef.resize(c.size);
  transform(std::span<const LidarPoint>(c.points.data(), c.size), std::span<Eigen::Vector3d>(w.ecef.data(), c.size),
            c.firstRecord);
  const double inv = 1.0 / grid.voxelSizeM;
  constexpr double kLimit = kMaxVoxelIndex;
  for (std::size_t n = 0; n < c.size; ++n) {
    const std::uint8_t cls = c.points[n].classification;
    ++w.perClass[cls];
    const ClassTarget target = targetOf(classMap, src.role, cls);
    if (target == ClassTarget::Ignore) {
      ++w.ignored;
      continue;
    }
    const Eigen::Vector3d& e = w.ecef[n];
    if (!e.allFinite()) {
      throw InputError(src.name, c.firstRecord + n + 1, "point does not transform to a finite ECEF position");
    }
    const Geodetic g = ecefToGeodetic(e);
    w.extent.add(g);
    if (target == ClassTarget::Ground) {
      w.terrain.add(g);
      ++w.ground;
      continue;
    }
    const Eigen::Vector3d f = ((e - grid.anchorEcef) * inv).array().floor();
    if (!(std::abs(f.x()) <= kLimit && std::abs(f.y()) <= kLimit && std::abs(f.z()) <= kLimit)) {
      throw ProcessingError(src.name + ": point " + std::to_string(c.firstRecord + n + 1) + " lies " +
                            formatFixed((e - grid.anchorEcef).norm() / 1000.0, 1) +
                            " km from the map anchor, beyond the grid's " + std::to_string(kMaxVoxelIndex) +
                            " voxels; use a larger voxel size or split the survey");
    }
    const auto layer = static_cast<std::size_t>(layerOfTarget(target));
    w.layers[layer].add(
        {static_cast<std::int32_t>(f.x()), static_cast<std::int32_t>(f.y()), static_cast<std::int32_t>(f.z())});
    ++w.perLayer[layer];
  }
}

std::string nowUtc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string mib(std::uint64_t bytes) { return formatFixed(static_cast<double>(bytes) / (1024.0 * 1024.0), 1) + " MiB"; }

// Every source's header corners, or empty when one of the sources with points lacks them.
std::vector<Eigen::Vector3d> allCorners(const std::vector<MapSource>& sources) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& s : sources) {
    if (s.cornersEcef.empty()) {
      return {};
    }
    out.insert(out.end(), s.cornersEcef.begin(), s.cornersEcef.end());
  }
  return out;
}

double snap(double v, double step) { return std::round(v / step) * step; }

} // namespace

std::string_view sourceRoleName(SourceRole role) {
  switch (role) {
  case SourceRole::Building: return "building";
  case SourceRole::Foliage: return "foliage";
  case SourceRole::Classified: break;
  }
  return "classified";
}

std::optional<std::uint64_t> availableMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  std::uint64_t value = 0;
  std::string unit;
  while (in >> key >> value) {
    std::getline(in, unit);
    if (key == "MemAvailable:") {
      return value * 1024; // the kernel reports kB (KiB)
    }
  }
  return std::nullopt;
}

std::uint64_t peakResidentBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024; // Linux reports KiB
}

Eigen::Vector3d lowerCentreAnchor(std::span<const Eigen::Vector3d> ecef, double voxelSizeM) {
  if (ecef.empty()) {
    throw ProcessingError("cannot place a map anchor without points");
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double minH = std::numeric_limits<double>::infinity();
  for (const auto& p : ecef) {
    mean += p;
    minH = std::min(minH, ecefToGeodetic(p).heightM);
  }
  mean /= static_cast<double>(ecef.size());
  const Geodetic c = ecefToGeodetic(mean);
  const Eigen::Vector3d a = geodeticToEcef({c.latDeg, c.lonDeg, minH});
  return {snap(a.x(), voxelSizeM), snap(a.y(), voxelSizeM), snap(a.z(), voxelSizeM)};
}

MemoryEstimate estimateBuildMemory(const std::vector<MapSource>& sources, const BuildOptions& opt, unsigned threads) {
  MemoryEstimate m;
  for (const auto& s : sources) {
    m.points += s.pointCount;
  }
  const std::uint64_t t = std::max(1U, threads);
  const auto corners = allCorners(sources);
  std::uint64_t boxBricks = 0;
  std::uint64_t terrainGrid = 0;
  if (!corners.empty()) {
    // The box in the local ENU frame at the data: far tighter than an ECEF-aligned box for a
    // thin survey tile. Dilated by a voxel diagonal, as ECEF-aligned voxels straddle its faces.
    const EnuFrame enu(ecefToGeodetic(lowerCentreAnchor(corners, opt.voxelSizeM)));
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& c : corners) {
      const Eigen::Vector3d p = enu.toEnu(c);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3d size = (hi - lo).array() + std::sqrt(3.0) * opt.voxelSizeM;
    const auto cells = [](const Eigen::Vector3d& extent, double step, int axes) {
      double n = 1.0;
      for (int a = 0; a < axes; ++a) {
        n *= std::ceil(extent[a] / step) + 1.0;
      }
      return n;
    };
    const double limit = 1e18;
    m.boxCells = static_cast<std::uint64_t>(std::min(limit, cells(size, opt.voxelSizeM, 3)));
    boxBricks = static_cast<std::uint64_t>(std::min(limit, cells(size, opt.voxelSizeM * kBrickSize, 3)));
    terrainGrid = static_cast<std::uint64_t>(std::min(limit, cells(size, opt.terrainCellM, 2)));
  }
  const auto capped = [](std::uint64_t points, std::uint64_t box) { return box == 0 ? points : std::min(points, box); };
  const auto mul = [](std::uint64_t a, std::uint64_t b) {
    return (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) ? std::numeric_limits<std::uint64_t>::max()
                                                                         : a * b;
  };
  // Each thread's two builders hold at most 2 x box cells; all of them together at most one per point.
  m.voxelBound = capped(m.points, mul(2 * t, m.boxCells));
  const std::uint64_t finalVoxels = capped(m.points, 2 * m.boxCells);
  const std::uint64_t finalBricks = capped(finalVoxels, 2 * boxBricks);
  m.terrainCells = capped(m.points, terrainGrid);
  // Buffers grow only as points arrive: a small input never fills them.
  const std::uint64_t chunkPoints =
      m.points == 0 ? opt.chunkPoints : std::min<std::uint64_t>(m.points, opt.chunkPoints);
  const std::uint64_t stagingKeys =
      m.points == 0 ? opt.stagingKeys : std::min<std::uint64_t>(m.points, opt.stagingKeys);
  const std::uint64_t terrainStaging =
      m.points == 0 ? kTerrainStaging : std::min<std::uint64_t>(m.points, kTerrainStaging);
  const std::uint64_t chunkBytes = mul((2 * t + 2) * chunkPoints, sizeof(LidarPoint) + sizeof(Eigen::Vector3d));
  const std::uint64_t terms[] = {
      mul(m.voxelBound, 2 * VoxelLayerBuilder::kBytesPerVoxel), // sorted keys and counts, doubled while merging
      mul(finalVoxels, sizeof(std::uint16_t)),                  // the finished layers' counts ...
      mul(finalBricks, sizeof(VoxelBrick)),                     // ... and bricks
      mul(2 * t * stagingKeys, sizeof(std::uint64_t)),          // voxel staging buffers
      mul(t * terrainStaging, 16),                              // terrain staging buffers
      mul(m.terrainCells, TerrainBuilder::kBytesPerCell),       // terrain cell sums
      mul(terrainGrid, 26),                                     // terrain grid and gap filling (26 B per cell)
      chunkBytes,                                               // chunks in flight
  };
  for (const auto v : terms) {
    m.bytes = (m.bytes > std::numeric_limits<std::uint64_t>::max() - v) ? std::numeric_limits<std::uint64_t>::max()
                                                                        : m.bytes + v;
  }
  return m;
}

BuildResult buildMap(std::vector<MapSource> sources, const BuildOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  if (!(opt.voxelSizeM >= 0.05 && opt.voxelSizeM <= 10.0)) {
    throw ConfigurationError("voxel size " + formatFixed(opt.voxelSizeM, 3) + " m is outside 0.05 to 10 m");
  }
  if (!(opt.terrainCellM >= 0.1 && opt.terrainCellM <= 100.0)) {
    throw ConfigurationError("terrain resolution " + formatFixed(opt.terrainCellM, 3) + " m is outside 0.1 to 100 m");
  }
  if (sources.empty()) {
    throw ConfigurationError("no input point clouds");
  }
  for (const auto& s : sources) {
    if (!s.read || !s.makeTransform) {
      throw Error("map source '" + s.name + "' has no reader or no transformation");
    }
  }
  const std::size_t chunkPoints = std::max<std::size_t>(opt.chunkPoints, 1);
  // More threads than cores gains nothing, and TBB would print a warning about it.
  const auto cores = static_cast<unsigned>(std::max(1, tbb::info::default_concurrency()));
  const unsigned threads = opt.threads ? std::min(opt.threads, cores) : cores;

  BuildResult result;
  BuildSummary& sum = result.summary;
  sum.threads = threads;
  for (const auto& s : sources) {
    for (const auto& w : s.warnings) {
      if (std::find(sum.warnings.begin(), sum.warnings.end(), w) == sum.warnings.end()) {
        sum.warnings.push_back(w);
      }
    }
  }
  sum.estimate = estimateBuildMemory(sources, opt, threads);
  sum.availableBytes = opt.maxMemoryBytes ? opt.maxMemoryBytes : availableMemoryBytes();
  if (sum.availableBytes && sum.estimate.bytes > *sum.availableBytes) {
    throw ProcessingError("voxelizing needs up to " + mib(sum.estimate.bytes) + " (" +
                          std::to_string(sum.estimate.points) + " points, at most " +
                          std::to_string(sum.estimate.voxelBound) + " voxels being built by " +
                          std::to_string(threads) + " threads) but only " + mib(*sum.availableBytes) +
                          " are available" + (opt.maxMemoryBytes ? " (--max-memory)" : " (MemAvailable)") +
                          "; use a larger voxel size, fewer threads, split the survey, or raise --max-memory");
  }

  // Chunks are pooled: at most a few per thread ever exist.
  std::vector<std::unique_ptr<Chunk>> owned;
  tbb::concurrent_queue<Chunk*> freeChunks;
  const auto acquire = [&]() -> Chunk* {
    Chunk* c = nullptr;
    if (!freeChunks.try_pop(c)) {
      owned.push_back(std::make_unique<Chunk>());
      c = owned.back().get();
      c->points.resize(chunkPoints);
    }
    return c;
  };
  std::vector<std::uint64_t> readPerSource(sources.size(), 0);
  std::size_t current = 0;
  std::uint64_t pointsRead = 0;
  std::uint64_t total = 0;
  for (const auto& s : sources) {
    if (s.pointCount == 0) {
      total = 0;
      break;
    }
    total += s.pointCount;
  }
  // Serial: the next chunk of points from the sources in order, or nullptr at the end.
  const auto readChunk = [&]() -> Chunk* {
    while (current < sources.size()) {
      Chunk* c = acquire();
      const std::size_t n = sources[current].read(std::span<LidarPoint>(c->points.data(), chunkPoints));
      if (n == 0) {
        freeChunks.push(c);
        ++current;
        continue;
      }
      if (n > chunkPoints) {
        throw Error("map source '" + sources[current].name + "' returned more points than asked for");
      }
      c->source = current;
      c->firstRecord = readPerSource[current];
      c->size = n;
      readPerSource[current] += n;
      pointsRead += n;
      if (opt.progress) {
        opt.progress(pointsRead, total);
      }
      return c;
    }
    return nullptr;
  };

  // The anchor: forced, or from the header corners, or from the first chunk of points.
  Chunk* first = nullptr;
  Eigen::Vector3d anchor;
  if (opt.anchorEcef) {
    anchor = *opt.anchorEcef;
  } else if (const auto corners = allCorners(sources); !corners.empty()) {
    anchor = lowerCentreAnchor(corners, opt.voxelSizeM);
  } else {
    first = readChunk();
    if (!first) {
      throw ProcessingError("the inputs hold no points");
    }
    std::vector<Eigen::Vector3d> ecef(first->size);
    sources[first->source].makeTransform()(std::span<const LidarPoint>(first->points.data(), first->size), ecef,
                                           first->firstRecord);
    const auto bad = std::find_if(ecef.begin(), ecef.end(), [](const Eigen::Vector3d& p) { return !p.allFinite(); });
    if (bad != ecef.end()) {
      throw InputError(sources[first->source].name, first->firstRecord + (bad - ecef.begin()) + 1,
                       "point does not transform to a finite ECEF position");
    }
    anchor = lowerCentreAnchor(ecef, opt.voxelSizeM);
  }
  GridFrame grid;
  grid.anchorEcef = anchor;
  grid.voxelSizeM = opt.voxelSizeM;
  const EnuFrame enu(ecefToGeodetic(anchor));

  tbb::enumerable_thread_specific<std::unique_ptr<Worker>> workers;
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_pipeline(
        2 * threads + 1,
        tbb::make_filter<void, Chunk*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Chunk* {
          if (first) {
            return std::exchange(first, nullptr);
          }
          Chunk* c = readChunk();
          if (!c) {
            fc.stop();
          }
          return c;
        }) & tbb::make_filter<Chunk*, void>(tbb::filter_mode::parallel, [&](Chunk* c) {
          auto& w = workers.local();
          if (!w) {
            w = std::make_unique<Worker>(enu, opt, sources.size());
          }
          process(*w, *c, sources[c->source], grid, opt.classMap);
          freeChunks.push(c);
        }));
  });
  owned.clear();

  // Merge the threads' builders and counters.
  std::array<VoxelLayerBuilder, kLayerRoleCount> layers{VoxelLayerBuilder(1), VoxelLayerBuilder(1)};
  TerrainBuilder terrain(enu, opt.terrainCellM, 1);
  Extent extent;
  for (auto& w : workers) {
    if (!w) {
      continue;
    }
    for (std::size_t l = 0; l < kLayerRoleCount; ++l) {
      layers[l].merge(std::move(w->layers[l]));
      sum.pointsPerLayer[l] += w->perLayer[l];
    }
    terrain.merge(std::move(w->terrain));
    for (std::size_t c = 0; c < 256; ++c) {
      sum.pointsPerClass[c] += w->perClass[c];
    }
    sum.groundPoints += w->ground;
    sum.ignoredPoints += w->ignored;
    extent.add(w->extent);
    w.reset();
  }

  VoxelMap& map = result.map;
  map.frame = grid;
  map.layers = VoxelMap::standardLayers(layers[0].build(), layers[1].build());
  for (const MapLayer& l : map.layers) {
    sum.voxelsPerLayer[static_cast<std::size_t>(l.role)] = l.voxels.voxelCount();
  }
  // The terrain grid covers the ground points' bounding box, unknown before the pass when the
  // sources have no header bounds: refuse a grid that would not fit rather than swap.
  std::uint64_t maxTerrainCells = std::uint64_t{1} << 31;
  if (sum.availableBytes) {
    maxTerrainCells = std::min<std::uint64_t>(maxTerrainCells, *sum.availableBytes / 26);
  }
  map.terrain = terrain.build(maxTerrainCells);

  auto& prov = map.provenance;
  std::set<std::string> crsTexts;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const auto& src = sources[s];
    prov.sources.push_back(
        {src.name, src.format, std::string(sourceRoleName(src.role)), readPerSource[s], src.crsDescription});
    if (!src.crsText.empty() && crsTexts.insert(src.crsText).second) {
      prov.sourceCrs += (prov.sourceCrs.empty() ? "" : "\n") + src.crsText;
    }
  }
  prov.classMap = opt.classMap.toString();
  prov.gnssrayVersion = versionString();
  prov.createdUtc = nowUtc();

  sum.pointsRead = pointsRead;
  if (extent.any) {
    sum.pointExtent = GeodeticBox{extent.minLat, extent.minLon, extent.minH, extent.maxLat, extent.maxLon, extent.maxH};
  }
  sum.anchorEcef = anchor;
  sum.anchor = enu.originGeodetic();
  sum.terrainCells = map.terrain.heights().size();
  sum.terrainMeasuredCells = map.terrain.measuredCount();
  if (opt.progress) {
    opt.progress(pointsRead, total == 0 ? pointsRead : total);
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sum.peakRssBytes = peakResidentBytes();
  return result;
}

} // namespace gnssray
