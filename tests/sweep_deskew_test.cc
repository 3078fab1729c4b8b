// Motion compensation of a spinning sweep: a sensor driving at 10 m/s past a wall measures it
// smeared along the road; with the sweep's motion applied, the points land where the wall is.
// The same on the real KITTI raw sample is in kitti_lidar_ba_test.cc (label data: --quick runs
// without the drive).

#include <gtest/gtest.h>

#include "lidar/sweep_deskew.h"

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

}  // namespace
}  // namespace lvba
