// The map alignment stage (visual/map_alignment.h) on the simulated street: LiDAR poses at ground
// truth, true exposures, every camera 3 cm / 0.3 deg off (the size of the patch BA's residual
// errors on real drives); the stage alone must bring the cameras to the truth and raise the
// colorize-and-render PSNR to the true poses'.

#include <gtest/gtest.h>

#include <algorithm>

#include "evaluation/evaluator.h"
#include "pipeline/alignment_stage.h"
#include "support/visual_street.h"

namespace lvba {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The true exposure of every image, and its perturbed input pose.
void ExposuresAndInputPoses(const Dataset& d, std::vector<double>* exposures, std::vector<Rigid3d>* poses) {
  for (const CameraFrame& f : d.camera_frames) {
    exposures->push_back(d.ground_truth->exposures.at(f.name));
    poses->push_back(f.world_from_cam);
  }
}

TEST(MapAlignment, BringsPerturbedCamerasToTheTruth) {
  const testing::VisualStreet street(4, 0.03, 0.3);
  const Dataset& d = street.dataset;
  std::vector<double> exposures;
  std::vector<Rigid3d> start;
  ExposuresAndInputPoses(d, &exposures, &start);
  // Priors (the LiDAR's camera poses, here the truth) five times looser than the defaults: the
  // images, not the priors, must place the cameras; the priors' mean still holds the common mode.
  MapAlignmentOptions options;
  options.prior_translation_m = 0.1;
  options.prior_rotation_deg = 2.5;
  options.prior_start = false;  // the priors are the truth here: the stage must get there itself
  std::vector<Rigid3d> aligned = start;
  const MapAlignmentResult r =
      RunMapAlignment(d, street.lidar.world_from_lidar, Rigid3d(), exposures, 0.0, false, options, &aligned);
  EXPECT_TRUE(r.kept_at_input.empty());
  EXPECT_LT(r.cost_after, r.cost_before);

  std::vector<double> t_before, t_after, r_before, r_after;
  for (size_t i = 0; i < aligned.size(); ++i) {
    const Rigid3d& truth = d.ground_truth->world_from_cam[i];
    t_before.push_back(TranslationDifference(start[i], truth));
    t_after.push_back(TranslationDifference(aligned[i], truth));
    r_before.push_back(RotationDifferenceDeg(start[i].rotation, truth.rotation));
    r_after.push_back(RotationDifferenceDeg(aligned[i].rotation, truth.rotation));
  }
  // Measured (seed 4): 2.2 cm / 0.25 deg -> 0.30 cm / 0.011 deg median (0.38 / 0.023 with the
  // last blur level at 1 pixel instead of 0.5).
  EXPECT_LT(Median(t_after), 0.3 * Median(t_before));
  EXPECT_LT(Median(r_after), 0.3 * Median(r_before));
  EXPECT_LT(Median(t_after), 0.005) << Median(t_after);
  EXPECT_LT(Median(r_after), 0.05) << Median(r_after);

  auto psnr = [&](const std::vector<Rigid3d>& poses) {
    EvaluationInput in = InputFromDataset(d);
    in.world_from_cam = poses;
    in.exposures = exposures;
    return Evaluate(in, EvaluationOptions()).psnr;
  };
  // Measured: 28.39 -> 31.28 dB, the true poses' 31.29.
  EXPECT_GT(psnr(aligned), psnr(start) + 1.0);
  EXPECT_GT(psnr(aligned), psnr(d.ground_truth->world_from_cam) - 0.05) << psnr(aligned);
}

// The stage starts from the priors only where the map they colour agrees with them better than
// the given poses' map with those: given poses 3 cm / 0.3 deg off and priors at the truth, it
// takes the priors; given poses at the truth and priors turned by a common 0.5 deg (a wrong
// extrinsic, through the correction), it keeps the given poses.
TEST(MapAlignment, StartsFromThePriorsOnlyWhereTheMapAgreesWithThemBetter) {
  const testing::VisualStreet street(4, 0.03, 0.3);
  const Dataset& d = street.dataset;
  std::vector<double> exposures;
  std::vector<Rigid3d> poses;
  ExposuresAndInputPoses(d, &exposures, &poses);
  MapAlignmentOptions options;
  options.rounds_per_level = 1;
  const MapAlignmentResult bad_given =
      RunMapAlignment(d, street.lidar.world_from_lidar, Rigid3d(), exposures, 0.0, false, options, &poses);
  EXPECT_TRUE(bad_given.started_at_prior);
  EXPECT_LT(bad_given.start_cost_prior, bad_given.start_cost_given);

  const Rigid3d turn(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI / 180, Eigen::Vector3d(1, 1, 0).normalized())),
                     Eigen::Vector3d::Zero());
  poses = d.ground_truth->world_from_cam;
  const MapAlignmentResult bad_priors =
      RunMapAlignment(d, street.lidar.world_from_lidar, turn, exposures, 0.0, false, options, &poses);
  EXPECT_FALSE(bad_priors.started_at_prior);
  EXPECT_LT(bad_priors.start_cost_given, bad_priors.start_cost_prior);
  // Measured: given 47.03 against priors 27.44; then given 27.42 against priors 32.40.
}

TEST(MapAlignment, OptionsCheck) {
  MapAlignmentOptions o;
  EXPECT_EQ(o.Check(), "");
  o.blur_sigmas.clear();
  EXPECT_NE(o.Check(), "");
  o = MapAlignmentOptions();
  o.huber = 0;
  EXPECT_NE(o.Check(), "");
}

}  // namespace
}  // namespace lvba
