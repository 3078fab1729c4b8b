#include <gtest/gtest.h>

#include <ceres/ceres.h>

#include <algorithm>

#include "evaluation/evaluator.h"
#include "evaluation/pose_metrics.h"
#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "simulator/simulator.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "support/visual_street.h"
#include "visual/photometric_cost.h"

namespace lvba {
namespace {

// LiDAR poses and plane points at ground truth; camera poses off by 0.1 m / 1 deg per frame;
// exposures over [0.6, 1.4].
class VisualBA : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    dataset_ = new Dataset(testing::SimulateAndLoadAllFrames(testing::SmallStreet(3, 0.1, 1.0), *dir_ / "sim"));
    LidarStageOptions lo;
    lo.skip_ba = true;  // LiDAR at ground truth: this tests the visual stage alone
    lidar_ = new LidarStageResult(RunLidarStage(*dataset_, lo));
    full_ = new VisualStageResult(RunVisualStage(*dataset_, *lidar_, VisualBAOptions()));
  }
  static void TearDownTestSuite() {
    delete full_;
    delete lidar_;
    delete dataset_;
    delete dir_;
  }
  static double Psnr(const std::vector<Rigid3d>& world_from_cam, const std::vector<double>& exposures) {
    EvaluationInput in = InputFromDataset(*dataset_);
    in.world_from_cam = world_from_cam;
    in.exposures = exposures;
    return Evaluate(in, EvaluationOptions()).psnr;
  }
  static std::vector<double> TrueExposures() {
    std::vector<double> e;
    for (const CameraFrame& f : dataset_->camera_frames) e.push_back(dataset_->ground_truth->exposures.at(f.name));
    return e;
  }
  static testing::TempDir* dir_;
  static Dataset* dataset_;
  static LidarStageResult* lidar_;
  static VisualStageResult* full_;  // the default run, shared by the tests
};
testing::TempDir* VisualBA::dir_ = nullptr;
Dataset* VisualBA::dataset_ = nullptr;
LidarStageResult* VisualBA::lidar_ = nullptr;
VisualStageResult* VisualBA::full_ = nullptr;

// The issue's bounds on a visual stage result: median camera error under 1 cm and 0.1 deg (raw,
// in the LiDAR map's frame), exposures within 2 % of the truth.
void ExpectIssueBounds(const VisualStageResult& r, const Dataset& d) {
  EXPECT_TRUE(r.ba.flagged_frames.empty());
  EXPECT_GT(r.ba.global_points, 0u);
  std::vector<double> t, rot;
  for (size_t i = 0; i < r.world_from_cam.size(); ++i) {
    t.push_back(TranslationDifference(r.world_from_cam[i], d.ground_truth->world_from_cam[i]));
    rot.push_back(RotationDifferenceDeg(r.world_from_cam[i].rotation, d.ground_truth->world_from_cam[i].rotation));
  }
  std::sort(t.begin(), t.end());
  std::sort(rot.begin(), rot.end());
  EXPECT_LT(t[t.size() / 2], 0.01);
  EXPECT_LT(rot[rot.size() / 2], 0.1);
  EXPECT_LT(ComputePoseErrors(r.world_from_cam, d.ground_truth->world_from_cam).translation_aligned.median, 0.01);
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    const double truth = d.ground_truth->exposures.at(d.camera_frames[i].name) /
                         d.ground_truth->exposures.at(d.camera_frames[0].name);
    EXPECT_NEAR(r.exposures[i] / r.exposures[0], truth, 0.02 * truth) << i;
  }
}

TEST_F(VisualBA, ConvergesFromTenCentimetresAndOneDegreeAndRecoversExposures) {
  const VisualStageResult& r = *full_;
  // Measured (4x4-supersampled images): 0.20 cm / 0.04-0.08 deg median from 8 cm / 0.84 deg,
  // relative poses within 2 mm, exposures within 0.1 %, PSNR above the ground truth's.
  ExpectIssueBounds(r, *dataset_);
  EXPECT_GT(Psnr(r.world_from_cam, r.exposures), Psnr(dataset_->ground_truth->world_from_cam, TrueExposures()) - 0.5);
  // The rig's extrinsic is exact here: the common correction D the solve finds is noise, so it is
  // held at identity. Its sigma comes from the per-frame priors: never below the prior's over
  // sqrt(frames) (what all n priors together allow), above it by how little the photometric term
  // holds each frame's own rotation (measured up to 1.27x, the roll at a 0.1 deg prior).
  ASSERT_TRUE(r.ba.correction_evidence.has_value());
  EXPECT_LT(r.ba.correction_evidence->chi2, VisualBAOptions().extrinsic_min_chi2);
  EXPECT_TRUE(r.ba.correction_evidence->held());
  EXPECT_EQ(r.ba.prior_correction.rotation.angularDistance(Eigen::Quaterniond::Identity()), 0.0);
  const double prior_sigma_rad = VisualBAOptions().prior_rotation_deg * M_PI / 180;
  const double frames = double(dataset_->camera_frames.size());
  for (int k = 0; k < 3; ++k) {
    const double sigma = std::sqrt(r.ba.correction_evidence->covariance(k, k));
    EXPECT_GT(sigma, 0.99 * prior_sigma_rad / std::sqrt(frames)) << k;
    EXPECT_LT(sigma, 1.5 * prior_sigma_rad / std::sqrt(frames)) << k;
  }
  // The scene points come out as COLMAP points3D: reference first, then targets, with normals.
  ASSERT_FALSE(r.ba.scene.Points3D().empty());
  EXPECT_EQ(r.ba.scene.Validate(), "");
  for (const auto& [id, point] : r.ba.scene.Points3D()) {
    EXPECT_GE(point.track.size(), 2u);
    EXPECT_TRUE(point.normal.has_value());
  }
}

