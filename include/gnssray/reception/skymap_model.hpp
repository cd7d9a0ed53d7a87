#pragma once
// The sky-map visibility model of Dandurand et al. ("Predicting GNSS satellite visibility from
// dense point clouds") over a voxel map: a model that judges a receiver's whole sky at once.
//
// Receiver frame: the receiver's ENU frame tilted so that its z axis is the ground normal under
// the receiver (frame=normal, the paper) or left vertical (frame=vertical). The ground normal is
// that of the map's terrain model, from central differences of the terrain height one terrain
// cell east, west, north and south of the receiver's foot point; where one of those four lies
// outside the terrain (or the map has none) the frame stays vertical. The tilted frame's north
// is true north projected onto the tilted horizon; azimuths run clockwise from it.
//
// Voxels to cells: every occupied voxel of every layer whose centre lies within `radiusM` of the
// receiver and above the receiver's (tilted) horizon (z > 0) counts once in the cell holding the
// direction from the receiver to the voxel's centre (SkyGrid::cellOf). Its delta is the layer's
// "delta" channel (f32, one value per voxel, written by voxelize --classify) when the layer has
// one, else the nominal value of the layer's role: -1 for building voxels (planar), +1 for
// foliage voxels (diffuse). So m counts voxels, not points: at the paper's 0.1 m voxel filter a
// voxel is one of its points. Per cell, p, b and max(p, b) follow SkyGrid (features/skymap.hpp).
//
// Per satellite: its direction in the same frame, its Gaussian over the cells above the mask
// normalised to 1, and the received fraction q = sum of its weights times max(p, b), in [0, 1];
// v_hat of a receiver is the sum of q over its satellites. The verdict: SignalResult::probability
// = q, attenuation = 1 - q (unit "lost", dimensionless), usable when q >= usable (default 0.5),
// status clear when q >= 0.999, blocked when not usable, attenuated between.
//
// Spec: "skymap[:sigma=12.5,alpha=4,beta=0.25,gamma=1e-10,m_occ=5,cell_el=7.5,cell_az=9,mask=0,
// radius=50,frame=normal,binary=0,usable=0.5]" (binary=1: the Maier and Kleiner baseline, any
// voxel masks its cell).

#include "gnssray/features/skymap.hpp"
#include "gnssray/reception/signal_model.hpp"

#include <array>
#include <memory>
#include <mutex>
#include <unordered_map>

namespace gnssray {

struct VoxelMap;

struct SkyMapModelParams {
  SkyMapParams sky;          ///< grid, Gaussian and reduction (paper defaults)
  double radiusM = 50.0;     ///< voxels whose centre is farther from the receiver are left out (m, > 0)
  bool alignToGround = true; ///< tilt the hemisphere to the ground normal ("frame=normal"), else vertical
  double usable = 0.5;       ///< usable when the received fraction q >= this (dimensionless, in (0, 1])
};

/// The reduction grid of one receiver: cells() values of max(p, b), the voxels per cell, and the
/// rotation from ECEF to the receiver's (tilted) frame.
struct SkyReduction {
  std::vector<double> reduction;
  std::vector<int> voxels;
  Eigen::Matrix3d ecefToFrame = Eigen::Matrix3d::Identity();
};

class SkyMapModel final : public SignalModel {
public:
  /// Throws ConfigurationError for a bad parameter.
  explicit SkyMapModel(const SkyMapModelParams& params = {});
  std::string_view name() const override { return "skymap"; }
  std::string_view attenuationUnit() const override { return "lost"; }
  std::string spec() const override;
  /// One ray alone: q = 1 when it crosses nothing; a ray that crosses voxels throws
  /// ProcessingError (the model needs the whole sky: predictSignals or castSatelliteRays).
  SignalResult evaluate(const RayStats& ray, double elevationDeg) const override;
  bool judgesSky() const override { return true; }
  ProbabilityKind probabilityKind() const override { return ProbabilityKind::ReceivedFraction; }
  std::vector<std::pair<std::string, std::string>> channelsRead() const override {
    return {{"delta", "its voxels take the nominal delta of the layer's role (-1 building, +1 foliage); voxelize "
                      "--classify writes the channel"}};
  }
  /// Throws ProcessingError when no map was attached.
  std::vector<SignalResult> evaluateSky(const Eigen::Vector3d& receiverEcef,
                                        std::span<const Eigen::Vector3d> satellitesEcef) const override;
  void attachMap(const VoxelMap* map) override;

  /// The reduction grid at a receiver (cached per receiver position, up to 4096 receivers).
  std::shared_ptr<const SkyReduction> reductionAt(const Eigen::Vector3d& receiverEcef) const;
  /// The verdict for a received fraction q.
  SignalResult verdict(double received) const;
  const SkyMapModelParams& params() const { return m_p; }
  const SkyGrid& grid() const { return m_grid; }

private:
  SkyReduction computeReduction(const Eigen::Vector3d& receiverEcef) const;

  SkyMapModelParams m_p;
  SkyGrid m_grid;
  bool m_attached = false;
  const VoxelMap* m_map = nullptr;
  struct KeyHash {
    std::size_t operator()(const std::array<double, 3>& k) const;
  };
  mutable std::mutex m_mutex;
  mutable std::unordered_map<std::array<double, 3>, std::shared_ptr<const SkyReduction>, KeyHash> m_cache;
};

} // namespace gnssray
