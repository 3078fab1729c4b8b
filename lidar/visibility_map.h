#pragma once
// The LiDAR-assisted global visibility voxel map (paper Sec. II-C-3a): for every voxel, the LiDAR
// scans whose points fell into it (the voxel is visible from those scan positions), and from them
// the camera frames nearest in time to those scans. Global scene points take their candidate
// target frames from here instead of ray casting.

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "geometry/rigid3.h"

namespace lvba {

struct VisibilityMapOptions {
  double voxel_size = 0.5;  // metres
  // Camera frames within this many seconds of a scan count as near it; the nearest one always does.
  double time_window = 0.0;
  std::string Check() const;
};

class VisibilityMap {
 public:
  // `scans[j]` in scan j's frame, placed by world_from_scan[j] (after LiDAR BA); times sorted.
  // `camera_shots[c]`: camera frame c's rig shot (empty: one camera, each frame its own shot);
  // the nearest frame's whole shot counts as near a scan, so every camera of a rig sees it.
  VisibilityMap(const std::vector<std::vector<Eigen::Vector3d>>& scans, const std::vector<Rigid3d>& world_from_scan,
                const std::vector<double>& scan_times, const std::vector<double>& camera_times,
                const VisibilityMapOptions& options, const std::vector<uint32_t>& camera_shots = {});

  // Sorted camera frame indices that see the voxel of `world_point` (empty if none).
  const std::vector<uint32_t>& CamerasSeeing(const Eigen::Vector3d& world_point) const;
  const std::vector<uint32_t>& ScansSeeing(const Eigen::Vector3d& world_point) const;
  size_t NumVoxels() const { return voxels_.size(); }
  // Voxel key of a point (exposed so global scene point selection can group points per voxel).
  uint64_t KeyOf(const Eigen::Vector3d& world_point) const;

 private:
  struct Entry {
    std::vector<uint32_t> scans, cameras;
  };
  double voxel_size_;
  std::unordered_map<uint64_t, Entry> voxels_;
  static const std::vector<uint32_t> kEmpty;
};

}  // namespace lvba
