#pragma once
// Stage 3 of the pipeline on a Dataset: every image aligned to the LiDAR map coloured by the
// other images (visual/map_alignment.h), after the patch BA. The map is built from the raw scans
// at the LiDAR BA's poses, as the colorize-and-render evaluation builds its own.

#include <vector>

#include "dataset/dataset.h"
#include "visual/map_alignment.h"

namespace lvba {

// Moves `world_from_cam` (per camera frame) in place; `min_range` drops the vehicle's own returns.
// Each image's prior is the LiDAR trajectory at its time times its camera's lidar_from_cam and the
// visual BA's extrinsic correction D (as the visual BA's priors: world_from_cam = world_from_lidar
// * lidar_from_cam * D^-1). With `rigid_shots` a shot's images move as one, at their relative
// poses in `world_from_cam`, under the prior of the rig's first camera (D is that camera's).
MapAlignmentResult RunMapAlignment(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar,
                                   const Rigid3d& correction, const std::vector<double>& exposures, double min_range,
                                   bool rigid_shots, const MapAlignmentOptions& options,
                                   std::vector<Rigid3d>* world_from_cam);

}  // namespace lvba
