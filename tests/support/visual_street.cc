#include "support/visual_street.h"

#include "support/simulated_dataset.h"

namespace lvba::testing {

VisualStreet::VisualStreet(uint64_t seed, double pose_noise_m, double pose_noise_deg, int frames) {
  SimulatorOptions sim = SmallStreet(seed, pose_noise_m, pose_noise_deg);
  if (frames > 0) sim.frames = frames;
  dataset = SimulateAndLoadAllFrames(sim, dir / "sim");
  LidarStageOptions options;
  options.skip_ba = true;
  lidar = RunLidarStage(dataset, options);
}

}  // namespace lvba::testing
