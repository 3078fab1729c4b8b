#pragma once
// COLMAP 3.8 sparse model as little-endian binary: cameras.bin, images.bin, points3D.bin.
//   cameras.bin:  u64 n; n x {u32 camera_id, i32 model_id, u64 width, u64 height, f64 params[]}
//   images.bin:   u64 n; n x {u32 image_id, f64 qw qx qy qz, f64 tx ty tz, u32 camera_id,
//                 name + NUL, u64 num_points2D, num_points2D x {f64 x, f64 y, u64 point3D_id}}
//   points3D.bin: u64 n; n x {u64 point3D_id, f64 x y z, u8 r g b, f64 error, u64 track_length,
//                 track_length x {u32 image_id, u32 point2D_idx}}
// The quaternion is cam_from_world, w first; an unobserved 2D point has point3D_id 2^64 - 1.

#include <string>

#include "scene/reconstruction.h"

namespace lvba {

void ReadModelBinary(const std::string& dir, Reconstruction* reconstruction);
void WriteModelBinary(const std::string& dir, const Reconstruction& reconstruction);

}  // namespace lvba
