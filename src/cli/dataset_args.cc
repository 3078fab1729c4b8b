#include "cli/dataset_args.h"

#include <CLI/CLI.hpp>

namespace lvba {

void AddDatasetOptions(CLI::App* cmd, DatasetArgs* args) {
  cmd->add_option("--dataset", args->dir, "dataset folder")->required();
  cmd->add_option("--format", args->load.format, "auto, folder, kitti_raw, kitti_odometry or fastlivo2")->capture_default_str();
  cmd->add_option("--frames", args->frames, "camera frame range a:b (b exclusive)");
  cmd->add_option("--images", args->load.image_list, "file of image names: only these camera frames (a chunk)");
  cmd->add_option("--initial-poses", args->load.initial_poses, "kitti_odometry: TUM world_from_lidar initial poses");
  cmd->add_flag("!--no-keyframes", args->load.select_keyframes, "keep every camera frame in the range");
}

Dataset LoadFromArgs(DatasetArgs* args) {
  if (!args->frames.empty()) ParseFrameRange(args->frames, &args->load);
  return LoadDataset(args->dir, args->load);
}

}  // namespace lvba
