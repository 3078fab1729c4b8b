// alignment_bias_probe DATASET [key=value ...]
//
// Where does the map alignment's common-mode bias come from? On a simulated recording (LiDAR at
// ground truth: `lvba simulate --lidar-drift 0,0`) runs the map alignment alone, from the
// recording's input cameras or from the truth, with options given as key=value:
//   voxel=0.05 blur=2,1 huber=12 rounds=2 hold=0|1 prior_t=0.02 prior_r=0.5 start=input|truth
// and prints the cameras' mean signed error in their own axes (x right, y down, z forward, cm),
// the median errors, and the evaluation's PSNR at the aligned and the true poses, with the paper's
// colouring and held out.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "evaluation/evaluator.h"
#include "pipeline/alignment_stage.h"
#include "pipeline/lidar_stage.h"
#include "probe_dataset.h"

namespace lvba {
namespace {

int Main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: alignment_bias_probe DATASET [key=value ...]\n");
    return 2;
  }
  const std::optional<Dataset> loaded = LoadProbeDataset(argv[1]);
  if (!loaded) return 2;
  const Dataset& d = *loaded;
  MapAlignmentOptions options;
  options.hold_mean_rotation = options.hold_mean_translation = false;
  bool from_truth = false;
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    const size_t eq = arg.find('=');
    const std::string key = arg.substr(0, eq), value = arg.substr(eq + 1);
    if (key == "voxel") options.voxel_size = std::stod(value);
    else if (key == "huber") options.huber = std::stod(value);
    else if (key == "rounds") options.rounds_per_level = std::stoi(value);
    else if (key == "hold") options.hold_mean_rotation = options.hold_mean_translation = value == "1";
    else if (key == "prior_t") options.prior_translation_m = std::stod(value);
    else if (key == "prior_r") options.prior_rotation_deg = std::stod(value);
    else if (key == "start") from_truth = value == "truth";
    else if (key == "blur") {
      options.blur_sigmas.clear();
      std::stringstream s(value);
      for (std::string item; std::getline(s, item, ',');) options.blur_sigmas.push_back(std::stod(item));
    } else {
      std::fprintf(stderr, "unknown key %s\n", key.c_str());
      return 2;
    }
  }
  LidarStageOptions lidar_options;
  lidar_options.skip_ba = true;
  const LidarStageResult lidar = RunLidarStage(d, lidar_options);
  std::vector<double> exposures;
  std::vector<Rigid3d> poses;
  for (size_t i = 0; i < d.camera_frames.size(); ++i) {
    exposures.push_back(d.ground_truth->exposures.at(d.camera_frames[i].name));
    poses.push_back(from_truth ? d.ground_truth->world_from_cam[i] : d.camera_frames[i].world_from_cam);
  }
  RunMapAlignment(d, lidar.world_from_lidar, Rigid3d(), exposures, 0.0, false, options, &poses);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<double> errors, turns;
  Eigen::Vector3d mean_turn = Eigen::Vector3d::Zero();  // deg, camera axes
  for (size_t i = 0; i < poses.size(); ++i) {
    const Rigid3d& truth = d.ground_truth->world_from_cam[i];
    mean += truth.rotation.inverse() * (poses[i].translation - truth.translation);
    const Eigen::AngleAxisd turn(truth.rotation.inverse() * poses[i].rotation);
    mean_turn += turn.axis() * turn.angle() * 180 / M_PI;
    errors.push_back(TranslationDifference(poses[i], truth));
    turns.push_back(RotationDifferenceDeg(poses[i].rotation, truth.rotation));
  }
  mean /= poses.size();
  mean_turn /= poses.size();
  std::sort(errors.begin(), errors.end());
  std::sort(turns.begin(), turns.end());
  auto psnr = [&](const std::vector<Rigid3d>& p, bool held_out) {
    EvaluationInput in = InputFromDataset(d);
    in.world_from_cam = p;
    in.exposures = exposures;
    EvaluationOptions evaluation;
    evaluation.held_out = held_out;
    return Evaluate(in, evaluation).psnr;
  };
  std::printf("mean error (camera axes, cm) x %.2f y %.2f z %.2f, turn (deg) %.3f %.3f %.3f; median |error| %.2f cm %.3f deg; PSNR %.3f (truth %.3f), "
              "held out %.3f (truth %.3f)\n",
              100 * mean.x(), 100 * mean.y(), 100 * mean.z(), mean_turn.x(), mean_turn.y(), mean_turn.z(), 100 * errors[errors.size() / 2], turns[turns.size() / 2],
              psnr(poses, false), psnr(d.ground_truth->world_from_cam, false), psnr(poses, true),
              psnr(d.ground_truth->world_from_cam, true));
  return 0;
}

}  // namespace
}  // namespace lvba

int main(int argc, char** argv) { return lvba::Main(argc, argv); }
