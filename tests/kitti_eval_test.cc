// lvba eval on the real KITTI raw sample: the OXTS poses give a finite PSNR with real coverage, and a
// 2-degree yaw error on every camera pose makes the map worse by both measures.

#include <gtest/gtest.h>

#include <filesystem>

#include "dataset/dataset_loader.h"
#include "evaluation/evaluator.h"
#include "support/data_dir.h"

namespace lvba {
namespace {

TEST(KittiEval, OxtsPosesScoreBetterThanYawedOnes) {
  ASSERT_TRUE(std::filesystem::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.last_frame = 20;  // reduced for the test suite; bench/ runs all 51
  const Dataset d = LoadDataset(testing::KittiRawDrive(), load);
  const EvaluationResult oxts = Evaluate(InputFromDataset(d), EvaluationOptions());
  EXPECT_EQ(oxts.images.size(), 20u);
  EXPECT_TRUE(std::isfinite(oxts.psnr));
  EXPECT_GT(oxts.psnr, 12.0);
  EXPECT_GT(oxts.coverage, 0.2);
  EvaluationInput yawed = InputFromDataset(d);
  const Rigid3d yaw(Eigen::Quaterniond(Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  for (Rigid3d& p : yawed.world_from_cam) p = p * yaw;  // camera y is down: a yaw of the camera
  const EvaluationResult worse = Evaluate(yawed, EvaluationOptions());
  EXPECT_LT(worse.psnr, oxts.psnr - 0.3) << oxts.psnr << " vs " << worse.psnr;
  EXPECT_LT(worse.ssim, oxts.ssim) << oxts.ssim << " vs " << worse.ssim;
}

}  // namespace
}  // namespace lvba
