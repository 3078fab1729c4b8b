// Motion compensation of a spinning sweep: a sensor driving at 10 m/s past a wall measures it
// smeared along the road; with the sweep's motion applied, the points land where the wall is.
// On the real KITTI raw sample the compensated map is thinner than the raw one, which also pins
// down the head's turning direction and the timing convention.

#include <gtest/gtest.h>

#include <filesystem>

#include "dataset/dataset_loader.h"
#include "lidar/sweep_deskew.h"
#include "pipeline/lidar_stage.h"
#include "support/data_dir.h"

namespace lvba {
namespace {

TEST(SweepDeskew, FractionFollowsAClockwiseHeadFromTheBack) {
  EXPECT_NEAR(SweepFraction(Eigen::Vector3d(-1, 1e-9, 0), true), 0.0, 1e-6);   // starts facing back
  EXPECT_NEAR(SweepFraction(Eigen::Vector3d(0, 1, 0), true), 0.25, 1e-9);      // then left
  EXPECT_NEAR(SweepFraction(Eigen::Vector3d(1, 0, 0), true), 0.5, 1e-9);       // forward at mid-sweep
  EXPECT_NEAR(SweepFraction(Eigen::Vector3d(0, -1, 0), true), 0.75, 1e-9);     // then right
  EXPECT_NEAR(SweepFraction(Eigen::Vector3d(0, 1, 0), false), 0.75, 1e-9);     // the other way round
}

TEST(SweepDeskew, PutsAWallSeenWhileDrivingBackInPlace) {
  const double speed = 10.0, period = 0.1;
  Scan raw, truth;
  for (int k = 1; k < 1000; ++k) {
    const double f = k / 1000.0;                 // clockwise from the back: azimuth pi - 2 pi f
    const double azimuth = M_PI - 2 * M_PI * f;
    const Eigen::Vector3d direction(std::cos(azimuth), std::sin(azimuth), -0.05);
    if (std::abs(direction.y()) < 0.2) continue;  // the walls at y = +-5 only
    const double t = (f - 0.5) * period;          // reference time: mid-sweep
    const Eigen::Vector3d sensor(speed * t, 0, 0);
    const double wall_y = direction.y() > 0 ? 5.0 : -5.0;
    const Eigen::Vector3d hit = sensor + direction * ((wall_y - sensor.y()) / direction.y());
    const Eigen::Vector3d measured = hit - sensor;  // the sensor does not rotate here
    raw.push_back({float(measured.x()), float(measured.y()), float(measured.z()), 1});
    truth.push_back({float(hit.x()), float(hit.y()), float(hit.z()), 1});
  }
  SweepMotion motion;
  motion.ref_from_start = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-speed * period / 2, 0, 0));
  motion.ref_from_end = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(speed * period / 2, 0, 0));
  const Scan fixed = DeskewSweep(raw, motion);
  ASSERT_EQ(fixed.size(), raw.size());
  double worst_raw = 0, worst_fixed = 0;
  for (size_t i = 0; i < raw.size(); ++i) {
    worst_raw = std::max(worst_raw, (raw[i].Position() - truth[i].Position()).norm());
    worst_fixed = std::max(worst_fixed, (fixed[i].Position() - truth[i].Position()).norm());
  }
  EXPECT_GT(worst_raw, 0.4);     // half a sweep at 10 m/s
  EXPECT_LT(worst_fixed, 0.002);  // azimuth bins of 0.1 deg
}

TEST(SweepDeskew, KittiMapIsThinnerWithMotionCompensation) {
  ASSERT_TRUE(std::filesystem::is_directory(testing::KittiRawDrive())) << "set LVBA_DATA_DIR";
  DatasetLoadOptions load;
  load.select_keyframes = false;
  load.validate_images = false;
  load.last_frame = 15;
  Dataset d = LoadDataset(testing::KittiRawDrive(), load);
  ASSERT_TRUE(d.lidar_frames[0].sweep.has_value());
  // After LiDAR BA the scans agree as well as their own shape allows: what is left is each scan's
  // smear (plus range noise), which compensation removes and compensation the wrong way round
  // (head turning counter-clockwise) makes worse.
  const LidarStageOptions o;
  const double compensated = RunLidarStage(d, o).ba.final_thickness;
  Dataset wrong_way = d;
  for (LidarFrame& f : wrong_way.lidar_frames) f.sweep->clockwise = false;
  const double wrong = RunLidarStage(wrong_way, o).ba.final_thickness;
  for (LidarFrame& f : d.lidar_frames) f.sweep.reset();
  const double raw = RunLidarStage(d, o).ba.final_thickness;
  std::printf("plane thickness after LiDAR BA: compensated %.5f, raw %.5f, wrong way %.5f m\n", compensated, raw, wrong);
  EXPECT_LT(compensated, raw);
  EXPECT_LT(raw, wrong);
}

}  // namespace
}  // namespace lvba
