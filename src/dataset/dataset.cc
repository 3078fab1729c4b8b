#include "dataset/dataset.h"

#include <filesystem>
#include <set>

#include "util/nearest_in_time.h"

namespace lvba {

size_t Dataset::NearestLidarFrame(size_t camera_index) const {
  return NearestInTime(lidar_frames, camera_frames.at(camera_index).timestamp,
                       [](const LidarFrame& f) { return f.timestamp; });
}

std::vector<std::string> DatasetInputPaths(const Dataset& dataset) {
  std::set<std::string> folders;
  for (const CameraFrame& f : dataset.camera_frames) folders.insert(std::filesystem::path(f.image_path).parent_path().string());
  for (const LidarFrame& f : dataset.lidar_frames) folders.insert(std::filesystem::path(f.scan_path).parent_path().string());
  std::vector<std::string> paths = {dataset.root};
  paths.insert(paths.end(), folders.begin(), folders.end());
  paths.insert(paths.end(), dataset.outside_files.begin(), dataset.outside_files.end());
  return paths;
}

}  // namespace lvba
