#pragma once
// `lvba import-colmap-pcd`: Colmap-PCD's result back in our world frame and image names, as a
// model `lvba eval --model` judges on the same frames.
//   model     its COLMAP sparse model: images hold cam_from_world in its internal frame
//             (colmap_pcd_frames.h); matched to our frames by image name
//   pose.ply  what its GUI saves: ASCII PLY, one vertex per image id 1..N with x y z (map frame,
//             m) and roll pitch yaw (radians, R_map_from_body = Rz Ry Rx), "nan" for an image it
//             did not register. Image ids are COLMAP's feature_extractor order, i.e. the image
//             names sorted, which is how the vertices are matched to our frames.
// The result: our camera (id 1), image i + 1 per registered camera frame i, no points.

#include <string>

#include "dataset/dataset.h"
#include "scene/reconstruction.h"

namespace lvba {

Reconstruction ImportColmapPcdModel(const Reconstruction& colmap_pcd_model, const Dataset& dataset);
// Throws FormatError naming the file and line.
Reconstruction ImportColmapPcdPosePly(const std::string& path, const Dataset& dataset);

}  // namespace lvba
