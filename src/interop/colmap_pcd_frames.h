#pragma once
// The frames Colmap-PCD (a COLMAP 3.8 fork that registers images against a LiDAR map) works in,
// and how ours map onto them. Measured on Colmap-PCD 9cd7d9b (docs/interop.md):
//   map frame       its LiDAR map (map.ply) and init pose: x front, y left, z up. We use the
//                   first camera's body frame (below), so image 1's init pose is all zero: its
//                   pair initialisation assumes image 1 at the origin (ColmapPcdMapFromWorld).
//   internal frame  its COLMAP model's world frame: x_int = -y_map, y_int = -z_map, z_int = x_map.
//   body frame      a camera's orientation as Colmap-PCD prints it (init pose, pose.ply): x front,
//                   y left, z up; R_map_from_body = Rz(yaw) Ry(pitch) Rx(roll); all zero is a
//                   camera at the map origin, level, looking along +x.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dataset/dataset.h"
#include "geometry/rigid3.h"

namespace lvba {

// int_from_map (also the camera's cam_from_body with the axes named alike).
Eigen::Matrix3d ColmapPcdInternalFromMap();

// The map frame of a dataset (the first camera's body frame, see above). Deterministic, so export
// and import agree without a side file.
Rigid3d ColmapPcdMapFromWorld(const Dataset& dataset);

struct RollPitchYaw {
  double roll = 0, pitch = 0, yaw = 0;  // radians
};
// R = Rz(yaw) Ry(pitch) Rx(roll) and back (pitch in [-pi/2, pi/2]).
Eigen::Matrix3d RotationFromRollPitchYaw(const RollPitchYaw& rpy);
RollPitchYaw RollPitchYawFromRotation(const Eigen::Matrix3d& r);

// A camera's map_from_body <-> our world_from_cam.
Rigid3d WorldFromCamFromMapBody(const Rigid3d& map_from_world, const Eigen::Matrix3d& map_from_body_rotation,
                                const Eigen::Vector3d& position_in_map);
void MapBodyFromWorldFromCam(const Rigid3d& map_from_world, const Rigid3d& world_from_cam, Eigen::Matrix3d* map_from_body,
                             Eigen::Vector3d* position_in_map);

}  // namespace lvba
