#include <gtest/gtest.h>
#include <omp.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "colmap_io/model_io.h"
#include "dataset/dataset_loader.h"
#include "evaluation/evaluator.h"
#include "evaluation/radiance_map.h"
#include "lidar/scan_io.h"
#include "simulator/simulator.h"
#include "support/simulated_dataset.h"
#include "support/temp_dir.h"
#include "util/error.h"

namespace lvba {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

// Exact LiDAR poses, exposures varying over [0.6, 1.4]: the camera poses and exposures handed to
// the evaluator are the only thing that changes between runs.
class Evaluation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    SimulatorOptions o;
    o.frames = 10;
    o.width = 320;
    o.height = 240;
    o.lidar = "spinning32";
    o.pose_noise_m = 0, o.pose_noise_deg = 0, o.lidar_drift_m = 0, o.lidar_drift_deg = 0;
    o.exposure_min = 0.6, o.exposure_max = 1.4;
    o.seed = 5;
    dataset_ = new Dataset(testing::SimulateAndLoadAllFrames(o, *dir_ / "sim"));
  }
  static void TearDownTestSuite() {
    delete dataset_;
    delete dir_;
  }
  // Ground-truth camera poses and exposures.
  static EvaluationInput Truth() {
    EvaluationInput input = InputFromDataset(*dataset_);
    input.world_from_cam = dataset_->ground_truth->world_from_cam;
    for (size_t i = 0; i < dataset_->camera_frames.size(); ++i) {
      input.exposures[i] = dataset_->ground_truth->exposures.at(dataset_->camera_frames[i].name);
    }
    return input;
  }
  static EvaluationResult Run(const EvaluationInput& input) { return Evaluate(input, EvaluationOptions()); }
  static TempDir* dir_;
  static Dataset* dataset_;
};
TempDir* Evaluation::dir_ = nullptr;
Dataset* Evaluation::dataset_ = nullptr;

TEST_F(Evaluation, GroundTruthGivesHighPsnrAndZeroErrors) {
  const EvaluationResult r = Run(Truth());
  EXPECT_EQ(r.images.size(), 10u);
  EXPECT_GT(r.psnr, 26.0);
  EXPECT_GT(r.ssim, 0.5);
  EXPECT_GT(r.coverage, 0.3);
  EXPECT_GT(r.map_points, 20000u);
  ASSERT_TRUE(r.pose_errors.has_value());
  EXPECT_LT(r.pose_errors->translation_raw.max, 1e-12);
  ASSERT_TRUE(r.exposure_errors.has_value());
  EXPECT_LT(r.exposure_errors->max, 1e-12);
}

TEST_F(Evaluation, PsnrFallsMonotonicallyWithPoseNoise) {
  double previous_psnr = Run(Truth()).psnr, previous_ssim = 1.0;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  for (double size : {0.01, 0.05, 0.20}) {
    EvaluationInput input = Truth();
    for (Rigid3d& p : input.world_from_cam) {
      // size metres of translation and size * 10 degrees of rotation, random directions.
      const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      p = p * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(size * 10 * M_PI / 180, axis)), size * dir);
    }
    const EvaluationResult r = Run(input);
    // Measured (points): 32.47 (truth), 31.63, 26.62, 22.09 dB. Even 1 cm (below a pixel at
    // 320x240) costs 0.8 dB; with splats it cost 0.04 (28.58 -> 28.54).
    EXPECT_LT(r.psnr, previous_psnr - (size > 0.02 ? 1.0 : 0.0)) << size;
    EXPECT_LT(r.ssim, previous_ssim) << size;
    EXPECT_NEAR(r.pose_errors->translation_raw.median, size, 1e-9);
    previous_psnr = r.psnr, previous_ssim = r.ssim;
  }
}

// The same pose noise judged by both render modes: splats fill holes with colour from the voxel's
// neighbourhood and so hide part of the misplacement.
TEST_F(Evaluation, PointRenderingSeparatesNoisyPosesMoreSharplyThanSplats) {
  EvaluationInput noisy = Truth();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  for (Rigid3d& p : noisy.world_from_cam) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    p = p * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI / 180, axis)), 0.05 * dir);
  }
  double gap[2];
  for (RenderMode mode : {RenderMode::kPoints, RenderMode::kSplat}) {
    EvaluationOptions o;
    o.render.mode = mode;
    gap[int(mode)] = Evaluate(Truth(), o).psnr - Evaluate(noisy, o).psnr;
  }
  // Measured: points 6.76 dB, splat 3.44 dB.
  EXPECT_GT(gap[int(RenderMode::kSplat)], 0.5);
  EXPECT_GT(gap[int(RenderMode::kPoints)], 1.2 * gap[int(RenderMode::kSplat)]) << gap[0] << " vs " << gap[1];
}

