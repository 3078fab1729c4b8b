#pragma once
// The dataset options every command that reads a dataset shares (--dataset, --format, --frames, ...).

#include <string>

#include "dataset/dataset_loader.h"

namespace CLI {
class App;
}

namespace lvba {

struct DatasetArgs {
  std::string dir, frames;
  DatasetLoadOptions load;
};

void AddDatasetOptions(CLI::App* cmd, DatasetArgs* args);
Dataset LoadFromArgs(DatasetArgs* args);

}  // namespace lvba
