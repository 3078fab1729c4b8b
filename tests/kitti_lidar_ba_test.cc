// LiDAR BA on the real KITTI raw sample (first 15 frames, for the suite's time budget; bench/ runs
// all 51): from the OXTS poses the merged map gets thinner, the cost falls, no pose jumps, and the
// colourised map renders closer to the images.

#include <gtest/gtest.h>

#include <filesystem>

#include "dataset/dataset_loader.h"
#include "evaluation/evaluator.h"
#include "pipeline/lidar_stage.h"
#include "support/data_dir.h"

namespace lvba {
namespace {

TEST(KittiLidarBA, ThinnerMapLowerCostSaneMotionBetterColours) {
  ASSERT_TRUE(std::filesystem::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.last_frame = 15;
  const Dataset d = LoadDataset(testing::KittiRawDrive(), load);
  const LidarStageResult r = RunLidarStage(d, LidarStageOptions());
  ASSERT_TRUE(r.ba.optimised) << (r.warnings.empty() ? "" : r.warnings[0]);
  EXPECT_LT(r.ba.final_cost, r.ba.initial_cost);
  EXPECT_LT(r.ba.final_thickness, 0.8 * r.ba.initial_thickness)
      << r.ba.initial_thickness << " -> " << r.ba.final_thickness;
  for (size_t j = 0; j < d.lidar_frames.size(); ++j) {
    EXPECT_LT(TranslationDifference(r.world_from_lidar[j], d.lidar_frames[j].world_from_lidar), 0.5) << j;
  }
  EXPECT_GT(r.plane_points.size(), 10000u);
  EvaluationInput before = InputFromDataset(d), after = InputFromDataset(d);
  after.world_from_lidar = r.world_from_lidar;
  after.world_from_cam = r.world_from_cam;
  const EvaluationResult eb = Evaluate(before, EvaluationOptions()), ea = Evaluate(after, EvaluationOptions());
  EXPECT_GT(ea.psnr, eb.psnr + 0.3) << eb.psnr << " -> " << ea.psnr;
  EXPECT_GT(ea.ssim, eb.ssim) << eb.ssim << " -> " << ea.ssim;
}

}  // namespace
}  // namespace lvba
