#pragma once
// The peers of bench_raycast behind one interface, each in its own source file so that PCL,
// OctoMap and Embree headers stay out of each other's (and gnssray's) way.
//
// Every peer gets the same voxels (the union of the map's layers) and the same rays, in a local
// metric frame whose axes are the grid's (ECEF) axes and whose origin is the corner of voxel c0:
// voxel v spans [(v - c0) * size, (v - c0 + 1) * size] on each axis, so the peers' voxels coincide
// with gnssray's.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace bench {

struct PeerVoxels {
  std::vector<std::array<std::int32_t, 3>> voxels; ///< occupied voxels, relative to c0
  std::array<std::int32_t, 3> min{};               ///< inclusive bounds, relative to c0
  std::array<std::int32_t, 3> max{};
  double voxelSizeM = 0.5;
};

struct PeerRay {
  Eigen::Vector3d origin;    ///< local frame (m)
  Eigen::Vector3d direction; ///< unit
  double maxRangeM;          ///< where the ray leaves the voxels' bounding box (m)
};

/// A first hit: the voxel (relative to c0), or none.
struct PeerHit {
  bool hit = false;
  std::array<std::int32_t, 3> voxel{};
};

class Peer {
public:
  virtual ~Peer() = default;
  virtual std::string name() const = 0;
  /// Builds the structure; returns the bytes it holds (measured by the library where it can
  /// tell, else the growth of the resident set).
  virtual std::size_t build(const PeerVoxels& voxels) = 0;
  /// The first occupied voxel along the ray (or just whether there is one, for peers that
  /// cannot name it: then voxel is left zero and compareVoxel() is false).
  virtual PeerHit firstHit(const PeerRay& ray) = 0;
  virtual bool comparesVoxel() const { return true; }
  /// Whether any occupied voxel is crossed (an any-hit query); -1 when the peer has none.
  virtual int occluded(const PeerRay&) { return -1; }
  /// Occupied voxels crossed by the ray up to maxRangeM; -1 when the peer has no such query.
  virtual long long countOccupied(const PeerRay& ray) = 0;
  /// What else the table should say (how the structure was made, its size).
  virtual std::string notes() const { return ""; }
  /// The query names for the table.
  virtual std::string firstHitQuery() const = 0;
  virtual std::string traversalQuery() const = 0;
};

std::unique_ptr<Peer> makeOctomapPeer();
std::unique_ptr<Peer> makePclPeer();
std::unique_ptr<Peer> makeEmbreeBoxPeer();
std::unique_ptr<Peer> makeEmbreeMeshPeer();

/// Bytes in use on the heap (malloc's own count).
std::size_t heapBytes();

} // namespace bench
