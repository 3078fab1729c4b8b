// `lvba run` on the real KITTI raw sample (frames 0-19; bench/ runs all 51): every output is
// written and the colorize-and-render PSNR/SSIM after the pipeline are higher than with the OXTS
// poses it started from, and the visual BA raises both over the LiDAR BA's; then the visual BA's
// gain split into its exposure part and its pose part (bench/pose_gain.sh on all 51 frames).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "colmap_io/model_io.h"
#include "support/data_dir.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

TEST(KittiRun, EndToEndImprovesOnTheOxtsPoses) {
  ASSERT_TRUE(fs::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  testing::TempDir dir;
  const auto r = testing::RunCommand(std::string(LVBA_BINARY) + " run --dataset " + testing::KittiRawDrive() +
                                     " --frames 0:20 --no-keyframes --quiet --out " + dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"sparse/0/images.bin", "sparse/0/points3D.bin", "database.db", "project.ini", "exposures.txt",
                        "poses/camera_poses.txt", "poses/lidar_poses.txt", "map_rgb.ply", "report.json", "report.html"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / "out/" + f)) << f;
  }
  std::ifstream f(dir / "out/report.json");
  const nlohmann::json report = nlohmann::json::parse(f);
  const auto& m = report["metrics"];
  EXPECT_GT(m["final"]["psnr"].get<double>(), m["initial"]["psnr"].get<double>()) << report["metrics"].dump();
  EXPECT_GT(m["final"]["ssim"].get<double>(), m["initial"]["ssim"].get<double>()) << report["metrics"].dump();
  // The visual BA itself (after LiDAR BA -> final) raises both.
  EXPECT_GT(m["final"]["psnr"].get<double>(), m["after_lidar_ba"]["psnr"].get<double>()) << report["metrics"].dump();
  EXPECT_GT(m["final"]["ssim"].get<double>(), m["after_lidar_ba"]["ssim"].get<double>()) << report["metrics"].dump();
  EXPECT_EQ(ReadModel(dir / "out/sparse/0").Images().size(), 20u);

  // The LiDAR BA's cameras scored with the full run's exposures (and LiDAR poses): against the
  // LiDAR BA's own score that is the exposure part, against the full run's the pose part.
  const std::string common = " --dataset " + testing::KittiRawDrive() + " --frames 0:20 --no-keyframes";
  ASSERT_EQ(testing::RunCommand(std::string(LVBA_BINARY) + " run" + common + " --skip-visual-ba --no-eval --quiet --out " +
                                dir / "lidar_ba").exit_code, 0);
  const auto scored = testing::RunCommand(std::string(LVBA_BINARY) + " eval" + common + " --model " + dir / "lidar_ba/sparse/0" +
                                          " --exposures " + dir / "out/exposures.txt" + " --lidar-poses " +
                                          dir / "out/poses/lidar_poses.txt" + " --out " + dir / "scored");
  ASSERT_EQ(scored.exit_code, 0) << scored.output;
  std::ifstream g(dir / "scored/report.json");
  const double lidar_cameras = nlohmann::json::parse(g)["summary"]["psnr"].get<double>();
  const double exposure_part = lidar_cameras - m["after_lidar_ba"]["psnr"].get<double>();
  const double pose_part = m["final"]["psnr"].get<double>() - lidar_cameras;
  // Measured: exposure part +0.79 dB, pose part +0.09 dB (all 51 frames: +1.04 / +0.06); the
  // patch BA's cameras alone were -0.05 (-0.07), the map alignment after them adds +0.14 (+0.13).
  // The pose part's goal (>= +0.3 dB) is open (docs/method.md).
  EXPECT_GT(exposure_part, 0.4) << lidar_cameras;
  EXPECT_GT(pose_part, 0.04) << lidar_cameras;
  EXPECT_GT(m["final"]["psnr"].get<double>(), m["before_map_alignment"]["psnr"].get<double>() + 0.08)
      << report["metrics"].dump();
}

}  // namespace
}  // namespace lvba
