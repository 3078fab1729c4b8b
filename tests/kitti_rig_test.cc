// `lvba run --cameras 2,3` on the real KITTI drive (shots 0-7: 16 images): a rig of KITTI's colour
// pair with one COLMAP camera each, unique names under one image root, each camera's
// colorize-and-render PSNR raised over the LiDAR BA's with the rig rigid (the default: one pose
// per shot, camera 3's rig correction) and the stereo baseline the same in every shot; with the
// images free it stays within centimetres of its calibration. bench/rig.sh runs all 51 shots
// against the one-camera run.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "colmap_io/model_io.h"
#include "support/data_dir.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

// Centre distances of each shot's pair in a run's model (shots 0 to shots - 1).
std::vector<double> Baselines(const Reconstruction& model, int shots = 8) {
  std::map<std::string, const Image*> by_name;
  for (const auto& [id, image] : model.Images()) by_name[image.name] = &image;
  std::vector<double> baselines;
  for (int k = 0; k < shots; ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "%010d.png", k);
    const Image* left = by_name.at(std::string("image_02/") + name);
    const Image* right = by_name.at(std::string("image_03/") + name);
    baselines.push_back(TranslationDifference(left->cam_from_world.Inverse(), right->cam_from_world.Inverse()));
  }
  return baselines;
}

TEST(KittiRig, StereoPairGivesOneModelWithTwoCamerasAndEachCameraGains) {
  ASSERT_TRUE(fs::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  testing::TempDir dir;
  const std::string out = dir / "out";
  const auto r = testing::RunCommand(std::string(LVBA_BINARY) + " run --dataset " + testing::KittiRawDrive() +
                                     " --cameras 2,3 --frames 0:8 --no-keyframes --quiet --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Reconstruction model = ReadModel(out + "/sparse/0");
  ASSERT_EQ(model.Cameras().size(), 2u);
  ASSERT_EQ(model.Images().size(), 16u);
  for (const auto& [id, image] : model.Images()) {
    EXPECT_EQ(image.camera_id, image.name.rfind("image_02/", 0) == 0 ? 1u : 2u) << image.name;
    EXPECT_TRUE(fs::exists(out + "/images/" + image.name)) << "the image root holds every name";
  }
  // Rigid (the default): one pose per shot, the same baseline in every shot, the calibrated one
  // up to camera 3's rig correction (a rotation: the centres keep their distance).
  const std::vector<double> held = Baselines(model);
  const auto [shortest, longest] = std::minmax_element(held.begin(), held.end());
  EXPECT_NEAR(*shortest, 0.533, 0.005);
  EXPECT_LT(*longest - *shortest, 0.0005);
  // COLMAP reads it: two cameras, every image registered.
  ASSERT_TRUE(testing::ColmapAvailable());
  const auto analyzer = testing::RunCommand("colmap model_analyzer --path " + out + "/sparse/0");
  ASSERT_EQ(analyzer.exit_code, 0) << analyzer.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Cameras"), 2.0) << analyzer.output;
  EXPECT_EQ(testing::ColmapAnalyzerValue(analyzer.output, "Registered images"), 16.0) << analyzer.output;
  // A TUM file per camera, and the evaluation per camera.
  for (const char* f : {"/poses/camera_poses.txt", "/poses/camera_poses_image_03.txt"}) {
    std::ifstream in(out + f);
    std::string line;
    int poses = 0;
    while (std::getline(in, line)) poses += !line.empty() && line[0] != '#';
    EXPECT_EQ(poses, 8) << f;
  }
  std::ifstream f(out + "/report.json");
  const nlohmann::json m = nlohmann::json::parse(f)["metrics"];
  ASSERT_EQ(m["final"]["cameras"].size(), 2u) << m.dump();
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(m["final"]["cameras"][c]["n_images"].get<size_t>(), 8u);
    EXPECT_GT(m["final"]["cameras"][c]["psnr"].get<double>(), m["after_lidar_ba"]["cameras"][c]["psnr"].get<double>())
        << m.dump();
  }
  EXPECT_EQ(m["final"]["cameras"][1]["name"], "image_03");
  // Camera 3's rig correction is reported, a fraction of a degree (measured 0.045 deg).
  std::ifstream report(out + "/report.json");
  const nlohmann::json corrections = nlohmann::json::parse(report)["rig_corrections"];
  ASSERT_EQ(corrections.size(), 1u);
  EXPECT_EQ(corrections[0]["camera"], "image_03");
  EXPECT_LT(corrections[0]["rotation_deg"].get<double>(), 0.3);

  // Free images: each pair within centimetres of the calibrated 0.533 m (measured 0.522-0.537).
  std::ofstream(dir / "free.yaml") << "visual:\n  rig_rigid: false\n";
  const auto free = testing::RunCommand(std::string(LVBA_BINARY) + " run --dataset " + testing::KittiRawDrive() +
                                        " --cameras 2,3 --frames 0:8 --no-keyframes --no-eval --no-trainer-outputs --quiet" +
                                        " --config " + dir / "free.yaml --out " + dir / "free");
  ASSERT_EQ(free.exit_code, 0) << free.output;
  for (double b : Baselines(ReadModel(dir / "free/sparse/0"))) EXPECT_NEAR(b, 0.533, 0.03);
}

// Chunked: chunks count shots (8 with 4 shared), each shot's two images come from one chunk, so
// the merged rig is as rigid as each chunk's.
TEST(KittiRig, ChunkedRunKeepsEveryShotWhole) {
  ASSERT_TRUE(fs::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  testing::TempDir dir;
  const std::string out = dir / "out";
  const auto r = testing::RunCommand(std::string(LVBA_BINARY) + " run --dataset " + testing::KittiRawDrive() +
                                     " --cameras 2,3 --frames 0:12 --no-keyframes --chunk 8 --overlap 4 --no-eval" +
                                     " --no-trainer-outputs --quiet --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Reconstruction model = ReadModel(out + "/sparse/0");
  EXPECT_EQ(model.Cameras().size(), 2u);
  ASSERT_EQ(model.Images().size(), 24u);
  const std::vector<double> baselines = Baselines(model, 12);
  const auto [shortest, longest] = std::minmax_element(baselines.begin(), baselines.end());
  EXPECT_NEAR(*shortest, 0.533, 0.005);
  EXPECT_LT(*longest - *shortest, 0.0005);
}

}  // namespace
}  // namespace lvba
