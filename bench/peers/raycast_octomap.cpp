// OctoMap as a peer: an OcTree at the voxel size, one updateNode per occupied voxel by key;
// castRay for the first hit, computeRayKeys plus search() per key for the traversal.
#include "raycast_peers.hpp"

#include <octomap/OcTree.h>

namespace bench {

namespace {

constexpr int kKeyOffset = 32768; // OctoMap keys are offset by half the 16-bit range

class OctomapPeer final : public Peer {
public:
  std::string name() const override { return "OctoMap 1.9"; }
  std::string firstHitQuery() const override { return "castRay"; }
  std::string traversalQuery() const override { return "computeRayKeys + search"; }

  std::size_t build(const PeerVoxels& v) override {
    m_tree = std::make_unique<octomap::OcTree>(v.voxelSizeM);
    for (const auto& p : v.voxels) {
      const octomap::OcTreeKey key(static_cast<octomap::key_type>(p[0] + kKeyOffset),
                                   static_cast<octomap::key_type>(p[1] + kKeyOffset),
                                   static_cast<octomap::key_type>(p[2] + kKeyOffset));
      m_tree->updateNode(key, true, true);
    }
    m_tree->updateInnerOccupancy();
    return m_tree->memoryUsage();
  }

  PeerHit firstHit(const PeerRay& r) override {
    const octomap::point3d o(static_cast<float>(r.origin.x()), static_cast<float>(r.origin.y()),
                             static_cast<float>(r.origin.z()));
    const octomap::point3d d(static_cast<float>(r.direction.x()), static_cast<float>(r.direction.y()),
                             static_cast<float>(r.direction.z()));
    octomap::point3d end;
    PeerHit h;
    h.hit = m_tree->castRay(o, d, end, true, r.maxRangeM);
    if (h.hit) {
      const octomap::OcTreeKey k = m_tree->coordToKey(end);
      h.voxel = {k[0] - kKeyOffset, k[1] - kKeyOffset, k[2] - kKeyOffset};
    }
    return h;
  }

  long long countOccupied(const PeerRay& r) override {
    const octomap::point3d o(static_cast<float>(r.origin.x()), static_cast<float>(r.origin.y()),
                             static_cast<float>(r.origin.z()));
    const Eigen::Vector3d e = r.origin + r.direction * r.maxRangeM;
    const octomap::point3d end(static_cast<float>(e.x()), static_cast<float>(e.y()), static_cast<float>(e.z()));
    if (!m_tree->computeRayKeys(o, end, m_keys)) {
      return -1;
    }
    long long n = 0;
    for (const auto& k : m_keys) {
      const octomap::OcTreeNode* node = m_tree->search(k);
      n += node && m_tree->isNodeOccupied(node);
    }
    return n;
  }

private:
  std::unique_ptr<octomap::OcTree> m_tree;
  octomap::KeyRay m_keys;
};

} // namespace

std::unique_ptr<Peer> makeOctomapPeer() { return std::make_unique<OctomapPeer>(); }

} // namespace bench
