#pragma once
// The tests' usual start: a simulated recording written to a folder and loaded back through the
// folder-format loader with every frame kept (no keyframe selection), so that frame i of the
// dataset is frame i of the simulator's ground truth.

#include <cstdint>
#include <string>

#include "dataset/dataset.h"
#include "simulator/simulator.h"

namespace lvba::testing {

Dataset SimulateAndLoadAllFrames(const SimulatorOptions& options, const std::string& dir);

// The visual tests' street: 16 frames of 320x240, LiDAR poses without drift (at ground truth),
// exposures over [0.6, 1.4], camera poses off by `pose_noise_m` / `pose_noise_deg` per frame.
SimulatorOptions SmallStreet(uint64_t seed, double pose_noise_m, double pose_noise_deg);

}  // namespace lvba::testing
