#include "dataset/dataset.h"

#include "util/nearest_in_time.h"

namespace lvba {

size_t Dataset::NearestLidarFrame(size_t camera_index) const {
  return NearestInTime(lidar_frames, camera_frames.at(camera_index).timestamp,
                       [](const LidarFrame& f) { return f.timestamp; });
}

}  // namespace lvba
