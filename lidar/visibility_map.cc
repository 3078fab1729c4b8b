#include "lidar/visibility_map.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "geometry/voxel_key.h"
#include "util/nearest_in_time.h"

namespace lvba {

const std::vector<uint32_t> VisibilityMap::kEmpty;

std::string VisibilityMapOptions::Check() const {
  if (!(voxel_size > 0)) return "visibility voxel_size must be positive";
  if (!(time_window >= 0)) return "visibility time_window must be >= 0";
  return "";
}

uint64_t VisibilityMap::KeyOf(const Eigen::Vector3d& p) const {
  // 21 bits per axis (+-1 million voxels): ample for any recording at decimetre voxels.
  auto axis = [&](double v) { return uint64_t(VoxelIndexOf(v, voxel_size_) + (1 << 20)) & 0x1fffff; };
  return axis(p.x()) | (axis(p.y()) << 21) | (axis(p.z()) << 42);
}

VisibilityMap::VisibilityMap(const std::vector<std::vector<Eigen::Vector3d>>& scans,
                             const std::vector<Rigid3d>& world_from_scan, const std::vector<double>& scan_times,
                             const std::vector<double>& camera_times, const VisibilityMapOptions& options,
                             const std::vector<uint32_t>& camera_shots)
    : voxel_size_(options.voxel_size) {
  std::vector<std::vector<uint32_t>> cameras_of_scan(scans.size());
  for (size_t j = 0; j < scans.size(); ++j) {
    if (camera_times.empty()) break;
    const size_t nearest = NearestInTime(camera_times, scan_times[j], [](double t) { return t; });
    std::set<uint32_t> near = {uint32_t(nearest)};
    for (size_t c = 0; c < camera_times.size(); ++c) {
      const bool same_shot = !camera_shots.empty() && camera_shots[c] == camera_shots[nearest];
      if (same_shot || std::abs(camera_times[c] - scan_times[j]) <= options.time_window) near.insert(uint32_t(c));
    }
    cameras_of_scan[j].assign(near.begin(), near.end());
  }
  for (size_t j = 0; j < scans.size(); ++j) {
    for (const Eigen::Vector3d& p : scans[j]) {
      Entry& e = voxels_[KeyOf(world_from_scan[j] * p)];
      if (e.scans.empty() || e.scans.back() != j) e.scans.push_back(uint32_t(j));  // scans are visited in order
    }
  }
  for (auto& [key, e] : voxels_) {
    std::set<uint32_t> cams;
    for (uint32_t s : e.scans) cams.insert(cameras_of_scan[s].begin(), cameras_of_scan[s].end());
    e.cameras.assign(cams.begin(), cams.end());
  }
}

const std::vector<uint32_t>& VisibilityMap::CamerasSeeing(const Eigen::Vector3d& p) const {
  auto it = voxels_.find(KeyOf(p));
  return it == voxels_.end() ? kEmpty : it->second.cameras;
}

const std::vector<uint32_t>& VisibilityMap::ScansSeeing(const Eigen::Vector3d& p) const {
  auto it = voxels_.find(KeyOf(p));
  return it == voxels_.end() ? kEmpty : it->second.scans;
}

}  // namespace lvba
