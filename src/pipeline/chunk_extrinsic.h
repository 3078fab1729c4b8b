#pragma once
// One camera-LiDAR extrinsic for a chunked recording. Each chunk's visual BA estimates its own
// correction D of the rig's extrinsic (the camera priors are world_from_lidar * lidar_from_cam *
// D^-1) and its cameras follow it; D is a property of the rig, not of a stretch of road, and short
// chunks estimate it poorly (0.12 and 0.37 deg on two 8-shot KITTI chunks; 0.48 deg on one
// 20-frame simulated chunk whose truth is 0). Once the hierarchy places every chunk by its LiDAR
// poses, those differences are the cameras' seams. The merge therefore puts every chunk's cameras
// on one correction: the frame-weighted median of the chunks' D, per component of its rotation
// vector and translation (each D as its run kept it: identity where its evidence test held it),
// applied as cam * D_k * median^-1. A median, not a mean: one chunk's false estimate must not
// turn every camera of the drive (the 0.48 deg above moved a mean by 0.1 deg).

#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "geometry/rigid3.h"
#include "pipeline/chunk_plan.h"

namespace lvba {

struct RecordingExtrinsic {
  Rigid3d mean_correction;              // the recording's D (the weighted median)
  std::vector<Rigid3d> chunk_correction;  // each chunk's own D (identity where its run had none)
  // Per chunk: the right factor that moves its cameras onto the mean: D_k * mean^-1.
  std::vector<Rigid3d> camera_fix;
};

// Reads each chunk's D from its report.json (extrinsic_correction.refined_lidar_from_cam_row_major
// against the rig's first camera). A report without one (--skip-visual-ba) counts as identity; a
// damaged one throws FormatError naming it.
RecordingExtrinsic MeanChunkExtrinsic(const Dataset& dataset, const ChunkPlan& plan, const std::vector<std::string>& run_dirs);

}  // namespace lvba
