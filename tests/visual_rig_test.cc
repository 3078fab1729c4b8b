// The visual BA on a simulated stereo rig (two cameras 0.5 m apart firing together): with the rig
// rigid (the default) each shot has one pose that both cameras' patches move, the right camera
// follows at the calibrated relative pose times its rig correction E (one per camera, rotation
// only by default), so the baseline is the same in every shot; with it free every image is
// refined on its own. Against the simulator's ground truth and the one-camera street of the same
// seed, and with a wrong relative calibration that only E can take up.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "simulator/simulator.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "support/visual_street.h"

namespace lvba {
namespace {

struct Errors {
  double translation_m = 0, rotation_deg = 0;  // medians
};

// Median errors of the images of camera `camera` (< 0: all) against the ground truth.
Errors MedianErrors(const VisualStageResult& r, const Dataset& d, int camera = -1) {
  std::vector<double> t, rot;
  for (size_t i = 0; i < r.world_from_cam.size(); ++i) {
    if (camera >= 0 && d.camera_frames[i].camera != uint32_t(camera)) continue;
    t.push_back(TranslationDifference(r.world_from_cam[i], d.ground_truth->world_from_cam[i]));
    rot.push_back(RotationDifferenceDeg(r.world_from_cam[i].rotation, d.ground_truth->world_from_cam[i].rotation));
  }
  std::sort(t.begin(), t.end());
  std::sort(rot.begin(), rot.end());
  return {t[t.size() / 2], rot[rot.size() / 2]};
}

class VisualRig : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    SimulatorOptions sim = testing::SmallStreet(3, 0.1, 1.0);
    sim.cameras = "stereo";
    stereo_ = new Dataset(testing::SimulateAndLoadAllFrames(sim, *dir_ / "stereo"));
    LidarStageOptions lo;
    lo.skip_ba = true;  // LiDAR at ground truth: the visual stage alone
    lidar_ = new LidarStageResult(RunLidarStage(*stereo_, lo));
  }
  static void TearDownTestSuite() {
    delete lidar_;
    delete stereo_;
    delete dir_;
  }
  // The visual stage on the stereo street, its result within the visual tests' bounds (median
  // camera error under 1 cm and 0.1 deg, no frame held by a guard).
  static VisualStageResult SolveWithinBounds(VisualBAOptions o) {
    VisualStageResult r = RunVisualStage(*stereo_, *lidar_, o);
    EXPECT_TRUE(r.ba.flagged_frames.empty());
    const Errors all = MedianErrors(r, *stereo_);
    EXPECT_LT(all.translation_m, 0.01);
    EXPECT_LT(all.rotation_deg, 0.1);
    return r;
  }
  // right camera -> left camera, as calibrated (the simulated rig has no extrinsic error).
  static Rigid3d CalibratedLeftFromRight() {
    return stereo_->rig.cameras[0].lidar_from_cam.Inverse() * stereo_->rig.cameras[1].lidar_from_cam;
  }
  static testing::TempDir* dir_;
  static Dataset* stereo_;
  static LidarStageResult* lidar_;
};
testing::TempDir* VisualRig::dir_ = nullptr;
Dataset* VisualRig::stereo_ = nullptr;
LidarStageResult* VisualRig::lidar_ = nullptr;

