#include "dataset/dataset.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>

#include "util/error.h"

#include "util/nearest_in_time.h"

namespace lvba {

size_t Dataset::NearestLidarFrame(size_t camera_index) const {
  return NearestInTime(lidar_frames, camera_frames.at(camera_index).timestamp,
                       [](const LidarFrame& f) { return f.timestamp; });
}

void SortImagesAndNumberShots(Dataset* d) {
  std::vector<CameraFrame>& frames = d->camera_frames;
  std::vector<size_t> order(frames.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return frames[a].timestamp != frames[b].timestamp ? frames[a].timestamp < frames[b].timestamp
                                                      : frames[a].camera < frames[b].camera;
  });
  std::vector<CameraFrame> sorted;
  for (size_t i : order) sorted.push_back(frames[i]);
  frames = std::move(sorted);
  if (d->ground_truth && d->ground_truth->world_from_cam.size() == order.size()) {
    std::vector<Rigid3d> gt;
    for (size_t i : order) gt.push_back(d->ground_truth->world_from_cam[i]);
    d->ground_truth->world_from_cam = std::move(gt);
  }
  // A shot is camera 0's image and, of the other cameras, the images nearest to it in time.
  std::vector<CameraFrame> first_camera;
  for (const CameraFrame& f : frames) {
    if (f.camera == 0) first_camera.push_back(f);
  }
  if (first_camera.empty() && !frames.empty()) {
    throw FormatError(d->root + ": no image of the rig's first camera" +
                      (d->rig.cameras.empty() ? std::string() : " (" + d->rig.cameras[0].name + ")"));
  }
  for (CameraFrame& f : frames) {
    f.shot = static_cast<uint32_t>(NearestInTime(first_camera, f.timestamp, [](const CameraFrame& c) { return c.timestamp; }));
  }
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

std::vector<uint32_t> RigShotsOfFrames(const Dataset& dataset) {
  std::vector<uint32_t> shots;
  if (dataset.rig.cameras.size() > 1) {
    for (const CameraFrame& f : dataset.camera_frames) shots.push_back(f.shot);
  }
  return shots;
}

std::vector<std::vector<size_t>> NearestShotImagesOfScans(const Dataset& dataset, const std::vector<bool>& use_camera) {
  std::vector<size_t> used;  // in time order
  for (size_t i = 0; i < dataset.camera_frames.size(); ++i) {
    if (use_camera[i]) used.push_back(i);
  }
  std::map<uint32_t, std::vector<size_t>> images_of_shot;
  for (size_t i : used) images_of_shot[dataset.camera_frames[i].shot].push_back(i);
  for (auto& [shot, images] : images_of_shot) {
    std::sort(images.begin(), images.end(),
              [&](size_t a, size_t b) { return dataset.camera_frames[a].camera < dataset.camera_frames[b].camera; });
  }
  std::vector<std::vector<size_t>> out;
  for (const LidarFrame& frame : dataset.lidar_frames) {
    const size_t nearest = NearestInTime(used, frame.timestamp, [&](size_t i) { return dataset.camera_frames[i].timestamp; });
    out.push_back(images_of_shot.at(dataset.camera_frames[used[nearest]].shot));
  }
  return out;
}

}  // namespace lvba
