#include "cli/dataset_args.h"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <tuple>

#include "util/error.h"
#include "util/text_lines.h"

namespace lvba {

void AddDatasetOptions(CLI::App* cmd, DatasetArgs* args) {
  cmd->add_option("--dataset", args->dir, "dataset folder, or a ROS1 .bag file")->required();
  cmd->add_option("--format", args->load.format, "auto, folder, kitti_raw, kitti_odometry, fastlivo2 or rosbag")->capture_default_str();
  cmd->add_option("--frames", args->frames, "camera frame range a:b (b exclusive)");
  cmd->add_option("--images", args->load.image_list, "file of image names: only these camera frames (a chunk)");
  cmd->add_option("--initial-poses", args->load.initial_poses,
                  "kitti_odometry: TUM world_from_lidar initial poses; rosbag: TUM poses replacing the pose topic");
  cmd->add_flag("!--no-keyframes", args->load.select_keyframes, "keep every camera frame in the range");
  cmd->add_option("--cameras", args->load.kitti_cameras, "kitti_raw: cameras of the rig, e.g. 2,3 (default 2)")
      ->delimiter(',');
  cmd->add_option("--perturb-cameras", args->perturb_cameras,
                  "T_M,R_DEG: add lvba simulate's pose noise to every input camera pose (a bad start, for tests)");
  AddRosbagOptions(cmd, &args->load.rosbag);
}

void AddRosbagOptions(CLI::App* cmd, RosbagOptions* rosbag) {
  cmd->add_option("--rig", rosbag->rig_path, "rosbag: rig.yaml (default: rig.yaml beside the bag)");
  cmd->add_option("--lidar-topic", rosbag->lidar_topic, "rosbag: PointCloud2 or livox CustomMsg topic (default: the only one)");
  cmd->add_option("--image-topic", rosbag->image_topic, "rosbag: Image or CompressedImage topic (default: the only one)");
  cmd->add_option("--pose-topic", rosbag->pose_topic, "rosbag: Odometry or PoseStamped topic (default: the only one)");
  cmd->add_option("--bag-cache", rosbag->cache_dir, "rosbag: folder for the unpacked frames (default: BAG.lvba)");
}

std::vector<std::string> RosbagArgs(const RosbagOptions& rosbag) {
  std::vector<std::string> args;
  const auto add = [&](const char* flag, const std::string& value, bool is_path) {
    if (!value.empty()) args.insert(args.end(), {flag, is_path ? std::filesystem::absolute(value).string() : value});
  };
  add("--rig", rosbag.rig_path, true);
  add("--lidar-topic", rosbag.lidar_topic, false);
  add("--image-topic", rosbag.image_topic, false);
  add("--pose-topic", rosbag.pose_topic, false);
  add("--bag-cache", rosbag.cache_dir, true);
  return args;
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
