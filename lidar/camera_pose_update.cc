#include "lidar/camera_pose_update.h"

#include "util/nearest_in_time.h"

namespace lvba {

std::vector<Rigid3d> UpdateCameraPoses(const std::vector<double>& camera_times, const std::vector<Rigid3d>& world_from_cam,
                                       const std::vector<double>& lidar_times, const std::vector<Rigid3d>& lidar_before,
                                       const std::vector<Rigid3d>& lidar_after) {
  std::vector<Rigid3d> out(world_from_cam.size());
  for (size_t i = 0; i < world_from_cam.size(); ++i) {
    const size_t l = NearestInTime(lidar_times, camera_times[i], [](double t) { return t; });
    out[i] = lidar_after[l] * lidar_before[l].Inverse() * world_from_cam[i];  // eq. (1)
  }
  return out;
}

}  // namespace lvba
