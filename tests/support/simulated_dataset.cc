#include "support/simulated_dataset.h"

#include "dataset/dataset_loader.h"

namespace lvba::testing {

Dataset SimulateAndLoadAllFrames(const SimulatorOptions& options, const std::string& dir) {
  Simulate(options, dir);
  DatasetLoadOptions load;
  load.select_keyframes = false;
  return LoadDataset(dir, load);
}

SimulatorOptions SmallStreet(uint64_t seed, double pose_noise_m, double pose_noise_deg) {
  SimulatorOptions o;
  o.frames = 16;
  o.width = 320, o.height = 240;
  o.pose_noise_m = pose_noise_m, o.pose_noise_deg = pose_noise_deg;
  o.lidar_drift_m = 0, o.lidar_drift_deg = 0;
  o.exposure_min = 0.6, o.exposure_max = 1.4;
  o.seed = seed;
  return o;
}

}  // namespace lvba::testing