TEST_F(Evaluation, RangeLimitsSelectTheColouredPoints) {
  EvaluationOptions o;
  const size_t all = Evaluate(Truth(), o).map_points;
  o.map.max_range = 10;
  const size_t near = Evaluate(Truth(), o).map_points;
  o.map.min_range = 10, o.map.max_range = 0;
  const size_t far = Evaluate(Truth(), o).map_points;
  EXPECT_GT(near, 0u);
  EXPECT_GT(far, 0u);
  // Voxels straddling 10 m hold points of both sides.
  EXPECT_GE(near + far, all);
  EXPECT_LT(near + far, all + all / 20);
  o.map.max_range = 5;  // below min_range
  EXPECT_NE(o.Check(), "");
}

TEST_F(Evaluation, RightExposuresCorrectBrightnessWrongOnesCost) {
  const EvaluationResult right = Run(Truth());
  EvaluationInput ones = Truth();
  std::fill(ones.exposures.begin(), ones.exposures.end(), 1.0);
  const EvaluationResult wrong = Run(ones);
  EXPECT_GT(right.psnr, wrong.psnr + 1.0);
  EXPECT_GT(wrong.exposure_errors->max, 0.1);
  // A common scale on every exposure changes nothing: only relative exposure is observable.
  EvaluationInput scaled = Truth();
  for (double& e : scaled.exposures) e *= 1.7;
  EXPECT_NEAR(Run(scaled).psnr, right.psnr, 0.05);
  EXPECT_LT(Run(scaled).exposure_errors->max, 1e-12);
}

// One camera off. Held out, its own image is rendered only from the other half's colours, and the
// images of its own half do not see its colours at all; in the paper's protocol every image is
// rendered from a map it coloured in part.
TEST_F(Evaluation, HeldOutColouringScoresAnImageByTheOtherHalfOfTheShots) {
  const size_t off = 4;
  EvaluationInput input = Truth();
  input.world_from_cam[off] =
      input.world_from_cam[off] *
      Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d(1, 2, 0).normalized())),
              Eigen::Vector3d(0.02, -0.01, 0.03));
  EvaluationOptions held;
  held.held_out = true;
  const EvaluationResult all_truth = Run(Truth()), all_off = Run(input);
  const EvaluationResult held_truth = Evaluate(Truth(), held), held_off = Evaluate(input, held);
  EXPECT_TRUE(held_truth.held_out);
  EXPECT_EQ(held_truth.map, nullptr);
  ASSERT_EQ(held_off.images.size(), 10u);
  // Measured: the off image loses 4.30 dB in the paper's protocol, 4.36 held out (on ten
  // frames that all see each other its own share of the colours is small); its neighbour 1.09.
  const double all_drop = all_truth.images[off].psnr - all_off.images[off].psnr;
  const double held_drop = held_truth.images[off].psnr - held_off.images[off].psnr;
  EXPECT_GT(all_drop, 2.0);
  EXPECT_GT(held_drop, 2.0);
  // Its neighbours, of the other half, are rendered from a map it coloured: they lose.
  EXPECT_GT(held_truth.images[off + 1].psnr, held_off.images[off + 1].psnr + 0.3);
  // The images of its own half do not see its colours (in the paper's protocol they do).
  for (size_t k : {off - 2, off + 2}) {
    EXPECT_EQ(held_truth.images[k].psnr, held_off.images[k].psnr) << k;
    EXPECT_NE(all_truth.images[k].psnr, all_off.images[k].psnr) << k;
  }
  // Colours from a neighbouring shot instead of the image's own: the true poses score a little
  // lower (measured 32.03 against 32.47 dB: resampling from another viewpoint and occlusion).
  EXPECT_LT(held_truth.psnr, all_truth.psnr);
  EXPECT_GT(held_truth.psnr, all_truth.psnr - 1.5);
  TempDir dir;
  WriteEvaluationReport(dir / "report.json", held_truth);
  std::ifstream f(dir / "report.json");
  EXPECT_EQ(nlohmann::json::parse(f)["protocol"]["colouring"], "held_out");
  // One shot has no other half to colour it.
  EvaluationInput one = Truth();
  std::fill(one.evaluated.begin(), one.evaluated.end(), false);
  one.evaluated[3] = true;
  EXPECT_THROW(Evaluate(one, held), OptionError);
}

