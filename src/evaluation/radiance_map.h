#pragma once
// The paper's colorize step (Sec. III-B, "Evaluation Method"): every LiDAR point, placed by its
// scan's pose, takes the radiance r = eps^-1 * I(Pi(cam_from_world * p)) of the camera frame
// nearest in time (bilinear lookup; points outside that image get none); coloured points are then
// averaged per voxel.

#include <vector>

#include <Eigen/Core>

#include "dataset/dataset.h"

namespace lvba {

struct RadianceMap {
  std::vector<Eigen::Vector3f> xyz;       // voxel centroid, world frame
  std::vector<Eigen::Vector3f> radiance;  // mean of I / eps, 8-bit scale
  size_t Size() const { return xyz.size(); }
};

struct RadianceMapOptions {
  double voxel_size = 0.05;  // metres
  // Points nearer than this to their camera are skipped (the rig itself, lens flare).
  double min_depth = 0.5;
  // LiDAR range (distance from the scanner) a point must have to be coloured, metres; max_range 0
  // means no limit. Near returns are the vehicle and its mounts; far ones are few per scan and
  // their colour comes from a handful of pixels.
  double min_range = 0;
  double max_range = 0;
  // Scans coloured at a time: only their coloured points are held (64 bytes each); the map is the
  // same for any batch size.
  int batch_scans = 32;
  std::string Check() const;
};

// `world_from_cam` and `exposures` are per dataset camera frame; `world_from_lidar` per LiDAR frame.
// Only camera frames with `use_camera[i]` colour points (the evaluated images). Deterministic for
// any thread count.
RadianceMap BuildRadianceMap(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar,
                             const std::vector<Rigid3d>& world_from_cam, const std::vector<double>& exposures,
                             const std::vector<bool>& use_camera, const RadianceMapOptions& options);

}  // namespace lvba
