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
#include <unordered_map>
#include <unordered_set>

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

// Outlier detection: points binned into cubes of BuildOptions::outlierDistanceM in the ENU
// frame of the first pass's anchor; a cube's key packs its three 21-bit indices.
std::uint64_t cubeKey(const EnuFrame& frame, double cubeM, const Eigen::Vector3d& ecef) {
  const Eigen::Vector3d q = (frame.toEnu(ecef) / cubeM).array().floor();
  std::uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const double v = std::clamp(q[a], -1048576.0, 1048575.0);
    key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + 1048576);
  }
  return key;
}
std::uint64_t neighbourKey(std::uint64_t key, int di, int dj, int dk) {
  const std::int64_t d[3] = {di, dj, dk};
  std::uint64_t out = 0;
  for (int a = 0; a < 3; ++a) {
    const auto v = static_cast<std::int64_t>((key >> (21 * (2 - a))) & 0x1fffff) + d[a];
    out = (out << 21) | static_cast<std::uint64_t>(std::clamp<std::int64_t>(v, 0, 0x1fffff));
  }
  return out;
}

// What the points of one source in one cube measured: counts, the ECEF sum (relative to the
// cube frame's origin) and the bounding box in the file's own coordinates.
struct CubeStats {
  std::uint64_t points = 0, kept = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  void add(const CubeStats& o) {
    points += o.points;
    kept += o.kept;
    sum += o.sum;
    lo = lo.cwiseMin(o.lo);
    hi = hi.cwiseMax(o.hi);
  }
};
struct CubeId {
  std::uint64_t cube;
  std::size_t source;
  bool operator==(const CubeId&) const = default;
};
struct CubeIdHash {
  std::size_t operator()(const CubeId& c) const { return std::hash<std::uint64_t>()(c.cube * 31 + c.source); }
};
using CubeMap = std::unordered_map<CubeId, CubeStats, CubeIdHash>;

