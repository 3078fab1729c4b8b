#pragma once
// Stage 2 of the pipeline on a Dataset: image pyramids, the pose priors (the LiDAR trajectory after
// LiDAR BA, interpolated at each image time, times lidar_from_cam), and the photometric visual BA
// starting from the camera poses the LiDAR stage produced (eq. 1).

#include <vector>

#include "dataset/dataset.h"
#include "pipeline/lidar_stage.h"
#include "visual/visual_ba.h"

namespace lvba {

struct VisualStageResult {
  std::vector<Rigid3d> world_from_cam;  // per camera frame
  std::vector<double> exposures;        // per camera frame, first 1
  VisualBAResult ba;                    // scene: image ids are camera frame indices, names the frames'
};

// What the visual BA reads of a dataset and the LiDAR stage: the image pyramids (options'
// levels and blur), each frame's nearest LiDAR frame, the plane points and the visibility map
// (pointers into `dataset` and `lidar`, which must outlive the result).
VisualFrames LoadVisualFrames(const Dataset& dataset, const LidarStageResult& lidar, const VisualBAOptions& options);

// Per camera frame, where the LiDAR puts the camera: the LiDAR trajectory (world_from_lidar per
// LiDAR frame) interpolated at the image time, times its camera's lidar_from_cam; cam_from_world.
std::vector<Rigid3d> LidarCameraPriors(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar);

// What the visual BA's corrections are for each rig camera (index as in the rig): its own
// correction cam_from_cam' (lidar_from_cam' = lidar_from_cam * own^-1): D for the first camera,
// for a rigid rig's others their E after D carried from the first camera's frame; and the
// transform that takes D out of its images (world_from_cam * without_d) and keeps E (the rig's
// relative calibration).
struct CameraCorrections {
  std::vector<Rigid3d> own, without_d;
};
CameraCorrections RigCameraCorrections(const Rig& rig, const VisualBAResult& ba);

VisualStageResult RunVisualStage(const Dataset& dataset, const LidarStageResult& lidar, const VisualBAOptions& options);

}  // namespace lvba
