#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "dataset/dataset_loader.h"
#include "image/image_io.h"
#include "lidar/scan_io.h"
#include "simulator/simulator.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

std::string ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

SimulatorOptions SmallOptions() {
  SimulatorOptions o;
  o.frames = 6;
  o.width = 320;
  o.height = 240;
  o.lidar = "spinning32";
  return o;
}

TEST(Simulator, SameSeedSameFilesOtherSeedOtherImages) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.frames = 3;
  Simulate(o, dir / "a");
  Simulate(o, dir / "b");
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "a")) {
    if (!entry.is_regular_file()) continue;
    const std::string relative = fs::relative(entry.path(), dir / "a").string();
    EXPECT_EQ(ReadBytes(entry.path().string()), ReadBytes(dir / "b/" + relative)) << relative;
    ++files;
  }
  EXPECT_GE(files, 3u * 2 + 6);  // scans, images, rig, poses, lists, ground truth
  o.seed = 2;
  Simulate(o, dir / "c");
  EXPECT_NE(ReadBytes(dir / "a/camera/images/000001.png"), ReadBytes(dir / "c/camera/images/000001.png"));
}

TEST(Simulator, WritesTheFolderFormatWithGroundTruth) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.exposure_min = 0.6;
  o.exposure_max = 1.4;
  const Dataset d = testing::SimulateAndLoadAllFrames(o, dir / "sim");
  EXPECT_EQ(d.format, "folder");
  EXPECT_EQ(d.camera_frames.size(), 6u);
  EXPECT_EQ(d.lidar_frames.size(), 6u);
  ASSERT_TRUE(d.ground_truth.has_value());
  EXPECT_EQ(d.ground_truth->world_from_cam.size(), 6u);
  EXPECT_EQ(d.ground_truth->exposures.size(), 6u);
  for (const auto& [name, eps] : d.ground_truth->exposures) {
    EXPECT_GE(eps, 0.6);
    EXPECT_LE(eps, 1.4);
  }
  const ScanReadResult scan = ReadScan(d.lidar_frames[0].scan_path);
  EXPECT_GT(scan.points.size(), 20000u);  // 32 x 1800 beams, most hit something in a street
  EXPECT_EQ(scan.num_non_finite_dropped, 0u);
}

TEST(Simulator, RejectsBadOptionsAndKeepsEarlierOutput) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.frames = 2;
  Simulate(o, dir / "sim");
  const std::string before = ReadBytes(dir / "sim/lidar/poses.txt");
  o.trajectory = "zigzag";
  EXPECT_THROW(Simulate(o, dir / "sim"), OptionError);
  o = SmallOptions();
  o.exposure_min = 2, o.exposure_max = 1;
  EXPECT_THROW(Simulate(o, dir / "sim"), OptionError);
  EXPECT_EQ(ReadBytes(dir / "sim/lidar/poses.txt"), before);
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

// With ground-truth poses, the image at a LiDAR point's projection shows that point's surface: the
// image luminance divided by the exposure follows the LiDAR intensity (the albedo the beam hit).
// Under a perturbed camera pose the correspondence breaks.
struct Consistency {
  double correlation = 0;
  double exposure_ratio = 0;  // mean(image luminance) / mean(intensity)
  size_t samples = 0;
};

Consistency MeasureConsistency(const Dataset& d, size_t frame, const Rigid3d& world_from_cam) {
  const GroundTruth& gt = *d.ground_truth;
  const ImageRgb8 image = ReadImageRgb8(d.camera_frames[frame].image_path);
  const Scan scan = ReadScan(d.lidar_frames[frame].scan_path).points;
  const Rigid3d cam_from_lidar = world_from_cam.Inverse() * gt.world_from_lidar[frame];
  std::vector<double> a, b;
  for (size_t i = 0; i < scan.size(); i += 3) {
    const Eigen::Vector3d p_cam = cam_from_lidar * scan[i].Position();
    if (p_cam.z() < 1.0 || p_cam.norm() > 25) continue;
    Eigen::Vector3f rgb;
    if (!SampleBilinear(image, d.rig.cameras[0].camera.ImgFromCam(p_cam).x(), d.rig.cameras[0].camera.ImgFromCam(p_cam).y(), &rgb)) continue;
    a.push_back(Luminance(rgb));
    b.push_back(scan[i].intensity);
  }
  Consistency c;
  c.samples = a.size();
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= a.size(), mb /= b.size();
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb), saa += (a[i] - ma) * (a[i] - ma), sbb += (b[i] - mb) * (b[i] - mb);
  }
  c.correlation = sab / std::sqrt(saa * sbb);
  c.exposure_ratio = ma / mb;
  return c;
}

