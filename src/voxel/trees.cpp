#include "gnssray/voxel/trees.hpp"

#include "gnssray/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace gnssray {

namespace {

struct FoliageVoxel {
  double east = 0.0, north = 0.0, height = 0.0; ///< ENU (m) and height above ground (m) of its top
  std::uint16_t points = 0;
  std::int32_t cell = -1;
};

// A raster over the foliage's horizontal extent.
struct Raster {
  int cols = 0, rows = 0;
  double east0 = 0.0, north0 = 0.0, cell = 1.0;
  int index(double e, double n) const {
    const int c = std::clamp(static_cast<int>(std::floor((e - east0) / cell)), 0, cols - 1);
    const int r = std::clamp(static_cast<int>(std::floor((n - north0) / cell)), 0, rows - 1);
    return r * cols + c;
  }
};

constexpr double kNoCanopy = -std::numeric_limits<double>::infinity();

std::vector<double> smooth(const Raster& g, const std::vector<double>& chm) {
  std::vector<double> out = chm;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      if (chm[static_cast<std::size_t>(r * g.cols + c)] == kNoCanopy) {
        continue;
      }
      double sum = 0.0;
      int n = 0;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr >= 0 && rr < g.rows && cc >= 0 && cc < g.cols &&
              chm[static_cast<std::size_t>(rr * g.cols + cc)] != kNoCanopy) {
            sum += chm[static_cast<std::size_t>(rr * g.cols + cc)];
            ++n;
          }
        }
      }
      out[static_cast<std::size_t>(r * g.cols + c)] = sum / n;
    }
  }
  return out;
}

// Voxel tops in ENU about the anchor, heights above the terrain (or above the lowest foliage).
std::vector<FoliageVoxel> foliageVoxels(const VoxelMap& map, const VoxelLayer& voxels) {
  const EnuFrame enu(map.anchorGeodetic());
  const double half = 0.5 * map.frame.voxelSizeM;
  std::vector<FoliageVoxel> fv;
  fv.reserve(voxels.voxelCount());
  voxels.forEach([&](const VoxelIndex& v, std::uint16_t count) {
    const Eigen::Vector3d ecef = map.frame.centerEcef(v);
    const Eigen::Vector3d e = enu.toEnu(ecef);
    double height = e.z() + half;
    if (!map.terrain.empty()) {
      const Geodetic g = ecefToGeodetic(ecef);
      if (const auto ground = map.terrain.heightAt(g.latDeg, g.lonDeg)) {
        height = g.heightM + half - ground->heightM;
      }
    }
    fv.push_back({e.x(), e.y(), height, count, -1});
  });
  if (map.terrain.empty()) {
    double low = std::numeric_limits<double>::infinity();
    for (const auto& f : fv) {
      low = std::min(low, f.height - 2 * half);
    }
    for (auto& f : fv) {
      f.height -= low;
    }
  }
  return fv;
}

// The canopy height models: the CHM on the segmentation's cells (kept above the minimum height,
// smoothed), each cell's own top, and the canopy surface on a raster of the voxel size for the
// canopy ratio (a coarser cell would put the lower voxels of a sloping crown edge below it).
struct Canopy {
  Raster g, fine;
  std::vector<double> chm, surface, cellTop;
};

