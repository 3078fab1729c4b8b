#include "support/simulated_dataset.h"

#include "dataset/dataset_loader.h"

namespace lvba::testing {

Dataset SimulateAndLoadAllFrames(const SimulatorOptions& options, const std::string& dir) {
  Simulate(options, dir);
  DatasetLoadOptions load;
  load.select_keyframes = false;
  return LoadDataset(dir, load);
}

}  // namespace lvba::testing