TEST(Simulator, ImagesAreConsistentWithScansUnderGroundTruthOnly) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.exposure_min = 0.6;
  o.exposure_max = 1.4;
  const Dataset d = testing::SimulateAndLoadAllFrames(o, dir / "sim");
  const GroundTruth& gt = *d.ground_truth;
  for (size_t frame : {0u, 3u, 5u}) {
    const Consistency truth = MeasureConsistency(d, frame, gt.world_from_cam[frame]);
    ASSERT_GT(truth.samples, 2000u);
    // Measured 0.74-0.77: a pixel averages several 1 cm texels, the LiDAR samples one point.
    EXPECT_GT(truth.correlation, 0.65) << "frame " << frame;
    // The image is exposure times radiance: the ratio recovers the frame's exposure.
    const double eps = gt.exposures.at(d.camera_frames[frame].name);
    EXPECT_NEAR(truth.exposure_ratio / eps, 1.0, 0.05) << "frame " << frame;
    const Rigid3d perturbation(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized())),
                               Eigen::Vector3d(0.03, -0.02, 0.0));
    const Consistency wrong = MeasureConsistency(d, frame, gt.world_from_cam[frame] * perturbation);
    EXPECT_LT(wrong.correlation, truth.correlation - 0.15) << "frame " << frame;  // measured ~0.53
  }
}

TEST(Simulator, InitialPosesCarryTheRequestedErrors) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.frames = 10;
  o.pose_noise_m = 0.1, o.pose_noise_deg = 1.0;
  o.lidar_drift_m = 0, o.lidar_drift_deg = 0;
  Simulate(o, dir / "noisy");
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  const Dataset d = LoadDataset(dir / "noisy", load);
  double t_sum = 0, r_sum = 0;
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    t_sum += TranslationDifference(d.camera_frames[i].world_from_cam, d.ground_truth->world_from_cam[i]);
    r_sum += RotationDifferenceDeg(d.camera_frames[i].world_from_cam.rotation, d.ground_truth->world_from_cam[i].rotation);
    // Without drift the LiDAR poses are exact.
    EXPECT_LT(TranslationDifference(d.lidar_frames[i].world_from_lidar, d.ground_truth->world_from_lidar[i]), 1e-12);
  }
  EXPECT_NEAR(t_sum / 10, 0.1, 0.05);
  EXPECT_NEAR(r_sum / 10, 1.0, 0.5);

  o.pose_noise_m = 0, o.pose_noise_deg = 0;
  o.lidar_drift_m = 0.02, o.lidar_drift_deg = 0.2;
  Simulate(o, dir / "drift");
  const Dataset drift = LoadDataset(dir / "drift", load);
  // A random walk: the error grows along the sequence, and camera and LiDAR share it.
  const double first = TranslationDifference(drift.lidar_frames[1].world_from_lidar, drift.ground_truth->world_from_lidar[1]);
  const double last = TranslationDifference(drift.lidar_frames[9].world_from_lidar, drift.ground_truth->world_from_lidar[9]);
  EXPECT_GT(last, first);
  const Rigid3d lidar_error = drift.lidar_frames[9].world_from_lidar * drift.ground_truth->world_from_lidar[9].Inverse();
  const Rigid3d cam_error = drift.camera_frames[9].world_from_cam * drift.ground_truth->world_from_cam[9].Inverse();
  EXPECT_LT(RotationDifferenceDeg(lidar_error.rotation, cam_error.rotation), 1e-6);

  o.lidar_drift_m = 0, o.lidar_drift_deg = 0;
  o.extrinsic_error_m = 0.05, o.extrinsic_error_deg = 2.0;
  Simulate(o, dir / "extrinsic");
  const Dataset ext = LoadDataset(dir / "extrinsic", load);
  for (size_t i = 0; i < ext.camera_frames.size(); ++i) {
    EXPECT_NEAR(RotationDifferenceDeg(ext.camera_frames[i].world_from_cam.rotation, ext.ground_truth->world_from_cam[i].rotation), 2.0, 1e-6);
  }
}

