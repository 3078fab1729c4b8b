// LiDAR BA on the real KITTI raw sample (first 15 frames, for the suite's time budget; bench/ runs
// all 51): from the OXTS poses the merged map gets thinner, the cost falls, no pose jumps, and the
// colourised map renders closer to the images.

#include <gtest/gtest.h>

#include <filesystem>

#include "dataset/dataset_loader.h"
#include "evaluation/evaluator.h"
#include "lidar/sweep_deskew.h"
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

// On the real sweeps the compensated map is thinner than the raw one, which also pins down the
// head's turning direction and the timing convention.
TEST(SweepDeskew, KittiMapIsThinnerWithMotionCompensation) {
  ASSERT_TRUE(std::filesystem::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  load.last_frame = 15;
  Dataset d = LoadDataset(testing::KittiRawDrive(), load);
  ASSERT_TRUE(d.lidar_frames[0].sweep.has_value());
  // After LiDAR BA the scans agree as well as their own shape allows: what is left is each scan's
  // smear (plus range noise), which compensation removes and compensation the wrong way round
  // (head turning counter-clockwise) makes worse.
  const LidarStageOptions o;
  const double compensated = RunLidarStage(d, o).ba.final_thickness;
  Dataset wrong_way = d;
  for (LidarFrame& f : wrong_way.lidar_frames) f.sweep->clockwise = false;
  const double wrong = RunLidarStage(wrong_way, o).ba.final_thickness;
  for (LidarFrame& f : d.lidar_frames) f.sweep.reset();
  const double raw = RunLidarStage(d, o).ba.final_thickness;
  std::printf("plane thickness after LiDAR BA: compensated %.5f, raw %.5f, wrong way %.5f m\n", compensated, raw, wrong);
  EXPECT_LT(compensated, raw);
  EXPECT_LT(raw, wrong);
}

}  // namespace
}  // namespace lvba
