#pragma once
// The planar feature points LiDAR BA hands to the visual BA (paper Sec. II-B, II-C-1): points of
// plane voxels at the optimised poses, thinned to one per `spacing` cell per voxel, each with its
// voxel's plane normal (facing the scans that saw it) and the scans whose points it came from
// (so scene point generation can take "points captured when the LiDAR was close to this camera").

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidar/plane_voxel_map.h"

namespace lvba {

struct PlanePoint {
  Eigen::Vector3d xyz;     // world frame
  Eigen::Vector3d normal;  // unit, towards the observing scans
  std::vector<uint32_t> scans;  // sorted
};

std::vector<PlanePoint> ExtractPlanePoints(const std::vector<PlaneVoxel>& voxels,
                                           const std::vector<std::vector<Eigen::Vector3d>>& scans,
                                           const std::vector<Rigid3d>& world_from_scan, double spacing);

// Binary little-endian PLY of the points with their normals (float x y z nx ny nz), written
// atomically: `lvba lidar-ba`'s plane_points.ply.
void WritePlanePointsPly(const std::string& path, const std::vector<PlanePoint>& points);

}  // namespace lvba