// Windows of four shots (10 = 4 + 4 + 2; two is half a window, so the last stays a window of
// its own): every image still evaluated, each window's map smaller than the whole one, figures
// near the one map's, an image moved off still loses in its window, and the protocol says so. Held-out colouring
// works per window.
TEST_F(Evaluation, WindowsOfShotsBoundTheMapAndKeepEveryImage) {
  const EvaluationResult whole = Run(Truth());
  EvaluationOptions windowed;
  windowed.window_shots = 4;
  const EvaluationResult w = Evaluate(Truth(), windowed);
  ASSERT_EQ(w.images.size(), 10u);
  for (size_t i = 0; i < 10; ++i) EXPECT_EQ(w.images[i].name, whole.images[i].name);
  EXPECT_EQ(w.window_shots, 4);
  EXPECT_EQ(whole.window_shots, 0);
  EXPECT_EQ(w.map, nullptr);
  EXPECT_LT(w.map_points, 0.8 * whole.map_points);
  // Fewer images per map: each one's own colours weigh more (measured 33.71 against 32.47 dB).
  EXPECT_GT(w.psnr, whole.psnr - 0.5);
  EXPECT_LT(w.psnr, whole.psnr + 2.0);
  EXPECT_EQ(w.pose_errors->translation_raw.max, whole.pose_errors->translation_raw.max);
  // A recording no longer than the window is evaluated as one map, bit for bit.
  windowed.window_shots = 10;
  EXPECT_EQ(Evaluate(Truth(), windowed).psnr, whole.psnr);
  windowed.window_shots = 4;
  EvaluationInput off = Truth();
  off.world_from_cam[5] =
      off.world_from_cam[5] *
      Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * M_PI / 180, Eigen::Vector3d(1, 2, 0).normalized())),
              Eigen::Vector3d(0.02, -0.01, 0.03));
  EXPECT_LT(Evaluate(off, windowed).images[5].psnr, w.images[5].psnr - 1.0);
  windowed.held_out = true;
  EXPECT_EQ(Evaluate(Truth(), windowed).images.size(), 10u);
  TempDir dir;
  WriteEvaluationReport(dir / "report.json", w);
  std::ifstream f(dir / "report.json");
  EXPECT_EQ(nlohmann::json::parse(f)["protocol"]["window_shots"], 4);
  windowed.window_shots = -1;
  EXPECT_THROW(Evaluate(Truth(), windowed), OptionError);
}

TEST_F(Evaluation, AlignedErrorsRemoveACommonOffset) {
  EvaluationInput input = Truth();
  const Rigid3d offset(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(0.1, 0, 0));
  for (Rigid3d& p : input.world_from_cam) p = offset * p;
  const PoseErrors e = ComputePoseErrors(input.world_from_cam, dataset_->ground_truth->world_from_cam);
  EXPECT_GT(e.translation_raw.median, 0.09);
  EXPECT_LT(e.translation_aligned.max, 1e-9);
  EXPECT_LT(e.rotation_aligned_deg.max, 1e-6);
  EXPECT_NEAR(e.rotation_raw_deg.median, 0.01 * 180 / M_PI, 1e-9);
}

