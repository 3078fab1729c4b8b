// Visual BA against rig errors a front-end hands over (LiDAR poses and plane points at ground
// truth, so only the camera side is wrong): initial camera poses made with a 2 deg / 5 cm wrong
// lidar_from_cam and taken 30 ms late on the trajectory, and a rig file whose extrinsic rotation
// is 2 deg off too (its translation is right: the visual BA holds the extrinsic translation by
// default, docs/method.md, Visual BA). On this straight drive the common roll about the travel direction
// is the weak direction the pose prior guards: it must not creep.

#include <gtest/gtest.h>

#include <algorithm>

#include "evaluation/pose_metrics.h"
#include "geometry/timed_pose.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "simulator/simulator.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"

namespace lvba {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(VisualRigError, ExtrinsicErrorAndTimeOffsetAreAbsorbedAndRollDoesNotCreep) {
  testing::TempDir dir;
  SimulatorOptions o = testing::SmallStreet(3, 0.02, 0.2);
  o.extrinsic_error_m = 0.05, o.extrinsic_error_deg = 2.0;
  o.time_offset = 0.03;
  Dataset d = testing::SimulateAndLoadAllFrames(o, dir / "sim");
  const std::vector<Rigid3d>& gt = d.ground_truth->world_from_cam;
  std::vector<TimedPose> lidar_truth;
  for (size_t j = 0; j < d.lidar_frames.size(); ++j) lidar_truth.push_back({d.lidar_frames[j].timestamp, d.ground_truth->world_from_lidar[j]});
  const Rigid3d true_lidar_from_cam = InterpolatePose(lidar_truth, d.camera_frames[0].timestamp).Inverse() * gt[0];
  ASSERT_GT(RotationDifferenceDeg(d.rig.cameras[0].lidar_from_cam.rotation, true_lidar_from_cam.rotation), 1.0);
  ASSERT_GT(TranslationDifference(d.rig.cameras[0].lidar_from_cam, true_lidar_from_cam), 0.02);
  d.rig.cameras[0].lidar_from_cam.translation = true_lidar_from_cam.translation;
  LidarStageOptions lo;
  lo.skip_ba = true;
  const LidarStageResult lidar = RunLidarStage(d, lo);
  const VisualStageResult r = RunVisualStage(d, lidar, VisualBAOptions());
  EXPECT_TRUE(r.ba.flagged_frames.empty());
  std::vector<double> t_in, r_in, t_out, r_out, roll;
  for (size_t i = 0; i < gt.size(); ++i) {
    t_in.push_back(TranslationDifference(lidar.world_from_cam[i], gt[i]));
    r_in.push_back(RotationDifferenceDeg(lidar.world_from_cam[i].rotation, gt[i].rotation));
    t_out.push_back(TranslationDifference(r.world_from_cam[i], gt[i]));
    r_out.push_back(RotationDifferenceDeg(r.world_from_cam[i].rotation, gt[i].rotation));
    // Roll: the error rotation's component about the camera's optical axis, which on this drive
    // is the travel direction.
    const Eigen::AngleAxisd error(gt[i].rotation.conjugate() * r.world_from_cam[i].rotation);
    roll.push_back(std::abs(error.angle() * error.axis().z()) * 180 / M_PI);
  }
  // The start is far off: the 30 ms lag alone is 15 cm along the road.
  EXPECT_GT(Median(t_in), 0.1);
  EXPECT_GT(Median(r_in), 1.0);
  // The bounds (1 cm / 0.1 deg); measured 0.22 cm / 0.03 deg, relative poses 1.8 mm, D
  // rotation 2.01 deg of the 2 (seeds 4 and 5 of the same setting: 0.31 / 0.27 cm, 0.07 / 0.10 deg).
  EXPECT_LT(Median(t_out), 0.01);
  EXPECT_LT(Median(r_out), 0.1);
  EXPECT_LT(ComputePoseErrors(r.world_from_cam, gt).translation_aligned.median, 0.01);
  EXPECT_LT(Median(roll), 0.05);
  // The shared prior correction found most of the extrinsic's rotation error.
  const Rigid3d true_correction = true_lidar_from_cam.Inverse() * d.rig.cameras[0].lidar_from_cam;
  EXPECT_LT(RotationDifferenceDeg(r.ba.prior_correction.rotation, true_correction.rotation), 0.5);
  // 2 deg is far outside what per-frame noise makes: D is significant and kept (chi-square 1544).
  ASSERT_TRUE(r.ba.correction_evidence.has_value());
  const CorrectionEvidence& found = *r.ba.correction_evidence;
  EXPECT_GT(found.chi2, 100.0);
  EXPECT_FALSE(found.held());
  const double angle = RotationDifferenceDeg(found.estimated.rotation, Eigen::Quaterniond::Identity());
  EXPECT_NEAR(found.kept, 1 - VisualBAOptions().extrinsic_min_chi2 / found.chi2, 1e-12);
  EXPECT_NEAR(RotationDifferenceDeg(r.ba.prior_correction.rotation, Eigen::Quaterniond::Identity()), found.kept * angle,
              1e-6);

  // The kept fraction is continuous in the evidence: at a threshold of half the chi-square the
  // same solve keeps half of D, and every camera turns back by the other half, no more.
  VisualBAOptions half;
  half.extrinsic_min_chi2 = found.chi2 / 2;
  const VisualStageResult h = RunVisualStage(d, lidar, half);
  ASSERT_TRUE(h.ba.correction_evidence.has_value());
  EXPECT_NEAR(RotationDifferenceDeg(h.ba.correction_evidence->estimated.rotation, found.estimated.rotation), 0, 1e-9);
  EXPECT_NEAR(h.ba.correction_evidence->kept, 0.5, 1e-9);
  EXPECT_FALSE(h.ba.correction_evidence->held());
  EXPECT_NEAR(RotationDifferenceDeg(h.ba.prior_correction.rotation, Eigen::Quaterniond::Identity()), angle / 2, 1e-6);
  const Rigid3d back = h.ba.prior_correction * r.ba.prior_correction.Inverse();  // cam_from_cam
  for (size_t i = 0; i < gt.size(); ++i) {
    const Rigid3d expected = r.world_from_cam[i] * back.Inverse();
    EXPECT_LT(TranslationDifference(h.world_from_cam[i], expected), 1e-6) << i;
    EXPECT_LT(RotationDifferenceDeg(h.world_from_cam[i].rotation, expected.rotation), 1e-6) << i;
  }
}

}  // namespace
}  // namespace lvba
