#include "evaluation/shot_windows.h"

#include <set>

#include "util/nearest_in_time.h"

namespace lvba {
namespace {

// Camera frames [first, last) of `input` with the LiDAR frames whose nearest camera frame is among
// them, as an input of their own (the dataset sliced with it: `*slice`).
EvaluationInput SliceInput(const EvaluationInput& input, size_t first, size_t last, Dataset* slice) {
  const Dataset& d = *input.dataset;
  slice->root = d.root;
  slice->format = d.format;
  slice->rig = d.rig;
  slice->frame_cache = d.frame_cache;  // keyed by path: shared
  slice->camera_frames.assign(d.camera_frames.begin() + first, d.camera_frames.begin() + last);
  EvaluationInput s;
  s.dataset = slice;
  s.cameras = input.cameras;
  s.world_from_cam.assign(input.world_from_cam.begin() + first, input.world_from_cam.begin() + last);
  s.exposures.assign(input.exposures.begin() + first, input.exposures.begin() + last);
  s.evaluated.assign(input.evaluated.begin() + first, input.evaluated.begin() + last);
  std::vector<size_t> lidar;
  const auto time_of = [](const CameraFrame& f) { return f.timestamp; };
  for (size_t j = 0; j < d.lidar_frames.size(); ++j) {
    const size_t nearest = NearestInTime(d.camera_frames, d.lidar_frames[j].timestamp, time_of);
    if (nearest >= first && nearest < last) lidar.push_back(j);
  }
  for (size_t j : lidar) {
    slice->lidar_frames.push_back(d.lidar_frames[j]);
    s.world_from_lidar.push_back(input.world_from_lidar[j]);
  }
  if (d.ground_truth) {
    GroundTruth gt;
    gt.exposures = d.ground_truth->exposures;
    if (d.ground_truth->world_from_cam.size() == d.camera_frames.size()) {
      gt.world_from_cam.assign(d.ground_truth->world_from_cam.begin() + first, d.ground_truth->world_from_cam.begin() + last);
    }
    if (d.ground_truth->world_from_lidar.size() == d.lidar_frames.size()) {
      for (size_t j : lidar) gt.world_from_lidar.push_back(d.ground_truth->world_from_lidar[j]);
    }
    slice->ground_truth = gt;
  }
  return s;
}

}  // namespace

bool NeedsShotWindows(const EvaluationInput& input, int window_shots) {
  if (window_shots <= 0) return false;
  std::set<uint32_t> shots;
  for (size_t i = 0; i < input.dataset->camera_frames.size(); ++i) {
    if (input.evaluated[i]) shots.insert(input.dataset->camera_frames[i].shot);
  }
  return shots.size() > static_cast<size_t>(window_shots);
}

void ForEachShotWindow(const EvaluationInput& input, int window_shots,
                       const std::function<void(const EvaluationInput& window)>& visit) {
  const Dataset& d = *input.dataset;
  const size_t n = d.camera_frames.size(), window = static_cast<size_t>(std::max(window_shots, 1));
  // The first camera frame of every shot with an evaluated image.
  std::vector<size_t> evaluated_shots;
  for (size_t i = 0; i < n; ++i) {
    const bool first_of_shot = i == 0 || d.camera_frames[i].shot != d.camera_frames[i - 1].shot;
    if (!first_of_shot) continue;
    for (size_t k = i; k < n && d.camera_frames[k].shot == d.camera_frames[i].shot; ++k) {
      if (input.evaluated[k]) {
        evaluated_shots.push_back(i);
        break;
      }
    }
  }
  std::vector<size_t> window_starts;
  for (size_t w = 0; w < evaluated_shots.size(); w += window) window_starts.push_back(w);
  if (window_starts.size() > 1 && 2 * (evaluated_shots.size() - window_starts.back()) < window) window_starts.pop_back();
  for (size_t w = 0; w < window_starts.size(); ++w) {
    const size_t first = w == 0 ? 0 : evaluated_shots[window_starts[w]];
    const size_t last = w + 1 < window_starts.size() ? evaluated_shots[window_starts[w + 1]] : n;
    Dataset slice;
    const EvaluationInput part = SliceInput(input, first, last, &slice);
    if (!part.world_from_lidar.empty()) visit(part);
  }
}

}  // namespace lvba
