#pragma once
// What 3D Gaussian Splatting, gsplat and nerfstudio read from `lvba run`'s output folder, so a
// trainer can be pointed at OUT as it is:
//   images/<name>       every image of the model under its images.txt name: a link to the source
//                       when the camera has no distortion, otherwise undistorted onto the PINHOLE
//                       camera with the same fx fy cx cy (image/undistort.h). sparse/0 and
//                       database.db describe a PINHOLE camera whenever the rig's model is another
//                       one (their 2D points undistorted alike); with normalize_exposure each
//                       image is divided by its eps (relative to frame 0's) and written.
//   depths/<stem>.png   16-bit PNG, millimetres along the camera's z axis, 0 = no depth: the
//                       nearest LiDAR point per pixel from the scans within +-depth_window of the
//                       image's nearest scan, placed by the refined LiDAR poses.
//   transforms.json     nerfstudio's layout (process_data/colmap_utils.py, colmap_to_json):
//                       camera_model OPENCV with k = p = 0, fl_x fl_y cx cy w h, frames with
//                       file_path ./images/<name>, transform_matrix = COLMAP's camera-to-world
//                       with its y and z columns negated (OpenCV -> OpenGL axes), colmap_im_id,
//                       depth_file_path; world = lvba's metric LiDAR world (z up already), so no
//                       axis swap is applied and "applied_transform" says so (identity).
//   sparse_pc.ply       the coloured initial cloud transforms.json names: init_points points of
//                       the exposure-compensated map (every k-th voxel), binary PLY.

#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "evaluation/radiance_map.h"
#include "scene/reconstruction.h"

namespace lvba {

struct TrainerOutputOptions {
  bool images = true;
  bool depths = true;
  int depth_window = 2;  // scans on each side of the image's nearest one
  bool transforms_json = true;
  int init_points = 200000;  // 0: no sparse_pc.ply
  bool normalize_exposure = false;
  std::string Check() const;
};

// Writes the files above into `dir`. `model` is the exported model (image id = frame + 1, its
// camera already undistorted when `options.images`); exposures and poses per dataset frame.
void WriteTrainerOutputs(const Dataset& dataset, const Reconstruction& model, const std::vector<Rigid3d>& world_from_lidar,
                         const RadianceMap& map, const TrainerOutputOptions& options, const std::string& dir);

}  // namespace lvba