Canopy canopyOf(std::vector<FoliageVoxel>& fv, const TreeSegmentationParams& p, double voxelSizeM) {
  Canopy c;
  Raster& g = c.g;
  g.cell = p.cellM;
  double e1 = -std::numeric_limits<double>::infinity(), n1 = e1;
  g.east0 = g.north0 = std::numeric_limits<double>::infinity();
  for (const auto& f : fv) {
    g.east0 = std::min(g.east0, f.east);
    g.north0 = std::min(g.north0, f.north);
    e1 = std::max(e1, f.east);
    n1 = std::max(n1, f.north);
  }
  g.cols = static_cast<int>(std::floor((e1 - g.east0) / g.cell)) + 1;
  g.rows = static_cast<int>(std::floor((n1 - g.north0) / g.cell)) + 1;
  const std::size_t cells = static_cast<std::size_t>(g.cols) * static_cast<std::size_t>(g.rows);
  if (cells > (std::size_t{1} << 28)) {
    throw ProcessingError("tree segmentation: the canopy height model would have " + std::to_string(cells) +
                          " cells; use a larger cell");
  }
  c.chm.assign(cells, kNoCanopy);
  for (auto& f : fv) {
    f.cell = g.index(f.east, f.north);
    auto& h = c.chm[static_cast<std::size_t>(f.cell)];
    h = std::max(h, f.height);
  }
  c.fine = g;
  c.fine.cell = voxelSizeM;
  c.fine.cols = static_cast<int>(std::floor((e1 - g.east0) / c.fine.cell)) + 1;
  c.fine.rows = static_cast<int>(std::floor((n1 - g.north0) / c.fine.cell)) + 1;
  c.surface.assign(static_cast<std::size_t>(c.fine.cols) * static_cast<std::size_t>(c.fine.rows), kNoCanopy);
  c.cellTop.assign(cells, kNoCanopy);
  for (const auto& f : fv) {
    auto& h = c.surface[static_cast<std::size_t>(c.fine.index(f.east, f.north))];
    h = std::max(h, f.height);
    c.cellTop[static_cast<std::size_t>(f.cell)] = std::max(c.cellTop[static_cast<std::size_t>(f.cell)], f.height);
  }
  for (double& h : c.chm) {
    h = h >= p.minHeightM ? h : kNoCanopy;
  }
  for (int pass = 0; pass < p.smoothPasses; ++pass) {
    c.chm = smooth(g, c.chm);
  }
  return c;
}

// The trees: tops, then the watershed that gives every canopy cell the label of its tree.
class TreeLabels {
public:
  TreeLabels(const Canopy& c, std::vector<TreeComponent>& trees) : m_c(c), m_trees(trees), m_label(c.chm.size(), 0) {}

  // Tops: cells higher than every cell within the radius (ties go to the lower index).
  void findTops(double peakRadiusM) {
    const Raster& g = m_c.g;
    const auto& chm = m_c.chm;
    const int reach = static_cast<int>(std::floor(peakRadiusM / g.cell));
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        const std::size_t i = static_cast<std::size_t>(r * g.cols + c);
        if (chm[i] == kNoCanopy) {
          continue;
        }
        bool top = true;
        for (int dr = -reach; dr <= reach && top; ++dr) {
          for (int dc = -reach; dc <= reach && top; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if ((dr == 0 && dc == 0) || rr < 0 || rr >= g.rows || cc < 0 || cc >= g.cols ||
                (dr * dr + dc * dc) * g.cell * g.cell > peakRadiusM * peakRadiusM) {
              continue;
            }
            const std::size_t j = static_cast<std::size_t>(rr * g.cols + cc);
            top = chm[j] < chm[i] || (chm[j] == chm[i] && j > i);
          }
        }
        if (top) {
          newTree(i);
        }
      }
    }
  }

  // Marker watershed from the tops, highest cells first, over 8-connected canopy cells; canopy no
  // top reached becomes a component of its own, from its highest cell.
  void watershed() {
    const auto& chm = m_c.chm;
    for (std::size_t i = 0; i < chm.size(); ++i) {
      if (m_label[i] != 0) {
        m_queue.emplace(chm[i], i);
      }
    }
    flood();
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < chm.size(); ++i) {
      if (m_label[i] == 0 && chm[i] != kNoCanopy) {
        order.push_back(i);
      }
    }
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return chm[a] > chm[b]; });
    for (const std::size_t i : order) {
      if (m_label[i] == 0) {
        newTree(i);
        m_queue.emplace(chm[i], i);
        flood();
      }
    }
  }

  std::uint32_t label(std::size_t cell) const { return m_label[cell]; }

private:
  void newTree(std::size_t cell) {
    if (m_trees.size() >= 65535) {
      throw ProcessingError("tree segmentation: more than 65,535 trees; segment a smaller map");
    }
    const Raster& g = m_c.g;
    TreeComponent t;
    t.id = static_cast<std::uint16_t>(m_trees.size() + 1);
    t.eastM = g.east0 + (static_cast<double>(cell % static_cast<std::size_t>(g.cols)) + 0.5) * g.cell;
    t.northM = g.north0 + (static_cast<double>(cell / static_cast<std::size_t>(g.cols)) + 0.5) * g.cell;
    t.topHeightM = m_c.cellTop[cell];
    m_trees.push_back(t);
    m_label[cell] = t.id;
  }

  void flood() {
    const Raster& g = m_c.g;
    while (!m_queue.empty()) {
      const std::size_t i = m_queue.top().second;
      m_queue.pop();
      const int r = static_cast<int>(i / static_cast<std::size_t>(g.cols));
      const int c = static_cast<int>(i % static_cast<std::size_t>(g.cols));
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || rr >= g.rows || cc < 0 || cc >= g.cols) {
            continue;
          }
          const std::size_t j = static_cast<std::size_t>(rr * g.cols + cc);
          if (m_label[j] == 0 && m_c.chm[j] != kNoCanopy) {
            m_label[j] = m_label[i];
            m_queue.emplace(m_c.chm[j], j);
          }
        }
      }
    }
  }

  const Canopy& m_c;
  std::vector<TreeComponent>& m_trees;
  std::vector<std::uint32_t> m_label;
  std::priority_queue<std::pair<double, std::size_t>> m_queue;
};

} // namespace