TEST_F(Evaluation, DeterministicAndReportHasStableKeys) {
  const EvaluationResult a = Run(Truth()), b = Run(Truth());
  EXPECT_EQ(a.psnr, b.psnr);
  EXPECT_EQ(a.ssim, b.ssim);
  EXPECT_EQ(a.map_points, b.map_points);
  TempDir dir;
  WriteEvaluationReport(dir / "report.json", a);
  std::ifstream f(dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  for (const char* key : {"psnr", "ssim", "coverage", "n_images"}) EXPECT_TRUE(j["summary"].contains(key)) << key;
  EXPECT_EQ(j["summary"]["n_images"], 10);
  EXPECT_DOUBLE_EQ(j["summary"]["psnr"].get<double>(), a.psnr);
  EXPECT_EQ(j["images"].size(), 10u);
  EXPECT_TRUE(j.contains("pose_errors"));
  EXPECT_EQ(j["protocol"]["render"], "points");
  EXPECT_EQ(j["protocol"]["colouring"], "all");
  EXPECT_DOUBLE_EQ(j["protocol"]["voxel_size_m"].get<double>(), 0.05);
  EXPECT_TRUE(j["protocol"]["max_range_m"].is_null());  // no limit
  EXPECT_FALSE(j["protocol"].contains("max_splat_px"));
}

// The scans are coloured a batch at a time (bounded memory on long drives); the map must not
// depend on the batch size, nor on the thread count.
TEST_F(Evaluation, RadianceMapDoesNotDependOnTheBatchOrThreads) {
  const EvaluationInput input = Truth();
  RadianceMapOptions whole;
  whole.batch_scans = 1000;
  const RadianceMap reference = BuildRadianceMap(*dataset_, input.world_from_lidar, input.world_from_cam, input.exposures,
                                                 input.evaluated, whole);
  ASSERT_GT(reference.Size(), 1000u);
  for (int batch : {1, 3, 32}) {
    for (int threads : {1, 2}) {
      RadianceMapOptions o;
      o.batch_scans = batch;
      const int previous = omp_get_max_threads();
      omp_set_num_threads(threads);
      const RadianceMap map = BuildRadianceMap(*dataset_, input.world_from_lidar, input.world_from_cam, input.exposures,
                                               input.evaluated, o);
      omp_set_num_threads(previous);
      ASSERT_EQ(map.Size(), reference.Size()) << batch << " " << threads;
      EXPECT_TRUE(map.xyz == reference.xyz) << batch << " " << threads;
      EXPECT_TRUE(map.radiance == reference.radiance) << batch << " " << threads;
    }
  }
}

TEST_F(Evaluation, ModelPosesAreMatchedByNameAndBadInputIsNamed) {
  // A COLMAP model holding the true poses of frames 2..7 under their names, ids in another order.
  Reconstruction model;
  Camera camera = dataset_->rig.cameras[0].camera;
  camera.camera_id = 3;
  model.AddCamera(camera);
  for (size_t i = 2; i < 8; ++i) {
    Image image;
    image.image_id = static_cast<image_t>(20 - i);
    image.name = dataset_->camera_frames[i].name;
    image.camera_id = 3;
    image.cam_from_world = dataset_->ground_truth->world_from_cam[i].Inverse();
    image.exposure = dataset_->ground_truth->exposures.at(image.name);
    model.AddImage(image);
  }
  TempDir dir;
  WriteModel(dir / "model", model);
  EvaluationInput input = InputFromDataset(*dataset_);
  ApplyModel(ReadModel(dir / "model"), dir / "model", &input);
  const EvaluationResult r = Run(input);
  ASSERT_EQ(r.images.size(), 6u);
  EXPECT_EQ(r.images[0].name, dataset_->camera_frames[2].name);
  EXPECT_LT(r.pose_errors->translation_raw.max, 1e-9);

  Reconstruction strangers = model;
  Reconstruction renamed;
  renamed.AddCamera(camera);
  Image image = strangers.Images().begin()->second;
  image.name = "other_drive_0001.png";
  renamed.AddImage(image);
  EvaluationInput bad = InputFromDataset(*dataset_);
  try {
    ApplyModel(renamed, "MODEL", &bad);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("none of the model's 1 image names matches"), std::string::npos) << e.what();
  }
  Reconstruction wrong_size;
  Camera small = camera;
  small.width = 100;
  wrong_size.AddCamera(small);
  wrong_size.AddImage(strangers.Images().begin()->second);
  EXPECT_THROW(ApplyModel(wrong_size, "MODEL", &bad), FormatError);

  std::map<std::string, double> partial = {{dataset_->camera_frames[0].name, 1.0}};
  EvaluationInput all = InputFromDataset(*dataset_);
  try {
    ApplyExposures(partial, "EXPOSURES", &all);
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("EXPOSURES: no exposure for image " + dataset_->camera_frames[1].name),
              std::string::npos) << e.what();
  }
}

TEST_F(Evaluation, DumpWritesComparisonsPlotAndMap) {
  TempDir dir;
  EvaluationOptions options;
  options.dump_dir = dir / "dump";
  const EvaluationResult r = Evaluate(Truth(), options);
  EXPECT_TRUE(fs::exists(dir / "dump/000000_compare.png"));
  EXPECT_TRUE(fs::exists(dir / "dump/000009_compare.png"));
  std::ifstream svg(dir / "dump/psnr_per_frame.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<polyline"), std::string::npos);
  // The PLY reads back with our own reader: one vertex per map point.
  EXPECT_EQ(ReadScan(dir / "dump/map_rgb.ply").points.size(), r.map_points);
}

}  // namespace
}  // namespace lvba
