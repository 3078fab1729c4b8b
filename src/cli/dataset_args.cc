#include "cli/dataset_args.h"

#include <CLI/CLI.hpp>

#include <tuple>

#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {

void AddDatasetOptions(CLI::App* cmd, DatasetArgs* args) {
  cmd->add_option("--dataset", args->dir, "dataset folder")->required();
  cmd->add_option("--format", args->load.format, "auto, folder, kitti_raw, kitti_odometry or fastlivo2")->capture_default_str();
  cmd->add_option("--frames", args->frames, "camera frame range a:b (b exclusive)");
  cmd->add_option("--images", args->load.image_list, "file of image names: only these camera frames (a chunk)");
  cmd->add_option("--initial-poses", args->load.initial_poses, "kitti_odometry: TUM world_from_lidar initial poses");
  cmd->add_flag("!--no-keyframes", args->load.select_keyframes, "keep every camera frame in the range");
  cmd->add_option("--perturb-cameras", args->perturb_cameras,
                  "T_M,R_DEG: add lvba simulate's pose noise to every input camera pose (a bad start, for tests)");
}

std::pair<double, double> ParsePair(const std::string& text, const std::string& option) {
  const size_t comma = text.find(',');
  double a, b;
  if (comma == std::string::npos || !ParseDouble(text.substr(0, comma), &a) || !ParseDouble(text.substr(comma + 1), &b)) {
    throw OptionError(option + ": expected two numbers 'A,B', got '" + text + "'");
  }
  return {a, b};
}

Dataset LoadFromArgs(DatasetArgs* args) {
  if (!args->frames.empty()) ParseFrameRange(args->frames, &args->load);
  if (!args->perturb_cameras.empty()) {
    std::tie(args->load.perturb_cameras_m, args->load.perturb_cameras_deg) = ParsePair(args->perturb_cameras, "--perturb-cameras");
  }
  return LoadDataset(args->dir, args->load);
}

}  // namespace lvba
