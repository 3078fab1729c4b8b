#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "geometry/rigid3.h"
#include "geometry/timed_pose.h"
#include "geometry/twist.h"
#include "geometry/voxel_key.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

Rigid3d RandomRigid(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  return Rigid3d(Eigen::Quaterniond(u(*rng), u(*rng), u(*rng), u(*rng)),
                 Eigen::Vector3d(5 * u(*rng), 5 * u(*rng), 5 * u(*rng)));
}

TEST(Rigid3d, ComposeAndInverseAgreeWithMatrices) {
  std::mt19937 rng(1);
  for (int i = 0; i < 20; ++i) {
    const Rigid3d b_from_a = RandomRigid(&rng), c_from_b = RandomRigid(&rng);
    const Eigen::Vector3d x_a(0.3, -2.0, 7.0);
    const Rigid3d c_from_a = c_from_b * b_from_a;
    EXPECT_LT((c_from_a * x_a - c_from_b * (b_from_a * x_a)).norm(), 1e-12);
    EXPECT_LT((c_from_a.ToMatrix4d() - c_from_b.ToMatrix4d() * b_from_a.ToMatrix4d()).norm(), 1e-12);
    EXPECT_LT((b_from_a.Inverse() * (b_from_a * x_a) - x_a).norm(), 1e-12);
    EXPECT_LT((b_from_a.Inverse().ToMatrix4d() - b_from_a.ToMatrix4d().inverse()).norm(), 1e-12);
  }
}

TEST(Rigid3d, FromMatrixReorthonormalisesRoundedRotation) {
  std::mt19937 rng(2);
  const Rigid3d original = RandomRigid(&rng);
  Eigen::Matrix4d m = original.ToMatrix4d();
  // 6 decimals, as in many calibration files: no longer exactly orthonormal.
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = std::round(m(r, c) * 1e6) / 1e6;
  const Rigid3d back = Rigid3d::FromMatrix4d(m);
  EXPECT_NEAR(back.rotation.norm(), 1.0, 1e-15);
  EXPECT_LT(RotationDifferenceDeg(back.rotation, original.rotation), 1e-4);
  EXPECT_LT(TranslationDifference(back, original), 1e-6);
}

TEST(Rigid3d, CameraCentreFromCamFromWorld) {
  const Eigen::Vector3d centre(1, 2, 3);
  const Eigen::Quaterniond world_from_cam_rotation(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  const Rigid3d world_from_cam(world_from_cam_rotation, centre);
  EXPECT_LT((world_from_cam.Inverse().OriginInSource() - centre).norm(), 1e-12);
}

TEST(Rigid3d, InterpolationEndpointsAndMidpoint) {
  const Rigid3d a(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0));
  const Rigid3d b(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                  Eigen::Vector3d(2, 0, 0));
  EXPECT_LT(RotationDifferenceDeg(InterpolateRigid3d(a, b, 0).rotation, a.rotation), 1e-9);
  EXPECT_LT(RotationDifferenceDeg(InterpolateRigid3d(a, b, 1).rotation, b.rotation), 1e-9);
  const Rigid3d mid = InterpolateRigid3d(a, b, 0.5);
  EXPECT_NEAR(RotationDifferenceDeg(mid.rotation, a.rotation), 45.0, 1e-9);
  EXPECT_LT((mid.translation - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
}

TEST(Twist, ExpUndoesLogAtAnyAngle) {
  std::mt19937 rng(4);
  for (int i = 0; i < 50; ++i) {
    Rigid3d t = RandomRigid(&rng);
    if (i % 10 == 0) t.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1e-8 * i, Eigen::Vector3d::UnitY()));  // near identity
    if (i % 10 == 1) t.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI - 1e-6, Eigen::Vector3d(1, 2, 3).normalized()));
    const Rigid3d back = ExpRigid3d(LogRigid3d(t));
    EXPECT_LT(RotationDifferenceDeg(back.rotation, t.rotation), 1e-9) << i;
    EXPECT_LT((back.translation - t.translation).norm(), 1e-9) << i;
    EXPECT_LE(LogRigid3d(t).tail<3>().norm(), M_PI + 1e-12);
  }
}

// A sensor on a circle of radius 9 m at 10 m/s, facing along its path (the simulator's loop):
// its velocity is constant in its own frame, so the screw between two poses 0.1 s apart passes
// through every pose in between and beyond, where slerp/lerp cuts the chord 1.4 cm inside.
TEST(Twist, ConstantVelocityTurnIsInterpolatedExactly) {
  const double radius = 9, speed = 10;
  auto world_from_sensor = [&](double t) {
    const double angle = speed * t / radius;
    return Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(angle + M_PI / 2, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(radius * std::cos(angle), radius * std::sin(angle), 1.4));
  };
  const Rigid3d a = world_from_sensor(0.3), b = world_from_sensor(0.4);
  for (double s : {-0.5, 0.0, 0.2, 0.5, 0.9, 1.0, 1.7}) {
    const Rigid3d truth = world_from_sensor(0.3 + 0.1 * s);
    const Rigid3d screw = InterpolateConstantTwist(a, b, s);
    EXPECT_LT((screw.translation - truth.translation).norm(), 1e-9) << s;
    EXPECT_LT(RotationDifferenceDeg(screw.rotation, truth.rotation), 1e-9) << s;
  }
  const double chord_error = (InterpolateRigid3d(a, b, 0.5).translation - world_from_sensor(0.35).translation).norm();
  EXPECT_GT(chord_error, 0.013);
  // InterpolatePose follows the screw.
  const std::vector<TimedPose> trajectory = {{0.3, a}, {0.4, b}};
  EXPECT_LT((InterpolatePose(trajectory, 0.32).translation - world_from_sensor(0.32).translation).norm(), 1e-9);
  // On a straight path the screw is the straight segment.
  const Rigid3d c(a.rotation, a.translation + a.rotation * Eigen::Vector3d(0, 0, 1));
  EXPECT_LT((InterpolateConstantTwist(a, c, 0.25).translation - InterpolateRigid3d(a, c, 0.25).translation).norm(), 1e-12);
}

