#pragma once
// `lvba export-colmap-pcd`: what Colmap-PCD needs to register the images against our LiDAR map.
//   OUT/map.ply              binary little-endian PLY, float x y z normal_x normal_y normal_z, in
//                            the map frame (colmap_pcd_frames.h); voxel-grid centroids, normals
//                            from local PCA, turned towards the scans that saw them
//   OUT/images/              links to the dataset's images (COLMAP image names)
//   OUT/camera.txt           "OPENCV W H fx fy cx cy 0 0 0 0": its LiDAR code reads params[4..7],
//                            so a PINHOLE camera breaks it
//   OUT/mapper_options.txt   --Mapper.init_image_id1 1 and _id2 2 (the init pose is id1's), then
//                            --Mapper.init_image_x/y/z (m) and _roll/_pitch/_yaw (deg) of the
//                            first image, one option per line, for the mapper command line
//   OUT/map_from_world.txt   the map frame from our world frame, row-major 4x4 (import recomputes it)

#include <string>
#include <vector>

#include "dataset/dataset.h"
#include "interop/colmap_pcd_frames.h"

namespace lvba {

struct ColmapPcdExportOptions {
  double voxel_size = 0.04;     // the 3-5 cm
  double normal_radius = 0.15;  // neighbourhood of the PCA normal (m)
  int min_neighbours = 6;       // fewer: no reliable normal, the point is left out
  double min_range = 1.0, max_range = 80.0;
  std::string Check() const;
};

struct ColmapPcdExportSummary {
  size_t map_points = 0;
  Eigen::Vector3d init_position = Eigen::Vector3d::Zero();  // first image, map frame
  RollPitchYaw init_rotation;                               // radians
};

// `world_from_lidar` per dataset LiDAR frame (the dataset's or refined ones). Atomic output;
// `overwrite` as for RunPipeline.
ColmapPcdExportSummary ExportColmapPcd(const Dataset& dataset, const std::vector<Rigid3d>& world_from_lidar,
                                       const ColmapPcdExportOptions& options, const std::string& out_dir,
                                       bool overwrite = false);

}  // namespace lvba
