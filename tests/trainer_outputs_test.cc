// What 3DGS / nerfstudio read from `lvba run`'s folder: images/ links (or undistorted
// copies for a distorted camera), LiDAR depth PNGs that agree with the scene points, and a
// transforms.json whose matrices are the model's poses in nerfstudio's axis convention.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>

#include "colmap_io/model_io.h"
#include "image/image_io.h"
#include "support/read_file.h"
#include "support/run_command.h"
#include "support/simulated_run.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
const std::string kLvba = LVBA_BINARY;

using testing::ReadJson;

using testing::ReadText;

struct TrainerArgs {
  static constexpr const char* kSimulate = "--frames 10 --width 320 --height 240 --pose-noise 0.02,0.2 --seed 4";
  static constexpr const char* kRun = "--no-keyframes --no-eval --quiet";
};
class TrainerOutputs : public testing::SimulatedRunTest<TrainerArgs> {};

TEST_F(TrainerOutputs, ImagesAreLinksAndTheProjectPointsAtThem) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const Reconstruction model = ReadModel(out + "/sparse/0");
  EXPECT_EQ(model.GetCamera(1).model_id, CameraModelId::kPinhole);
  for (const auto& [id, image] : model.Images()) {
    const fs::path link = fs::path(out) / "images" / image.name;
    ASSERT_TRUE(fs::is_symlink(link)) << link;
    EXPECT_TRUE(fs::equivalent(link, fs::path(*dir_ / "sim/camera/images") / image.name)) << link;
  }
  EXPECT_NE(ReadText(out + "/project.ini").find("image_path=" + fs::absolute(out).lexically_normal().string() + "/images"),
            std::string::npos);
}

TEST_F(TrainerOutputs, DepthsAgreeWithTheScenePoints) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const Reconstruction model = ReadModel(out + "/sparse/0");
  std::vector<double> differences;
  for (const auto& [id, image] : model.Images()) {
    int w = 0, h = 0;
    const std::vector<uint16_t> mm = ReadDepthPng16(out + "/depths/" + fs::path(image.name).replace_extension(".png").string(), &w, &h);
    ASSERT_EQ(w, 320);
    ASSERT_EQ(h, 240);
    EXPECT_GT(std::count_if(mm.begin(), mm.end(), [](uint16_t v) { return v > 0; }), long(mm.size() / 10)) << image.name;
    const Camera& camera = model.GetCamera(1);
    for (const Point2D& point : image.points2D) {
      if (!point.HasPoint3D()) continue;
      const Eigen::Vector3d in_cam = image.cam_from_world * model.GetPoint3D(point.point3D_id).xyz;
      const Eigen::Vector2d px = camera.ImgFromCam(in_cam);
      if (!camera.IsInside(px)) continue;
      const uint16_t stored = mm[size_t(px.y()) * w + size_t(px.x())];
      if (stored > 0) differences.push_back(std::abs(stored / 1000.0 - in_cam.z()) / in_cam.z());
    }
  }
  ASSERT_GT(differences.size(), 100u);
  std::sort(differences.begin(), differences.end());
  // The nearest scan point in the scene point's pixel lies on the same surface. Measured: relative
  // depth difference 0.3 % median, 0.8 % at the 90th percentile.
  EXPECT_LT(differences[differences.size() / 2], 0.01);
  EXPECT_LT(differences[differences.size() * 9 / 10], 0.03);
}

TEST_F(TrainerOutputs, TransformsJsonHoldsTheModelPosesInNerfstudioAxes) {
  ASSERT_EQ(run_->exit_code, 0) << run_->output;
  const std::string out = *dir_ / "out";
  const Reconstruction model = ReadModel(out + "/sparse/0");
  const nlohmann::json j = ReadJson(out + "/transforms.json");
  const Camera& camera = model.GetCamera(1);
  EXPECT_EQ(j["camera_model"], "OPENCV");
  EXPECT_DOUBLE_EQ(j["fl_x"].get<double>(), camera.params[0]);
  EXPECT_DOUBLE_EQ(j["cy"].get<double>(), camera.params[3]);
  EXPECT_EQ(j["w"].get<int>(), 320);
  ASSERT_EQ(j["frames"].size(), model.Images().size());
  for (const nlohmann::json& frame : j["frames"]) {
    const Image& image = model.GetImage(frame["colmap_im_id"].get<image_t>());
    EXPECT_EQ(frame["file_path"], "./images/" + image.name);
    EXPECT_TRUE(fs::exists(out + "/" + frame["file_path"].get<std::string>()));
    EXPECT_TRUE(fs::exists(out + "/" + frame["depth_file_path"].get<std::string>()));
    Eigen::Matrix4d c2w;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) c2w(r, c) = frame["transform_matrix"][r][c].get<double>();
    }
    const Rigid3d world_from_cam = image.cam_from_world.Inverse();
    // OpenGL camera: x right, y up, looking along -z; position in the (unchanged) world frame.
    const Eigen::Matrix3d r = world_from_cam.rotation.toRotationMatrix();
    EXPECT_LT((c2w.block<3, 1>(0, 3) - world_from_cam.translation).norm(), 1e-9);
    EXPECT_LT((c2w.block<3, 1>(0, 0) - r.col(0)).norm(), 1e-9);
    EXPECT_LT((c2w.block<3, 1>(0, 1) + r.col(1)).norm(), 1e-9);
    EXPECT_LT((-c2w.block<3, 1>(0, 2) - r.col(2)).norm(), 1e-9);  // -z_gl is the view direction
    EXPECT_EQ(c2w.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  }
  EXPECT_EQ(j["applied_transform"][0][0].get<double>(), 1.0);
  const std::string ply = ReadText(out + "/" + j["ply_file_path"].get<std::string>());
  std::smatch vertices;
  ASSERT_TRUE(std::regex_search(ply, vertices, std::regex("element vertex ([0-9]+)")));
  EXPECT_GT(std::stoul(vertices[1]), 1000u);
  EXPECT_LE(std::stoul(vertices[1]), 200000u);
  EXPECT_NE(ply.find("property uchar red"), std::string::npos);
}

