// KITTI odometry layout built from a simulated recording, so every transform is known: cam2 is the
// simulated camera, cam0 sits 0.54 m to its left (as on KITTI) and poses/NN.txt holds world_from_cam0.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "dataset/dataset_loader.h"
#include "geometry/timed_pose.h"
#include "simulator/simulator.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;

std::string Row3x4(const Rigid3d& t) {
  const Eigen::Matrix<double, 3, 4> m = t.ToMatrix3x4d();
  std::string out;
  char buffer[40];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buffer, sizeof(buffer), "%s%.17g", out.empty() ? "" : " ", m(r, c));
      out += buffer;
    }
  return out;
}

TEST(KittiOdometry, LoadsSequenceWithGroundTruthAndInitialPoses) {
  testing::TempDir dir;
  SimulatorOptions o;
  o.frames = 5;
  o.width = 160;
  o.height = 120;
  o.lidar = "spinning32";
  Simulate(o, dir / "sim");
  DatasetLoadOptions all;
  all.select_keyframes = false;
  const Dataset sim = LoadDataset(dir / "sim", all);

  const std::string seq = dir / "odometry/sequences/07";
  fs::create_directories(seq + "/image_2");
  fs::create_directories(seq + "/velodyne");
  fs::create_directories(dir / "odometry/poses");
  const Camera& cam = sim.rig.cameras[0].camera;
  const Eigen::Vector3d b(0.54, 0.0, 0.0);  // cam2 = cam0 + b
  const Rigid3d cam2_from_velo = sim.rig.cameras[0].lidar_from_cam.Inverse();
  const Rigid3d cam0_from_velo = Rigid3d(Eigen::Quaterniond::Identity(), -b) * cam2_from_velo;
  {
    std::ofstream calib(seq + "/calib.txt");
    const double fx = cam.params[0], fy = cam.params[1], cx = cam.params[2], cy = cam.params[3];
    calib << "P0: " << fx << " 0 " << cx << " 0 0 " << fy << " " << cy << " 0 0 0 1 0\n";
    calib << "P1: " << fx << " 0 " << cx << " 0 0 " << fy << " " << cy << " 0 0 0 1 0\n";
    calib.precision(17);
    calib << "P2: " << fx << " 0 " << cx << " " << fx * b.x() << " 0 " << fy << " " << cy << " 0 0 0 1 0\n";
    calib << "P3: " << fx << " 0 " << cx << " 0 0 " << fy << " " << cy << " 0 0 0 1 0\n";
    calib << "Tr: " << Row3x4(cam0_from_velo) << "\n";
  }
  std::ofstream times(seq + "/times.txt"), poses(dir / "odometry/poses/07.txt");
  times.precision(17);
  for (size_t i = 0; i < sim.lidar_frames.size(); ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06zu", i);
    fs::create_symlink(sim.camera_frames[i].image_path, seq + "/image_2/" + name + ".png");
    fs::create_symlink(sim.lidar_frames[i].scan_path, seq + "/velodyne/" + name + ".bin");
    times << sim.lidar_frames[i].timestamp << "\n";
    poses << Row3x4(sim.ground_truth->world_from_lidar[i] * cam0_from_velo.Inverse()) << "\n";
  }
  times.close();
  poses.close();

  EXPECT_EQ(DetectDatasetFormat(seq), "kitti_odometry");
  const Dataset d = LoadDataset(seq, all);
  EXPECT_EQ(d.format, "kitti_odometry");
  ASSERT_EQ(d.lidar_frames.size(), 5u);
  EXPECT_EQ(d.rig.cameras[0].camera.width, 160u);
  EXPECT_EQ(d.rig.cameras[0].camera.height, 120u);
  EXPECT_LT((d.rig.cameras[0].lidar_from_cam.ToMatrix4d() - sim.rig.cameras[0].lidar_from_cam.ToMatrix4d()).norm(), 1e-9);
  ASSERT_TRUE(d.ground_truth.has_value());
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_LT(TranslationDifference(d.lidar_frames[i].world_from_lidar, sim.ground_truth->world_from_lidar[i]), 1e-9);
    // The camera of a KITTI odometry frame is the LiDAR pose times the extrinsic.
    const Rigid3d expected = sim.ground_truth->world_from_lidar[i] * sim.rig.cameras[0].lidar_from_cam;
    EXPECT_LT(TranslationDifference(d.camera_frames[i].world_from_cam, expected), 1e-9);
  }

  // --initial-poses replaces the initial estimate; ground truth stays.
  std::vector<TimedPose> initial;
  for (const LidarFrame& f : sim.lidar_frames) {
    const Rigid3d& truth = sim.ground_truth->world_from_lidar[initial.size()];
    initial.push_back({f.timestamp, Rigid3d(truth.rotation, truth.translation + Eigen::Vector3d(0.3, 0, 0))});
  }
  WriteTumFile(dir / "initial.txt", initial);
  DatasetLoadOptions with_initial = all;
  with_initial.initial_poses = dir / "initial.txt";
  const Dataset di = LoadDataset(seq, with_initial);
  EXPECT_NEAR(TranslationDifference(di.lidar_frames[2].world_from_lidar, di.ground_truth->world_from_lidar[2]), 0.3, 1e-9);

  initial.pop_back();
  WriteTumFile(dir / "initial.txt", initial);
  EXPECT_THROW(LoadDataset(seq, with_initial), FormatError);
  std::ofstream(seq + "/times.txt", std::ios::app) << "99\n";
  EXPECT_THROW(LoadDataset(seq, all), FormatError);
}

}  // namespace
}  // namespace lvba
