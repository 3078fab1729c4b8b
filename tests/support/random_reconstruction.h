#pragma once
// Random but consistent reconstructions for property tests of the COLMAP I/O: every camera model,
// images with many keypoints (observed and not), points with tracks, normals and exposures.

#include <cstdint>

#include "scene/reconstruction.h"

namespace lvba::testing {

struct RandomReconstructionOptions {
  int num_cameras = 3;
  int num_images = 6;
  int num_points = 40;
  int keypoints_per_image = 30;
  // Fraction of points given a normal (the side file must cope with partial coverage).
  double normal_fraction = 0.5;
};

Reconstruction MakeRandomReconstruction(uint32_t seed, const RandomReconstructionOptions& options = {});

// Field-by-field equality with an explanation of the first difference (empty when equal).
// Quaternions compare up to sign (q and -q are the same rotation).
std::string DescribeDifference(const Reconstruction& a, const Reconstruction& b,
                               bool compare_side_data = true);

}  // namespace lvba::testing