// A scan of random bytes holds coordinates near 1e38 (and NaN): their voxel index is clamped
// instead of an undefined float-to-int64 cast, and their hash is defined (under UBSan the fault
// matrix ended on the signed overflow). Ordinary coordinates keep their keys and hashes.
TEST(VoxelKey, HugeAndNonFiniteCoordinatesAreClampedAndHashed) {
  const VoxelKey huge = VoxelKeyOf(Eigen::Vector3d(1e38, -1e38, std::nan("")), 0.05);
  EXPECT_EQ(huge.x, int64_t(1) << 62);
  EXPECT_EQ(huge.y, -(int64_t(1) << 62));
  EXPECT_EQ(huge.z, -(int64_t(1) << 62));
  EXPECT_NE(VoxelKeyHash()(huge), VoxelKeyHash()(VoxelKey{}));
  const VoxelKey near = VoxelKeyOf(Eigen::Vector3d(1.26, -0.01, 0), 0.05);
  EXPECT_EQ(near.x, 25);
  EXPECT_EQ(near.y, -1);
  EXPECT_EQ(near.z, 0);
  // The signed formula's value where it did not overflow.
  EXPECT_EQ(VoxelKeyHash()(near), static_cast<size_t>(25LL * 73856093LL ^ -1LL * 19349663LL ^ 0LL * 83492791LL));
}

TEST(TimedPose, TumLineRoundTripIsExact) {
  std::mt19937 rng(3);
  for (int i = 0; i < 50; ++i) {
    TimedPose pose{1317384506.123456789 + i * 0.1, RandomRigid(&rng)};
    const TimedPose back = ParseTumLine(FormatTumLine(pose), "test");
    EXPECT_EQ(back.timestamp, pose.timestamp);
    EXPECT_EQ(back.world_from_sensor.translation, pose.world_from_sensor.translation);
    EXPECT_LT(RotationDifferenceDeg(back.world_from_sensor.rotation, pose.world_from_sensor.rotation), 1e-12);
  }
}

TEST(TimedPose, TumLineIsQuaternionWLast) {
  const TimedPose pose = ParseTumLine("5 1 2 3 0 0 0.7071067811865476 0.7071067811865476", "x");
  EXPECT_NEAR(pose.world_from_sensor.rotation.w(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(pose.world_from_sensor.rotation.z(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(pose.world_from_sensor.translation, Eigen::Vector3d(1, 2, 3));
}

TEST(TimedPose, BadTumFileNamesFileAndLine) {
  testing::TempDir dir;
  const std::string path = dir / "poses.txt";
  std::ofstream(path) << "# comment\n0 0 0 0 0 0 0 1\n\n1 0 0 0 0 0 nan 1\n";
  try {
    ReadTumFile(path);
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("qz"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "0 0 0 0 0 0 1\n";
  EXPECT_THROW(ReadTumFile(path), FormatError);
  std::ofstream(path) << "0 0 0 0 0 0 0 0\n";
  EXPECT_THROW(ReadTumFile(path), FormatError);
  EXPECT_THROW(ReadTumFile(dir / "missing.txt"), IoError);
}

TEST(TimedPose, FileRoundTrip) {
  testing::TempDir dir;
  std::mt19937 rng(4);
  std::vector<TimedPose> poses;
  for (int i = 0; i < 10; ++i) poses.push_back({0.1 * i, RandomRigid(&rng)});
  WriteTumFile(dir / "p.txt", poses);
  const std::vector<TimedPose> back = ReadTumFile(dir / "p.txt");
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].world_from_sensor.translation, poses[i].world_from_sensor.translation);
  }
}

TEST(TimedPose, NearestAndInterpolatedPose) {
  std::vector<TimedPose> poses;
  for (int i = 0; i < 5; ++i) {
    poses.push_back({1.0 * i, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, 0))});
  }
  EXPECT_EQ(NearestPoseIndex(poses, -3.0), 0u);
  EXPECT_EQ(NearestPoseIndex(poses, 1.4), 1u);
  EXPECT_EQ(NearestPoseIndex(poses, 1.6), 2u);
  EXPECT_EQ(NearestPoseIndex(poses, 99.0), 4u);
  EXPECT_NEAR(InterpolatePose(poses, 2.25).translation.x(), 2.25, 1e-12);
  // Just outside the ends the end segment's motion continues (a camera frame after the last LiDAR
  // frame); farther out it is held one segment beyond the end.
  EXPECT_NEAR(InterpolatePose(poses, -0.5).translation.x(), -0.5, 1e-12);
  EXPECT_NEAR(InterpolatePose(poses, 4.2).translation.x(), 4.2, 1e-12);
  EXPECT_NEAR(InterpolatePose(poses, -3.0).translation.x(), -1.0, 1e-12);
  EXPECT_NEAR(InterpolatePose(poses, 7.0).translation.x(), 5.0, 1e-12);
  const std::vector<TimedPose> one(poses.begin(), poses.begin() + 1);
  EXPECT_NEAR(InterpolatePose(one, 3.0).translation.x(), 0.0, 1e-12);
}

}  // namespace
}  // namespace lvba
