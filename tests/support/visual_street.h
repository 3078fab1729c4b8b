#pragma once
// The start of the tests that judge the visual stage alone: a SmallStreet (simulated_dataset.h)
// written and loaded with every frame, then the LiDAR stage without its BA, so the LiDAR poses
// and plane points are the simulator's ground truth.

#include <cstdint>

#include "dataset/dataset.h"
#include "pipeline/lidar_stage.h"
#include "support/temp_dir.h"

namespace lvba::testing {

struct VisualStreet {
  // `frames` 0 keeps SmallStreet's 16.
  VisualStreet(uint64_t seed, double pose_noise_m, double pose_noise_deg, int frames = 0);
  TempDir dir;
  Dataset dataset;
  LidarStageResult lidar;
};

}  // namespace lvba::testing
