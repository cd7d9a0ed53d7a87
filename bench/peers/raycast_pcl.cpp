// The PCL octree as a peer: OctreePointCloudSearch at the voxel size over one point per occupied
// voxel (its centre), with a bounding box a power-of-two cube from the voxels' lower corner so
// that its leaves are gnssray's voxels (PCL centres any slack, which would shift them);
// getIntersectedVoxelIndices for both queries (max 1 voxel for the first hit).
#include "raycast_peers.hpp"

#include <pcl/octree/octree_search.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <malloc.h>

namespace bench {

std::size_t heapBytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

namespace {

class PclPeer final : public Peer {
public:
  std::string name() const override { return "PCL 1.13 octree"; }
  std::string firstHitQuery() const override { return "getIntersectedVoxelIndices(max 1)"; }
  std::string traversalQuery() const override { return "getIntersectedVoxelIndices"; }

  std::size_t build(const PeerVoxels& v) override {
    const std::size_t before = heapBytes();
    m_size = v.voxelSizeM;
    m_cloud.reset(new pcl::PointCloud<pcl::PointXYZ>);
    m_cloud->reserve(v.voxels.size());
    for (const auto& p : v.voxels) {
      m_cloud->push_back(pcl::PointXYZ(static_cast<float>((p[0] + 0.5) * m_size),
                                       static_cast<float>((p[1] + 0.5) * m_size),
                                       static_cast<float>((p[2] + 0.5) * m_size)));
    }
    m_tree = std::make_unique<pcl::octree::OctreePointCloudSearch<pcl::PointXYZ>>(m_size);
    int extent = 1;
    for (int a = 0; a < 3; ++a) {
      while (extent < v.max[a] - v.min[a] + 1) {
        extent *= 2;
      }
    }
    const double lo[3] = {v.min[0] * m_size, v.min[1] * m_size, v.min[2] * m_size};
    m_tree->defineBoundingBox(lo[0], lo[1], lo[2], lo[0] + extent * m_size, lo[1] + extent * m_size,
                              lo[2] + extent * m_size);
    m_tree->setInputCloud(m_cloud);
    m_tree->addPointsFromInputCloud();
    return heapBytes() - before; // PCL has no memory query: what its build allocated
  }

  PeerHit firstHit(const PeerRay& r) override {
    m_indices.clear();
    m_tree->getIntersectedVoxelIndices(r.origin.cast<float>(), r.direction.cast<float>(), m_indices, 1);
    PeerHit h;
    if (!m_indices.empty()) {
      const auto& p = (*m_cloud)[static_cast<std::size_t>(m_indices.front())];
      h.hit = true;
      h.voxel = {static_cast<std::int32_t>(std::floor(p.x / m_size)),
                 static_cast<std::int32_t>(std::floor(p.y / m_size)),
                 static_cast<std::int32_t>(std::floor(p.z / m_size))};
    }
    return h;
  }

  long long countOccupied(const PeerRay& r) override {
    m_indices.clear();
    m_tree->getIntersectedVoxelIndices(r.origin.cast<float>(), r.direction.cast<float>(), m_indices, 0);
    return static_cast<long long>(m_indices.size());
  }

private:
  double m_size = 0.5;
  pcl::PointCloud<pcl::PointXYZ>::Ptr m_cloud;
  std::unique_ptr<pcl::octree::OctreePointCloudSearch<pcl::PointXYZ>> m_tree;
  pcl::Indices m_indices;
};

} // namespace

std::unique_ptr<Peer> makePclPeer() { return std::make_unique<PclPeer>(); }

} // namespace bench