// What a pass needs besides the sources: the map frame, the cube frame, and the outlier cubes
// to leave out (empty in a first pass).
struct PassSetup {
  GridFrame grid;
  EnuFrame enu;
  EnuFrame cubeFrame;
  double cubeM = 50.0;
  std::unordered_set<std::uint64_t> drop;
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
  std::uint64_t dropped = 0;
  Extent extent;
  CubeMap cubes;
  CubeId lastId{~std::uint64_t{0}, 0};
  CubeStats* last = nullptr; // element references of an unordered_map survive rehashing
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

void measureCube(Worker& w, const PassSetup& setup, std::size_t source, const LidarPoint& p, const Eigen::Vector3d& e,
                 std::uint64_t cube, bool kept) {
  const CubeId id{cube, source};
  if (!w.last || !(w.lastId == id)) {
    w.last = &w.cubes[id];
    w.lastId = id;
  }
  CubeStats& c = *w.last;
  ++c.points;
  c.kept += kept ? 1 : 0;
  c.sum += e - setup.cubeFrame.originEcef();
  const Eigen::Vector3d xyz(p.x, p.y, p.z);
  c.lo = c.lo.cwiseMin(xyz);
  c.hi = c.hi.cwiseMax(xyz);
}

void process(Worker& w, const Chunk& c, const MapSource& src, const PassSetup& setup, const ClassMap& classMap) {
  auto& transform = w.transforms[c.source];
  if (!transform) {
    transform = src.makeTransform();
  }
  w.ecef.resize(c.size);
  transform(std::span<const LidarPoint>(c.points.data(), c.size), std::span<Eigen::Vector3d>(w.ecef.data(), c.size),
            c.firstRecord);
  const GridFrame& grid = setup.grid;
  const double inv = 1.0 / grid.voxelSizeM;
  constexpr double kLimit = kMaxVoxelIndex;
  const bool measure = setup.drop.empty();
  for (std::size_t n = 0; n < c.size; ++n) {
    const std::uint8_t cls = c.points[n].classification;
    ++w.perClass[cls];
    const ClassTarget target = targetOf(classMap, src.role, cls);
    const Eigen::Vector3d& e = w.ecef[n];
    const bool finite = e.allFinite();
    const std::uint64_t cube = finite ? cubeKey(setup.cubeFrame, setup.cubeM, e) : 0;
    if (finite && measure) {
      measureCube(w, setup, c.source, c.points[n], e, cube, target != ClassTarget::Ignore);
    }
    if (target == ClassTarget::Ignore) {
      ++w.ignored;
      continue;
    }
    if (!finite) {
      throw InputError(src.name, c.firstRecord + n + 1, "point does not transform to a finite ECEF position");
    }
    if (!measure && setup.drop.count(cube)) {
      ++w.dropped;
      continue;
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
      mul(m.terrainCells, 2 * sizeof(TerrainCell)),             // terrain cells and the sparse model
      chunkBytes,                                               // chunks in flight
  };
  for (const auto v : terms) {
    m.bytes = (m.bytes > std::numeric_limits<std::uint64_t>::max() - v) ? std::numeric_limits<std::uint64_t>::max()
                                                                        : m.bytes + v;
  }
  return m;
}

namespace {

void validate(const std::vector<MapSource>& sources, const BuildOptions& opt) {
  if (!(opt.voxelSizeM >= 0.05 && opt.voxelSizeM <= 10.0)) {
    throw ConfigurationError("voxel size " + formatFixed(opt.voxelSizeM, 3) + " m is outside 0.05 to 10 m");
  }
  if (!(opt.terrainCellM >= 0.1 && opt.terrainCellM <= 100.0)) {
    throw ConfigurationError("terrain resolution " + formatFixed(opt.terrainCellM, 3) + " m is outside 0.1 to 100 m");
  }
  if (!(opt.outlierDistanceM >= 1.0 && opt.outlierDistanceM <= 100000.0)) {
    throw ConfigurationError("outlier distance " + formatFixed(opt.outlierDistanceM, 3) +
                             " m is outside 1 to 100000 m");
  }
  if (!(opt.outlierMaxFraction >= 0.0 && opt.outlierMaxFraction <= 1.0)) {
    throw ConfigurationError("outlier fraction " + formatFixed(opt.outlierMaxFraction, 6) + " is outside 0 to 1");
  }
  if (sources.empty()) {
    throw ConfigurationError("no input point clouds");
  }
  for (const auto& s : sources) {
    if (!s.read || !s.makeTransform) {
      throw Error("map source '" + s.name + "' has no reader or no transformation");
    }
  }
}

void checkBudget(const BuildSummary& sum, const BuildOptions& opt, unsigned threads) {
  if (sum.availableBytes && sum.estimate.bytes > *sum.availableBytes) {
    throw ProcessingError("voxelizing needs up to " + mib(sum.estimate.bytes) + " (" +
                          std::to_string(sum.estimate.points) + " points, at most " +
                          std::to_string(sum.estimate.voxelBound) + " voxels being built by " +
                          std::to_string(threads) + " threads) but only " + mib(*sum.availableBytes) +
                          " are available" + (opt.maxMemoryBytes ? " (--max-memory)" : " (MemAvailable)") +
                          "; use a larger voxel size, fewer threads, split the survey, or raise --max-memory");
  }
}

// Serial reading of the sources in order, in pooled chunks (at most a few per thread exist).
class ChunkReader {
public:
  ChunkReader(std::vector<MapSource>& sources, const BuildOptions& opt)
      : readPerSource(sources.size(), 0), m_sources(sources), m_opt(opt),
        m_chunkPoints(std::max<std::size_t>(opt.chunkPoints, 1)) {
    for (const auto& s : sources) {
      if (s.pointCount == 0) {
        total = 0;
        break;
      }
      total += s.pointCount;
    }
  }
  // The next chunk of points, or nullptr at the end.
  Chunk* next() {
    while (m_current < m_sources.size()) {
      Chunk* c = acquire();
      const std::size_t n = m_sources[m_current].read(std::span<LidarPoint>(c->points.data(), m_chunkPoints));
      if (n == 0) {
        release(c);
        ++m_current;
        continue;
      }
      if (n > m_chunkPoints) {
        throw Error("map source '" + m_sources[m_current].name + "' returned more points than asked for");
      }
      c->source = m_current;
      c->firstRecord = readPerSource[m_current];
      c->size = n;
      readPerSource[m_current] += n;
      pointsRead += n;
      if (m_opt.progress) {
        m_opt.progress(pointsRead, total);
      }
      return c;
    }
    return nullptr;
  }
  void release(Chunk* c) { m_free.push(c); }

  std::uint64_t total = 0; // from the headers, 0 when one is unknown
  std::vector<std::uint64_t> readPerSource;
  std::uint64_t pointsRead = 0;

private:
  Chunk* acquire() {
    Chunk* c = nullptr;
    if (!m_free.try_pop(c)) {
      std::lock_guard lock(m_mutex);
      m_owned.push_back(std::make_unique<Chunk>());
      c = m_owned.back().get();
      c->points.resize(m_chunkPoints);
    }
    return c;
  }
  std::vector<MapSource>& m_sources;
  const BuildOptions& m_opt;
  std::size_t m_chunkPoints;
  std::size_t m_current = 0;
  std::mutex m_mutex;
  std::vector<std::unique_ptr<Chunk>> m_owned;
  tbb::concurrent_queue<Chunk*> m_free;
};

// The anchor from the first chunk of points, when no header gives bounds; the chunk is kept
// for the pass.
Eigen::Vector3d firstChunkAnchor(ChunkReader& reader, std::vector<MapSource>& sources, const BuildOptions& opt,
                                 Chunk*& first) {
  first = reader.next();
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
  return lowerCentreAnchor(ecef, opt.voxelSizeM);
}

// One pass's builders and counters, merged over the threads.
struct Pass {
  Pass(const EnuFrame& enu, double cellM) : terrain(enu, cellM, 1) {}
  std::array<VoxelLayerBuilder, kLayerRoleCount> layers{VoxelLayerBuilder(1), VoxelLayerBuilder(1)}; // one per role
  TerrainBuilder terrain;
  std::array<std::uint64_t, 256> perClass{};
  std::array<std::uint64_t, kLayerRoleCount> perLayer{};
  std::uint64_t ground = 0, ignored = 0, dropped = 0;
  Extent extent;
  CubeMap cubes;
};

void mergeWorker(Pass& pass, Worker& w) {
  for (std::size_t l = 0; l < kLayerRoleCount; ++l) {
    pass.layers[l].merge(std::move(w.layers[l]));
    pass.perLayer[l] += w.perLayer[l];
  }
  pass.terrain.merge(std::move(w.terrain));
  for (std::size_t c = 0; c < 256; ++c) {
    pass.perClass[c] += w.perClass[c];
  }
  pass.ground += w.ground;
  pass.ignored += w.ignored;
  pass.dropped += w.dropped;
  pass.extent.add(w.extent);
  for (const auto& [id, stats] : w.cubes) {
    pass.cubes[id].add(stats);
  }
}

// Reads every point once: transforms and bins them in parallel, one worker per thread.
void runPass(Pass& pass, std::vector<MapSource>& sources, const BuildOptions& opt, unsigned threads,
             const PassSetup& setup, ChunkReader& reader, Chunk* first) {
  tbb::enumerable_thread_specific<std::unique_ptr<Worker>> workers;
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_pipeline(
        2 * threads + 1,
        tbb::make_filter<void, Chunk*>(tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Chunk* {
          if (first) {
            return std::exchange(first, nullptr);
          }
          Chunk* c = reader.next();
          if (!c) {
            fc.stop();
          }
          return c;
        }) & tbb::make_filter<Chunk*, void>(tbb::filter_mode::parallel, [&](Chunk* c) {
          auto& w = workers.local();
          if (!w) {
            w = std::make_unique<Worker>(setup.enu, opt, sources.size());
          }
          process(*w, *c, sources[c->source], setup, opt.classMap);
          reader.release(c);
        }));
  });
  for (auto& w : workers) {
    if (w) {
      mergeWorker(pass, *w);
      w.reset();
    }
  }
}

// Clusters of touching cubes (26 neighbours); those other than the largest that hold at most
// outlierMaxFraction of the points and some points for a layer or the terrain are outliers.
struct OutlierScan {
  std::vector<OutlierCluster> clusters;
  std::unordered_set<std::uint64_t> cubes; // of the outlier clusters
};

OutlierScan findOutliers(const CubeMap& cubes, const PassSetup& setup, const BuildOptions& opt) {
  std::unordered_map<std::uint64_t, CubeStats> cells;
  std::uint64_t total = 0;
  for (const auto& [id, stats] : cubes) {
    cells[id.cube].add(stats);
    total += stats.points;
  }
  std::unordered_map<std::uint64_t, std::size_t> label;
  std::vector<std::vector<std::uint64_t>> members;
  std::vector<CubeStats> sums;
  for (const auto& [seed, unused] : cells) {
    if (label.count(seed)) {
      continue;
    }
    const std::size_t id = members.size();
    members.emplace_back(std::vector<std::uint64_t>{seed});
    sums.emplace_back();
    label[seed] = id;
    for (std::size_t n = 0; n < members[id].size(); ++n) {
      const std::uint64_t cube = members[id][n];
      sums[id].add(cells[cube]);
      for (int d = 0; d < 27; ++d) {
        const std::uint64_t nb = neighbourKey(cube, d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1);
        if (cells.count(nb) && label.emplace(nb, id).second) {
          members[id].push_back(nb);
        }
      }
    }
  }
  OutlierScan out;
  if (sums.size() < 2) {
    return out;
  }
  const std::size_t largest = static_cast<std::size_t>(
      std::max_element(sums.begin(), sums.end(), [](const auto& a, const auto& b) { return a.points < b.points; }) -
      sums.begin());
  const Eigen::Vector3d core = sums[largest].sum / static_cast<double>(sums[largest].points);
  for (std::size_t c = 0; c < sums.size(); ++c) {
    const auto& k = sums[c];
    if (c == largest || k.kept == 0 || static_cast<double>(k.points) > opt.outlierMaxFraction * total) {
      continue;
    }
    const Eigen::Vector3d centre = k.sum / static_cast<double>(k.points);
    out.clusters.push_back(
        {k.points, k.kept, ecefToGeodetic(centre + setup.cubeFrame.originEcef()), (centre - core).norm()});
    out.cubes.insert(members[c].begin(), members[c].end());
  }
  return out;
}

// Per source, the ECEF of the 8 corners of the file-coordinate box of its points (those outside
// `leaveOut` cubes); empty for a source without such points or whose corners do not transform.
std::vector<std::vector<Eigen::Vector3d>> measuredCorners(const std::vector<MapSource>& sources, const CubeMap& cubes,
                                                          const std::unordered_set<std::uint64_t>& leaveOut) {
  std::vector<CubeStats> box(sources.size());
  for (const auto& [id, stats] : cubes) {
    if (!leaveOut.count(id.cube)) {
      box[id.source].add(stats);
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> out(sources.size());
  for (std::size_t s = 0; s < sources.size(); ++s) {
    if (box[s].points == 0) {
      continue;
    }
    std::vector<LidarPoint> corners(8);
    for (int c = 0; c < 8; ++c) {
      auto& p = corners[static_cast<std::size_t>(c)];
      p.x = (c & 1) ? box[s].hi.x() : box[s].lo.x();
      p.y = (c & 2) ? box[s].hi.y() : box[s].lo.y();
      p.z = (c & 4) ? box[s].hi.z() : box[s].lo.z();
    }
    std::vector<Eigen::Vector3d> ecef(8);
    try {
      sources[s].makeTransform()(corners, ecef, 0);
    } catch (const InputError&) {
      continue;
    }
    if (std::all_of(ecef.begin(), ecef.end(), [](const Eigen::Vector3d& e) { return e.allFinite(); })) {
      out[s] = std::move(ecef);
    }
  }
  return out;
}

// A warning when a source's header bounds and its points' bounds differ by more than 1 m or 1 %
// of the extent on an axis of the local ENU frame; empty when they agree.
std::string headerMismatch(const MapSource& src, const std::vector<Eigen::Vector3d>& measured, const EnuFrame& enu) {
  if (src.cornersEcef.empty() || measured.empty()) {
    return {};
  }
  const auto box = [&](const std::vector<Eigen::Vector3d>& corners) {
    std::array<Eigen::Vector3d, 2> b{Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                                     Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity())};
    for (const auto& c : corners) {
      b[0] = b[0].cwiseMin(enu.toEnu(c));
      b[1] = b[1].cwiseMax(enu.toEnu(c));
    }
    return b;
  };
  const auto h = box(src.cornersEcef), p = box(measured);
  bool differ = false;
  for (int a = 0; a < 3; ++a) {
    const double tol = std::max(1.0, 0.01 * std::max(h[1][a] - h[0][a], p[1][a] - p[0][a]));
    differ = differ || std::abs(h[0][a] - p[0][a]) > tol || std::abs(h[1][a] - p[1][a]) > tol;
  }
  if (!differ) {
    return {};
  }
  const auto text = [](const std::array<Eigen::Vector3d, 2>& b) {
    return "east " + formatFixed(b[0].x(), 1) + " .. " + formatFixed(b[1].x(), 1) + ", north " +
           formatFixed(b[0].y(), 1) + " .. " + formatFixed(b[1].y(), 1) + ", up " + formatFixed(b[0].z(), 1) + " .. " +
           formatFixed(b[1].z(), 1) + " m";
  };
  return src.name + ": the header's bounds (" + text(h) + ") disagree with its points' (" + text(p) +
         ", local ENU frame at the map anchor); the memory estimate uses the points'";
}

// After a first pass: outliers, header checks and the estimate from the measured bounds.
// Returns whether a second pass is needed (outliers to leave out).
bool reviewFirstPass(const Pass& pass, std::vector<MapSource>& sources, const BuildOptions& opt, unsigned threads,
                     PassSetup& setup, BuildSummary& sum) {
  OutlierScan scan = findOutliers(pass.cubes, setup, opt);
  sum.outliers = scan.clusters;
  const bool leaveOut = !scan.clusters.empty() && !opt.keepOutliers;
  const bool canReread = std::all_of(sources.begin(), sources.end(), [](const MapSource& s) { return bool(s.rewind); });
  if (leaveOut && !canReread) {
    sum.warnings.push_back("outliers kept: an input cannot be read a second time");
  }
  const auto all = measuredCorners(sources, pass.cubes, {});
  for (std::size_t s = 0; s < sources.size(); ++s) {
    if (const auto w = headerMismatch(sources[s], all[s], setup.enu); !w.empty()) {
      sum.warnings.push_back(w);
    }
  }
  const bool second = leaveOut && canReread;
  const auto kept = second ? measuredCorners(sources, pass.cubes, scan.cubes) : all;
  // The estimate from what the points measured, not from what the headers claimed.
  std::vector<MapSource> measured(sources.size());
  std::vector<Eigen::Vector3d> keptCorners;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    measured[s].pointCount = sources[s].pointCount;
    measured[s].cornersEcef = kept[s];
    keptCorners.insert(keptCorners.end(), kept[s].begin(), kept[s].end());
  }
  sum.estimate = estimateBuildMemory(measured, opt, threads);
  if (second) {
    checkBudget(sum, opt, threads);
    if (!opt.anchorEcef && !keptCorners.empty()) {
      setup.grid.anchorEcef = lowerCentreAnchor(keptCorners, opt.voxelSizeM);
      setup.enu = EnuFrame(ecefToGeodetic(setup.grid.anchorEcef));
    }
    setup.drop = std::move(scan.cubes);
  }
  return second;
}

// The finished map and the summary's counts from the final pass.
void finishMap(Pass& pass, const ChunkReader& reader, const std::vector<MapSource>& sources, const BuildOptions& opt,
               const PassSetup& setup, BuildResult& result) {
  BuildSummary& sum = result.summary;
  VoxelMap& map = result.map;
  map.frame = setup.grid;
  map.layers = VoxelMap::standardLayers(pass.layers[static_cast<std::size_t>(Layer::Building)].build(),
                                        pass.layers[static_cast<std::size_t>(Layer::Foliage)].build());
  for (const MapLayer& l : map.layers) {
    sum.voxelsPerLayer[static_cast<std::size_t>(l.role)] = l.voxels.voxelCount();
  }
  map.terrain = pass.terrain.build();
  auto& prov = map.provenance;
  std::set<std::string> crsTexts;
  for (std::size_t s = 0; s < sources.size(); ++s) {
    const auto& src = sources[s];
    prov.sources.push_back(
        {src.name, src.format, std::string(sourceRoleName(src.role)), reader.readPerSource[s], src.crsDescription});
    if (!src.crsText.empty() && crsTexts.insert(src.crsText).second) {
      prov.sourceCrs += (prov.sourceCrs.empty() ? "" : "\n") + src.crsText;
    }
  }
  prov.classMap = opt.classMap.toString();
  prov.gnssrayVersion = versionString();
  prov.createdUtc = nowUtc();

  sum.pointsRead = reader.pointsRead;
  sum.pointsPerClass = pass.perClass;
  sum.pointsPerLayer = pass.perLayer;
  sum.groundPoints = pass.ground;
  sum.ignoredPoints = pass.ignored;
  sum.outlierPoints = pass.dropped;
  const Extent& e = pass.extent;
  if (e.any) {
    sum.pointExtent = GeodeticBox{e.minLat, e.minLon, e.minH, e.maxLat, e.maxLon, e.maxH};
  }
  sum.anchorEcef = setup.grid.anchorEcef;
  sum.anchor = setup.enu.originGeodetic();
  sum.terrainCells = map.terrain.cellCount();
  sum.terrainMeasuredCells = map.terrain.measuredCount();
}

} // namespace