TEST_F(TrainerOutputs, EachPartCanBeSwitchedOff) {
  const std::string out = *dir_ / "off";
  std::ofstream(*dir_ / "off.yaml") << "output:\n  images: false\n  depths: false\n  transforms_json: false\n"
                                    << "  init_points: 0\n";
  const auto r = testing::RunCommand(kLvba + " run --dataset " + *dir_ / "sim" + " --no-keyframes --no-eval --quiet --config " +
                                     *dir_ / "off.yaml" + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"images", "depths", "transforms.json", "sparse_pc.ply"}) EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
  EXPECT_NE(ReadText(out + "/project.ini").find("image_path=" + fs::absolute(*dir_ / "sim/camera/images").string()),
            std::string::npos);
}

// For trainers without per-image appearance codes: images divided by their exposure (relative to
// frame 0's), so one radiance looks the same in every image.
TEST_F(TrainerOutputs, NormalizedImagesAreDividedByTheirExposure) {
  const std::string out = *dir_ / "normalized";
  std::ofstream(*dir_ / "normalized.yaml") << "output:\n  normalize_exposure: true\n  depths: false\n";
  const auto r = testing::RunCommand(kLvba + " run --dataset " + *dir_ / "sim" + " --no-keyframes --no-eval --quiet --config " +
                                     *dir_ / "normalized.yaml" + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Reconstruction model = ReadModel(out + "/sparse/0");
  const double eps0 = model.GetImage(1).exposure;
  size_t checked = 0;
  for (const auto& [id, image] : model.Images()) {
    EXPECT_FALSE(fs::is_symlink(fs::path(out) / "images" / image.name));
    const ImageRgb8 normalized = ReadImageRgb8(out + "/images/" + image.name);
    const ImageRgb8 source = ReadImageRgb8(*dir_ / "sim/camera/images/" + image.name);
    for (int y = 0; y < source.height; y += 17) {
      for (int x = 0; x < source.width; x += 13) {
        const double expected = std::min(255.0, source.At(x, y)[1] * eps0 / image.exposure);
        EXPECT_NEAR(normalized.At(x, y)[1], expected, 0.51) << image.name << " " << x << " " << y;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000u);
}

// A distorted camera (OPENCV, k1 = -0.05): images/ holds undistorted copies on a PINHOLE camera
// with the same fx fy cx cy, and the model's 2D points are in that camera too.
TEST_F(TrainerOutputs, ADistortedCameraIsUndistortedWithItsModel) {
  const std::string sim = *dir_ / "sim_opencv";
  fs::create_directories(sim);
  for (const char* sub : {"camera", "lidar", "gt"}) {
    fs::create_directory_symlink(fs::absolute(*dir_ / "sim") / sub, fs::path(sim) / sub);
  }
  std::string rig = ReadText(*dir_ / "sim/rig.yaml");
  rig = std::regex_replace(rig, std::regex("model: PINHOLE"), "model: OPENCV");
  rig = std::regex_replace(rig, std::regex("params: \\[([^\\]]*)\\]"), "params: [$1, -0.05, 0, 0, 0]");
  std::ofstream(sim + "/rig.yaml") << rig;
  const std::string out = *dir_ / "out_opencv";
  const auto r = testing::RunCommand(kLvba + " run --dataset " + sim + " --no-keyframes --no-eval --quiet --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Reconstruction model = ReadModel(out + "/sparse/0");
  const Camera& camera = model.GetCamera(1);
  ASSERT_EQ(camera.model_id, CameraModelId::kPinhole);
  EXPECT_EQ(camera.params, (std::vector<double>{240, 240, 160, 120}));
  Camera distorted = camera;
  distorted.model_id = CameraModelId::kOpenCV;
  distorted.params = {240, 240, 160, 120, -0.05, 0, 0, 0};
  size_t observations = 0, closer_to_pinhole = 0;
  for (const auto& [id, image] : model.Images()) {
    EXPECT_FALSE(fs::is_symlink(fs::path(out) / "images" / image.name));
    const ImageRgb8 undistorted = ReadImageRgb8(out + "/images/" + image.name);
    const ImageRgb8 source = ReadImageRgb8(*dir_ / "sim/camera/images/" + image.name);
    ASSERT_EQ(undistorted.width, 320);
    // No distortion at the principal point: the same pixel.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(undistorted.At(159, 119)[k], source.At(159, 119)[k], 1) << image.name;
    // The 2D points were made at the poses before the last solve, so they sit near, not at, the
    // projections; away from the centre the distortion (1-7 pixels) tells which camera they are in.
    for (const Point2D& point : image.points2D) {
      if (!point.HasPoint3D() || (point.xy - Eigen::Vector2d(160, 120)).norm() < 100) continue;
      const Eigen::Vector3d in_cam = image.cam_from_world * model.GetPoint3D(point.point3D_id).xyz;
      const double to_pinhole = (camera.ImgFromCam(in_cam) - point.xy).norm();
      const double to_distorted = (distorted.ImgFromCam(in_cam) - point.xy).norm();
      ++observations;
      closer_to_pinhole += to_pinhole < to_distorted;
    }
  }
  ASSERT_GT(observations, 30u);
  EXPECT_GT(closer_to_pinhole, 0.9 * observations) << closer_to_pinhole << " of " << observations;
}

}  // namespace
}  // namespace lvba
