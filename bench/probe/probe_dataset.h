#pragma once
// The probes' input: a simulated recording with every frame (no keyframe selection) and its
// ground truth (gt/), which every probe measures against.

#include <optional>
#include <string>

#include <cstdio>

#include "dataset/dataset_loader.h"

namespace lvba {

// The dataset at `path`, or nothing (the reason printed to stderr) when it has no ground truth.
inline std::optional<Dataset> LoadProbeDataset(const std::string& path) {
  DatasetLoadOptions load;
  load.select_keyframes = false;
  Dataset d = LoadDataset(path, load);
  if (!d.ground_truth) {
    std::fprintf(stderr, "%s: no ground truth (gt/): a probe needs a simulated recording\n", path.c_str());
    return std::nullopt;
  }
  return d;
}

}  // namespace lvba
