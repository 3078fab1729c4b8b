// PhotometricBundleAdjuster in the manner of COLMAP's bundle_adjustment_test.cc: exact counts of
// what the problem holds, and constant parameter blocks left bit for bit as they were.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "pipeline/lidar_stage.h"
#include "pipeline/visual_stage.h"
#include "support/visual_street.h"
#include "visual/scene_points.h"
#include "visual/visual_ba.h"

namespace lvba {
namespace {

TEST(PhotometricBundleAdjuster, CountsBlocksExactlyAndHoldsConstantBlocks) {
  const testing::VisualStreet street(4, 0.03, 0.3, 6);
  const Dataset& dataset = street.dataset;
  const LidarStageResult& lidar = street.lidar;
  VisualBAOptions options;
  options.pyramid_levels = 1;
  const VisualFrames frames = LoadVisualFrames(dataset, lidar, options);
  const size_t n = dataset.camera_frames.size();
  std::vector<Rigid3d> start(n), priors(n);
  std::vector<std::string> names(n);
  for (size_t i = 0; i < n; ++i) {
    start[i] = priors[i] = lidar.world_from_cam[i].Inverse();
    names[i] = dataset.camera_frames[i].name;
  }
  const std::vector<double> exposures(n, 1.0);
  const std::vector<ScenePoint> points = GenerateScenePoints(frames, start, 0, options);
  Reconstruction rec = ScenePointsToReconstruction(points, frames.cameras, start, exposures, names);

  // Images 0-4 in the problem (5 is left out), image 2's pose and images 0 and 3's exposures held.
  VisualBAConfig config;
  for (image_t i = 0; i < 5; ++i) config.images.insert(i);
  config.constant_poses = {2};
  config.constant_exposures = {0, 3};
  size_t expected_blocks = 0;
  for (const auto& [id, point] : rec.Points3D()) {
    const image_t ref = point.track[0].image_id;
    for (size_t k = 1; k < point.track.size(); ++k) {
      expected_blocks += config.images.count(ref) && config.images.count(point.track[k].image_id);
    }
  }
  ASSERT_GT(expected_blocks, 100u);
  config.frames = &frames;
  config.level = 0;
  config.priors = priors;
  const Reconstruction before = rec;
  const AdjusterReport report = PhotometricBundleAdjuster(options, config).Solve(&rec);
  EXPECT_EQ(report.residual_blocks, expected_blocks);
  EXPECT_GT(report.iterations, 0);
  EXPECT_LT(report.final_cost, report.initial_cost);
  size_t per_image = 0;
  for (size_t c : report.blocks_per_image) per_image += c;
  EXPECT_EQ(per_image, 2 * (report.residual_blocks - report.outlier_blocks));  // each block: a reference and a target
  EXPECT_EQ(report.blocks_per_image[5], 0u);
  // Constant and absent blocks are untouched, bit for bit; the free ones moved.
  const Image& held = rec.GetImage(2);
  EXPECT_EQ(held.cam_from_world.translation, before.GetImage(2).cam_from_world.translation);
  EXPECT_EQ(held.cam_from_world.rotation.coeffs(), before.GetImage(2).cam_from_world.rotation.coeffs());
  EXPECT_EQ(rec.GetImage(5).cam_from_world.translation, before.GetImage(5).cam_from_world.translation);
  EXPECT_EQ(rec.GetImage(0).exposure, 1.0);
  EXPECT_EQ(rec.GetImage(3).exposure, 1.0);
  EXPECT_EQ(rec.GetImage(5).exposure, 1.0);
  for (image_t i : {image_t(0), image_t(1), image_t(3), image_t(4)}) {
    EXPECT_GT(TranslationDifference(rec.GetImage(i).cam_from_world, before.GetImage(i).cam_from_world), 1e-6) << i;
  }
  for (image_t i : {image_t(1), image_t(2), image_t(4)}) EXPECT_NE(rec.GetImage(i).exposure, 1.0) << i;
  // The photometric sigma was measured: several times one residual's spread (a patch's residuals
  // share much of their error).
  EXPECT_GT(report.noise.redundancy, 1.0);
  EXPECT_NEAR(report.noise.sigma, report.noise.residual_spread * std::sqrt(report.noise.redundancy), 1e-9);
  // D at the solution comes back in the report (held at identity in translation by its prior).
  EXPECT_LT(report.prior_correction.translation.norm(), 1e-3);
  // A config that cannot build the problem is refused before anything is touched.
  VisualBAConfig incomplete = config;
  incomplete.priors.resize(3);
  const Reconstruction solved = rec;
  EXPECT_THROW(PhotometricBundleAdjuster(options, incomplete).Solve(&rec), std::invalid_argument);
  incomplete = config;
  incomplete.frames = nullptr;
  EXPECT_THROW(PhotometricBundleAdjuster(options, incomplete).Solve(&rec), std::invalid_argument);
  EXPECT_EQ(rec.GetImage(1).cam_from_world.translation, solved.GetImage(1).cam_from_world.translation);
}

// The images of `keep` with the points seen only by them: a model whose image ids do not run
// 0..n-1, as a COLMAP model or a subset of frames has them.
Reconstruction SubsetOf(const Reconstruction& rec, const std::set<image_t>& keep) {
  Reconstruction out;
  for (const auto& [id, camera] : rec.Cameras()) out.AddCamera(camera);
  std::set<point3D_t> points;
  for (const auto& [pid, point] : rec.Points3D()) {
    bool inside = true;
    for (const TrackElement& el : point.track) inside = inside && keep.count(el.image_id) > 0;
    if (inside) points.insert(pid);
  }
  for (image_t id : keep) {
    Image image = rec.GetImage(id);
    for (Point2D& p : image.points2D) {
      if (p.HasPoint3D() && points.count(p.point3D_id) == 0) p.point3D_id = kInvalidPoint3DId;
    }
    out.AddImage(image);
  }
  for (point3D_t pid : points) out.InsertPoint3D(pid, rec.GetPoint3D(pid));
  return out;
}

TEST(PhotometricBundleAdjuster, SolvesAModelWhoseImageIdsDoNotStartAtZero) {
  const testing::VisualStreet street(4, 0.03, 0.3, 6);
  const VisualBAOptions options = [] {
    VisualBAOptions o;
    o.pyramid_levels = 1;
    return o;
  }();
  const VisualFrames frames = LoadVisualFrames(street.dataset, street.lidar, options);
  const size_t n = street.dataset.camera_frames.size();
  std::vector<Rigid3d> start(n);
  std::vector<std::string> names(n);
  for (size_t i = 0; i < n; ++i) {
    start[i] = street.lidar.world_from_cam[i].Inverse();
    names[i] = street.dataset.camera_frames[i].name;
  }
  const std::vector<ScenePoint> points = GenerateScenePoints(frames, start, 0, options);
  const Reconstruction all =
      ScenePointsToReconstruction(points, frames.cameras, start, std::vector<double>(n, 1.0), names);
  // Images 3..5 only: three images, ids up to 5 (arrays sized by the image count overflowed).
  Reconstruction rec = SubsetOf(all, {3, 4, 5});
  ASSERT_EQ(rec.Images().size(), 3u);
  ASSERT_GT(rec.Points3D().size(), 20u);
  VisualBAConfig config;
  config.images = {3, 4, 5};
  config.constant_poses = {3};
  config.frames = &frames;
  config.level = 0;
  config.priors = start;
  const Reconstruction before = rec;
  const AdjusterReport report = PhotometricBundleAdjuster(options, config).Solve(&rec);
  ASSERT_EQ(report.blocks_per_image.size(), 6u);
  for (image_t i : {image_t(0), image_t(1), image_t(2)}) EXPECT_EQ(report.blocks_per_image[i], 0u) << i;
  for (image_t i : {image_t(3), image_t(4), image_t(5)}) EXPECT_GT(report.blocks_per_image[i], 0u) << i;
  EXPECT_LT(report.final_cost, report.initial_cost);
  EXPECT_EQ(rec.GetImage(3).cam_from_world.translation, before.GetImage(3).cam_from_world.translation);
  for (image_t i : {image_t(4), image_t(5)}) {
    EXPECT_GT(TranslationDifference(rec.GetImage(i).cam_from_world, before.GetImage(i).cam_from_world), 1e-6) << i;
    EXPECT_LT(TranslationDifference(rec.GetImage(i).cam_from_world, before.GetImage(i).cam_from_world), 0.1) << i;
  }
}

}  // namespace
}  // namespace lvba
