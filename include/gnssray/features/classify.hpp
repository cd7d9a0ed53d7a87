#pragma once
// Classification of an unlabelled cloud from its geometry features (docs/classify.md):
//   ground (2)      the paper's rule (delta < delta_ground, normal within eps of vertical) for
//                   points near a terrain surface; the surface comes from a grid of lowest
//                   points, where a progressive morphological filter flags cells that stand
//                   above growing windows by more than the window's height threshold (roofs up
//                   to the largest window, trees) and region growing from the lowest unflagged
//                   cells of each block keeps only cells reached through small steps (a roof
//                   is cut off by the step at its eaves even when wider than the windows);
//   building (6)    planar points (delta < planarBelow) at least minBuildingHeight above the
//                   terrain, grown into connected 3-D cells; a group of planar-majority cells
//                   with at least minBuildingCells cells is a building and every point in its
//                   cells with u < buildingMaxU is building (edges and ridges, whose u and delta
//                   sit between planes and crowns, go with the cell's majority);
//   vegetation      other non-ground points that are not planar, by height above the terrain:
//                   3 (low) below lowVegetationM, 4 (medium) below highVegetationM, else 5;
//   unclassified 1  the rest (small planar objects, points just above the terrain that fail the
//                   ground rule).
// Outliers by d_nn are classified from their own features (the terrain grid leaves them out);
// points whose neighbours have no spread take the class of the nearest point with features
// within outlierAdoptM, else stay 1.
// Frame: metres, z up (local ENU), as for computeFeatures.

#include "gnssray/features/features.hpp"
#include "gnssray/geodesy/geodesy.hpp"
#include "gnssray/lidar/point_cloud.hpp"

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace gnssray {

struct ClassifyOptions {
  FeatureOptions features;
  double groundDelta = -0.6;          ///< delta_ground: ground points have delta below this
  double groundNormalDeg = 10.0;      ///< eps: largest angle of a ground normal from vertical (deg)
  double terrainNormalDeg = 25.0;     ///< sloped ground: planar points (delta < delta_ground) whose
                                      ///< normal is within this of vertical (deg) also make the terrain
                                      ///< grid and count as ground near it (hillsides steeper than eps)
  double slopeNormalMarginDeg = 15.0; ///< near the terrain, ground normals may also lean as far as the
                                      ///< terrain's local slope plus this (deg); see docs/classify.md
  double groundToleranceM = 0.3;      ///< ground points lie within this of the terrain surface (m);
                                      ///< of the ground found, plus half a grid cell times its slope
  double groundNearM = 0.2;           ///< within this of the surface a point is ground whatever its shape (m)
  double gridCellM = 1.0;             ///< cell of the lowest-point grid and of the terrain surface (m)
  double maxWindowM = 40.0;           ///< largest morphological window (m): wider roofs stay ground
  double terrainSlope = 0.5;          ///< terrain slope the filter tolerates (m per m)
  double initialHeightM = 0.3;        ///< height threshold of the smallest window (m)
  double maxHeightM = 2.5;            ///< cap of the height threshold (m): roofs lower than this may stay ground
  double maxStepM = 1.0;              ///< terrain region growing: largest rise between neighbour cells, m per m
  double planarBelow = -0.3;          ///< planar points: delta below this and u below planarMaxU
  double planarMaxU = 0.06;           ///< planar points: u = l1/l3 below this
  double diffuseAbove = 0.0;          ///< diffuse points: delta above this, or u above diffuseMinU
  double diffuseMinU = 0.1;           ///< diffuse points: u above this (airborne canopy is a rough
                                      ///< 2.5-D surface: its delta stays negative, its u does not)
  double minBuildingHeightM = 2.0;    ///< building seeds stand at least this above the terrain (m)
  double buildingCellM = 1.0;         ///< cell of the building region growing (m)
  double roofMarginM = 0.75;          ///< inside a footprint, within this of the roof round it is roof (m)
  int minBuildingCells = 15;          ///< smallest building, in cells
  double buildingMaxU = 0.15;         ///< in a building's cells every point with u below this is building
  double lowVegetationM = 0.5;        ///< below this above the terrain: low vegetation, 3 (m)
  double highVegetationM = 2.0;       ///< below this: medium vegetation, 4; else high, 5 (m)
  double minVegetationM = 0.2;        ///< vegetation stands at least this above the terrain (m)
  double outlierAdoptM = 1.0;         ///< a point without features takes the class of the nearest one within this (m)
};

struct Classification {
  std::vector<std::uint8_t> classes;     ///< ASPRS class per input point
  std::vector<float> heightAboveGroundM; ///< per input point, above the terrain surface (m)
  FeatureCloud features;                 ///< the features the classes came from
  std::size_t counts[4] = {0, 0, 0, 0};  ///< ground, building, vegetation, other (input points)
};

/// Classifies every input point. Throws what computeFeatures throws and ConfigurationError for
/// an option out of range.
Classification classifyCloud(std::span<const Eigen::Vector3d> points, const ClassifyOptions& options = {});

/// Point clouds read from files and classified together, in one local ENU frame about their
/// centroid (so lengths are metres whatever the files' units).
struct ClassifiedFiles {
  std::vector<CloudInfo> infos;        ///< per file
  std::vector<std::size_t> firstPoint; ///< per file, the index of its first point below
  std::vector<LidarPoint> points;      ///< every point as read (the input's own classes)
  std::vector<Eigen::Vector3d> enu;    ///< the same points in the local ENU frame (m)
  EnuFrame frame;                      ///< that frame (origin: the points' centroid)
  Classification result;               ///< classes from the geometry alone
  std::size_t alreadyClassified = 0;   ///< points whose input class is neither 0 nor 1
};

/// Reads the files (CRS from each file or crs.crsOverride) and classifies their points together.
/// Throws InputError for unreadable files, a missing CRS, or a cloud too sparse for k neighbours.
ClassifiedFiles classifyFiles(const std::vector<std::filesystem::path>& paths, const CrsOptions& crs,
                              const ClassifyOptions& options = {});

/// True for the ASPRS classes that say a point's nature is not known: 7 (low noise), 12 (overlap
/// points, LAS 1.0-1.3; reserved in 1.4) and 18 (high noise).
bool withheldClass(std::uint8_t asprsClass);

/// Agreement of two labellings at voxel level: each voxel (cubic, `voxelM` edge, aligned on
/// multiples of it) gets the majority group of its points under each labelling (ground 2,
/// building 6, vegetation 3-5, other; ties to the lower group), and F1 = 2 TP / (2 TP + FP + FN)
/// per group over the voxels. Points whose `truth` class is withheld (withheldClass) count in
/// neither labelling, and a voxel holding only such points is not compared.
struct GroupAgreement {
  std::size_t truthVoxels = 0;
  std::size_t predictedVoxels = 0;
  std::size_t bothVoxels = 0;
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
};
struct VoxelAgreement {
  GroupAgreement ground, building, vegetation;
  std::size_t voxels = 0;
};
VoxelAgreement voxelAgreement(std::span<const Eigen::Vector3d> points, std::span<const std::uint8_t> truth,
                              std::span<const std::uint8_t> predicted, double voxelM = 0.5);

/// "ground", "building", "vegetation" or "other" for an ASPRS class.
std::string classGroupName(std::uint8_t asprsClass);

} // namespace gnssray
