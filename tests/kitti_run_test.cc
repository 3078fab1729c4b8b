// `lvba run` on the real KITTI raw sample (frames 0-19; bench/ runs all 51): every output is
// written and the colorize-and-render PSNR/SSIM after the pipeline are higher than with the OXTS
// poses it started from, and the visual BA raises both over the LiDAR BA's (exposures and poses
// together; the pose part alone is measured by bench/pose_gain.sh, docs/method.md, Visual BA).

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
}

}  // namespace
}  // namespace lvba