TreeSegmentation segmentTrees(const VoxelMap& map, const TreeSegmentationParams& p) {
  if (!(p.cellM > 0.0) || !(p.peakRadiusM >= 0.0) || !(p.canopyDepthM > 0.0) || !std::isfinite(p.minHeightM) ||
      p.smoothPasses < 0 || p.smoothPasses > 5) {
    throw ConfigurationError("tree segmentation: expected cell > 0 m, peak radius >= 0 m, canopy depth > 0 m, a "
                             "finite minimum height and 0..5 smoothing passes");
  }
  const MapLayer* layer = map.find(p.layer);
  if (layer == nullptr || layer->role != Layer::Foliage) {
    throw ConfigurationError("tree segmentation: the map has no foliage layer named '" + std::string(p.layer) + "'");
  }
  TreeSegmentation out;
  const VoxelLayer& voxels = layer->voxels;
  out.voxelTree.assign(voxels.voxelCount(), 0);
  if (voxels.empty()) {
    return out;
  }
  std::vector<FoliageVoxel> fv = foliageVoxels(map, voxels);
  const Canopy canopy = canopyOf(fv, p, map.frame.voxelSizeM);
  TreeLabels labels(canopy, out.trees);
  labels.findTops(p.peakRadiusM);
  labels.watershed();
  // Voxels take the tree of their column; canopy and below-canopy points per tree.
  for (std::size_t v = 0; v < fv.size(); ++v) {
    const auto& f = fv[v];
    const std::uint32_t id = labels.label(static_cast<std::size_t>(f.cell));
    if (id == 0) {
      ++out.unassignedVoxels;
      continue;
    }
    out.voxelTree[v] = static_cast<std::uint16_t>(id);
    auto& t = out.trees[id - 1];
    ++t.voxels;
    if (f.height >= canopy.surface[static_cast<std::size_t>(canopy.fine.index(f.east, f.north))] - p.canopyDepthM) {
      t.canopyPoints += f.points;
    } else {
      t.belowPoints += f.points;
    }
  }
  for (auto& t : out.trees) {
    const auto all = t.canopyPoints + t.belowPoints;
    t.canopyRatio = all > 0 ? static_cast<double>(t.canopyPoints) / static_cast<double>(all) : 0.0;
  }
  return out;
}

void addTreeChannels(VoxelMap& map, const TreeSegmentation& s, std::string_view layerName) {
  MapLayer* layer = map.find(layerName);
  if (layer == nullptr || layer->voxels.voxelCount() != s.voxelTree.size()) {
    throw ConfigurationError("tree channels: the segmentation does not match layer '" + std::string(layerName) + "'");
  }
  std::vector<float> ratio(s.voxelTree.size(), 0.0F);
  for (std::size_t v = 0; v < ratio.size(); ++v) {
    if (s.voxelTree[v] != 0) {
      ratio[v] = static_cast<float>(s.trees[s.voxelTree[v] - 1U].canopyRatio);
    }
  }
  std::erase_if(layer->channels,
                [](const VoxelChannel& c) { return c.name == "tree_id" || c.name == "tree_canopy_ratio"; });
  layer->channels.push_back(VoxelChannel::of<std::uint16_t>(
      "tree_id", 1, s.voxelTree, "tree component of the voxel (1-based, 0: none), from segmentTrees"));
  layer->channels.push_back(VoxelChannel::of<float>(
      "tree_canopy_ratio", 1, ratio,
      "canopy ratio of the voxel's tree: canopy points / (canopy + below-canopy points), dimensionless"));
}

} // namespace gnssray
