#include "gnssray/voxel/export.hpp"

#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "voxel/octomap_readback.hpp"

#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <fstream>
#include <memory>
#include <string>

namespace gnssray {

namespace {

constexpr std::int64_t kKeyCentre = 32768; // OctoMap's tree_max_val at depth 16
constexpr std::int64_t kKeySpan = 65536;

// OctoMap's binary stream (.bt) for one node: two bytes with two bits per child, children 0-3
// then 4-7; for child c, bit 2c set alone marks a free leaf, bit 2c+1 alone an occupied leaf,
// both an inner node, neither no child. Then
// the inner children, in order. Written here rather than through OcTree::writeBinary(), which
// prints progress to stderr from inside the shared library.
void writeBinaryNode(std::ostream& os, const octomap::OcTree& tree, const octomap::OcTreeNode* node) {
  std::array<unsigned char, 2> bits{};
  for (unsigned c = 0; c < 8; ++c) {
    if (!tree.nodeChildExists(node, c)) {
      continue;
    }
    const octomap::OcTreeNode* child = tree.getNodeChild(node, c);
    unsigned code = 0;
    if (tree.nodeHasChildren(child)) {
      code = 3;
    } else {
      code = tree.isNodeOccupied(child) ? 2 : 1;
    }
    bits[c / 4] = static_cast<unsigned char>(bits[c / 4] | (code << (2 * (c % 4))));
  }
  os.write(reinterpret_cast<const char*>(bits.data()), 2);
  for (unsigned c = 0; c < 8; ++c) {
    if (tree.nodeChildExists(node, c) && tree.nodeHasChildren(tree.getNodeChild(node, c))) {
      writeBinaryNode(os, tree, tree.getNodeChild(node, c));
    }
  }
}

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, r.ptr};
}

} // namespace

void exportCsv(const VoxelLayer& layer, const std::filesystem::path& path) {
  AtomicFile out(path, true);
  auto& os = out.stream();
  os << "i,j,k,count\n";
  std::string buf;
  buf.reserve(1 << 20);
  char num[16];
  const auto field = [&](long long v, char sep) {
    const auto r = std::to_chars(num, num + sizeof num, v);
    buf.append(num, r.ptr);
    buf += sep;
  };
  layer.forEach([&](const VoxelIndex& v, std::uint16_t count) {
    field(v.i, ',');
    field(v.j, ',');
    field(v.k, ',');
    field(count, '\n');
    if (buf.size() > (1 << 20) - 64) {
      os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  });
  os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  out.commit();
}

OctomapExport exportOctomap(const VoxelLayer& layer, const GridFrame& frame, const std::filesystem::path& path) {
  const std::string ext = toLower(path.extension().string());
  if (ext != ".bt" && ext != ".ot") {
    throw ConfigurationError(path.string() + ": OctoMap output must end in .bt (binary) or .ot (full), got '" + ext +
                             "'");
  }
  OctomapExport info;
  info.resolutionM = frame.voxelSizeM;
  info.voxels = layer.voxelCount();
  if (!layer.empty()) {
    const IndexBox& b = layer.bounds();
    // ceil((lo + hi) / 2): offsets then lie in [-span/2, span/2 - 1], i.e. keys in [0, 65535]
    // whenever span <= 65536.
    const auto mid = [](std::int32_t lo, std::int32_t hi) {
      return static_cast<std::int32_t>((std::int64_t{lo} + hi + 1) >> 1);
    };
    info.centre = {mid(b.min.i, b.max.i), mid(b.min.j, b.max.j), mid(b.min.k, b.max.k)};
    const std::int64_t spans[3] = {std::int64_t{b.max.i} - b.min.i + 1, std::int64_t{b.max.j} - b.min.j + 1,
                                   std::int64_t{b.max.k} - b.min.k + 1};
    for (int a = 0; a < 3; ++a) {
      if (spans[a] > kKeySpan) {
        throw ProcessingError("the layer spans " + std::to_string(spans[a]) + " voxels on ECEF " +
                              std::string(1, static_cast<char>('x' + a)) + ", more than the " +
                              std::to_string(kKeySpan) + " an OctoMap key holds; export a coarser map");
      }
    }
  }
  info.originEcef = frame.anchorEcef + Eigen::Vector3d(info.centre.i, info.centre.j, info.centre.k) * frame.voxelSizeM;

  octomap::OcTree tree(frame.voxelSizeM);
  const float occupied = tree.getClampingThresMaxLog();
  layer.forEach([&](const VoxelIndex& v, std::uint16_t) {
    const octomap::OcTreeKey key(static_cast<octomap::key_type>(v.i - info.centre.i + kKeyCentre),
                                 static_cast<octomap::key_type>(v.j - info.centre.j + kKeyCentre),
                                 static_cast<octomap::key_type>(v.k - info.centre.k + kKeyCentre));
    tree.setNodeValue(key, occupied, true);
  });
  tree.updateInnerOccupancy();
  tree.prune();

  AtomicFile out(path, true);
  auto& os = out.stream();
  if (ext == ".bt") {
    // The header OctoMap's readBinary() expects; it reads the data only when size > 0.
    os << "# Octomap OcTree binary file\nid OcTree\nsize " << tree.size() << "\nres " << shortest(frame.voxelSizeM)
       << "\ndata\n";
    if (tree.getRoot()) {
      writeBinaryNode(os, tree, tree.getRoot());
    }
  } else if (!tree.write(os)) {
    throw Error(path.string() + ": OctoMap could not write the tree");
  }
  out.commit();
  return info;
}

namespace detail {

OctomapContent readOctomapOccupied(const std::filesystem::path& path) {
  std::unique_ptr<octomap::OcTree> tree;
  if (toLower(path.extension().string()) == ".bt") {
    tree = std::make_unique<octomap::OcTree>(0.1);
    if (!tree->readBinary(path.string())) {
      throw InputError(path.string(), 0, "OctoMap cannot read this binary tree");
    }
  } else {
    std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path.string()));
    auto* t = dynamic_cast<octomap::OcTree*>(any.get());
    if (!t) {
      throw InputError(path.string(), 0, "OctoMap cannot read this file as an OcTree");
    }
    any.release();
    tree.reset(t);
  }
  OctomapContent out;
  out.resolutionM = tree->getResolution();
  const unsigned maxDepth = tree->getTreeDepth();
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    if (!tree->isNodeOccupied(*it)) {
      continue;
    }
    // A pruned leaf at depth d covers 2^(16 - d) finest cells per axis from its key rounded down.
    const int size = 1 << (maxDepth - it.getDepth());
    const octomap::OcTreeKey k = it.getKey();
    const int base[3] = {(k[0] & ~(size - 1)) - 32768, (k[1] & ~(size - 1)) - 32768, (k[2] & ~(size - 1)) - 32768};
    for (int z = 0; z < size; ++z) {
      for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
          out.occupied.push_back({base[0] + x, base[1] + y, base[2] + z});
        }
      }
    }
  }
  std::sort(out.occupied.begin(), out.occupied.end());
  return out;
}

} // namespace detail

} // namespace gnssray