// The LiDAR drift is an odometry error per frame-to-frame step, the same everywhere along the
// drive. Composed about the world origin it grew with the distance from it (0.05 deg moved a scan
// 450 m out by 0.4 m per frame), and long drives fell apart on their input, not on the method.
TEST(Simulator, DriftPerFrameDoesNotGrowAlongTheDrive) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.frames = 400;
  o.width = 16, o.height = 16;
  o.pose_noise_m = 0, o.pose_noise_deg = 0;
  o.lidar_drift_m = 0.01, o.lidar_drift_deg = 0.05;
  const Dataset d = testing::SimulateAndLoadAllFrames(o, dir / "sim");
  const auto& gt = d.ground_truth->world_from_lidar;
  // Median error of the input's frame-to-frame motion over frames [first, first + 50).
  auto step_error = [&](size_t first) {
    std::vector<double> e;
    for (size_t j = first + 1; j < first + 50; ++j) {
      const Rigid3d input = d.lidar_frames[j - 1].world_from_lidar.Inverse() * d.lidar_frames[j].world_from_lidar;
      e.push_back(TranslationDifference(input, gt[j - 1].Inverse() * gt[j]));
    }
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
  };
  ASSERT_GT(gt.back().translation.norm(), 150.0);  // far enough out for the lever arm to show
  const double near = step_error(0), far = step_error(350);
  EXPECT_GT(near, 0.004);  // the drift is there
  EXPECT_LT(near, 0.03);
  EXPECT_LT(far, 1.5 * near) << "near the start " << near << " m, 150+ m out " << far << " m";
}

TEST(Simulator, TimeOffsetDelaysInitialCameraPosesAlongTheDrive) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.frames = 4;
  o.pose_noise_m = 0, o.pose_noise_deg = 0, o.lidar_drift_m = 0, o.lidar_drift_deg = 0;
  o.time_offset = 0.03;
  Simulate(o, dir / "late");
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  const Dataset d = LoadDataset(dir / "late", load);
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    // The street car drives at 5 m/s: 30 ms late is 15 cm ahead, mostly along the drive (+x).
    const Eigen::Vector3d ahead = d.camera_frames[i].world_from_cam.translation - d.ground_truth->world_from_cam[i].translation;
    EXPECT_NEAR(ahead.norm(), 0.15, 0.01) << i;
    EXPECT_GT(ahead.x(), 0.14) << i;
  }
}

TEST(Simulator, LoopReturnsToItsStart) {
  TempDir dir;
  SimulatorOptions o = SmallOptions();
  o.frames = 30;
  o.width = 64, o.height = 48;
  o.trajectory = "loop";
  o.lidar = "livox";
  Simulate(o, dir / "loop");
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  const Dataset d = LoadDataset(dir / "loop", load);
  const auto& gt = d.ground_truth->world_from_cam;
  double farthest = 0;
  for (const Rigid3d& p : gt) farthest = std::max(farthest, TranslationDifference(p, gt.front()));
  EXPECT_GT(farthest, 15.0);  // it goes around the block...
  double closest_late = 1e9;  // ...and comes back: a late frame sees the start again
  for (size_t i = gt.size() - 4; i < gt.size(); ++i) closest_late = std::min(closest_late, TranslationDifference(gt[i], gt.front()));
  EXPECT_LT(closest_late, 2.0);
  EXPECT_GT(ReadScan(d.lidar_frames[0].scan_path).points.size(), 10000u);  // livox: 24k beams forward
}

}  // namespace
}  // namespace lvba