TEST_F(VisualRig, RigidStereoKeepsTheBaselineAndIsAsAccurateAsOneCamera) {
  VisualBAOptions o;
  o.rig_rigid = true;
  const VisualStageResult rigid = SolveWithinBounds(o);
  // The baseline is the calibrated one (the simulated rig is exact), and the same in every shot.
  const Rigid3d calibrated = CalibratedLeftFromRight();
  Rigid3d first;
  for (size_t i = 1; i < stereo_->camera_frames.size(); i += 2) {
    ASSERT_EQ(stereo_->camera_frames[i].shot, stereo_->camera_frames[i - 1].shot);
    const Rigid3d left_from_right = rigid.world_from_cam[i - 1].Inverse() * rigid.world_from_cam[i];
    EXPECT_LT(TranslationDifference(left_from_right, calibrated), 5e-4) << i;
    EXPECT_LT(RotationDifferenceDeg(left_from_right.rotation, calibrated.rotation), 0.02) << i;
    if (i == 1) first = left_from_right;
    EXPECT_LT(TranslationDifference(left_from_right, first), 2e-4) << i;
    EXPECT_LT(RotationDifferenceDeg(left_from_right.rotation, first.rotation), 2e-3) << i;
  }
  // Exposures per image (each camera has its own walk).
  for (size_t i = 0; i < stereo_->camera_frames.size(); ++i) {
    const double truth = stereo_->ground_truth->exposures.at(stereo_->camera_frames[i].name) /
                         stereo_->ground_truth->exposures.at(stereo_->camera_frames[0].name);
    EXPECT_NEAR(rigid.exposures[i] / rigid.exposures[0], truth, 0.02 * truth) << i;
  }
  // The one-camera street of the same seed: the rig's left camera is at least as accurate.
  testing::VisualStreet mono(3, 0.1, 1.0);
  const VisualStageResult one = RunVisualStage(mono.dataset, mono.lidar, VisualBAOptions());
  const Errors single = MedianErrors(one, mono.dataset);
  const Errors left = MedianErrors(rigid, *stereo_, 0);
  EXPECT_LE(left.translation_m, single.translation_m + 0.001) << single.translation_m;
  EXPECT_LE(left.rotation_deg, single.rotation_deg + 0.01) << single.rotation_deg;
}

// The right camera's calibration relative to the left one off by 0.3 deg (images rendered with
// the true one): a rigid rig cannot take it up by moving its shots, only by the camera's rig
// correction E. With E the right camera's error is found and both cameras stay accurate; with E
// held at identity the shots drift (on KITTI's colour pair a 0.05 deg relative error turned every
// shot by 1 deg).
TEST_F(VisualRig, RigCorrectionTakesUpAWrongRelativeCalibration) {
  Dataset wrong = *stereo_;
  const Rigid3d error(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized())),
                      Eigen::Vector3d::Zero());
  RigCamera& right = wrong.rig.cameras[1];
  const Rigid3d true_lidar_from_cam = right.lidar_from_cam;
  right.lidar_from_cam = right.lidar_from_cam * error.Inverse();  // so the prior is error * truth
  for (CameraFrame& f : wrong.camera_frames) {
    if (f.camera == 1) f.world_from_cam = f.world_from_cam * true_lidar_from_cam.Inverse() * right.lidar_from_cam;
  }
  LidarStageOptions lo;
  lo.skip_ba = true;
  const LidarStageResult lidar = RunLidarStage(wrong, lo);
  VisualBAOptions o;
  o.rig_rigid = true;
  const VisualStageResult calibrated = RunVisualStage(wrong, lidar, o);
  ASSERT_EQ(calibrated.ba.rig_corrections.size(), 1u);
  const Rigid3d e = calibrated.ba.rig_corrections.begin()->second;
  // E = cam_from_cam' takes the calibrated frame to the true one: the error's inverse.
  EXPECT_LT(RotationDifferenceDeg(e.rotation, error.rotation.inverse()), 0.05);
  // The data ask for it: its chi-square is far above the threshold, and it was kept.
  ASSERT_EQ(calibrated.ba.rig_correction_evidence.size(), 1u);
  const CorrectionEvidence& evidence = calibrated.ba.rig_correction_evidence.begin()->second;
  EXPECT_FALSE(evidence.held());
  EXPECT_GT(evidence.chi2, 10 * o.extrinsic_min_chi2) << evidence.chi2;
  EXPECT_LT(std::sqrt(evidence.covariance(1, 1)) * 180 / M_PI, 0.05);  // a sigma well below the 0.3 deg found
  const Errors left = MedianErrors(calibrated, wrong, 0), all = MedianErrors(calibrated, wrong);
  EXPECT_LT(all.translation_m, 0.01);
  EXPECT_LT(all.rotation_deg, 0.05);
  o.rig_prior_deg = 1e-6;
  const VisualStageResult held = RunVisualStage(wrong, lidar, o);
  const Errors held_left = MedianErrors(held, wrong, 0);
  EXPECT_GT(held_left.rotation_deg, left.rotation_deg + 0.02) << left.rotation_deg << " " << held_left.rotation_deg;
}

