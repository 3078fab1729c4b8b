// The real KITTI raw sample (drive 0009, frames 0-50): the loaders and the calibration chain checked
// against the world.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "dataset/dataset_loader.h"
#include "dataset/kitti_calib.h"
#include "dataset/kitti_raw.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "support/data_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

class KittiRaw : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::is_directory(testing::KittiRawDrive())) return;
    DatasetLoadOptions o;
    o.select_keyframes = false;
    dataset_ = new Dataset(LoadDataset(testing::KittiRawDrive(), o));
  }
  static void TearDownTestSuite() { delete dataset_; }
  void SetUp() override {
    ASSERT_NE(dataset_, nullptr) << "KITTI raw sample not found at " << testing::KittiRawDrive()
                                 << " (set LVBA_DATA_DIR)";
  }
  static Dataset* dataset_;
};
Dataset* KittiRaw::dataset_ = nullptr;

TEST_F(KittiRaw, CountsCameraAndTimestamps) {
  const Dataset& d = *dataset_;
  EXPECT_EQ(DetectDatasetFormat(testing::KittiRawDrive()), "kitti_raw");
  EXPECT_EQ(d.lidar_frames.size(), 51u);
  EXPECT_EQ(d.camera_frames.size(), 51u);
  EXPECT_EQ(d.rig.cameras[0].camera.width, 1242u);
  EXPECT_EQ(d.rig.cameras[0].camera.height, 375u);
  EXPECT_NEAR(d.rig.cameras[0].camera.params[0], 721.5377, 1e-9);
  EXPECT_NEAR(d.rig.cameras[0].camera.params[2], 609.5593, 1e-9);
  EXPECT_EQ(d.camera_frames[0].name, "0000000000.png");
  // 2011-09-26 13:08:24.967930880 UTC.
  EXPECT_NEAR(d.camera_frames[0].timestamp, 1317042504.967930880, 1e-5);
  for (size_t i = 1; i < 51; ++i) {
    EXPECT_NEAR(d.camera_frames[i].timestamp - d.camera_frames[i - 1].timestamp, 0.1036, 0.01) << i;
    EXPECT_NEAR(d.lidar_frames[i].timestamp - d.lidar_frames[i - 1].timestamp, 0.1036, 0.01) << i;
  }
  // Image and scan of a frame were taken within a few milliseconds (synced data).
  EXPECT_LT(std::abs(d.camera_frames[10].timestamp - d.lidar_frames[10].timestamp), 0.02);
}

TEST_F(KittiRaw, OxtsPosesStartAtTheOriginAndFollowTheDrive) {
  const Dataset& d = *dataset_;
  const std::string calib = testing::KittiRawDrive() + "/..";
  const Rigid3d imu_from_velo = KittiCalibFile(calib + "/calib_imu_to_velo.txt").RigidFromRT("R", "T").Inverse();
  // The first scan (24.957 s) precedes the first OXTS sample (the world origin, 24.970 s), so its
  // pose continues the first OXTS segment backwards: 12.2 ms at about 10.8 m/s, 13 cm behind the
  // origin along the drive (the IMU's +x), turned by next to nothing.
  const Rigid3d world_from_imu0 = d.lidar_frames[0].world_from_lidar * imu_from_velo.Inverse();
  EXPECT_NEAR(world_from_imu0.translation.x(), -0.13, 0.02);
  EXPECT_LT(std::abs(world_from_imu0.translation.y()), 0.02);
  EXPECT_LT(std::abs(world_from_imu0.translation.z()), 0.02);
  EXPECT_LT(RotationDifferenceDeg(world_from_imu0.rotation, Eigen::Quaterniond::Identity()), 0.05);
  // The car drives forward at about 10 m/s: ~1 m between frames, along the LiDAR's +x.
  for (size_t i = 1; i < 51; ++i) {
    const Rigid3d& a = d.lidar_frames[i - 1].world_from_lidar;
    const Rigid3d& b = d.lidar_frames[i].world_from_lidar;
    const Eigen::Vector3d step_in_a = a.Inverse() * b.translation;
    EXPECT_GT(step_in_a.x(), 0.6) << i;
    EXPECT_LT(step_in_a.norm(), 1.6) << i;
    EXPECT_LT(std::abs(step_in_a.z()), 0.1) << i;
  }
}

