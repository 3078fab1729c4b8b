// --format fastlivo2 on a simulated recording rewritten in FAST-LIVO2's layout, with the images
// distorted by a known OPENCV model: the loader finds the same frames and poses as the folder
// format, and its one-time undistortion gives back the pinhole images.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "dataset/dataset_loader.h"
#include "dataset/folder_format.h"
#include "geometry/timed_pose.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "simulator/simulator.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

std::string TimeName(double t, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof(name), "%.6f%s", t, ext);
  return name;
}

void WriteAsciiPcd(const std::string& path, const Scan& scan) {
  std::ofstream f(path);
  f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH "
    << scan.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << scan.size() << "\nDATA ascii\n"
    << std::setprecision(9);
  for (const LidarPoint& p : scan) f << p.x << " " << p.y << " " << p.z << " " << p.intensity << "\n";
}

// The pinhole image as a camera with distortion `distorted` would have taken it.
ImageRgb8 Distort(const ImageRgb8& pinhole_image, const Camera& pinhole, const Camera& distorted) {
  ImageRgb8 out(pinhole_image.width, pinhole_image.height);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      const Eigen::Vector2d source = pinhole.ImgFromCam(distorted.CamFromImg(Eigen::Vector2d(x + 0.5, y + 0.5)));
      Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
      SampleBilinear(pinhole_image, source.x(), source.y(), &rgb);
      for (int c = 0; c < 3; ++c) out.At(x, y)[c] = static_cast<uint8_t>(std::lround(rgb[c]));
    }
  }
  return out;
}

TEST(FastLivo2, LoadsTheLayoutAndUndistortsOnce) {
  testing::TempDir dir;
  SimulatorOptions o;
  o.frames = 5;
  o.width = 160, o.height = 120;
  o.seed = 4;
  const Dataset folder = testing::SimulateAndLoadAllFrames(o, dir / "sim");

  const std::string root = dir / "livo";
  fs::create_directories(root + "/all_image");
  fs::create_directories(root + "/all_pcd_body");
  Rig rig = folder.rig;
  const Camera pinhole = rig.cameras[0].camera;
  rig.cameras[0].camera.model_id = CameraModelId::kOpenCV;
  rig.cameras[0].camera.params = {pinhole.params[0], pinhole.params[1], pinhole.params[2], pinhole.params[3], -0.12, 0.02, 0.001, -0.0005};
  WriteRigYaml(root + "/rig.yaml", rig);
  std::vector<TimedPose> image_poses, lidar_poses;
  for (const CameraFrame& f : folder.camera_frames) {
    WriteImagePng(root + "/all_image/" + TimeName(f.timestamp, ".png"), Distort(ReadImageRgb8(f.image_path), pinhole, rig.cameras[0].camera));
    image_poses.push_back({f.timestamp, f.world_from_cam});
  }
  for (const LidarFrame& f : folder.lidar_frames) {
    WriteAsciiPcd(root + "/all_pcd_body/" + TimeName(f.timestamp, ".pcd"), ReadScan(f.scan_path).points);
    lidar_poses.push_back({f.timestamp, f.world_from_lidar});
  }
  WriteTumFile(root + "/all_image/image_poses.txt", image_poses);
  WriteTumFile(root + "/all_pcd_body/lidar_poses.txt", lidar_poses);

  EXPECT_EQ(DetectDatasetFormat(root), "fastlivo2");
  DatasetLoadOptions load;
  load.select_keyframes = false;
  const Dataset livo = LoadDataset(root, load);
  EXPECT_EQ(livo.format, "fastlivo2");
  ASSERT_EQ(livo.camera_frames.size(), folder.camera_frames.size());
  ASSERT_EQ(livo.lidar_frames.size(), folder.lidar_frames.size());
  EXPECT_EQ(livo.rig.cameras[0].camera.model_id, CameraModelId::kPinhole);
  EXPECT_EQ(livo.rig.cameras[0].camera.params, pinhole.params);
  for (size_t i = 0; i < livo.camera_frames.size(); ++i) {
    EXPECT_LT(TranslationDifference(livo.camera_frames[i].world_from_cam, folder.camera_frames[i].world_from_cam), 1e-6);
    EXPECT_NEAR(livo.camera_frames[i].timestamp, folder.camera_frames[i].timestamp, 1e-6);
    // Undistorted back: equal to the pinhole image up to two bilinear resamplings (centre crop,
    // away from the border the distortion pushed out of view).
    const ImageRgb8 back = ReadImageRgb8(livo.camera_frames[i].image_path);
    const ImageRgb8 truth = ReadImageRgb8(folder.camera_frames[i].image_path);
    double diff = 0;
    size_t count = 0;
    for (int y = 20; y < 100; ++y)
      for (int x = 25; x < 135; ++x)
        for (int c = 0; c < 3; ++c) diff += std::abs(int(back.At(x, y)[c]) - int(truth.At(x, y)[c])), ++count;
    EXPECT_LT(diff / count, 6.0) << i;
  }
  EXPECT_EQ(ReadScan(livo.lidar_frames[2].scan_path).points.size(), ReadScan(folder.lidar_frames[2].scan_path).points.size());
  // Once: a second load reuses the undistorted files.
  const auto written = fs::last_write_time(livo.camera_frames[0].image_path);
  LoadDataset(root, load);
  EXPECT_EQ(fs::last_write_time(livo.camera_frames[0].image_path), written);
  // A pose whose time disagrees with its file's name is an error naming the file and line.
  image_poses[1].timestamp += 0.01;
  WriteTumFile(root + "/all_image/image_poses.txt", image_poses);
  try {
    LoadDataset(root, load);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("image_poses.txt: pose 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lvba
