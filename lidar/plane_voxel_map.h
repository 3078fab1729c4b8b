#pragma once
// BALM2's adaptive voxelization: points of all scans, placed by their current poses, are hashed
// into root voxels; a voxel whose merged covariance passes the plane test is a plane, otherwise it
// is split as an octree (up to max_layers times). A plane voxel keeps, per scan, the cluster of that
// scan's points in the scan's own frame, so the BA can transform it in closed form.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"
#include "lidar/point_cluster.h"

namespace lvba {

struct PlaneVoxelOptions {
  double root_voxel_size = 1.0;  // metres
  int max_layers = 3;            // splits below the root: 1 m -> 0.5 -> 0.25 -> 0.125 m
  int min_points = 10;           // per voxel node
  // Plane test: lambda_min < plane_eigen_ratio * lambda_mid (flat, not a line) and
  // sqrt(lambda_min) < plane_max_thickness metres (thin in absolute terms).
  double plane_eigen_ratio = 0.1;
  double plane_max_thickness = 0.1;
  int min_scans = 2;             // a plane seen by one scan constrains nothing
  std::string Check() const;
};

struct PlaneVoxel {
  Eigen::Vector3d center;  // of the voxel node
  double size = 0;
  std::vector<uint32_t> scans;           // sorted scan indices
  std::vector<PointCluster> local;       // per entry of `scans`, in that scan's frame
  std::vector<std::vector<uint32_t>> points;  // per entry of `scans`: indices into that scan's points
};

// `scans[j]` are scan j's points in its own frame; `world_from_scan[j]` its pose.
std::vector<PlaneVoxel> BuildPlaneVoxels(const std::vector<std::vector<Eigen::Vector3d>>& scans,
                                         const std::vector<Rigid3d>& world_from_scan, const PlaneVoxelOptions& options);

// Voxel-grid downsampling (centroid per cell), for scans before the BA.
std::vector<Eigen::Vector3d> DownsampleVoxelGrid(const std::vector<Eigen::Vector3d>& points, double cell);

}  // namespace lvba
