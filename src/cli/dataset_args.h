#pragma once
// The dataset options every command that reads a dataset shares (--dataset, --format, --frames, ...).

#include <string>
#include <utility>
#include <vector>

#include "dataset/dataset_loader.h"

namespace CLI {
class App;
}

namespace lvba {

struct DatasetArgs {
  std::string dir, frames, perturb_cameras;
  DatasetLoadOptions load;
};

// "A,B" -> two numbers, for options like --pose-noise T_M,R_DEG; OptionError naming `option`.
std::pair<double, double> ParsePair(const std::string& text, const std::string& option);

void AddDatasetOptions(CLI::App* cmd, DatasetArgs* args);
// --rig, --lidar-topic, --image-topic, --pose-topic, --bag-cache (part of AddDatasetOptions; also
// for merge-chunks, which reloads the dataset).
void AddRosbagOptions(CLI::App* cmd, RosbagOptions* rosbag);
// The same options again as arguments (absolute paths), for the `lvba run` of each chunk.
std::vector<std::string> RosbagArgs(const RosbagOptions& rosbag);
Dataset LoadFromArgs(DatasetArgs* args);

}  // namespace lvba
