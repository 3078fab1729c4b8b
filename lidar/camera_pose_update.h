#pragma once
// Paper eq. (1): after LiDAR BA, each camera keeps its offset from the LiDAR frame nearest to it
// in time: world_from_cam' = world_from_lidar' * world_from_lidar^-1 * world_from_cam.

#include <vector>

#include "geometry/rigid3.h"

namespace lvba {

std::vector<Rigid3d> UpdateCameraPoses(const std::vector<double>& camera_times, const std::vector<Rigid3d>& world_from_cam,
                                       const std::vector<double>& lidar_times, const std::vector<Rigid3d>& lidar_before,
                                       const std::vector<Rigid3d>& lidar_after);

}  // namespace lvba
