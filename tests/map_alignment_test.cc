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

TEST(MapAlignment, BringsPerturbedCamerasToTheTruth) {
  const testing::VisualStreet street(4, 0.03, 0.3);
  const Dataset& d = street.dataset;
  std::vector<double> exposures;
  std::vector<Rigid3d> start;
  for (const CameraFrame& f : d.camera_frames) {
    exposures.push_back(d.ground_truth->exposures.at(f.name));
    start.push_back(f.world_from_cam);
  }
  // Priors (the LiDAR's camera poses, here the truth) five times looser than the defaults: the
  // images, not the priors, must place the cameras; the priors' mean still holds the common mode.
  MapAlignmentOptions options;
  options.prior_translation_m = 0.1;
  options.prior_rotation_deg = 2.5;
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
