// `lvba run` on the real KITTI raw sample (frames 0-19; bench/ runs all 51): every output is
// written and the colorize-and-render PSNR/SSIM after the pipeline are higher than with the OXTS
// poses it started from, and the visual BA raises both over the LiDAR BA's; then the visual BA's
// gain split into its exposure part and its pose part (bench/pose_gain.sh on all 51 frames); and
// from cameras 0.1 m / 1 deg off the run ends where the clean run does (bench/bad_start.sh).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "colmap_io/model_io.h"
#include "geometry/timed_pose.h"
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

// Issue 16's robust start on a real drive: every camera 0.1 m / 1 deg off (the simulator's noise
// model through --perturb-cameras, LiDAR poses untouched). No guard fires and every frame ends
// within 2 cm / 0.05 deg of the run from the dataset's cameras. Measured on frames 0-7: 0.06 cm
// and 0.001 deg at worst (both runs hold D); on all 51 frames, where the clean run keeps 11 % of
// D and the bad start none, 0.68 cm / 0.038 deg (`bash bench/bad_start.sh OUT`, too long for the
// suite; docs/method.md, results).
// Twice from the bad start: with the map alignment started from the patch BA's cameras (so that
// the patch BA and the alignment must get there themselves), and with the default start, where
// the alignment may take the LiDAR's priors instead (where they agree better with the map; on
// these 8 frames the patch BA's cameras win).
TEST(KittiRun, FromABadStartTheCamerasEndWhereTheCleanRunsDo) {
  ASSERT_TRUE(fs::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  testing::TempDir dir;
  const std::string run = std::string(LVBA_BINARY) + " run --dataset " + testing::KittiRawDrive() +
                          " --frames 0:8 --no-keyframes --quiet";
  const auto clean = testing::RunCommand(run + " --no-eval --out " + dir / "clean");
  ASSERT_EQ(clean.exit_code, 0) << clean.output;
  const std::vector<TimedPose> a = ReadTumFile(dir / "clean/poses/camera_poses.txt");
  ASSERT_EQ(a.size(), 8u);
  std::ofstream(dir / "patch_ba_start.yaml") << "alignment:\n  prior_start: false\n";
  for (const bool prior_start : {false, true}) {
    const std::string name = prior_start ? "bad" : "bad_patch_ba_start";
    const auto bad = testing::RunCommand(run + " --perturb-cameras 0.1,1 --out " + dir / name +
                                         (prior_start ? "" : " --config " + dir / "patch_ba_start.yaml"));
    ASSERT_EQ(bad.exit_code, 0) << bad.output;
    std::ifstream f(dir / (name + "/report.json"));
    const nlohmann::json report = nlohmann::json::parse(f);
    EXPECT_TRUE(report["guards"]["visual_frames_kept_at_input"].empty()) << report["guards"].dump();
    EXPECT_TRUE(report["map_alignment"]["images_kept_at_input"].empty()) << report["map_alignment"].dump();
    if (!prior_start) EXPECT_EQ(report["map_alignment"]["start"]["from"], "visual BA");
    const std::vector<TimedPose> b = ReadTumFile(dir / (name + "/poses/camera_poses.txt"));
    ASSERT_EQ(b.size(), a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_LT(TranslationDifference(a[i].world_from_sensor, b[i].world_from_sensor), 0.02) << name << " " << i;
      EXPECT_LT(RotationDifferenceDeg(a[i].world_from_sensor.rotation, b[i].world_from_sensor.rotation), 0.05)
          << name << " " << i;
    }
    // The start was that far off: it scored far below where the run ended.
    EXPECT_LT(report["metrics"]["initial"]["psnr"].get<double>(), report["metrics"]["final"]["psnr"].get<double>() - 3)
        << report["metrics"].dump();
  }
}

}  // namespace
}  // namespace lvba
