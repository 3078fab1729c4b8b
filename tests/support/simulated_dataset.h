#pragma once
// The tests' usual start: a simulated recording written to a folder and loaded back through the
// folder-format loader with every frame kept (no keyframe selection), so that frame i of the
// dataset is frame i of the simulator's ground truth.

#include <string>

#include "dataset/dataset.h"
#include "simulator/simulator.h"

namespace lvba::testing {

Dataset SimulateAndLoadAllFrames(const SimulatorOptions& options, const std::string& dir);

}  // namespace lvba::testing
