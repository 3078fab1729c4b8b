// The shared KITTI raw drive written as a bag the way a user's recording would be (Velodyne
// PointCloud2 with per-point `time` from the sweep stamps, raw rgb8 images, OXTS as
// nav_msgs/Odometry of the IMU with `pose_frame: imu`): `--format rosbag` must give the kitti_raw
// loader's cameras and, through the whole run, its result.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "dataset/dataset_loader.h"
#include "geometry/timed_pose.h"
#include "lidar/scan_io.h"
#include "dataset/frame_scan.h"
#include "support/data_dir.h"
#include "support/run_command.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

TEST(KittiRosbag, GivesTheKittiRawLoadersCamerasScansAndResult) {
  ASSERT_TRUE(fs::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  testing::TempDir dir;
  const std::string bag = dir / "drive_0009.bag";
  const auto written = testing::RunCommand(std::string(LVBA_WRITE_TEST_BAG) + " --dataset " + testing::KittiRawDrive() +
                                           " --frames 0:12 --out " + bag + " --time velodyne --pose-frame imu --image rgb8");
  ASSERT_EQ(written.exit_code, 0) << written.output;

  DatasetLoadOptions load;
  load.select_keyframes = false;
  ParseFrameRange("0:12", &load);
  const Dataset kitti = LoadDataset(testing::KittiRawDrive(), load);
  DatasetLoadOptions bag_load;
  bag_load.select_keyframes = false;
  bag_load.rosbag.rig_path = bag + ".rig.yaml";
  const Dataset from_bag = LoadDataset(bag, bag_load);
  ASSERT_EQ(from_bag.camera_frames.size(), kitti.camera_frames.size());
  for (size_t i = 0; i < kitti.camera_frames.size(); ++i) {
    const Rigid3d& a = kitti.camera_frames[i].world_from_cam;
    const Rigid3d& b = from_bag.camera_frames[i].world_from_cam;
    EXPECT_LT(TranslationDifference(a, b), 0.02) << i;
    EXPECT_LT(RotationDifferenceDeg(a.rotation, b.rotation), 0.05) << i;
  }
  // Motion compensation along the pose track agrees with the loader's sweep model (measured: a few mm).
  ASSERT_EQ(from_bag.lidar_frames.size(), kitti.lidar_frames.size());
  const Scan a = ReadFrameScan(kitti.lidar_frames[5]).points, b = ReadScan(from_bag.lidar_frames[5].scan_path).points;
  ASSERT_EQ(a.size(), b.size());
  std::vector<double> d;
  for (size_t k = 0; k < a.size(); k += 11) d.push_back((a[k].Position() - b[k].Position()).norm());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  EXPECT_LT(d[d.size() / 2], 0.01);

  // Through the stages from both. After the LiDAR BA (and eq. 1) the cameras agree to millimetres
  // (measured 1.5 mm, 0.007 deg); the final PSNR within 0.3 dB (measured 0.02). The final cameras
  // agree to 2.4 cm only: the visual BA turns those millimetres into centimetres along the road on
  // 12 frames, its weakly observed direction (docs/method.md); the map alignment after it makes
  // that 3.8 cm / 0.059 deg (frames 0, 10), so they are held to 5 cm / 0.08 deg here.
  const std::string lvba = LVBA_BINARY;
  const std::string kitti_run = lvba + " run --dataset " + testing::KittiRawDrive() + " --frames 0:12";
  const std::string bag_run = lvba + " run --dataset " + bag + " --rig " + bag + ".rig.yaml";
  const std::string settings = " --no-keyframes --no-trainer-outputs --quiet";
  const auto expect_same_cameras = [&](const std::string& a, const std::string& b, double metres, double degrees) {
    const std::vector<TimedPose> pa = ReadTumFile(dir / a + "/poses/camera_poses.txt");
    const std::vector<TimedPose> pb = ReadTumFile(dir / b + "/poses/camera_poses.txt");
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) {
      EXPECT_NEAR(pa[i].timestamp, pb[i].timestamp, 1e-6);
      EXPECT_LT(TranslationDifference(pa[i].world_from_sensor, pb[i].world_from_sensor), metres) << a << " " << i;
      EXPECT_LT(RotationDifferenceDeg(pa[i].world_from_sensor.rotation, pb[i].world_from_sensor.rotation), degrees) << a << " " << i;
    }
  };
  for (const auto& [name, run] : {std::pair{"kitti", kitti_run}, std::pair{"bag", bag_run}}) {
    const auto full = testing::RunCommand(run + settings + " --out " + dir / name);
    ASSERT_EQ(full.exit_code, 0) << full.output;
    const auto lidar = testing::RunCommand(run + settings + " --skip-visual-ba --no-eval --out " + dir / name + "_lidar_ba");
    ASSERT_EQ(lidar.exit_code, 0) << lidar.output;
  }
  expect_same_cameras("kitti_lidar_ba", "bag_lidar_ba", 0.005, 0.02);
  expect_same_cameras("kitti", "bag", 0.05, 0.08);
  const auto psnr = [&](const std::string& name) {
    std::ifstream f(dir / name + "/report.json");
    return nlohmann::json::parse(f)["metrics"]["final"]["psnr"].get<double>();
  };
  EXPECT_NEAR(psnr("bag"), psnr("kitti"), 0.3);
}

}  // namespace
}  // namespace lvba