BuildResult buildMap(std::vector<MapSource> sources, const BuildOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  validate(sources, opt);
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
  checkBudget(sum, opt, threads);

  // The anchor: forced, or from the header corners, or from the first chunk of points.
  auto reader = std::make_unique<ChunkReader>(sources, opt);
  Chunk* first = nullptr;
  PassSetup setup;
  if (opt.anchorEcef) {
    setup.grid.anchorEcef = *opt.anchorEcef;
  } else if (const auto corners = allCorners(sources); !corners.empty()) {
    setup.grid.anchorEcef = lowerCentreAnchor(corners, opt.voxelSizeM);
  } else {
    setup.grid.anchorEcef = firstChunkAnchor(*reader, sources, opt, first);
  }
  setup.grid.voxelSizeM = opt.voxelSizeM;
  setup.enu = EnuFrame(ecefToGeodetic(setup.grid.anchorEcef));
  setup.cubeFrame = setup.enu;
  setup.cubeM = opt.outlierDistanceM;

  auto pass = std::make_unique<Pass>(setup.enu, opt.terrainCellM);
  runPass(*pass, sources, opt, threads, setup, *reader, first);
  if (reviewFirstPass(*pass, sources, opt, threads, setup, sum)) {
    // Leave the outliers out of the layers, the terrain and the anchor: read everything again.
    pass.reset();
    reader.reset();
    for (auto& s : sources) {
      s.rewind();
    }
    reader = std::make_unique<ChunkReader>(sources, opt);
    pass = std::make_unique<Pass>(setup.enu, opt.terrainCellM);
    runPass(*pass, sources, opt, threads, setup, *reader, nullptr);
    sum.passes = 2;
  }
  finishMap(*pass, *reader, sources, opt, setup, result);
  if (opt.progress) {
    opt.progress(reader->pointsRead, reader->total == 0 ? reader->pointsRead : reader->total);
  }
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  sum.peakRssBytes = peakResidentBytes();
  return result;
}

} // namespace gnssray
