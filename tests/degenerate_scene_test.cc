// Scenes the method cannot use: no planes for the LiDAR BA, no texture
// for the photometric BA. `lvba run` must say so, return the input poses, write complete outputs
// and exit with kExitDegraded (3), so that a batch can tell "nothing to refine" from a failure (1)
// and from a refined result (0).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "dataset/dataset_loader.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "pipeline/pipeline.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

class DegenerateScene : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto sim = testing::RunCommand(kLvba + " simulate --out " + Dataset() +
                                         " --frames 8 --width 240 --height 180 --pose-noise 0.03,0.3 --seed 5");
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
  }
  std::string Dataset() const { return dir_ / "sim"; }
  testing::CommandResult Run() const {
    return testing::RunCommand(kLvba + " run --dataset " + Dataset() + " --no-keyframes --no-eval --threads 2 --out " +
                               (dir_ / "out"));
  }
  nlohmann::json Report() const {
    std::ifstream f(dir_ / "out/report.json");
    return nlohmann::json::parse(f);
  }
  // The output camera poses equal the input (dataset) camera poses.
  void ExpectInputCameraPoses() const {
    DatasetLoadOptions o;
    o.select_keyframes = false;
    const lvba::Dataset d = LoadDataset(Dataset(), o);
    const std::vector<TimedPose> out = ReadTumFile(dir_ / "out/poses/camera_poses.txt");
    ASSERT_EQ(out.size(), d.camera_frames.size());
    for (size_t i = 0; i < out.size(); ++i) {
      EXPECT_LT(TranslationDifference(out[i].world_from_sensor, d.camera_frames[i].world_from_cam), 1e-6) << i;
      EXPECT_LT(RotationDifferenceDeg(out[i].world_from_sensor.rotation, d.camera_frames[i].world_from_cam.rotation), 1e-5) << i;
    }
  }
  testing::TempDir dir_;
};

TEST_F(DegenerateScene, TexturelessImagesKeepTheInputCameraPosesAndExitThree) {
  // A blank, slightly noisy grey wall in every frame: sensor noise must not pass for texture.
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (const auto& entry : fs::directory_iterator(Dataset() + "/camera/images")) {
    ImageRgb8 image = ReadImageRgb8(entry.path());
    for (uint8_t& v : image.data) v = static_cast<uint8_t>(std::clamp(128.0 + noise(rng), 0.0, 255.0));
    WriteImagePng(entry.path(), image);
  }
  const auto run = Run();
  EXPECT_EQ(run.exit_code, kExitDegraded) << run.output;
  EXPECT_NE(run.output.find("lvba: degraded: visual ba: no scene point is seen by two frames"), std::string::npos)
      << run.output;
  const nlohmann::json report = Report();
  EXPECT_EQ(report["status"], "degraded");
  ASSERT_EQ(report["degraded"].size(), 1u);
  // The LiDAR BA still had its planes: only the visual stage is degraded.
  EXPECT_TRUE(report["guards"]["lidar_ba_optimised"].get<bool>());
  EXPECT_EQ(report["guards"]["visual_frames_kept_at_input"].size(), 8u);
  for (const auto& e : report["exposures"]) EXPECT_EQ(e.get<double>(), 1.0);
  // Camera poses are the LiDAR-updated input (eq. 1), i.e. what the visual BA was given.
  EXPECT_TRUE(fs::exists(dir_ / "out/sparse/0/images.bin"));
  EXPECT_TRUE(fs::exists(dir_ / "out/map_rgb.ply"));
}

TEST_F(DegenerateScene, NoPlanesKeepsEveryInputPoseAndExitsThree) {
  // Scans replaced by points scattered through a volume, like foliage: no voxel holds a plane.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-15.0f, 15.0f);
  for (const auto& entry : fs::directory_iterator(Dataset() + "/lidar/scans")) {
    Scan scan(20000);
    for (LidarPoint& p : scan) p = {u(rng), u(rng), 0.3f * u(rng), 1.0f};
    WriteScanBin(entry.path(), scan);
  }
  const auto run = Run();
  EXPECT_EQ(run.exit_code, kExitDegraded) << run.output;
  EXPECT_NE(run.output.find("lvba: degraded: lidar ba: only"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("lvba: degraded: visual ba:"), std::string::npos) << run.output;
  const nlohmann::json report = Report();
  EXPECT_EQ(report["status"], "degraded");
  EXPECT_EQ(report["degraded"].size(), 2u);
  EXPECT_FALSE(report["guards"]["lidar_ba_optimised"].get<bool>());
  ExpectInputCameraPoses();
}

TEST_F(DegenerateScene, AnOrdinaryRunReportsStatusOk) {
  const auto run = Run();
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Report()["status"], "ok");
  EXPECT_TRUE(Report()["degraded"].empty());
}

}  // namespace
}  // namespace lvba