TEST(KittiRawFormulas, DevkitMercatorAndTimestamps) {
  // Mercator as in the devkit's latlonToMercator: x = s * r * lon * pi / 180,
  // y = s * r * log(tan(pi * (90 + lat) / 360)), r = 6378137.
  const double lat = 49.009347760599, lon = 8.4371344308375, s = std::cos(lat * M_PI / 180);
  const Rigid3d p = OxtsToWorldFromImu(lat, lon, 114.0, 0, 0, 0, s);
  EXPECT_NEAR(p.translation.x(), s * 6378137.0 * lon * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(p.translation.y(), s * 6378137.0 * std::log(std::tan(M_PI * (90 + lat) / 360)), 1e-6);
  // R = Rz(yaw) Ry(pitch) Rx(roll): a yaw of 90 deg turns the IMU's x axis to the world's y.
  const Rigid3d yawed = OxtsToWorldFromImu(lat, lon, 0, 0, 0, M_PI / 2, s);
  EXPECT_LT((yawed.rotation * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  EXPECT_NEAR(ParseKittiTimestamp("1970-01-01 00:00:01.500000000", "t"), 1.5, 1e-9);
  EXPECT_THROW(ParseKittiTimestamp("2011-09-26 13:08", "t"), FormatError);
}

// Projects a scan into its image; returns the fraction of all points landing inside.
double InsideFraction(const Dataset& d, size_t frame) {
  const Scan scan = ReadScan(d.lidar_frames[frame].scan_path).points;
  const Rigid3d cam_from_lidar = d.rig.cameras[0].lidar_from_cam.Inverse();
  size_t inside = 0;
  for (const LidarPoint& p : scan) {
    const Eigen::Vector3d pc = cam_from_lidar * p.Position();
    inside += pc.z() > 0.5 && d.rig.cameras[0].camera.IsInside(d.rig.cameras[0].camera.ImgFromCam(pc));
  }
  return double(inside) / scan.size();
}

TEST_F(KittiRaw, LidarPointsLandInTheImage) {
  // The camera's 81 x 29 deg field of view covers about a sixth of the 360 deg, +2..-25 deg scan.
  for (size_t frame : {0u, 25u, 50u}) {
    const double f = InsideFraction(*dataset_, frame);
    EXPECT_GT(f, 0.10) << frame;
    EXPECT_LT(f, 0.25) << frame;
  }
}

// Depth discontinuities of the projected scan (object outlines seen by the LiDAR) must fall on image
// gradients; with the true extrinsic they do better than with one rotated by 2 degrees.
double EdgeScore(const Dataset& d, size_t frame, const Rigid3d& lidar_from_cam, const std::vector<float>& gradient) {
  const Camera& cam = d.rig.cameras[0].camera;
  const Scan scan = ReadScan(d.lidar_frames[frame].scan_path).points;
  const Rigid3d cam_from_lidar = lidar_from_cam.Inverse();
  double sum = 0;
  size_t n = 0;
  for (size_t i = 1; i < scan.size(); ++i) {
    const double r0 = scan[i - 1].Position().norm(), r1 = scan[i].Position().norm();
    if (std::abs(r0 - r1) < 0.5 || std::min(r0, r1) > 40) continue;
    const LidarPoint& near = r0 < r1 ? scan[i - 1] : scan[i];
    const Eigen::Vector3d pc = cam_from_lidar * near.Position();
    if (pc.z() < 1) continue;
    const Eigen::Vector2d px = cam.ImgFromCam(pc);
    if (!cam.IsInside(px)) continue;
    sum += gradient[size_t(px.y()) * cam.width + size_t(px.x())];
    ++n;
  }
  return n > 0 ? sum / n : 0;
}

std::vector<float> GradientMagnitude(const ImageRgb8& image) {
  const int w = image.width, h = image.height;
  std::vector<float> grey(size_t(w) * h), blurred(grey.size()), g(grey.size(), 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = image.At(x, y);
      grey[size_t(y) * w + x] = Luminance(Eigen::Vector3f(p[0], p[1], p[2]));
    }
  // A 5x5 box blur widens edges to the few-pixel tolerance of a good calibration.
  for (int y = 2; y < h - 2; ++y)
    for (int x = 2; x < w - 2; ++x) {
      float s = 0;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) s += grey[size_t(y + dy) * w + x + dx];
      blurred[size_t(y) * w + x] = s / 25;
    }
  for (int y = 3; y < h - 3; ++y)
    for (int x = 3; x < w - 3; ++x) {
      const float gx = blurred[size_t(y) * w + x + 1] - blurred[size_t(y) * w + x - 1];
      const float gy = blurred[size_t(y + 1) * w + x] - blurred[size_t(y - 1) * w + x];
      g[size_t(y) * w + x] = std::sqrt(gx * gx + gy * gy);
    }
  return g;
}

TEST_F(KittiRaw, DepthEdgesAlignWithImageEdgesBetterThanUnderARotatedExtrinsic) {
  const Dataset& d = *dataset_;
  const double angle = 2.0 * M_PI / 180.0;
  const Rigid3d yaw(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  const Rigid3d pitch(Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX())), Eigen::Vector3d::Zero());
  double truth = 0, yawed = 0, pitched = 0;
  for (size_t frame = 0; frame < 51; frame += 10) {
    const std::vector<float> gradient = GradientMagnitude(ReadImageRgb8(d.camera_frames[frame].image_path));
    truth += EdgeScore(d, frame, d.rig.cameras[0].lidar_from_cam, gradient);
    yawed += EdgeScore(d, frame, d.rig.cameras[0].lidar_from_cam * yaw, gradient);
    pitched += EdgeScore(d, frame, d.rig.cameras[0].lidar_from_cam * pitch, gradient);
  }
  EXPECT_GT(truth, 1.1 * yawed) << truth << " vs " << yawed;
  EXPECT_GT(truth, 1.1 * pitched) << truth << " vs " << pitched;
}

}  // namespace
}  // namespace lvba