// Another street (seed 5: low-texture concrete, a flat box beside the road), where the
// photometric optimum of a common camera shift is furthest from the truth (docs/method.md, Visual BA):
// the same bounds hold because the cameras as a whole follow the LiDAR map.
TEST(VisualBAOtherStreet, MeetsTheSameBounds) {
  const testing::VisualStreet street(5, 0.1, 1.0);
  const VisualStageResult r = RunVisualStage(street.dataset, street.lidar, VisualBAOptions());
  ExpectIssueBounds(r, street.dataset);  // measured 0.29 cm
}

TEST_F(VisualBA, WithoutExposureEstimationPsnrIsLower) {
  VisualBAOptions o;
  o.estimate_exposure = false;
  const VisualStageResult fixed = RunVisualStage(*dataset_, *lidar_, o);
  for (double e : fixed.exposures) EXPECT_EQ(e, 1.0);
  EXPECT_GT(Psnr(full_->world_from_cam, full_->exposures), Psnr(fixed.world_from_cam, fixed.exposures) + 0.5);
}

// Appendix A: without the covariance weight the cost falls as all exposures grow; with it a common
// scale of the exposures changes nothing, so they stay where the data put them.
TEST(ExposureCovariance, UnweightedCostDriftsToLargeExposuresWeightedDoesNot) {
  FloatImage target;
  target.width = 64, target.height = 48;
  target.rgb.resize(64 * 48 * 3);
  for (size_t k = 0; k < target.rgb.size(); ++k) target.rgb[k] = 80.0f + float((k * 37) % 97);
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = 64, camera.height = 48;
  camera.params = {50, 50, 32, 24};
  ReferencePatch patch;
  patch.point = Eigen::Vector3d(0, 0, 4);
  patch.normal = Eigen::Vector3d(0, 0, -1);
  const Rigid3d pose;  // both frames at the origin: the target sees the reference patch exactly
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx) {
      const Eigen::Vector2d u(32.5 + dx, 24.5 + dy);
      patch.rays.push_back(camera.CamFromImg(u));
      Eigen::Vector3d c;
      target.Sample(u.x(), u.y(), &c);
      // The target frame was exposed 1.2x longer; +-3 levels of noise make the fit inexact.
      patch.colors.push_back(c * (1.0 / 1.2) + Eigen::Vector3d::Constant(((dx * 7 + dy * 3) % 5) * 1.5 - 3.0));
    }
  for (bool weighted : {false, true}) {
    double ref[7], tgt[7], eps_r = 1.0, eps_t = 1.0;
    PoseToBlock(pose, ref);
    PoseToBlock(pose, tgt);
    ceres::Problem problem;
    problem.AddResidualBlock(new PhotometricCost(&patch, &target, &camera, 0, 1.0, weighted), nullptr, ref, tgt, &eps_r, &eps_t);
    problem.SetParameterBlockConstant(ref);
    problem.SetParameterBlockConstant(tgt);
    for (double* e : {&eps_r, &eps_t}) problem.SetParameterLowerBound(e, 0, 0.05), problem.SetParameterUpperBound(e, 0, 20);
    ceres::Solver::Options options;
    options.max_num_iterations = 200;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (weighted) {
      EXPECT_NEAR(eps_t / eps_r, 1.2, 0.05);   // the data's ratio, up to the noise
      EXPECT_LT(std::max(eps_r, eps_t), 2.0);  // no drift
    } else {
      EXPECT_GT(std::max(eps_r, eps_t), 10.0);  // the wrong optimum: exposures run to the bound
    }
  }
}

}  // namespace
}  // namespace lvba