// An E the data do not ask for (here: a threshold no chi-square reaches) is held at identity as D
// is, and every right image then follows its left one at exactly the calibrated relative pose.
TEST_F(VisualRig, AnInsignificantRigCorrectionIsHeld) {
  VisualBAOptions o;
  o.rig_rigid = true;
  o.pyramid_levels = 1;
  o.outer_iterations = 1;
  o.extrinsic_min_chi2 = 1e12;
  const VisualStageResult r = RunVisualStage(*stereo_, *lidar_, o);
  ASSERT_EQ(r.ba.rig_correction_evidence.size(), 1u);
  const CorrectionEvidence& evidence = r.ba.rig_correction_evidence.begin()->second;
  EXPECT_TRUE(evidence.held());
  EXPECT_GT(RotationDifferenceDeg(evidence.estimated.rotation, Eigen::Quaterniond::Identity()), 0);
  EXPECT_LT(RotationDifferenceDeg(r.ba.rig_corrections.begin()->second.rotation, Eigen::Quaterniond::Identity()), 1e-9);
  ASSERT_TRUE(r.ba.correction_evidence.has_value());
  EXPECT_TRUE(r.ba.correction_evidence->held());  // D too, by the same threshold
  const Rigid3d calibrated = CalibratedLeftFromRight();
  for (size_t i = 1; i < stereo_->camera_frames.size(); i += 2) {
    const Rigid3d left_from_right = r.world_from_cam[i - 1].Inverse() * r.world_from_cam[i];
    EXPECT_LT(TranslationDifference(left_from_right, calibrated), 1e-9) << i;
    EXPECT_LT(RotationDifferenceDeg(left_from_right.rotation, calibrated.rotation), 1e-6) << i;
  }
}

TEST_F(VisualRig, FreeImagesAreEachRefined) {
  VisualBAOptions o;
  o.rig_rigid = false;
  const VisualStageResult free = SolveWithinBounds(o);
  // Not held, but measured: the baselines stay within millimetres of the calibrated one.
  const Rigid3d calibrated = CalibratedLeftFromRight();
  double largest = 0;
  for (size_t i = 1; i < stereo_->camera_frames.size(); i += 2) {
    largest = std::max(largest, TranslationDifference(free.world_from_cam[i - 1].Inverse() * free.world_from_cam[i], calibrated));
  }
  EXPECT_GT(largest, 1e-6);  // the images did move on their own
  EXPECT_LT(largest, 0.02);
}

TEST_F(VisualRig, CeresAndDirectSolveTheSameTiedProblem) {
  VisualBAOptions o;
  o.rig_rigid = true;
  o.pyramid_levels = 1;
  o.outer_iterations = 1;
  const VisualStageResult direct = RunVisualStage(*stereo_, *lidar_, o);
  o.solver = VisualSolverType::kCeres;
  const VisualStageResult ceres = RunVisualStage(*stereo_, *lidar_, o);
  for (size_t i = 0; i < direct.world_from_cam.size(); ++i) {
    EXPECT_LT(TranslationDifference(direct.world_from_cam[i], ceres.world_from_cam[i]), 1e-4) << i;
    EXPECT_LT(RotationDifferenceDeg(direct.world_from_cam[i].rotation, ceres.world_from_cam[i].rotation), 1e-3) << i;
  }
}

}  // namespace
}  // namespace lvba
